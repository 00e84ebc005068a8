"""``cranktrain torsion ENGINE``: torsional vibration over a speed sweep.

Reads the engine file's ``[torsion]`` section (the lumped model; with ``--rbody`` the crankshaft
part condensed from a reduced body), takes the cylinder torques of
the rigid crank-train analysis at every speed as excitation, and writes natural frequencies,
critical speeds and the per-order and synthesised forced response over ``speed``.
"""

from __future__ import annotations

import math

from cranktrain.cli.common import (
    add_engine_argument,
    add_quiet_argument,
    add_speed_arguments,
    bounded,
    parse_speed,
)


def register(sub):
    p = sub.add_parser(
        "torsion",
        help="torsional vibration: natural frequencies, Campbell diagram, forced response by order",
        description=(
            "Torsional vibration of the crank train described by the [torsion] section of ENGINE: "
            "natural frequencies and mode shapes, critical speeds of every engine order, and the "
            "steady-state response to the cylinder torques (gas + reciprocating inertia, from the "
            "rigid analysis) order by order and synthesised, over a speed sweep. Results in SI "
            "(angles rad, torques N m, stresses Pa, speeds rad/s with speed_rpm alongside)."
        ),
    )
    add_engine_argument(p)
    add_speed_arguments(p)
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="torsion.nc",
        help="result file, .nc (NetCDF) or .csv (default: torsion.nc)",
    )
    p.add_argument(
        "--plot",
        metavar="DIR",
        help="write PNG plots (Campbell, order amplitudes, synthesis, mode shapes, spectra) to DIR",
    )
    p.add_argument(
        "--max-order",
        type=bounded(float, 0.0, 200.0, above=True),
        metavar="Q",
        help="highest engine order analysed (default: [torsion].max_order, 12)",
    )
    p.add_argument(
        "--spectrum-speed",
        action="append",
        metavar="RPM",
        help="speed for the spectrum plot, rpm (repeat; default: the engine's operating points)",
    )
    p.add_argument(
        "--rbody",
        metavar="FILE",
        help=(
            "reduced crankshaft (.rbody.h5 from `cranktrain reduce` or `cranktrain run`): its "
            "condensed torsional stiffness and inertia replace the [torsion] shafts and throws "
            '(needed when [torsion] says crankshaft = "reduced")'
        ),
    )
    p.add_argument(
        "--reciprocating-inertia",
        choices=("mean", "variable"),
        help=(
            "mean: constant share of the piston inertia; variable: angle-dependent, solved as a "
            "linearised periodic (Hill) system (default: [torsion].reciprocating_inertia, mean)"
        ),
    )
    p.add_argument(
        "--resolution",
        type=float,
        default=1.0,
        metavar="DEG",
        help="crank-angle step of the rigid analysis in degrees (default 1)",
    )
    p.add_argument(
        "--misfire",
        type=bounded(int, 1),
        metavar="CYL",
        help=(
            "cylinder CYL (1-based) misfires: its gas torque is that of the motored pressure "
            "(compression and expansion only); the others fire"
        ),
    )
    p.add_argument(
        "--run-up",
        metavar="START:STOP",
        help=(
            "instead of the steady sweep: integrate the vibration in time through a linear speed "
            "ramp from START to STOP rpm (STOP < START: a run-down; units allowed, '1000 rpm'); "
            "needs --rate"
        ),
    )
    p.add_argument(
        "--rate",
        metavar="RPM_PER_S",
        help="speed change of the ramp in rpm/s (a number, or '100 rpm/s', '10 rad/s^2')",
    )
    p.add_argument(
        "--section",
        metavar="NAME",
        help=(
            "shaft section whose twist envelope --run-up reports, e.g. throw-1..throw-2 "
            "(default: the section of largest twist)"
        ),
    )
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from cranktrain.cli.common import output_file, output_folder, speeds_from_args
    from cranktrain.core.rigid import crank_angle_grid
    from cranktrain.dynamics.torsion.analysis import engine_torsion_analysis
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine

    if args.run_up is not None or args.rate is not None:
        return _run_up(args)
    if args.section is not None:
        from cranktrain.errors import EngineSpecError

        raise EngineSpecError(
            "--section: only with --run-up (the steady sweep reports every section)"
        )
    output_file(args.output)
    if args.plot:
        output_folder(args.plot, "--plot")
    engine = load_engine(args.engine)
    _check_misfire(engine, args.misfire)
    crank_angle_grid(engine, args.resolution, "--resolution")  # refused before any work
    speeds = speeds_from_args(args)
    speeds = sorted(engine.operating.speed_grid() if speeds is None else speeds)
    body, model = _body_and_model(engine, args.rbody)
    if not args.quiet:  # after every input is checked: a refusal stays one line
        import sys

        print(f"cranktrain torsion: {engine.name}, {len(speeds)} speeds", file=sys.stderr)
    ds = engine_torsion_analysis(
        engine,
        speeds,
        args.resolution,
        max_order=args.max_order,
        reduced_body=body,
        reciprocating_inertia=args.reciprocating_inertia,
        misfire=args.misfire,
        model=model,
    )
    write_dataset(ds, args.output)
    if args.plot:
        from cranktrain.report.torsion_plots import write_torsion_plots

        if args.spectrum_speed:
            rpm = [parse_speed(s, "--spectrum-speed") * 30 / math.pi for s in args.spectrum_speed]
        else:
            lo, hi = speeds[0], speeds[-1]
            rpm = [p.speed * 30 / math.pi for p in engine.pressure if lo <= p.speed <= hi] or None
        write_torsion_plots(ds, args.plot, spectrum_speeds_rpm=rpm)
    if not args.quiet:
        _summary(ds)
    return 0


