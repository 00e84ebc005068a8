"""``cranktrain dynamics ENGINE``: flexible crank train at constant speed (periodic steady state or
time domain) or with a flywheel and load torque (time domain), with bearing forces, twist,
torque and dynamic stress over crank angle, and optional PNG plots."""

from __future__ import annotations

from cranktrain.cli.common import (
    add_engine_argument,
    add_modes_argument,
    add_quiet_argument,
    bounded,
)

#: Stiffness factor of ``--rigid-crankshaft``: the limit in which the flexible model's bearing
#: and pin forces equal the rigid crank train to < 0.1 % (tests/validation/test_dynamics_limits.py)
#: while the elastic coordinates stay well conditioned.
RIGID_FACTOR = 1e4


def register(sub):
    p = sub.add_parser(
        "dynamics",
        help="flexible crankshaft with rigid or flexible rods and pistons: steady state or time domain",
        description=(
            "Rigid-flexible multibody analysis of ENGINE at one constant crank speed: the reduced "
            "(Craig-Bampton) crankshaft in its rotating frame, rigid rods and pistons driven by the "
            "crankpins (push or pull rods; --flexible-rod or --rod-rbody: reduced flexible rods), "
            "main bearings rigid, spring-damper or Ocvirk films, "
            "gas pressure from the engine file; or, with --drive load, a flywheel inertia and a "
            "load torque instead of the constant speed (time domain). "
            "--method steady solves the periodic steady state by harmonic balance; --method time "
            "integrates --cycles working cycles with generalized-alpha from the quasi-static state. "
            "Results (SI: N, N m, m, rad, Pa; crank_angle in degrees) over one working cycle: "
            "elastic coordinates, crankpin and main-bearing forces (block and crank-fixed), journal "
            "orbits, piston motion, free-end twist, flywheel torque, von Mises stress at every "
            "stress node and the tensor at the hot spot."
        ),
    )
    add_engine_argument(p)
    p.add_argument(
        "--speed", metavar="RPM", help="crank speed in rpm or with units (default: rated speed)"
    )
    p.add_argument(
        "--method", choices=("steady", "time"), default="steady", help="solver (default steady)"
    )
    p.add_argument(
        "--cycles",
        type=bounded(float, 0.0, 1000.0, above=True),
        default=3.0,
        help="time domain: working cycles to integrate (default 3)",
    )
    p.add_argument(
        "--steps-per-cycle",
        type=bounded(int, 16, 100_000),
        default=1440,
        metavar="N",
        help="time domain: fixed steps per working cycle (default 1440, i.e. 0.5 deg of crank angle)",
    )
    p.add_argument(
        "--harmonics",
        type=bounded(int, 1, 1024),
        default=64,
        help="steady state: initial harmonics of the cycle frequency (default 64)",
    )
    p.add_argument(
        "--rbody", metavar="FILE", help="reduced-body file (.rbody.h5) from `cranktrain reduce`"
    )
    p.add_argument(
        "--rigid-crankshaft",
        action="store_true",
        help="crankshaft as a rigid body: the reduced body stiffened 1e4 times (bearing and pin "
        "forces then equal the rigid crank train to < 0.1 %%)",
    )
    p.add_argument(
        "--bearings",
        choices=("rigid", "spring", "ocvirk"),
        help="main bearings: rigid supports, linear spring-dampers or short hydrodynamic "
        "(Ocvirk) bearings (default: [dynamics] bearings, else rigid)",
    )
    p.add_argument(
        "--bearing-stiffness",
        type=bounded(float, 0.0, above=True),
        metavar="N/m",
        help="spring bearings: radial stiffness in N/m (default 5e8)",
    )
    p.add_argument(
        "--bearing-damping",
        type=bounded(float, 0.0),
        metavar="Ns/m",
        help="spring bearings: radial damping in N s/m (default 2e3)",
    )
    p.add_argument(
        "--bearing-clearance",
        metavar="LENGTH",
        help='ocvirk bearings: radial clearance with units, e.g. "30 um"',
    )
    p.add_argument("--bearing-width", metavar="LENGTH", help='ocvirk bearings: width, e.g. "20 mm"')
    p.add_argument(
        "--oil-viscosity",
        metavar="VISCOSITY",
        help='ocvirk bearings: dynamic viscosity, e.g. "0.01 Pa s"',
    )
    p.add_argument(
        "--journal-radius",
        metavar="LENGTH",
        help="ocvirk bearings: journal radius (default: half the [crankshaft] journal diameter)",
    )
    p.add_argument(
        "--drive",
        choices=("speed", "load"),
        help="speed: prescribed constant speed; load: flywheel inertia and a load torque, the "
        "speed fluctuates (time domain only; --speed is the initial speed) "
        "(default: [dynamics] drive, else speed)",
    )
    p.add_argument(
        "--load-torque",
        metavar="TORQUE",
        help='load drive: resisting torque T0 with units, e.g. "90 N m" (negative drives)',
    )
    p.add_argument(
        "--load-coefficient",
        type=bounded(float, 0.0),
        metavar="N*m*s^2",
        help="load drive: c of the load law T = T0 + c w|w| in N m s^2 (default 0)",
    )
    p.add_argument(
        "--flywheel-inertia",
        metavar="INERTIA",
        help='load drive: flywheel inertia, e.g. "0.12 kg m^2" (default: the engine file\'s)',
    )
    p.add_argument(
        "--resolution",
        type=float,
        default=1.0,
        metavar="DEG",
        help="steady state: output crank-angle step in degrees (default 1)",
    )
    p.add_argument(
        "--mesh-size",
        default="12 mm",
        metavar="LENGTH",
        help="without --rbody: element size of the crankshaft mesh built and cached, with units "
        "(default '12 mm'; the engine file's finer mesh needs more than 6 GiB to reduce, use "
        "`cranktrain reduce`)",
    )
    p.add_argument(
        "--rod-rbody",
        metavar="FILE",
        help="flexible connecting rods: reduced rod file (.rbody.h5) with interfaces big_end and "
        "small_end (bore centres, eye axes along z), used for every piston; its bore distance "
        "must equal the engine file's rod_length",
    )
    p.add_argument(
        "--flexible-rod",
        action="store_true",
        help="flexible connecting rods built from the engine file (rod_length, [crankshaft] "
        "pin_diameter as big-end bore, [materials.rod]), meshed, reduced and cached "
        "(or [dynamics] flexible_rod = true)",
    )
    p.add_argument(
        "--rod-small-end-bore",
        metavar="LENGTH",
        help='--flexible-rod: small-end bore diameter, e.g. "19 mm" (default 0.45 x the big-end bore)',
    )
    p.add_argument(
        "--rod-mesh-size",
        metavar="LENGTH",
        help="--flexible-rod: element size of the rod mesh with units, e.g. '6 mm' (default: "
        "[dynamics] rod_mesh_size, else 6 mm)",
    )
    p.add_argument(
        "--rod-modes",
        type=bounded(int, 0, 500),
        metavar="N",
        help="--flexible-rod: fixed-interface modes of the reduced rod (default 6, or "
        "[dynamics] rod_modes)",
    )
    p.add_argument("--no-stress", action="store_true", help="skip stress recovery")
    p.add_argument(
        "-o", "--output", metavar="FILE", default="dyn.nc", help="result file .nc (default dyn.nc)"
    )
    p.add_argument(
        "--vtu",
        metavar="DIR",
        help="write the stress contour at the hot spot's peak crank angle as VTU into DIR",
    )
    p.add_argument(
        "--plot",
        metavar="DIR",
        help="write PNG plots (bearing polar diagrams, crankpin forces, orbits, twist, stress) "
        "into DIR",
    )
    add_modes_argument(p, minimum=0, extra="; without --rbody")
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    import sys
    import time

    import numpy as np

    from cranktrain.cli.common import output_file, output_folder, parse_speed
    from cranktrain.cli.dynamics_bodies import flexible_rods, mesh_size_mm, reduced_body
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.outputs import dynamics_dataset
    from cranktrain.errors import EngineSpecError
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine

    def say(text):
        if not args.quiet:
            print(text, file=sys.stderr)

    output_file(args.output)
    args.mesh_size = mesh_size_mm(args.mesh_size, "--mesh-size")  # refused before any work
    if args.rod_mesh_size is not None:
        args.rod_mesh_size = mesh_size_mm(args.rod_mesh_size, "--rod-mesh-size")
    for option, folder in (("--vtu", args.vtu), ("--plot", args.plot)):
        if folder:
            output_folder(folder, option)
    engine = load_engine(args.engine)
    omega = parse_speed(args.speed) if args.speed else engine.operating.rated_speed
    settings = _settings(args, engine)
    if settings["drive"] == "load" and args.method != "time":
        raise EngineSpecError("--drive load needs --method time (the speed fluctuates)")
    rb = reduced_body(args, engine, say)
    body = body_from_reduced(rb)
    if args.rigid_crankshaft:
        body = body.stiffened(RIGID_FACTOR)
    drive = "flywheel" if "flywheel" in body.reference_names else "flange"
    model = crank_train_model(
        engine,
        body,
        omega,
        bearings=settings["bearings"],
        radial_stiffness=settings["bearing_stiffness"],
        radial_damping=settings["bearing_damping"],
        clearance=settings["bearing_clearance"],
        viscosity=settings["oil_viscosity"],
        width=settings["bearing_width"],
        journal_radius=settings["journal_radius"],
        drive=drive,
    )
    rods = flexible_rods(args, engine, model, say)
    if rods is not None:
        from cranktrain.dynamics.multibody.engine_model import with_flexible_rods

        model = with_flexible_rods(model, rods)
    film = settings["bearings"] == "ocvirk"
    period = engine.cycle_angle / omega
    t0 = time.perf_counter()
    motion = {}
    if settings["drive"] == "load":
        from cranktrain.dynamics.multibody.drive import LoadDrive, integrate_drive

        load = LoadDrive(
            settings["flywheel_inertia"], settings["load_torque"], settings["load_coefficient"]
        )
        res = integrate_drive(
            model,
            load,
            args.cycles * period,
            period / args.steps_per_cycle,
            quiet=args.quiet,
            tangent_interval=1 if film else 8,
            max_iterations=100 if film else 30,
        )
        t, q, qd, qdd = res.t, res.q, res.qd, res.qdd
        motion = {"angle": res.angle, "speed": res.speed, "acceleration": res.acceleration}
        extra = {
            "cycles": args.cycles,
            "steps_per_cycle": args.steps_per_cycle,
            "drive": "load",
            "load_torque": load.load_torque,
            "load_coefficient": load.quadratic,
            "flywheel_inertia": load.flywheel_inertia,
        }
        say(
            f"load drive: {args.cycles} cycles, speed {res.speed.min() * 30 / np.pi:.0f}-"
            f"{res.speed.max() * 30 / np.pi:.0f} rpm, {time.perf_counter() - t0:.1f} s"
        )
    elif args.method == "steady":
        from cranktrain.core.rigid import crank_angle_grid
        from cranktrain.dynamics.multibody.steady_state import periodic_steady_state

        n_out = crank_angle_grid(engine, args.resolution, "--resolution").size
        ss = periodic_steady_state(model, cycle_angle=engine.cycle_angle, harmonics=args.harmonics)
        t = period * np.arange(n_out) / n_out
        q, qd, qdd = ss.sample(t)
        extra = {"harmonics": ss.harmonics, "harmonic_change": ss.change}
        say(
            f"steady state: {ss.harmonics} harmonics, change {ss.change:.1e}, {time.perf_counter() - t0:.1f} s"
        )
    else:
        from cranktrain.dynamics.multibody.time_domain import integrate

        res = integrate(
            model,
            args.cycles,
            args.steps_per_cycle,
            cycle_angle=engine.cycle_angle,
            tangent_interval=1 if film else 4,
            max_iterations=100 if film else 25,
            quiet=args.quiet,
        )
        n = args.steps_per_cycle
        sl = slice(-n - 1, -1)
        t, q, qd, qdd = res.t[sl], res.q[sl], res.qd[sl], res.qdd[sl]
        extra = {"periodicity": res.periodicity, "cycles": args.cycles, "steps_per_cycle": n}
        say(
            f"time domain: {args.cycles} cycles, last-cycle periodicity {res.periodicity:.1e}, {time.perf_counter() - t0:.1f} s"
        )
    ds = dynamics_dataset(model, t, q, qd, qdd, method=args.method, extra=extra, **motion)
    if not motion:  # a free rotation keeps the unwrapped flywheel angle
        ds = ds.assign_coords(
            crank_angle=np.mod(ds["crank_angle"].values, np.degrees(engine.cycle_angle))
        )
    if not args.no_stress and body.stress_modes is not None:
        from cranktrain.dynamics.multibody.stress_recovery import bearing_weights, stress_dataset

        weights = bearing_weights(model, t, q, qd, qdd, **motion)
        q = q[:, : body.n]  # crankshaft coordinates (flexible rods follow them)
        st = stress_dataset(body, q, ds["crank_angle"].values, weights=weights)
        ds = ds.merge(st)
        ds.attrs["hot_spot_node"] = st.attrs["hot_spot_node"]
        if args.vtu:
            _write_vtu(args.vtu, rb, body, q, weights, st)
    write_dataset(ds, args.output)
    say(f"wrote {args.output}")
    if args.plot:
        from cranktrain.report.dynamics_plots import write_dynamics_plots

        c = settings["bearing_clearance"] if film else None
        paths = write_dynamics_plots(
            ds, args.plot, clearance=None if c is None else float(np.min(c))
        )
        say(f"wrote {len(paths)} plots into {args.plot}")
    return 0


