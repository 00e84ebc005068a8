"""``cranktrain rigid ENGINE``: rigid crank-train analysis at one or more constant speeds."""

from __future__ import annotations

from cranktrain.cli.common import add_engine_argument, add_quiet_argument, add_speed_arguments


def register(sub):
    p = sub.add_parser(
        "rigid",
        help="rigid crank train: kinematics, forces, torque, bearing loads, balance",
        description=(
            "Rigid crank-train analysis of ENGINE at constant crank speed: exact piston and rod "
            "kinematics, gas and inertia forces, rod force, side thrust, crankpin tangential and "
            "radial forces, piston-pin force, cylinder and total torque, mean torque, IMEP, speed "
            "irregularity, main-bearing loads and free forces/moments by order. One --speed gives "
            "results over (cylinder, crank_angle); several speeds (or --speeds) add a speed "
            "dimension. Without a speed the engine's rated speed is used. Results are in SI "
            "(N, N m, Pa, m; crank_angle in degrees, 0 = throw 1 at top, cylinder 1's firing TDC when upright; speed in rad/s "
            "with speed_rpm alongside)."
        ),
    )
    add_engine_argument(p)
    add_speed_arguments(p)
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="rigid.nc",
        help="result file: .nc (NetCDF) or .csv by extension (default: rigid.nc)",
    )
    p.add_argument(
        "--resolution",
        type=float,
        default=1.0,
        metavar="DEG",
        help="crank-angle step in degrees; must divide the cycle (default 1)",
    )
    p.add_argument(
        "--plot",
        metavar="DIR",
        help="write PNG plots (kinematics, forces, torque, crankpin polar diagram, bearing loads) to DIR",
    )
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    import sys

    import numpy as np

    from cranktrain.cli.common import output_file, output_folder, speeds_from_args
    from cranktrain.core.rigid import crank_angle_grid, rigid_analysis
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine

    output_file(args.output)
    if args.plot:
        output_folder(args.plot, "--plot")
    engine = load_engine(args.engine)
    speeds = speeds_from_args(args)
    crank_angle_grid(engine, args.resolution, "--resolution")  # refused before any work
    if engine.layout == "opposed-piston":
        return _run_opposed(engine, speeds, args)
    if speeds is None:
        speeds = engine.operating.rated_speed
    elif len(speeds) == 1:
        speeds = speeds[0]
    else:
        speeds = np.array(speeds)
    ds = rigid_analysis(engine, speeds, args.resolution)
    path = write_dataset(ds, args.output)
    plots = []
    if args.plot:
        from cranktrain.report.rigid_plots import write_rigid_plots

        plots = write_rigid_plots(ds, args.plot)
    if not args.quiet:
        one = ds.isel(speed=-1) if "speed" in ds.dims else ds
        n = ds.sizes.get("speed", 1)
        print(
            f"cranktrain rigid: {engine.name}, {n} speed(s), {ds.sizes['crank_angle']} crank angles -> {path}",
            file=sys.stderr,
        )
        print(
            f"at {float(one['speed_rpm']):.0f} rpm: mean torque {float(one['mean_torque']):.1f} N m, "
            f"IMEP {float(one['imep']) / 1e5:.2f} bar, peak pressure {float(one['cylinder_pressure'].max()) / 1e5:.1f} bar, "
            f"peak main-bearing load {float(one['main_bearing_force'].max()) / 1e3:.2f} kN, "
            f"speed irregularity {float(one['speed_irregularity']):.4f}"
        )
        from cranktrain.core.balance import balance_summary

        print(balance_summary(engine, float(one["speed"]), max_order=4.0).table())
        for p in plots:
            print(f"plot {p}", file=sys.stderr)
    return 0


def _run_opposed(engine, speeds, args) -> int:
    """Opposed-piston engines: the exact two-piston model (push and pull rods)."""
    import math
    import sys

    from cranktrain.core.opposed.analysis import opposed_analysis
    from cranktrain.results import write_dataset

    speeds = speeds or [engine.operating.rated_speed]
    n = round(360.0 / args.resolution)
    ds = opposed_analysis(engine, speeds, n=n)
    path = write_dataset(ds, args.output)
    if args.plot:
        from cranktrain.report.opposed_plots import write_opposed_plots

        for p in write_opposed_plots(ds, args.plot):
            print(f"plot {p}", file=sys.stderr)
    if not args.quiet:
        print(
            f"cranktrain rigid: {engine.name} (opposed-piston), {len(speeds)} speed(s) -> {path}",
            file=sys.stderr,
        )
        for k, w in enumerate(speeds):
            one = ds.isel(speed=k)
            print(
                f"at {w * 30 / math.pi:.0f} rpm: mean torque {float(one['mean_torque']):.1f} N m, "
                f"max main-bearing load {float(one['max_main_bearing_load']) / 1e3:.2f} kN"
            )
    return 0
