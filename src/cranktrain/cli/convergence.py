"""``cranktrain convergence ENGINE --sizes ...``: mesh-independence table of crankshaft
frequencies; ``--fillet-size-factors ...``: of the fillet stress concentration factors."""

from __future__ import annotations

import itertools

from cranktrain.cli.common import (
    MAX_MODES,
    add_engine_argument,
    add_modes_argument,
    add_quiet_argument,
    bounded,
)
from cranktrain.cli.mesh import add_mesh_options


def register(sub):
    p = sub.add_parser(
        "convergence",
        help="mesh-convergence study of the crankshaft's natural frequencies or fillet stresses",
        description=(
            "With --sizes: mesh ENGINE's crankshaft at each element size (coarse to fine), solve "
            "the free-free modes and tabulate size, nodes, cells, mass and elastic frequencies, "
            "with the observed convergence order and Richardson-extrapolated frequencies from the "
            "three finest meshes.  With --fillet-size-factors: mesh every crank bay with its "
            "fillets at each size (a fraction of the fillet radius, coarse to fine), load it as "
            "UR M53's FE guidance does and tabulate the fillet stress concentration factors with "
            "their observed order, Richardson value and grid convergence index (the error band "
            "that cranktrain run states with its safety factor)."
        ),
    )
    add_engine_argument(p)
    study = p.add_mutually_exclusive_group(required=True)
    study.add_argument(
        "--sizes",
        nargs="+",
        metavar="LENGTH",
        help="global element sizes, coarse to fine, metres or with units, e.g. '10 mm' '7 mm' '5 mm'",
    )
    study.add_argument(
        "--fillet-size-factors",
        nargs="+",
        type=bounded(float, 0.0, 2.0, above=True),
        metavar="F",
        help="fillet element sizes as fractions of the fillet radius, coarse to fine, e.g. "
        "1.6 1.13 0.8 (with --size, default [crankshaft.mesh].size)",
    )
    p.add_argument(
        "--size",
        metavar="LENGTH",
        help="global element size of the fillet study (default: [crankshaft.mesh].size)",
    )
    p.add_argument(
        "--safety-factor",
        type=bounded(float, 0.0, above=True),
        metavar="S",
        help="with --fillet-size-factors: a fatigue safety factor computed at the finest level "
        "(e.g. min_safety_factor of a run's durability.nc), carried to every level and to the "
        "Richardson limit of each fillet kind",
    )
    p.add_argument(
        "--recovery",
        choices=("nodal", "membrane"),
        default="nodal",
        help="with --fillet-size-factors: fillet surface stress: nodal averaging (as `cranktrain run`) or a membrane "
        "coating, plane stress from the surface strain, which scatters less from mesh to mesh "
        "(docs/fatigue.md; default nodal)",
    )
    add_modes_argument(p, minimum=7, short=True)
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="convergence.nc",
        help="result file .nc or .csv (default convergence.nc)",
    )
    p.add_argument(
        "--show",
        type=bounded(int, 1, MAX_MODES),
        default=8,
        metavar="K",
        help="elastic modes shown in the printed table",
    )
    add_mesh_options(p, user_mesh=False, size=False)
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    if args.fillet_size_factors:
        return run_fillets(args)
    import numpy as np

    from cranktrain.cli.mesh import engine_mesh, parse_length, speaker
    from cranktrain.errors import EngineSpecError
    from cranktrain.flex.convergence import convergence_study
    from cranktrain.flex.crankshaft_fe import fe_material, mode_count
    from cranktrain.progress import progress
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine

    say = speaker(args.quiet)
    sizes = [parse_length(s, f"--sizes[{i}]") for i, s in enumerate(args.sizes)]
    if len(sizes) < 2:
        raise EngineSpecError("--sizes: a convergence study needs at least two mesh sizes")
    if any(b >= a for a, b in itertools.pairwise(sizes)):
        raise EngineSpecError("--sizes: mesh sizes must decrease (coarse to fine)")
    engine = load_engine(args.engine)
    E, nu, rho = fe_material(engine)
    ds = convergence_study(
        lambda h: engine_mesh(engine, args, size=h),
        sizes,
        E,
        nu,
        rho,
        n_modes=mode_count(args.modes, engine),
        progress=lambda it: progress(it, desc="meshes", total=len(sizes), quiet=args.quiet),
    )
    ds.attrs["engine"] = engine.name
    write_dataset(ds, args.output)
    k = min(args.show, ds.sizes["mode"])
    modes = ds["mode"].values[:k]
    head = f"{'size [mm]':>9} {'nodes':>8} {'cells':>8} {'mass [kg]':>10} " + " ".join(
        f"{'f' + str(m):>8}" for m in modes
    )
    print(head)
    for i, h in enumerate(ds["size"].values):
        print(
            f"{h * 1e3:9.3g} {int(ds.nodes[i]):8d} {int(ds.cells[i]):8d} {float(ds.mass[i]):10.4f} "
            + " ".join(f"{v:8.1f}" for v in ds.frequency.values[i, :k])
        )
    if np.isfinite(ds.rate.values[:k]).any():
        print(f"{'order p':>39} " + " ".join(f"{v:8.2f}" for v in ds.rate.values[:k]))
        print(f"{'extrapolated':>39} " + " ".join(f"{v:8.1f}" for v in ds.extrapolated.values[:k]))
    say(f"results in {args.output}")
    return 0