def parse_ramp(text: str) -> tuple[float, float]:
    """``--run-up START:STOP`` (rpm unless units are given) -> (start, stop) [rad/s]."""
    from cranktrain.errors import EngineSpecError

    parts = text.split(":")
    if len(parts) != 2:
        raise EngineSpecError(f"--run-up: expected START:STOP in rpm, got {text!r}")
    start, stop = (parse_speed(part, "--run-up") for part in parts)
    if start == stop:
        raise EngineSpecError(f"--run-up: START and STOP must differ, got {text!r}")
    return start, stop


def parse_rate(text: str) -> float:
    """``--rate`` in rpm/s unless units are given ('100 rpm/s', '10 rad/s^2') -> [rad/s²],
    positive."""
    from cranktrain.errors import EngineSpecError
    from cranktrain.units import parse_quantity

    try:
        float(text)
    except ValueError:
        rate = parse_quantity(text, "angular_acceleration", "--rate")
    else:  # a bare number is in rpm/s: the unit parser's factor and magnitude limits
        rate = parse_quantity(f"{text.strip()} rpm/s", "angular_acceleration", "--rate")
    if not (math.isfinite(rate) and rate > 0):
        raise EngineSpecError(f"--rate: {text!r} must be a positive, finite speed change")
    return rate


def _check_misfire(engine, cylinder) -> None:
    from cranktrain.errors import EngineSpecError

    numbers = [c.index for c in engine.cylinders]
    if cylinder is not None and cylinder not in numbers:
        raise EngineSpecError(
            f"--misfire: no cylinder {cylinder} in {engine.name} (cylinders {', '.join(map(str, numbers))})"
        )


def _run_up(args) -> int:
    """``--run-up START:STOP --rate R``: time integration through the ramp."""
    import sys

    from cranktrain.cli.common import output_file
    from cranktrain.core.rigid import crank_angle_grid
    from cranktrain.errors import EngineSpecError
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine

    if args.run_up is None:
        raise EngineSpecError("--rate: only with --run-up START:STOP")
    if args.rate is None:
        raise EngineSpecError("--run-up: give the ramp's speed change with --rate RPM_PER_S")
    for option, given in (
        ("--speed", args.speed),
        ("--speeds", args.speeds),
        ("--plot", args.plot),
        ("--spectrum-speed", args.spectrum_speed),
    ):
        if given:
            raise EngineSpecError(f"{option}: not with --run-up (the ramp sets the speeds)")
    if args.reciprocating_inertia == "variable":
        raise EngineSpecError(
            "--reciprocating-inertia: 'variable' is not available with --run-up (mean inertia only)"
        )
    start, stop = parse_ramp(args.run_up)
    rate = parse_rate(args.rate)
    output_file(args.output)
    engine = load_engine(args.engine)
    crank_angle_grid(engine, args.resolution, "--resolution")
    _check_misfire(engine, args.misfire)
    body, model = _body_and_model(engine, args.rbody)
    if args.section is not None:
        links = model.link_names
        if args.section not in links:
            raise EngineSpecError(
                f"--section: no shaft section {args.section!r} (have {', '.join(links)})"
            )
    from cranktrain.dynamics.torsion.runup import engine_run_up

    duration = abs(stop - start) / rate
    if not args.quiet:
        print(
            f"cranktrain torsion: {engine.name}, run-{'up' if stop > start else 'down'} "
            f"{start * 30 / math.pi:.0f} -> {stop * 30 / math.pi:.0f} rpm in {duration:.3g} s",
            file=sys.stderr,
        )
    ds = engine_run_up(
        engine,
        start,
        stop,
        rate,
        resolution=args.resolution,
        max_order=args.max_order,
        reduced_body=body,
        section=args.section,
        misfire=args.misfire,
        model=model,
    )
    write_dataset(ds, args.output)
    if not args.quiet:
        import numpy as np

        env = ds["section_twist_envelope"].values
        if env.size:
            i = int(np.argmax(env))
            print(
                f"{ds.attrs['section']}: largest twist {env[i] * 1e3:.3f} mrad at "
                f"{float(ds['envelope_speed_rpm'][i]):.0f} rpm (steady state there "
                f"{float(ds['section_twist_steady'][i]) * 1e3:.3f} mrad)"
            )
    return 0


def _body_and_model(engine, path):
    """The reduced body of ``--rbody`` `path` (None without one) and the torsion model of
    `engine` on it, built once before any work, so a bad model is refused in one line, naming
    ``--rbody`` when the body does not fit."""
    from cranktrain.dynamics.torsion.analysis import engine_torsion_model
    from cranktrain.errors import SolverError

    body = None
    if path:
        from cranktrain.flex.reduction.rbody_file import read_reduced_body

        body = read_reduced_body(path)
    try:
        return body, engine_torsion_model(engine, body)
    except SolverError as exc:
        if body is None:
            raise
        raise SolverError(
            f"--rbody {path}: {exc} (is it the reduced crankshaft of {engine.name}?)"
        ) from exc


def _summary(ds) -> None:
    import numpy as np

    f = ds["natural_frequency"].values
    print("mode  frequency[Hz]  damping ratio")
    for i in np.nonzero(f > 0)[0]:
        print(f"{i + 1:4d}  {f[i]:13.2f}  {ds['damping_ratio'].values[i]:13.4f}")
    crit = ds["critical_speed"].values
    rows = [
        (crit[m, q] * 30 / np.pi, m + 1, float(ds["order"].values[q]))
        for m, q in zip(*np.nonzero(np.isfinite(crit)), strict=True)
    ]
    if rows:
        print("critical speeds in range: rpm (mode, order)")
        print("  " + ", ".join(f"{r:.0f} ({m}, {q:g})" for r, m, q in sorted(rows)))
