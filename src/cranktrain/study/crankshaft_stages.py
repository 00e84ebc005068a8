"""The crankshaft's finite-element stages of ``cranktrain run``: mesh, free-free modes and
Craig-Bampton reduction of the ``[crankshaft]`` section at the fidelity's mesh size and number
of modes, on one shared free-free factor, each cached under a key of what it reads of the
engine file (:func:`crankshaft_inputs`).  The stage functions themselves are those of every
subcommand (:mod:`cranktrain.flex.crankshaft_fe`).
"""

from __future__ import annotations

import functools
from dataclasses import replace

from cranktrain import __version__
from cranktrain.spec.engine import Engine
from cranktrain.study.stage_cache import RunContext, cached_stage, dataset_stage
from cranktrain.study.store import input_key


def crankshaft_inputs(engine: Engine) -> dict[str, str]:
    """Keys of what the finite-element stages read of the engine file, so that editing
    anything else (a rod length, a pressure) reuses them: ``mesh`` the crankshaft geometry and
    mesh options, ``modes`` its material, ``reduce`` both and the reduction options (the
    stages' own settings and upstream keys are added by
    :func:`~cranktrain.study.stage_cache.cached_stage`)."""
    shaft = engine.crankshaft
    material = engine.materials.get("crankshaft")
    geometry = repr(replace(shaft, reduction=None))
    return {
        "mesh": input_key(crankshaft=geometry),
        "modes": input_key(material=repr(material)),
        "reduce": input_key(crankshaft=repr(shaft), material=repr(material)),
    }


def stage_crankshaft(ctx: RunContext) -> None:
    """Mesh, free-free modes and Craig-Bampton reduction of the ``[crankshaft]`` section."""
    from cranktrain.flex.crankshaft_fe import fe_material, fe_matrices, has_fe_material

    e = ctx.engine
    if e.crankshaft is None or not has_fe_material(e):
        return
    from cranktrain.geometry.crankshaft import mesh_crankshaft
    from cranktrain.geometry.mesh import read_mesh, write_mesh

    fid = ctx.fidelity
    mesh = cached_stage(
        ctx,
        "mesh",
        lambda: mesh_crankshaft(
            e.crankshaft,
            size=fid.mesh_size,
            fillet_size_factor=fid.fillet_size_factor,
            field=f"--fidelity {fid.name}",
        ),
        ext="msh",
        write=write_mesh,
        read=read_mesh,
        inputs=crankshaft_inputs(e)["mesh"],
        size=fid.mesh_size,
        fillet_size_factor=fid.fillet_size_factor,
    )
    ctx.objects["mesh"] = mesh

    material = fe_material(e)

    @functools.cache  # shared by modes and reduce
    def matrices():
        # the reduction needs a double-precision factor: refuse a mesh too fine for this
        # machine now, not in an out-of-memory kill later
        return fe_matrices(mesh, *material, what=f"the crankshaft mesh of --fidelity {fid.name}")

    from cranktrain.flex.reduction.craig_bampton import rigid_motions
    from cranktrain.flex.shifted_stiffness import factor_shifted

    factors = []  # the free-free factor K + s M, made once for modes and reduction

    def shifted():
        if not factors:
            K, M = matrices()
            factors.append(
                factor_shifted(
                    K,
                    M,
                    rigid_motions(mesh.nodes),
                    what=f"the free-free factor of {K.shape[0]:,} DOF",
                )
            )
        return factors[0]

    def release():
        while factors:
            factors.pop().free()

    try:
        _crankshaft_stages(ctx, mesh, material, matrices, shifted, release)
    finally:
        release()


def _crankshaft_stages(ctx: RunContext, mesh, material, matrices, shifted, release) -> None:
    """Modes and reduction of the meshed crankshaft on one shared free-free factor
    (``shifted()`` makes it when first needed, ``release()`` frees it)."""
    from cranktrain.flex.modal import modal_analysis, modes_dataset, modes_from_dataset

    e, fid = ctx.engine, ctx.fidelity
    n_modes = fid.n_modes
    ds = dataset_stage(
        ctx,
        "modes",
        lambda: modes_dataset(
            modal_analysis(mesh, *material, n_modes, matrices=matrices(), shifted=shifted()),
            mesh,
        ),
        depends=("mesh",),
        inputs=crankshaft_inputs(e)["modes"],
        n_modes=n_modes,
    )
    ctx.objects["modes"] = modes_from_dataset(ds)

    from cranktrain.flex.crankshaft_fe import reduced_crankshaft
    from cranktrain.flex.reduction.craig_bampton import ModalDamping
    from cranktrain.flex.reduction.rbody_file import read_reduced_body, write_reduced_body

    # the engine file's [crankshaft.reduction]: load path (bearing pressure on averaging
    # spiders by default), spiders and modal damping (a sweep over an undamped body answers at
    # a resonance with whatever amplitude the speed grid happens to give;
    # docs/reduced-body.md)
    options = e.crankshaft.reduction
    # recovery arrays in single precision: half the file and the workers' memory, 6e-8 rounding
    # of the recovered stress
    precision = "single"

    def reduce():
        return reduced_crankshaft(
            mesh,
            e.crankshaft,
            e.materials["crankshaft"],
            options,
            matrices=matrices,
            shared_factor=shifted,
            release=release,
            n_modes=n_modes,
            damping=ModalDamping(ratio=options.damping) if options.damping else None,
            provenance={
                "engine": e.name,
                "engine_sha256": e.source_hash,
                "software": f"cranktrain {__version__}",
                "fidelity": fid.name,
            },
            precision=precision,
        )

    ctx.objects["reduced_body"] = cached_stage(
        ctx,
        "reduce",
        reduce,
        ext="rbody.h5",
        write=write_reduced_body,
        read=read_reduced_body,
        out_name="crankshaft.rbody.h5",
        depends=("mesh",),
        inputs=crankshaft_inputs(e)["reduce"],
        n_modes=n_modes,
        spider=sorted(options.spider_map.items()),
        damping=options.damping,
        precision=precision,
        load=options.load,
        bearing=[options.bearing_arc, options.bearing_profile, options.bearing_harmonics],
        # the reduction's construction (shared shifted factor, bearing-load patterns)
        method=2,
    )