def run_fillets(args) -> int:
    """The fillet study of ``--fillet-size-factors``."""
    from cranktrain.cli.mesh import parse_length, speaker
    from cranktrain.durability.fillet_error import fillet_convergence, safety_factor_levels
    from cranktrain.errors import EngineSpecError
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine

    say = speaker(args.quiet)
    engine = load_engine(args.engine)
    if engine.crankshaft is None:
        raise EngineSpecError("the engine file has no [crankshaft] section")
    size = parse_length(args.size, "--size") or engine.crankshaft.mesh.size
    ds = fillet_convergence(
        engine,
        size=size,
        factors=args.fillet_size_factors,
        recovery=args.recovery,
        quiet=args.quiet,
    )
    ds.attrs["engine"] = engine.name
    write_dataset(ds, args.output)
    levels = ds["fillet_size_factor"].values
    print(
        f"fillet stress concentration factors ({args.recovery} recovery), global size "
        f"{size * 1e3:.3g} mm "
        f"(bay nodes {', '.join(str(int(n)) for n in ds['nodes'].values)})"
    )
    print(
        f"{'throw':>5} {'factor':>8} "
        + " ".join(f"{f'{f:.3g} r':>8}" for f in levels)
        + f" {'order p':>8} {'Richardson':>10} {'GCI':>7}  convergence"
    )
    print(
        f"{'achieved':>14} "
        + " ".join(f"{f'{f:.3g} r':>8}" for f in ds["fillet_edge_factor"].values)
        + "  (median fillet edge / radius)"
    )
    for t in ds["throw"].values:
        for name in ds["factor"].values:
            one = ds.sel(throw=t, factor=name)
            print(
                f"{int(t):5d} {name:>8} "
                + " ".join(f"{v:8.4f}" for v in one["scf"].values)
                + f" {float(one['order']):8.2f} {float(one['extrapolated']):10.4f}"
                + f" {100 * float(one['gci']) / float(one['scf'][-1]):6.1f}%  {one['state'].values!s}"
            )
    print(
        "relative error of the fillet stress at the finest level, and so of a fatigue safety "
        "factor there (inversely proportional to it): "
        f"pin {100 * ds.attrs['relative_error_pin']:.1f} %, "
        f"journal {100 * ds.attrs['relative_error_journal']:.1f} %"
    )
    if args.safety_factor is not None:
        print(f"safety factor {args.safety_factor:g} at {levels[-1]:.3g} r over fillet refinement:")
        for kind in ("pin", "journal"):
            sf = safety_factor_levels(ds, kind, args.safety_factor)
            print(
                f"  {kind} fillets ({sf['safety_factor_governing']}): "
                + ", ".join(
                    f"{v:.3f} ({f:.3g} r)"
                    for v, f in zip(sf["safety_factor_by_level"], levels, strict=True)
                )
                + f"; observed order {sf['safety_factor_order']:.2f}, Richardson limit "
                f"{sf['safety_factor_extrapolated']:.3f} ({sf['safety_factor_convergence']})"
            )
    say(f"results in {args.output}")
    return 0
