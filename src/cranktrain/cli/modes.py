"""``cranktrain modes ENGINE``: natural frequencies and mode shapes of the elastic crankshaft."""

from __future__ import annotations

from cranktrain.cli.common import add_engine_argument, add_modes_argument, add_quiet_argument
from cranktrain.cli.mesh import add_mesh_options


def register(sub):
    p = sub.add_parser(
        "modes",
        help="crankshaft natural frequencies and mode shapes (tet10 finite elements)",
        description=(
            "Lowest modes of ENGINE's crankshaft (its [crankshaft] section meshed with 10-node tetrahedra, or "
            "--mesh FILE), free-free (six rigid-body modes at ~0 Hz, labelled) or on its main journals. "
            "Each elastic mode is classified as torsion, bending (with plane), axial or local from its "
            "kinetic-energy split. Output: Dataset with frequency [Hz], mode_type, energy_fraction, "
            "effective_mass and the mass-normalised shapes over mode; the mesh summary as attrs."
        ),
    )
    add_engine_argument(p)
    add_modes_argument(p, short=True)
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="modes.nc",
        help="result file .nc or .csv (default modes.nc)",
    )
    p.add_argument(
        "--vtu", metavar="FILE", help="also write the mode shapes to FILE (.vtu) for ParaView"
    )
    p.add_argument(
        "--msh",
        metavar="FILE",
        help="also write the mesh with the mass-normalised mode shapes to FILE (.msh, gmsh "
        "2.2: tet10 cells, node sets as physical groups, one node-data field per mode named "
        "with its number, frequency and type) for gmsh and FE pre-processors",
    )
    p.add_argument(
        "--plot", metavar="DIR", help="render the first elastic mode shapes as PNGs into DIR"
    )
    p.add_argument(
        "--support",
        choices=("free", "radial", "fixed"),
        default="free",
        help="free-free (default); main journals on radial springs; or journal surfaces clamped",
    )
    p.add_argument(
        "--bearing-stiffness",
        metavar="STIFFNESS",
        default="5e8 N/m",
        help="radial stiffness of each main bearing for --support radial, N/m or with units "
        "(default 5e8 N/m)",
    )
    p.add_argument(
        "--solver",
        choices=("auto", "pardiso", "pardiso-single", "superlu"),
        default="auto",
        help="factorisation for shift-invert Lanczos (default auto: PARDISO, single precision "
        "above 1.2M DOF)",
    )
    p.add_argument(
        "--no-shapes", action="store_true", help="do not store mode shapes in the result file"
    )
    add_mesh_options(p)
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    import time

    from cranktrain.cli.common import output_file, output_folder
    from cranktrain.cli.mesh import engine_mesh, speaker
    from cranktrain.errors import EngineSpecError
    from cranktrain.flex.crankshaft_fe import fe_material, fe_matrices, mode_count
    from cranktrain.flex.modal import Support, modal_analysis, modes_dataset
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine
    from cranktrain.units import parse_quantity

    say = speaker(args.quiet)
    output_file(args.output)
    if args.vtu:
        output_file(args.vtu, "--vtu", suffixes=(".vtu",))
    if args.msh:
        output_file(args.msh, "--msh", suffixes=(".msh",))
    if args.plot:
        output_folder(args.plot, "--plot")
    engine = load_engine(args.engine)
    material = fe_material(engine)
    n_modes = mode_count(args.modes, engine)
    t0 = time.perf_counter()
    mesh = engine_mesh(engine, args, say=say)
    say(
        f"mesh: {mesh.n_nodes} nodes, {mesh.n_cells} tet10 cells, {mesh.n_dofs} DOF ({time.perf_counter() - t0:.1f} s)"
    )
    supports = []
    if args.support != "free":
        journals = sorted(
            (k for k in mesh.node_sets if k.startswith("journal_")),
            key=lambda k: int(k.split("_")[1]),
        )
        if not journals:
            raise EngineSpecError("--support: the mesh has no journal_<j> node sets")
        k = parse_quantity(args.bearing_stiffness, "stiffness", "--bearing-stiffness")
        if not k > 0:
            raise EngineSpecError(
                f"--bearing-stiffness: must be positive, got {args.bearing_stiffness!r}"
            )
        supports = [
            Support(j, args.support, k if args.support == "radial" else 0.0) for j in journals
        ]
    t0 = time.perf_counter()
    # a modal analysis alone factorises in single precision when it must (--solver auto)
    matrices = fe_matrices(mesh, *material, precision="single")
    t_assembly = time.perf_counter() - t0
    modes = modal_analysis(
        mesh, *material, n_modes, supports=supports, method=args.solver, matrices=matrices
    )
    say(
        f"modes: {modes.n_modes} in {time.perf_counter() - t0:.1f} s "
        f"(assembly {t_assembly:.1f} s, solve {modes.timings['solve']:.1f} s, {modes.solver})"
    )
    csv = str(args.output).lower().endswith(".csv")  # a CSV holds the table, not the shapes
    ds = modes_dataset(modes, mesh, include_shapes=not (args.no_shapes or csv))
    ds.attrs["engine"] = engine.name
    write_dataset(ds, args.output)
    if args.vtu:
        from cranktrain.report.vtu import write_modes_vtu

        write_modes_vtu(mesh, modes, args.vtu)
    if args.msh:
        from cranktrain.report.vtu import write_modes_msh

        write_modes_msh(mesh, modes, args.msh)
    if args.plot:
        from cranktrain.report.mode_plots import plot_mode_shapes

        plot_mode_shapes(mesh, modes, args.plot)
    print(f"{'mode':>4} {'frequency [Hz]':>15} {'type':<11} torsion bend_x bend_y axial local")
    for i in range(modes.n_modes):
        f = modes.energy_fractions[i]
        print(
            f"{i + 1:4d} {modes.frequencies[i]:15.2f} {modes.mode_type[i]:<11} "
            + " ".join(f"{v:6.2f}" for v in f)
        )
    print(f"mass {modes.mass:.4f} kg; results in {args.output}")
    return 0
