"""The whole job, ``cranktrain run``: every analysis the engine file supports, cached by stage.

Stages run in dependency order; each one's result is stored under ``OUT/cache`` with a key made
of everything it depends on (:mod:`cranktrain.study.store`: the engine file and the files it
refers to, the settings, the upstream keys), so a rerun with, say, a different speed list
recomputes only what the speeds touch.  A cached entry is used only when it matches its
checksum; a damaged one is recomputed with a one-line notice.  The final per-stage results
are copied to ``OUT/<stage>.nc`` (independent copies: editing one leaves the cache intact) and
the report is written to ``OUT/report.html``; every file is written atomically, and one run
at a time holds the output folder (:func:`~cranktrain.study.store.output_lock`).
"""

from __future__ import annotations

import json
import math
import platform
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from cranktrain import __version__
from cranktrain.results import atomic_path, write_dataset
from cranktrain.spec.engine import Engine
from cranktrain.study import store
from cranktrain.study.bearing_stage import stage_bearings
from cranktrain.study.crankshaft_stages import stage_crankshaft
from cranktrain.study.fidelity import FIDELITIES, Fidelity
from cranktrain.study.stage_cache import (
    RunContext,
    dataset_stage,
    stage_done,
    stage_started,
)
from cranktrain.study.store import Store


def sweep_speeds(engine: Engine, fidelity: Fidelity, step: float | None = None) -> np.ndarray:
    """Speeds [rad/s] of a sweep: the operating range at `step` (default: the fidelity's or the
    file's step), always including both ends and the rated speed."""
    op = engine.operating
    grid = op.speed_grid(step or fidelity.sweep_step)
    ends = np.array([op.speed_max, op.rated_speed])
    # a grid point that is an end or the rated speed but for round-off (1000 rpm + 100 x 50 rpm
    # is not 6000 rpm in rad/s: the v8 at standard fidelity) would be swept twice
    grid = grid[~np.isclose(grid[:, None], ends[None, :], rtol=1e-9, atol=0.0).any(axis=1)]
    return np.unique(np.concatenate([grid, ends]))


def stage_rigid(ctx: RunContext) -> None:
    """Rigid crank train at rated speed (full detail) and over the sweep speeds."""
    if ctx.engine.layout == "opposed-piston":
        _stage_opposed(ctx)
        return
    from cranktrain.core.rigid import rigid_analysis

    res_deg = math.degrees(ctx.fidelity.resolution)
    rated = ctx.engine.operating.rated_speed
    dataset_stage(
        ctx,
        "rigid",
        lambda: rigid_analysis(ctx.engine, rated, res_deg),
        resolution=res_deg,
        speed=rated,
    )
    dataset_stage(
        ctx,
        "rigid_sweep",
        lambda: rigid_analysis(ctx.engine, ctx.speeds, res_deg),
        resolution=res_deg,
        speeds=ctx.speeds,
    )


def _stage_opposed(ctx: RunContext) -> None:
    """Opposed-piston engines: exact two-piston model at the rated and maximum-torque speeds and
    over the sweep, with the closed-form mean-torque model and self-balance."""
    from cranktrain.core.opposed.analysis import opposed_analysis

    op = ctx.engine.operating
    n = round(2 * math.pi / ctx.fidelity.resolution)
    points = sorted({op.rated_speed, op.max_torque_speed or op.rated_speed})
    dataset_stage(
        ctx, "opposed", lambda: opposed_analysis(ctx.engine, points, n=n), n=n, speeds=points
    )
    dataset_stage(
        ctx,
        "opposed_sweep",
        lambda: opposed_analysis(ctx.engine, ctx.speeds, n=n),
        n=n,
        speeds=ctx.speeds,
    )


def stage_design(ctx: RunContext) -> None:
    """The design study (DOE, sensitivity, optimum) when the engine file has a ``[design]`` section."""
    if ctx.engine.layout != "opposed-piston" or ctx.engine.section("design") is None:
        return
    from cranktrain.study.design import run_design_study

    dataset_stage(ctx, "design", lambda: run_design_study(ctx.engine, scheduler=ctx.scheduler))


def _torsion_crankshaft(ctx: RunContext):
    """The reduced body the ``[torsion]`` model condenses (``crankshaft = "reduced"``) and the
    stage key it depends on, or ``(None, ())`` for a model from user values."""
    spec = ctx.engine.section("torsion")
    if spec is None or spec.crankshaft != "reduced":
        return None, ()
    if "reduced_body" not in ctx.objects:
        from cranktrain.errors import EngineSpecError

        raise EngineSpecError(
            "torsion.crankshaft: 'reduced' needs a [crankshaft] section with a crankshaft "
            "material (E, nu) so that the pipeline can build the reduced body"
        )
    return ctx.objects["reduced_body"], ("reduce",)


