"""``cranktrain run ENGINE -o OUT``: the whole job, with the HTML report."""

from __future__ import annotations

import sys
import time

from cranktrain.cli.common import (
    add_engine_argument,
    add_modes_argument,
    add_quiet_argument,
    add_speed_arguments,
    output_folder,
    speeds_from_args,
)


def register(sub):
    p = sub.add_parser(
        "run",
        help="the whole job: every analysis the engine file supports, and the HTML report",
        description=(
            "Validate ENGINE, then run the rigid crank train and balance (the two-piston model and, with "
            "a [design] section, the design study on Dask for opposed-piston engines), the main and "
            "big-end journal bearings over speed (with a [bearings] section: OUT/bearings.nc), torsional "
            "vibration (with a [torsion] section), the UR M53 check over speed, and with a [crankshaft] "
            "section the crankshaft mesh, modes, Craig-Bampton reduction, flexible dynamics at rated "
            "speed and the durability sweep (steady-state dynamics, fillet stresses and fatigue safety "
            "factor at every speed, on Dask). Writes OUT/<stage>.nc, OUT/modes.vtu (mode shapes), "
            "OUT/stress.vtu (rated-speed stress field on the surface: von Mises and tensor at the hot-spot "
            "crank angle and a few more), OUT/safety_factor.vtu (safety factor, clipped safety factor, "
            "amplitude, mean and damage on the fillet surface at the critical speed), "
            "OUT/safety_factor.pvd (the same at every sweep speed, OUT/safety_factor/*.vtu, a ParaView "
            "time series whose time is the speed in rpm), "
            "OUT/crankshaft.rbody.h5, OUT/report.html and OUT/provenance.json. Stage results are cached "
            "under OUT/cache, keyed by their inputs, so reruns only recompute what changed; an "
            "interrupted sweep resumes."
        ),
    )
    add_engine_argument(p)
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output folder (created)")
    p.add_argument(
        "--fidelity",
        choices=("draft", "standard", "fine"),
        default="draft",
        help="resolution preset: crank-angle step, mesh size, modes, harmonics, speed step (default: draft)",
    )
    add_speed_arguments(p)
    add_modes_argument(p, extra="; the draft, standard and fine presets: 12, 30, 40")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address (tcp://host:8786) for the sweeps; default: a local cluster",
    )
    add_quiet_argument(
        p,
        help="no progress on stderr: no stage lines, no sweep counts (both printed in a log "
        "file too), no bars (terminal only), no fatigue summary",
    )
    p.set_defaults(func=run)
    return p


def fatigue_lines(engine) -> list[str]:
    """The fatigue assessment's S-N curve, factors, survival probability, design life,
    mean-stress correction and stress measure, one line each."""
    from cranktrain.durability.engine_fatigue import fatigue_settings

    return [f"fatigue: {item:<15s} {value}" for item, value in fatigue_settings(engine).summary()]


def write_safety_vtu(ctx, path):
    """Fillet safety factor, amplitude, mean and damage at the critical speed (the sweep's
    smallest safety factor, :func:`~cranktrain.durability.verdict.critical_speed_index`) on
    the fillet surface (ParaView; :mod:`cranktrain.report.durability_vtu`)."""
    from cranktrain.report.durability_vtu import write_critical_speed_vtu

    return write_critical_speed_vtu(ctx.results["durability"], ctx.objects["mesh"], path)


def write_safety_series(ctx, path):
    """The same fields at every sweep speed: one VTU per speed in OUT/safety_factor/ and the
    ParaView collection `path` (``.pvd``) whose time is the speed in rpm."""
    from cranktrain.report.durability_vtu import write_safety_series as write

    return write(ctx.results["durability"], ctx.objects["mesh"], path)


def _timed(ctx, name, write, *args):
    """Run ``write(*args) -> path`` and list the file among the run's outputs (the report's
    provenance table and provenance.json), saying so on stderr as the stages do."""
    from cranktrain.study.stage_cache import stage_done, stage_started

    t0 = time.perf_counter()
    stage_started(ctx, name)
    path = write(*args)
    stage_done(ctx, name, t0, False, path)
    return path


def write_vtu_files(ctx, out) -> None:
    """The ParaView files of a run in folder `out`, each listed in ``ctx.records``: mode shapes
    (``modes.vtu``, and with the mesh as ``modes.msh`` for gmsh and FE pre-processors), the
    rated-speed stress field (``stress.vtu``), the fillet safety factors
    at the critical speed (``safety_factor.vtu``) and at every sweep speed (``safety_factor.pvd``
    with ``safety_factor/*.vtu``), as far as the stages produced them."""
    if "modes" in ctx.objects:
        from cranktrain.report.vtu import write_modes_vtu

        _timed(
            ctx,
            "mode shapes VTU",
            write_modes_vtu,
            ctx.objects["mesh"],
            ctx.objects["modes"],
            out / "modes.vtu",
        )
        from cranktrain.report.vtu import write_modes_msh

        _timed(
            ctx,
            "mode shapes MSH",
            write_modes_msh,
            ctx.objects["mesh"],
            ctx.objects["modes"],
            out / "modes.msh",
        )
    dyn = ctx.results.get("dynamics")
    if dyn is not None and "stress_field" in dyn and "mesh" in ctx.objects:
        from cranktrain.report.vtu import write_stress_vtu

        _timed(
            ctx,
            "stress field VTU",
            write_stress_vtu,
            ctx.objects["mesh"],
            dyn,
            out / "stress.vtu",
        )
    if "durability" in ctx.results and "mesh" in ctx.objects:
        _timed(ctx, "safety factor VTU", write_safety_vtu, ctx, out / "safety_factor.vtu")
        _timed(ctx, "safety factor PVD", write_safety_series, ctx, out / "safety_factor.pvd")


def run(args) -> int:
    from cranktrain.memory import keep_freed_memory
    from cranktrain.report.job_report import write_job_report
    from cranktrain.spec import load_engine
    from cranktrain.study.pipeline import run_pipeline, write_provenance
    from cranktrain.study.store import output_lock

    keep_freed_memory()  # stages free and reallocate GBs (cranktrain.memory)
    out = output_folder(args.output)
    engine = load_engine(args.engine)
    if engine.section("durability") is not None:
        from cranktrain.durability.engine_fatigue import fatigue_settings

        fatigue_settings(engine)  # a bad [durability] input (test file) fails before any stage
    speeds = speeds_from_args(args)
    with output_lock(out):  # one run per folder, until its report is written
        ctx = run_pipeline(
            engine,
            out,
            fidelity=args.fidelity,
            speeds=speeds,
            modes=args.modes,
            scheduler=args.scheduler,
            quiet=args.quiet,
            lock=False,
        )
        write_vtu_files(ctx, out)
        report = _timed(ctx, "report", write_job_report, ctx, out / "report.html")
        write_provenance(ctx)
    # the stages' lines are on stderr already, each printed as the stage ended
    if not args.quiet and "durability" in ctx.results:
        print("\n".join(fatigue_lines(ctx.engine)), file=sys.stderr)
        from cranktrain.report.summary import fatigue_summary_row, fillet_refinement_row

        dur = ctx.results["durability"]
        rows = [fatigue_summary_row(dur, ctx.engine.criteria), fillet_refinement_row(dur)]
        for label, value, _ in filter(None, rows):
            print(f"{label}: {value}", file=sys.stderr)
    print(report)
    return 0