def _settings(args, engine) -> dict:
    """Drive and bearing settings: command line over the engine file's [dynamics] over defaults."""
    from cranktrain.spec.dynamics import DynamicsSpec
    from cranktrain.units import parse_quantity

    spec = engine.section("dynamics") or DynamicsSpec(flywheel_inertia=engine.flywheel_inertia)
    out = {
        "drive": args.drive or spec.drive,
        "bearings": args.bearings or spec.bearings,
        "bearing_stiffness": args.bearing_stiffness or spec.bearing_stiffness,
        "bearing_damping": spec.bearing_damping
        if args.bearing_damping is None
        else args.bearing_damping,
        "load_coefficient": spec.load_coefficient
        if args.load_coefficient is None
        else args.load_coefficient,
    }
    options = {
        "load_torque": ("torque", "--load-torque"),
        "flywheel_inertia": ("inertia", "--flywheel-inertia"),
        "bearing_clearance": ("length", "--bearing-clearance"),
        "bearing_width": ("length", "--bearing-width"),
        "oil_viscosity": ("viscosity", "--oil-viscosity"),
        "journal_radius": ("length", "--journal-radius"),
    }
    for key, (kind, flag) in options.items():
        raw = getattr(args, key)
        out[key] = getattr(spec, key) if raw is None else parse_quantity(raw, kind, flag)
    if out["bearings"] == "ocvirk":
        for key in ("bearing_clearance", "bearing_width", "oil_viscosity"):
            if out[key] is None:
                from cranktrain.errors import EngineSpecError

                raise EngineSpecError(
                    f"--bearings ocvirk needs {options[key][1]} (or [dynamics] {key})"
                )
    return out


def _write_vtu(directory, rb, body, q, weights, st):
    from pathlib import Path

    import meshio
    import numpy as np

    from cranktrain.dynamics.multibody.stress_recovery import stress_history, von_mises

    k = int(np.argmax(st["hot_spot_von_mises"].values))
    w = None if weights is None else weights[k : k + 1]
    sigma = stress_history(body, q[k : k + 1], weights=w)[:, :, 0]
    vm = np.zeros(len(rb.nodes))
    vm[rb.stress_node_ids] = von_mises(sigma)
    u = rb.recover_displacement(q[k])
    angle = float(st["crank_angle"].values[k])
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    meshio.Mesh(
        rb.nodes, [("tetra10", rb.cells)], point_data={"von_mises": vm, "displacement": u}
    ).write(out / f"stress_{angle:06.1f}deg.vtu")