def stage_torsion(ctx: RunContext) -> None:
    """Torsional vibration over the operating range (engines with a ``[torsion]`` section);
    with ``[torsion] crankshaft = "reduced"`` on the crankshaft condensed from the reduction
    stage's reduced body (so this stage runs after it)."""
    spec = ctx.engine.section("torsion")
    if spec is None:
        return
    from cranktrain.dynamics.torsion.analysis import engine_torsion_analysis

    body, depends = _torsion_crankshaft(ctx)
    speeds = ctx.engine.operating.speed_grid(ctx.fidelity.torsion_step)
    res_deg = math.degrees(ctx.fidelity.resolution)
    dataset_stage(
        ctx,
        "torsion",
        lambda: engine_torsion_analysis(ctx.engine, speeds, res_deg, reduced_body=body),
        depends=depends,
        resolution=res_deg,
        speeds=speeds,
    )


def stage_m53(ctx: RunContext) -> None:
    """IACS UR M53 acceptability over the sweep speeds (inline engines with a ``[crankshaft]``)."""
    e = ctx.engine
    mat = e.materials.get("crankshaft")
    if (
        e.layout == "opposed-piston"
        or e.crankshaft is None
        or mat is None
        or mat.tensile_strength is None
    ):
        return
    from cranktrain.durability.m53_engine import m53_dataset

    body, depends = _torsion_crankshaft(ctx)
    res_deg = math.degrees(ctx.fidelity.resolution)
    dataset_stage(
        ctx,
        "m53",
        lambda: m53_dataset(e, ctx.speeds, resolution=res_deg, reduced_body=body),
        depends=depends,
        resolution=res_deg,
        speeds=ctx.speeds,
    )


def stage_fillet_convergence(ctx: RunContext) -> None:
    """The discretisation error of the fillet stress at the run's mesh resolution: the crank
    bays' fillet stress concentration factors over three fillet refinements ending at the
    run's (:mod:`cranktrain.durability.fillet_error`)."""
    e, fid = ctx.engine, ctx.fidelity
    if "reduced_body" not in ctx.objects:
        return
    from cranktrain.durability.fillet_error import fillet_convergence, fillet_levels

    dataset_stage(
        ctx,
        "fillet_convergence",
        lambda: fillet_convergence(
            e,
            size=fid.mesh_size,
            factors=fillet_levels(fid.fillet_size_factor),
            at=fid.fillet_size_factor,
            quiet=ctx.quiet,
        ),
        size=fid.mesh_size,
        fillet_size_factor=fid.fillet_size_factor,
        method=2,
    )


def stage_durability(ctx: RunContext) -> None:
    """Flexible dynamics at rated speed, then the durability sweep: steady state, fillet stresses
    and fatigue safety factor at every speed, on Dask (per-speed files: resumable;
    :mod:`cranktrain.study.durability_stage`)."""
    if "reduced_body" not in ctx.objects:
        return
    from cranktrain.durability.engine_fatigue import fatigue_settings
    from cranktrain.study.durability_stage import (
        STRESS_SNAPSHOTS,
        durability_sweep,
        rated_dynamics,
        sweep_folder,
    )

    e, fid = ctx.engine, ctx.fidelity
    fatigue = fatigue_settings(e)  # a bad [durability] input fails here, before the sweep
    n_angles = round(e.cycle_angle / fid.resolution)
    rbody = str(ctx.store.path("reduce", ctx.keys["reduce"], "rbody.h5"))
    dataset_stage(
        ctx,
        "dynamics",
        lambda: rated_dynamics(e, rbody, harmonics=fid.harmonics, resolution=fid.resolution),
        depends=("reduce",),
        harmonics=fid.harmonics,
        n_angles=n_angles,
        stress_snapshots=STRESS_SNAPSHOTS,
    )
    speeds = (
        sweep_speeds(e, fid, fid.durability_step) if ctx.speeds_given is None else ctx.speeds_given
    )
    folder = sweep_folder(
        ctx.store.root,
        e,
        ctx.keys["reduce"],
        harmonics=fid.harmonics,
        n_angles=n_angles,
        fatigue=fatigue,
    )
    t0 = time.perf_counter()
    ds, cached = durability_sweep(
        e,
        rbody,
        speeds,
        folder,
        harmonics=fid.harmonics,
        n_angles=n_angles,
        node_sets=ctx.objects["mesh"].node_sets,
        fillet_convergence=ctx.results.get("fillet_convergence"),
        scheduler=ctx.scheduler,
        quiet=ctx.quiet,
        started=lambda: stage_started(ctx, "durability"),
        fatigue=fatigue,
    )
    out = ctx.out_dir / "durability.nc"
    write_dataset(ds, out)
    ctx.results["durability"] = ds
    stage_done(ctx, "durability", t0, cached, out)


