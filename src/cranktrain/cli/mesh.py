"""``cranktrain mesh ENGINE -o crank.msh``: mesh the engine's parametric crankshaft with tet10.

Also holds the mesh options shared by ``modes`` and ``convergence`` (``--mesh FILE``,
``--mesh-scale``, ``--size``, ``--fillet-size-factor``).
"""

from __future__ import annotations

import sys

from cranktrain.cli.common import add_engine_argument, add_quiet_argument, bounded


def add_mesh_options(p, *, user_mesh: bool = True, size: bool = True) -> None:
    if user_mesh:
        p.add_argument(
            "--mesh",
            metavar="FILE",
            help="use this tet10/tet4 mesh (gmsh .msh, Abaqus .inp, Nastran .bdf, .vtu) instead of "
            "meshing [crankshaft]; node sets from its named groups",
        )
        p.add_argument(
            "--mesh-scale",
            type=bounded(float, 0.0, above=True),
            default=1.0,
            metavar="F",
            help="factor from mesh-file coordinates to metres, e.g. 0.001 for mm (default 1)",
        )
        add_node_set_options(p)
    if size:
        p.add_argument(
            "--size",
            metavar="LENGTH",
            help="global element size, metres or with units ('6 mm') (default: [crankshaft.mesh].size)",
        )
    p.add_argument(
        "--fillet-size-factor",
        type=bounded(float, 0.0, above=True),
        metavar="F",
        help="element size in fillets as a fraction of the fillet radius "
        "(default: [crankshaft.mesh].fillet_size_factor, 0.8)",
    )
    p.add_argument(
        "--no-fillet-refinement",
        action="store_true",
        help="do not refine the fillets (about 1.5 fillet radii there; quick coarse meshes)",
    )
    p.add_argument(
        "--straight",
        action="store_true",
        help="straight-edged tet10 (mid-edge nodes at edge midpoints, not on the CAD surfaces)",
    )


def add_node_set_options(p) -> None:
    """``--node-set NAME=cylinder:...`` (repeatable) and ``--node-sets FILE``."""
    p.add_argument(
        "--node-set",
        action="append",
        metavar="NAME=cylinder:x,y,z,dx,dy,dz,radius,smin,smax[,tol] [unit]",
        help="with --mesh: name the surface nodes on a cylinder (axis point, direction, radius, "
        "span along the "
        "axis from the point, optional tolerance; metres, or one unit at the end, e.g. "
        "'journal_1=cylinder:0,0,0,0,0,1,24,0,22 mm'), after --mesh-scale; repeatable; "
        "replaces a named group of the same name",
    )
    p.add_argument(
        "--node-sets",
        metavar="FILE",
        help="with --mesh: TOML file of [node_set.NAME] cylinder selections "
        "(docs/crankshaft-geometry.md)",
    )


def check_node_set_options(args) -> None:
    """``--node-set``/``--node-sets`` select nodes of a ``--mesh`` file only."""
    from cranktrain.errors import EngineSpecError

    if not getattr(args, "mesh", None) and (
        getattr(args, "node_set", None) or getattr(args, "node_sets", None)
    ):
        raise EngineSpecError(
            "--node-set/--node-sets: need --mesh FILE (the parametric crankshaft names its sets)"
        )


def apply_node_set_options(mesh, args):
    """`mesh` with the ``--node-sets`` file's and ``--node-set`` selections added."""
    from cranktrain.geometry.node_sets import (
        parse_node_set_option,
        read_node_set_file,
        select_node_sets,
    )

    selections = []
    if getattr(args, "node_sets", None):
        selections += read_node_set_file(args.node_sets)
    selections += [parse_node_set_option(t) for t in getattr(args, "node_set", None) or []]
    return select_node_sets(mesh, selections)


def parse_length(text: str | None, field: str) -> float | None:
    """A positive length given on the command line: metres, or with units (``"6 mm"``)."""
    if text is None:
        return None
    from cranktrain.errors import EngineSpecError
    from cranktrain.units import parse_quantity

    value = parse_quantity(text, "length", field)
    if not value > 0:
        raise EngineSpecError(f"{field}: must be a positive length, got {text!r}")
    return value


