"""The durability stage: flexible dynamics at rated speed and the fatigue sweep over speed,
plain functions of the engine, the reduced-body file and the settings, shared by
``cranktrain run`` (:func:`cranktrain.study.pipeline.stage_durability`) and
``cranktrain durability``.  The per-speed computation is
:func:`cranktrain.study.durability_sweep.speed_durability`; the sweep's per-speed files
(:mod:`cranktrain.study.sweep`) make it resumable.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

from cranktrain.study.store import input_key


def sweep_folder(
    root: Path, engine, body_key: str, *, harmonics: int, n_angles: int, fatigue
) -> Path:
    """The folder under `root` of the per-speed files of one sweep: keyed by the engine file
    and the files it refers to, `body_key` (the reduced body's), the steady-state settings and
    the fatigue assessment (:class:`~cranktrain.durability.engine_fatigue.FatigueSettings`),
    and the layout of the per-speed results (an older layout is recomputed, not merged)."""
    from cranktrain.study.durability_sweep import RESULT_LAYOUT

    return root / (
        "durability-"
        + input_key(
            engine=engine.inputs_hash,
            upstream=body_key,
            harmonics=harmonics,
            n_angles=n_angles,
            fatigue=fatigue.key(),
            layout=RESULT_LAYOUT,
        )
    )


def durability_sweep(
    engine,
    rbody: str,
    speeds,
    folder: Path,
    *,
    harmonics: int,
    n_angles: int,
    node_sets,
    fillet_convergence: xr.Dataset | None = None,
    scheduler: str | None = None,
    quiet: bool = False,
    started: Callable[[], None] | None = None,
    fatigue=None,
) -> tuple[xr.Dataset, bool]:
    """The fatigue sweep of `engine` (its file read by every task) on the reduced body of the
    file `rbody` at `speeds` [rad/s]: steady state (`harmonics`, `n_angles` crank angles per
    cycle), fillet stresses and safety factor at every speed, on Dask when more than one speed
    is to compute (`scheduler`: its address, default a local cluster); per-speed files in
    `folder` (:func:`sweep_folder`), so a damaged or missing speed alone is recomputed.

    The result carries the speeds in rpm, the fatigue settings, the discretisation error of
    the minimum safety factor (from `fillet_convergence`, the study of
    :func:`cranktrain.durability.fillet_error.fillet_convergence`; NaN without it) with the
    critical fillet found in `node_sets`, and the verdict against the engine's
    ``min_safety_factor``.  Returns (dataset, whether every speed came from `folder`);
    `started` is called before any speed is computed; `fatigue`: the engine's fatigue
    settings when the caller has them already.
    """
    from cranktrain.durability.engine_fatigue import fatigue_settings
    from cranktrain.durability.verdict import critical_speed_index, sweep_verdict
    from cranktrain.study.durability_sweep import speed_durability
    from cranktrain.study.parallel import dask_client
    from cranktrain.study.sweep import run_sweep, speed_file, trusted

    e = engine
    if fatigue is None:  # a bad [durability] input fails here, before the sweep
        fatigue = fatigue_settings(e)
    task = functools.partial(
        speed_durability,
        engine_path=e.source_path,
        rbody_path=rbody,
        harmonics=harmonics,
        n_angles=n_angles,
    )
    todo = sum(not trusted(speed_file(folder, "sweep", s)) for s in speeds)  # damaged: redone
    if todo and started is not None:
        started()
    sweep = functools.partial(
        run_sweep, task, speeds, folder, quiet=quiet, desc="durability sweep", unit="speeds"
    )
    if todo > 1:
        with dask_client(scheduler) as client:
            ds = sweep(client=client)
    else:
        ds = sweep()
    ds = ds.assign_coords(
        speed_rpm=(
            "speed",
            ds["speed"].values * 30 / math.pi,
            {"units": "rpm", "long_name": "crank speed"},
        )
    )
    _warn_undamped_resonances(ds)
    ds.attrs.update(
        _safety_factor_error(ds, critical_speed_index(ds), node_sets, fillet_convergence)
    )
    verdict = sweep_verdict(ds, e.criteria.min_safety_factor)
    ds.attrs.update(
        engine=e.name,
        **fatigue.attrs(),  # S-N curve, factors, survival, cycles, correction, stress measure
        min_safety_factor_required=e.criteria.min_safety_factor or float("nan"),
        min_safety_factor=verdict.safety_factor,
        min_safety_factor_error=verdict.error,
        verdict=verdict.state,
    )
    return ds, todo == 0


def _safety_factor_error(ds: xr.Dataset, k: int, node_sets, conv: xr.Dataset | None) -> dict:
    """The discretisation-error estimate of the minimum safety factor (speed `k` of the sweep
    `ds`, whose fillet nodes are in `node_sets`): the safety factor times the relative error of
    its fillet kind's stress from the fillet convergence study `conv`; NaN without one (the
    verdict is then NOT CONVERGED)."""
    from cranktrain.durability.fillet_error import fillet_kind, safety_factor_levels

    kind = fillet_kind(int(ds["critical_node"][k]), node_sets)
    sf = float(ds["min_safety_factor"][k])
    relative, levels = math.nan, {}
    if conv is not None and kind is not None:
        relative = float(conv.attrs[f"relative_error_{kind}"])
        levels = {f"min_{n}": v for n, v in safety_factor_levels(conv, kind, sf).items()}
        levels["fillet_size_factors"] = [float(f) for f in conv["fillet_size_factor"].values]
    return {
        "critical_fillet": kind or "unknown",
        "fillet_stress_relative_error": relative,
        "min_safety_factor_error": sf * relative,
        **levels,
    }


def _warn_undamped_resonances(ds: xr.Dataset) -> None:
    """One :class:`~cranktrain.durability.resonance.ResonanceWarning` for the speeds whose
    response an undamped mode dominates (the workers' own warnings stay in the workers)."""
    if "resonant" not in ds:
        return
    bad = ds["resonant"].values.astype(bool) & (ds["resonance_damping_ratio"].values < 1e-6)
    if bad.any():
        import warnings

        from cranktrain.durability.resonance import ResonanceWarning

        rpm = ", ".join(f"{r:.0f}" for r in ds["speed_rpm"].values[bad])
        warnings.warn(
            f"durability sweep: undamped resonance at {rpm} rpm; the safety factors there are "
            "set by the speed grid, not by the engine; give [crankshaft.reduction] damping",
            ResonanceWarning,
            stacklevel=2,
        )


def rated_dynamics(engine, rbody: str, *, harmonics: int, resolution: float) -> xr.Dataset:
    """Steady-state flexible crank train of `engine` on the reduced body of the file `rbody` at
    rated speed (`harmonics` of the cycle frequency, output every `resolution` [rad] of crank
    angle) with the hot-spot stress history and the stress field of :func:`_stress_field`."""
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.outputs import dynamics_dataset
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state
    from cranktrain.dynamics.multibody.stress_recovery import bearing_weights, stress_dataset
    from cranktrain.study.durability_sweep import _body

    e = engine
    body, _ = _body(rbody)
    w = e.operating.rated_speed
    model = crank_train_model(
        e, body, w, drive="flywheel" if "flywheel" in body.reference_names else "flange"
    )
    ss = periodic_steady_state(model, cycle_angle=e.cycle_angle, harmonics=harmonics)
    n = round(e.cycle_angle / resolution)
    t = (e.cycle_angle / w) * np.arange(n) / n
    q, qd, qdd = ss.sample(t)
    ds = dynamics_dataset(model, t, q, qd, qdd, method="steady", extra={"harmonics": ss.harmonics})
    angle = ds["crank_angle"]
    ds = ds.assign_coords(
        crank_angle=(
            "crank_angle",
            np.mod(angle.values, math.degrees(e.cycle_angle)),
            angle.attrs,  # units and meaning unchanged by the wrap into one cycle
        )
    )
    weights = bearing_weights(model, t, q, qd, qdd)
    st = stress_dataset(body, q, ds["crank_angle"].values, weights=weights)
    ds = ds.merge(st[["hot_spot_stress", "hot_spot_von_mises"]]).assign_attrs(
        hot_spot_node=st.attrs["hot_spot_node"]
    )
    return ds.merge(_stress_field(body, q, weights, st))


#: Crank angles, besides the hot spot's, at which the pipeline keeps the stress field of every
#: stress node (for ``OUT/stress.vtu``): this many, evenly spread over the engine cycle.
STRESS_SNAPSHOTS = 4


def _stress_field(body, q: np.ndarray, weights: np.ndarray | None, st: xr.Dataset) -> xr.Dataset:
    """Stress tensors (float32) at every stress node at the hot-spot crank angle (the angle of
    the hot spot's largest von Mises stress, first snapshot) and at :data:`STRESS_SNAPSHOTS`
    evenly spread angles, and the cycle maximum of von Mises at every stress node."""
    from cranktrain.dynamics.multibody.stress_recovery import stress_history

    n = st.sizes["crank_angle"]
    hot = int(np.argmax(st["hot_spot_von_mises"].values))
    even = [int(i) for i in np.arange(STRESS_SNAPSHOTS) * n // STRESS_SNAPSHOTS if i != hot]
    idx = np.array([hot, *even])
    tensor = stress_history(body, q[idx], weights=None if weights is None else weights[idx]).astype(
        np.float32
    )  # (stress_node, 6, snapshot)
    return xr.Dataset(
        {
            "stress_field": (
                ("stress_node", "component", "snapshot"),
                tensor,
                {
                    "units": "Pa",
                    "long_name": "stress tensor at every stress node (Voigt, crank-fixed axes)",
                },
            ),
            "von_mises_max": (
                ("stress_node",),
                st["von_mises"].values.max(axis=1),
                {"units": "Pa", "long_name": "largest von Mises stress over the cycle"},
            ),
        },
        coords={
            "stress_node": st["stress_node"],  # with its units and meaning
            "snapshot_angle": (
                "snapshot",
                st["crank_angle"].values[idx],
                {"units": "deg", "long_name": "crank angle of the snapshot (first: hot spot)"},
            ),
        },
    )