STAGES: list[tuple[str, Callable[[RunContext], None]]] = [
    ("rigid crank train", stage_rigid),
    ("journal bearings", stage_bearings),
    ("design study", stage_design),
    ("crankshaft FE model", stage_crankshaft),
    ("torsional vibration", stage_torsion),  # after the reduction: may use the reduced body
    ("UR M53 over speed", stage_m53),  # uses the torsional model
    ("fillet stress convergence", stage_fillet_convergence),
    ("flexible dynamics and durability over speed", stage_durability),
]


def run_pipeline(
    engine: Engine,
    out_dir: str | Path,
    *,
    fidelity: str = "draft",
    speeds=None,
    modes: int | None = None,
    scheduler: str | None = None,
    quiet: bool = False,
    lock: bool = True,
) -> RunContext:
    """Run every stage the engine supports; results in ``OUT/<stage>.nc`` (the report is made
    from the returned context by :mod:`cranktrain.report.job_report`).

    Parameters
    ----------
    engine : Engine
    out_dir : path
        Output folder (created); its ``cache`` subfolder makes reruns incremental.
    fidelity : {"draft", "standard", "fine"}
    speeds : array_like, optional
        Sweep speeds [rad/s]; default: the engine's operating range (see :func:`sweep_speeds`).
    modes : int, optional
        Number of modes (``--modes``) over the engine file's and the fidelity's
        (:func:`~cranktrain.flex.crankshaft_fe.mode_count`).
    scheduler : str, optional
        Address of a Dask scheduler for the sweeps; default: a local cluster.
    lock : bool
        Hold the output folder's lock (:func:`~cranktrain.study.store.output_lock`) while the
        stages run; False when the caller holds it (``cranktrain run`` holds it until the
        report is written too).  Under the lock, temporary files that a killed run left in
        the folder are removed first.
    """
    if lock:
        with store.output_lock(out_dir):
            return run_pipeline(
                engine,
                out_dir,
                fidelity=fidelity,
                speeds=speeds,
                modes=modes,
                scheduler=scheduler,
                quiet=quiet,
                lock=False,
            )
    from cranktrain.errors import CranktrainError
    from cranktrain.flex.crankshaft_fe import mode_count

    if fidelity not in FIDELITIES:
        raise CranktrainError(f"--fidelity: {fidelity!r} is not one of {', '.join(FIDELITIES)}")
    # the fidelity preset with the engine file's and the command line's settings over it
    fid = replace(FIDELITIES[fidelity], n_modes=mode_count(modes, engine, FIDELITIES[fidelity]))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    store.remove_stale_parts(out, older_than=time.time())
    sp = (
        sweep_speeds(engine, fid) if speeds is None else np.asarray(sorted(set(map(float, speeds))))
    )
    ctx = RunContext(
        engine=engine,
        out_dir=out,
        fidelity=fid,
        speeds=sp,
        store=Store.at(out),
        scheduler=scheduler,
        quiet=quiet,
        speeds_given=None if speeds is None else sp,
    )
    for _title, stage in STAGES:  # each says on stderr as it starts and ends (stage_done)
        stage(ctx)
    return ctx


def write_provenance(ctx: RunContext) -> None:
    """``OUT/provenance.json``: software, engine file hash, settings and stage timings."""
    info = {
        "cranktrain_version": __version__,
        "python": platform.python_version(),
        "engine_file": ctx.engine.source_path,
        "engine_sha256": ctx.engine.source_hash,
        "inputs_sha256": ctx.engine.inputs_hash,
        "fidelity": ctx.fidelity.name,
        "stages": [
            {
                "name": r.name,
                "seconds": round(r.seconds, 3),
                "cached": r.cached,
                "file": r.path.name if r.path else None,
            }
            for r in ctx.records
        ],
    }
    with atomic_path(ctx.out_dir / "provenance.json") as tmp:
        tmp.write_text(json.dumps(info, indent=2))
