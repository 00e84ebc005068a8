"""``cranktrain reduce ENGINE``: Craig-Bampton reduced crankshaft written to an open HDF5 file.

Meshes the engine's parametric crankshaft (or reads ``--mesh``), assembles K and M with the
engine's crankshaft material, ties every journal, crankpin, the flange and the nose to a
6-DOF reference point (rigid or averaging spider), reduces, and writes the reduced body
(schema: ``docs/reduced-body.md``); ``--export-mtx``, ``--export-dmig`` (Nastran bulk data)
and ``--export-vtu`` also write plain exports of it.
"""

from __future__ import annotations

from pathlib import Path

from cranktrain.cli.common import (
    add_engine_argument,
    add_modes_argument,
    add_quiet_argument,
)
from cranktrain.cli.mesh import add_mesh_options, check_node_set_options, parse_length

#: File names ``--export-dmig`` accepts (Nastran bulk-data includes).
DMIG_SUFFIXES = (".bdf", ".dat", ".nas", ".inc")


def register(sub):
    p = sub.add_parser(
        "reduce",
        help="Craig-Bampton reduction of the crankshaft to a reduced-body file (.rbody.h5)",
        description=(
            "Reduce the crankshaft of ENGINE (its [crankshaft] section, meshed with 10-node "
            "tetrahedra, or the mesh given by --mesh) to interface reference points at every "
            "main journal, crankpin, the flywheel flange and the nose, plus fixed-interface "
            "normal modes (Craig-Bampton), and write the reduced body to an HDF5 file. "
            "All values in the file are SI (m, kg, s, N, Pa, rad)."
        ),
    )
    add_engine_argument(p)
    add_mesh_options(p)  # --mesh FILE (node sets journal_<j>, pin_<k>, flange, nose) or meshing
    add_modes_argument(
        p, minimum=0, extra="; with --cutoff and no --modes: every mode below the cutoff"
    )
    p.add_argument(
        "--cutoff",
        type=float,
        metavar="HZ",
        help="keep all fixed-interface modes up to this frequency in Hz (instead of --modes)",
    )
    p.add_argument(
        "--spider",
        metavar="KIND|TYPE=KIND,...",
        help="interface coupling: rigid (RBE2-like) or average (weighted average, RBE3-like) for "
        "all interfaces, or per interface type/name, e.g. journal=average,pin=rigid,flange=rigid "
        "or average,pin_2=rigid (default: [crankshaft.reduction].spider, else average)",
    )
    p.add_argument(
        "--load",
        choices=("bearing-pressure", "spider"),
        help="how journal and crankpin forces enter the crankshaft: as a bearing pressure on "
        "their surfaces (needs averaging spiders there) or through the spiders alone (default: "
        "[crankshaft.reduction].load, else bearing-pressure)",
    )
    p.add_argument(
        "--craig-chang",
        action="store_true",
        help="orthonormalise the basis: each reduced coordinate is a free-free mode with a frequency",
    )
    p.add_argument(
        "--damping",
        type=float,
        metavar="RATIO",
        help="modal damping ratio of every elastic mode, e.g. 0.02 (default: the engine file's [crankshaft.reduction] damping, 0.02 unless given; 0 for none)",
    )
    p.add_argument(
        "--rayleigh",
        nargs=2,
        type=float,
        metavar=("ALPHA", "BETA"),
        help="Rayleigh damping alpha*M + beta*K, alpha in 1/s, beta in s",
    )
    p.add_argument(
        "--no-surface-stress",
        action="store_true",
        help="keep stress modes only for the fillet node sets, not for every surface node",
    )
    p.add_argument(
        "--compression",
        choices=["gzip", "lzf"],
        help="HDF5 compression of the recovery and stress-mode matrices (default: none)",
    )
    p.add_argument(
        "--export-mtx",
        metavar="DIR",
        help="also write the reduced matrices as Matrix Market files into DIR",
    )
    p.add_argument(
        "--export-dmig",
        metavar="FILE",
        help="also write the reduced stiffness, mass and damping as Nastran bulk data "
        "(.bdf: DMIG KAAX/MAAX/BAAX, a GRID per interface reference point, SPOINTs for the "
        "modal coordinates; SI units); an existing FILE is refused",
    )
    p.add_argument(
        "--export-vtu",
        metavar="FILE",
        help="also write mode shapes and stress modes to a VTU file (ParaView)",
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="crank.rbody.h5",
        help="reduced-body file to write (default: crank.rbody.h5)",
    )
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    import dataclasses
    import sys
    import time

    from cranktrain import __version__
    from cranktrain.cli.common import output_file
    from cranktrain.cli.mesh import engine_mesh
    from cranktrain.errors import EngineSpecError
    from cranktrain.flex.crankshaft_fe import (
        fe_material,
        fe_matrices,
        mode_count,
        reduced_crankshaft,
    )
    from cranktrain.flex.reduction.body import ModalDamping
    from cranktrain.flex.reduction.crankshaft_interfaces import parse_spider
    from cranktrain.flex.reduction.rbody_file import write_reduced_body
    from cranktrain.spec import load_engine
    from cranktrain.spec.crankshaft_reduction import CrankshaftReductionOptions

    def say(text):
        if not args.quiet:
            print(text, file=sys.stderr)

    output_file(args.output, suffixes=(".h5",))
    if args.export_mtx and Path(args.export_mtx).exists() and not Path(args.export_mtx).is_dir():
        # refused before the reduction, not after minutes of it
        raise EngineSpecError(f"--export-mtx: {args.export_mtx} is a file, not a folder")
    if args.export_dmig:
        dmig = output_file(args.export_dmig, "--export-dmig", suffixes=DMIG_SUFFIXES)
        if dmig.exists():
            raise EngineSpecError(
                f"--export-dmig: {args.export_dmig!r} exists; remove it or name another file"
            )
    if args.cutoff is not None and args.cutoff <= 0:
        raise EngineSpecError(f"--cutoff must be a positive frequency in Hz, got {args.cutoff}")
    if args.damping is not None and not 0 <= args.damping < 1:
        raise EngineSpecError(f"--damping must be a ratio in [0, 1), got {args.damping}")
    spider = parse_spider(args.spider) if args.spider is not None else None
    parse_length(args.size, "--size")  # a bad length: refused before loading anything
    check_node_set_options(args)

    t0 = time.perf_counter()
    engine = load_engine(args.engine)
    elastic = fe_material(engine)
    material = engine.materials["crankshaft"]
    n_modes = (
        None if args.cutoff is not None and args.modes is None else mode_count(args.modes, engine)
    )
    geometry = engine.crankshaft
    mesh = engine_mesh(engine, args, say=say)  # --size was checked above, before any work
    source = str(args.mesh) if args.mesh else "mesh_crankshaft"
    say(
        f"mesh: {mesh.n_nodes} nodes, {mesh.n_cells} tet10 cells ({time.perf_counter() - t0:.1f} s)"
    )
    options = geometry.reduction if geometry is not None else CrankshaftReductionOptions()
    if args.load is not None:
        options = dataclasses.replace(options, load=args.load)
    if spider is None:  # the engine file's [crankshaft.reduction] spider, else the default
        spider = options.spider_map

    def matrices():
        K, M = fe_matrices(mesh, *elastic)
        say(f"assembled {K.shape[0]} DOF ({time.perf_counter() - t0:.1f} s)")
        return K, M

    ratio = args.damping
    if ratio is None and not args.rayleigh and geometry is not None:
        ratio = geometry.reduction.damping  # the engine file's [crankshaft.reduction] damping
    damping = None
    if ratio or args.rayleigh:
        alpha, beta = args.rayleigh or (0.0, 0.0)
        damping = ModalDamping(ratio=ratio, mass_factor=alpha, stiffness_factor=beta)
    body = reduced_crankshaft(
        mesh,
        geometry if not args.mesh else None,
        material,
        options,
        matrices=matrices,
        spider=spider,
        say=say,
        n_modes=n_modes,
        cutoff=args.cutoff,
        orthonormalise=args.craig_chang,
        damping=damping,
        surface_stress=not args.no_surface_stress,
        provenance={
            "engine": engine.name,
            "engine_file": str(engine.source_path or args.engine),
            "engine_sha256": engine.source_hash,
            "mesh_source": source,
            "software": f"cranktrain {__version__}",
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        },
    )
    path = write_reduced_body(body, args.output, compression=args.compression)
    elastic = body.frequencies[6:12]
    say(
        f"reduced to {body.n_coordinates} coordinates ({6 * len(body.interfaces)} interface DOF + "
        f"{len(body.fixed_interface_frequencies)} modes) in {time.perf_counter() - t0:.1f} s"
    )
    say("first free-free frequencies [Hz]: " + ", ".join(f"{f:.1f}" for f in elastic))
    if args.export_mtx:
        from cranktrain.flex.reduction.export import export_matrix_market

        export_matrix_market(body, args.export_mtx)
    if args.export_dmig:
        from cranktrain.flex.reduction.nastran import export_dmig

        export_dmig(body, args.export_dmig)
    if args.export_vtu:
        from cranktrain.flex.reduction.export import export_vtu

        export_vtu(body, args.export_vtu)
    print(path)
    return 0
