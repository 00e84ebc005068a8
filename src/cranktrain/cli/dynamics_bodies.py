"""The bodies ``cranktrain dynamics`` builds itself when no file is given: the reduced
crankshaft of the engine file's ``[crankshaft]`` (without ``--rbody``) and the flexible
connecting rods (``--flexible-rod``), each meshed, reduced through the shared finite-element
stages (:mod:`cranktrain.flex.crankshaft_fe`) and cached in the working directory's
:data:`CACHE` under a name made of what it depends on."""

from __future__ import annotations

#: Folder (in the working directory) of the reduced bodies that `dynamics` builds itself.
CACHE = ".cranktrain-cache"


def mesh_size_mm(text: str, field: str) -> float:
    """A positive element size given with its unit (``"12 mm"``), in mm."""
    from cranktrain.cli.common import parse_length_with_unit
    from cranktrain.errors import EngineSpecError

    size = parse_length_with_unit(text, field)
    if not size > 0:
        raise EngineSpecError(f"{field}: must be a positive length, got {text!r}")
    return size * 1e3


def reduced_body_cache(engine, mesh_size: float, n_modes: int):
    """The cache file of the reduced crankshaft of `engine` meshed at `mesh_size` [mm] with
    `n_modes` fixed-interface modes: in :data:`CACHE`, named after the engine (the user's
    string, made safe as a file name: a name such as ``"../../x"`` cannot lead out of the
    folder), its file's hash and a tag of the resolved reduction options with the load-path
    model version."""
    import hashlib
    from pathlib import Path

    from cranktrain.cli.common import safe_name

    options = engine.crankshaft.reduction
    tag = hashlib.sha256(f"{options!r}|bearing-load-1".encode()).hexdigest()[:8]
    name = (
        f"{safe_name(engine.name)}-{engine.source_hash[:16]}-{mesh_size:g}mm-{n_modes}m-{tag}"
        ".rbody.h5"
    )
    return Path(CACHE) / name


def reduced_body(args, engine, say):
    from cranktrain.errors import EngineSpecError
    from cranktrain.flex.reduction.rbody_file import read_reduced_body, write_reduced_body

    if args.rbody:
        return read_reduced_body(args.rbody)
    if engine.crankshaft is None:
        raise EngineSpecError(
            f"{engine.name}: the engine file has no [crankshaft] section to build the reduced body from; "
            "give --rbody FILE (see `cranktrain reduce`)"
        )
    from cranktrain.flex.crankshaft_fe import (
        fe_material,
        fe_matrices,
        mode_count,
        reduced_crankshaft,
    )

    elastic = fe_material(engine)
    n_modes = mode_count(args.modes, engine)
    cache = reduced_body_cache(engine, args.mesh_size, n_modes)
    if cache.exists():
        say(f"reduced body from cache {cache}")
        return read_reduced_body(cache)
    from cranktrain.flex.reduction.body import ModalDamping
    from cranktrain.geometry.crankshaft import mesh_crankshaft

    options = engine.crankshaft.reduction
    say("meshing and reducing the crankshaft (cached for the next run) ...")
    mesh = mesh_crankshaft(engine.crankshaft, size=args.mesh_size * 1e-3, field="--mesh-size")
    body = reduced_crankshaft(
        mesh,
        engine.crankshaft,
        engine.materials["crankshaft"],
        options,
        matrices=lambda: fe_matrices(
            mesh, *elastic, what=f"the crankshaft mesh of {args.mesh_size:g} mm"
        ),
        n_modes=n_modes,
        damping=ModalDamping(ratio=options.damping),
        provenance={"engine": engine.name, "engine_sha256": engine.source_hash},
    )
    cache.parent.mkdir(exist_ok=True)
    write_reduced_body(body, cache)
    return body


def flexible_rods(args, engine, model, say):
    """One FlexibleRod per slider of `model` (or None without a flexible-rod option)."""
    from cranktrain.dynamics.multibody.flexible_rod import rod_from_reduced
    from cranktrain.errors import EngineSpecError
    from cranktrain.flex.reduction.rbody_file import read_reduced_body, write_reduced_body
    from cranktrain.spec.dynamics import DynamicsSpec

    spec = engine.section("dynamics") or DynamicsSpec()
    if args.rod_rbody and args.flexible_rod:
        raise EngineSpecError("give --rod-rbody FILE or --flexible-rod, not both")
    if args.rod_rbody:
        rod = rod_from_reduced(read_reduced_body(args.rod_rbody))
        return [rod] * len(model.cylinders)
    if not (args.flexible_rod or spec.flexible_rod):
        return None
    from pathlib import Path

    from cranktrain.dynamics.multibody.engine_model import engine_rod_geometry
    from cranktrain.dynamics.multibody.flexible_rod import reduce_rod_mesh
    from cranktrain.geometry.connecting_rod import mesh_connecting_rod
    from cranktrain.units import parse_quantity

    size = spec.rod_mesh_size if args.rod_mesh_size is None else args.rod_mesh_size * 1e-3
    n_modes = spec.rod_modes if args.rod_modes is None else args.rod_modes
    small = (
        parse_quantity(args.rod_small_end_bore, "length", "--rod-small-end-bore")
        if args.rod_small_end_bore
        else spec.rod_small_end_bore
    )
    mat = engine.materials.get("rod")
    if mat is None or mat.youngs_modulus is None or mat.poisson_ratio is None:
        raise EngineSpecError(
            f"{engine.name}: --flexible-rod needs [materials.rod] with density, youngs_modulus "
            "and poisson_ratio"
        )
    built: dict = {}
    rods = []
    for cyl in engine.cylinders:
        for pst in cyl.pistons:
            g = engine_rod_geometry(engine, pst, small)
            key = tuple(sorted(g.dimensions().items()))
            if key not in built:
                tag = "-".join(f"{v * 1e3:.3f}" for _, v in key)
                cache = Path(CACHE) / (
                    f"rod-{engine.source_hash[:12]}-{tag}-{size * 1e3:g}mm-{n_modes}m.rbody.h5"
                )
                if cache.exists():
                    say(f"reduced rod from cache {cache}")
                    rb = read_reduced_body(cache)
                else:
                    say("meshing and reducing the connecting rod (cached for the next run) ...")
                    mesh = mesh_connecting_rod(g, size)
                    refs = {"big_end": (0.0, 0.0, 0.0), "small_end": (g.length, 0.0, 0.0)}
                    rb = reduce_rod_mesh(
                        mesh,
                        mat.youngs_modulus,
                        mat.poisson_ratio,
                        mat.density,
                        n_modes=n_modes,
                        damping_ratio=0.02,
                        references=refs,
                    )
                    cache.parent.mkdir(exist_ok=True)
                    write_reduced_body(rb, cache)
                built[key] = rod_from_reduced(rb)
            rods.append(built[key])
    return rods
