"""``cranktrain balance-shaft ENGINE --order 1 --moment``: size balance shafts for one order."""

from __future__ import annotations

from cranktrain.cli.common import add_engine_argument


def register(sub):
    p = sub.add_parser(
        "balance-shaft",
        help="size a balance shaft that cancels one order's free force or moment",
        description=(
            "Split the free force (--force) or pitch/yaw moment (--moment) of one engine order "
            "into the component turning with the crank and the one turning against it, and size "
            "for each a balance shaft at +ORDER or -ORDER times crank speed that cancels it: the "
            "unbalance m e and phase of its eccentric mass(es), printed as a [[balance_shaft]] "
            "table for the engine file. --force puts one mass at --position (default: the middle "
            "of the cylinders); --moment two equal masses half a turn apart at two --position "
            "values (default: the first and last cylinder), a couple; both options together size "
            "two masses that cancel the force and moment components at once. The engine's own "
            "balance shafts are counted (what remains to cancel) unless --without-shafts. "
            "Amplitudes at --speed (rpm, default rated); the unbalances do not depend on it."
        ),
    )
    add_engine_argument(p)
    p.add_argument(
        "--order", type=int, required=True, choices=(1, 2), help="engine order to cancel (1 or 2)"
    )
    p.add_argument("--force", action="store_true", help="cancel the order's free force")
    p.add_argument("--moment", action="store_true", help="cancel the order's free moment")
    p.add_argument(
        "--rotation",
        choices=("co", "counter", "both"),
        default="both",
        help="size the co-rotating shaft, the counter-rotating one or both (default both)",
    )
    p.add_argument(
        "--position",
        action="append",
        metavar="LENGTH",
        help="axial position of a mass, with its unit ('82 mm'); once for --force, twice "
        "for --moment",
    )
    p.add_argument("--speed", metavar="RPM", help="speed of the printed amplitudes (default rated)")
    p.add_argument(
        "--without-shafts",
        action="store_true",
        help="size against the crank train alone, ignoring the engine file's balance shafts",
    )
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    import math

    from cranktrain.cli.common import parse_length_with_unit, parse_speed
    from cranktrain.core.balance import BALANCE_RTOL, balance_scales
    from cranktrain.core.balance_shaft_sizing import rotating_components, size_balance_shaft
    from cranktrain.errors import EngineSpecError
    from cranktrain.spec import load_engine
    from cranktrain.spec.balance_shaft import check_shaft_position

    if not (args.force or args.moment):
        raise EngineSpecError("--force/--moment: give --force, --moment or both")
    target = "both" if args.force and args.moment else ("force" if args.force else "moment")
    engine = load_engine(args.engine)
    positions = None
    if args.position:  # parse_quantity refuses non-finite values; the loader's range for a mass
        positions = [parse_length_with_unit(t, "--position") for t in args.position]
        lo, hi = engine.main_bearing_positions[0], engine.main_bearing_positions[-1]
        for z in positions:
            check_shaft_position("--position", z, lo, hi)
    omega = parse_speed(args.speed) if args.speed else engine.operating.rated_speed
    include = not args.without_shafts
    fp, fm, mp, mm = rotating_components(engine, args.order, include_shafts=include)
    f_scale, m_scale = balance_scales(engine, omega)
    w2 = omega**2
    rpm = omega * 30 / math.pi
    what = "with its balance shafts" if include and engine.balance_shafts else "crank train"
    print(f"order {args.order} of {engine.name} ({what}) at {rpm:.0f} rpm:")
    print(
        f"  free force:  {abs(fp) * w2:.4g} N turning with the crank, "
        f"{abs(fm) * w2:.4g} N against it (ellipse semi-major {(abs(fp) + abs(fm)) * w2:.4g} N)"
    )
    print(
        f"  free moment: {abs(mp) * w2:.4g} N m turning with the crank, "
        f"{abs(mm) * w2:.4g} N m against it (semi-major {(abs(mp) + abs(mm)) * w2:.4g} N m)"
    )
    signs = {"co": (1,), "counter": (-1,), "both": (1, -1)}[args.rotation]
    for sign in signs:
        s = size_balance_shaft(
            engine,
            args.order,
            sign * args.order,
            target,
            positions,
            omega=omega,
            include_shafts=include,
        )
        sense = "co-rotating" if sign > 0 else "counter-rotating"
        print()
        parts = []
        if target in ("force", "both") and s.force_component > BALANCE_RTOL * f_scale:
            parts.append(f"{s.force_component:.4g} N")
        if target in ("moment", "both") and s.moment_component > BALANCE_RTOL * m_scale:
            parts.append(f"{s.moment_component:.4g} N m")
        if not parts:
            print(f"# {sense} shaft: nothing to cancel (the component is balanced)")
            continue
        lever = ""
        if target == "moment":
            lever = f" (lever arm {abs(s.positions[1] - s.positions[0]) * 1e3:.1f} mm)"
        print(
            f"# {sense} shaft at {sign * args.order:+d} x crank speed cancels "
            f"{' and '.join(parts)}{lever}; centrifugal force of each mass "
            + ", ".join(f"{u * w2 * args.order**2:.4g} N" for u in s.unbalances)
        )
        print(s.toml())
    return 0
