"""``cranktrain durability ENGINE --rbody FILE -o OUT``: the fatigue sweep over speed of
``cranktrain run``, on a given reduced crankshaft."""

from __future__ import annotations

from cranktrain.cli.common import add_engine_argument, add_quiet_argument, add_speed_arguments


def register(sub):
    p = sub.add_parser(
        "durability",
        help="fatigue safety factor of the crankshaft fillets over speed, on a reduced body",
        description=(
            "The durability sweep of `cranktrain run` on the reduced crankshaft --rbody (from "
            "`cranktrain reduce` or a run's OUT/crankshaft.rbody.h5, with fillet_* node sets): "
            "periodic steady state of the flexible crank train, fillet stresses and the "
            "fatigue safety factor of the engine file's [durability] assessment at every "
            "speed, on Dask. Writes OUT/durability.nc, the file `run` writes; per-speed "
            "results are kept in OUT/cache, so an interrupted sweep resumes. Without the "
            "fillet convergence study of `run` the discretisation error of the safety factor "
            "is unknown and the verdict is NOT CONVERGED."
        ),
    )
    add_engine_argument(p)
    p.add_argument("--rbody", metavar="FILE", required=True, help="reduced-body file (.rbody.h5)")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output folder (created)")
    p.add_argument(
        "--fidelity",
        choices=("draft", "standard", "fine"),
        default="draft",
        help="crank-angle step, harmonics and speed step of the preset, as in `cranktrain run` "
        "(default: draft)",
    )
    add_speed_arguments(p)
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address (tcp://host:8786); default: a local cluster",
    )
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    import time
    from pathlib import Path

    import numpy as np

    from cranktrain import progress
    from cranktrain.cli.common import output_folder, speeds_from_args
    from cranktrain.durability.engine_fatigue import fatigue_settings
    from cranktrain.durability.verdict import critical_speed_index
    from cranktrain.errors import EngineSpecError
    from cranktrain.flex.reduction.rbody_file import read_node_sets
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine
    from cranktrain.study import store
    from cranktrain.study.durability_stage import durability_sweep, sweep_folder
    from cranktrain.study.fidelity import FIDELITIES
    from cranktrain.study.pipeline import sweep_speeds

    out = output_folder(args.output)
    rbody = Path(args.rbody)
    if not rbody.is_file():
        raise EngineSpecError(f"--rbody: {args.rbody!r} is not a file")
    speeds = speeds_from_args(args)
    engine = load_engine(args.engine)
    fatigue = fatigue_settings(engine)  # a bad [durability] input fails before the sweep
    node_sets = read_node_sets(str(rbody))
    if not any(name.startswith("fillet") for name in node_sets):
        raise EngineSpecError(f"--rbody: {args.rbody!r} has no fillet_* node sets to assess")
    fid = FIDELITIES[args.fidelity]
    n_angles = round(engine.cycle_angle / fid.resolution)
    speeds = (
        sweep_speeds(engine, fid, fid.durability_step)
        if speeds is None
        else np.asarray(sorted(set(speeds)))
    )
    with store.output_lock(out):
        cache = store.Store.at(out)
        folder = sweep_folder(
            cache.root,
            engine,
            store.file_digest(rbody),
            harmonics=fid.harmonics,
            n_angles=n_angles,
            fatigue=fatigue,
        )
        t0 = time.perf_counter()
        ds, cached = durability_sweep(
            engine,
            str(rbody.resolve()),
            speeds,
            folder,
            harmonics=fid.harmonics,
            n_angles=n_angles,
            node_sets=node_sets,
            scheduler=args.scheduler,
            quiet=args.quiet,
            started=lambda: progress.stage_started("durability", quiet=args.quiet),
            fatigue=fatigue,
        )
        path = out / "durability.nc"
        write_dataset(ds, path)
        progress.stage_done("durability", time.perf_counter() - t0, cached, path, quiet=args.quiet)
    k = critical_speed_index(ds)
    print(
        f"minimum safety factor {ds.attrs['min_safety_factor']:.3g} "
        f"± {ds.attrs['min_safety_factor_error']:.2g} at "
        f"{float(ds['speed_rpm'][k]):.0f} rpm ({ds.attrs['critical_fillet']} fillet), "
        f"verdict {ds.attrs['verdict']}; results in {path}"
    )
    return 0