def engine_mesh(engine, args, size: float | None = None, say=None):
    """The mesh of `engine`: ``--mesh`` if given, else the meshed ``[crankshaft]`` section
    (the mesh stage, :func:`~cranktrain.geometry.crankshaft.mesh_crankshaft`, with the
    command line's mesh options over the engine file's ``[crankshaft.mesh]``)."""
    from cranktrain.errors import EngineSpecError

    if getattr(args, "mesh", None):
        from cranktrain.geometry.mesh import read_mesh

        return apply_node_set_options(read_mesh(args.mesh, scale=args.mesh_scale), args)
    check_node_set_options(args)
    geometry = engine.crankshaft
    if geometry is None:
        raise EngineSpecError(
            f"{engine.name}: the engine file has no [crankshaft] section; add one "
            "(see docs/crankshaft-geometry.md) or give --mesh FILE"
        )
    from cranktrain.geometry.crankshaft import mesh_crankshaft

    if say:
        say("meshing the crankshaft ...")
    option = "--sizes" if size is not None else "--size"  # convergence gives its own sizes
    if size is None:
        size = parse_length(getattr(args, "size", None), "--size")
    factor = getattr(args, "fillet_size_factor", None)  # subcommands without the option:
    given = [o for o, v in ((option, size), ("--fillet-size-factor", factor)) if v]
    return mesh_crankshaft(  # the engine file's mesh options
        geometry,
        size=size,
        fillet_size_factor=factor,
        curved=False if getattr(args, "straight", False) else None,
        refine_fillets=not getattr(args, "no_fillet_refinement", False),
        field="/".join(given) or "crankshaft.mesh",
    )


def speaker(quiet: bool):
    def say(msg: str) -> None:
        if not quiet:
            print(msg, file=sys.stderr)

    return say


def register(sub):
    p = sub.add_parser(
        "mesh",
        help="mesh the parametric crankshaft with 10-node tetrahedra",
        description=(
            "Build the crankshaft of ENGINE's [crankshaft] section with gmsh (OpenCASCADE) and mesh it with "
            "quadratic tetrahedra, refined in the fillets. Named node sets: journal_<j>, pin_<k>, "
            "fillet_pin_<k>, fillet_journal_<j>, fillets, nose, flange, flange_face, and with oil bores "
            "oil_bore_<k>, oil_bore_<k>_pin_exit, oil_bore_<k>_journal_exit. Coordinates in metres, "
            "crank frame at crank angle 0 (z along the crankshaft from the nose)."
        ),
    )
    add_engine_argument(p)
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="crankshaft.msh",
        help="mesh file: .msh (gmsh 2.2), .vtu, .inp (Abaqus) or .bdf (Nastran) (default crankshaft.msh)",
    )
    add_mesh_options(p, user_mesh=False)
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    import time

    from cranktrain.cli.common import output_file
    from cranktrain.flex.crankshaft_fe import fe_material
    from cranktrain.geometry.mesh import quality, write_mesh
    from cranktrain.spec import load_engine

    say = speaker(args.quiet)
    output_file(args.output, suffixes=(".msh", ".vtu", ".inp", ".bdf"))
    engine = load_engine(args.engine)
    t0 = time.perf_counter()
    mesh = engine_mesh(engine, args, say=say)
    t_mesh = time.perf_counter() - t0
    write_mesh(mesh, args.output)
    q = quality(mesh)
    _, _, rho = fe_material(engine) if engine.materials.get("crankshaft") else (0, 0, 7850.0)
    mass, cg, _ = mesh.mass_properties(rho)
    print(f"{args.output}: {mesh.n_nodes} nodes, {mesh.n_cells} tet10 cells ({t_mesh:.1f} s)")
    print(
        f"mass {mass:.4f} kg, centre of gravity ({cg[0] * 1e3:.3f}, {cg[1] * 1e3:.3f}, {cg[2] * 1e3:.3f}) mm"
    )
    print(
        f"edges {q['edge_min'] * 1e3:.3g}..{q['edge_max'] * 1e3:.3g} mm, radius ratio min {q['radius_ratio_min']:.3f} "
        f"mean {q['radius_ratio_mean']:.3f}, scaled Jacobian min {q['scaled_jacobian_min']:.3f}, "
        f"{q['n_poor']} cells with radius ratio < 0.1"
    )
    print("node sets: " + ", ".join(f"{k} ({len(v)})" for k, v in sorted(mesh.node_sets.items())))
    return 0
