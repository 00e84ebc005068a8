"""The crankshaft's finite-element chain, one plain function per stage, shared by
``cranktrain run`` and the ``mesh``, ``modes``, ``reduce``, ``convergence`` and ``dynamics``
subcommands, so that none of them writes the chain a second time:

* mesh: :func:`cranktrain.geometry.crankshaft.mesh_crankshaft` (geometry + mesh options);
* K, M: :func:`fe_matrices` (mesh + material, after the memory check of
  :mod:`cranktrain.flex.footprint`);
* free-free modes: :func:`cranktrain.flex.modal.modal_analysis` with ``matrices=(K, M)``
  (K, M + the number of modes, :func:`mode_count`);
* reduced body: :func:`reduced_crankshaft` (mesh, K, M + the ``[crankshaft.reduction]``
  options).

The cache of ``run`` (:mod:`cranktrain.study.pipeline`) is a thin layer around these.
"""

from __future__ import annotations

from collections.abc import Callable

from cranktrain.errors import EngineSpecError

#: Number of modes when neither the command line, the engine file nor a fidelity preset
#: gives one: modes of the modal analysis (rigid-body modes included) and fixed-interface
#: modes of the reduction.
DEFAULT_MODES = 24


def mode_count(given: int | None, engine=None, fidelity=None) -> int:
    """The number of modes: `given` (``--modes``) over the engine file's
    ``[crankshaft.reduction] modes`` over the `fidelity` preset's ``n_modes`` over
    :data:`DEFAULT_MODES`.  One meaning everywhere: the modes of the free-free modal analysis
    (the six rigid-body modes included) and the fixed-interface modes of the reduction."""
    if given is not None:
        return int(given)
    shaft = getattr(engine, "crankshaft", None)
    if shaft is not None and shaft.reduction.modes is not None:
        return shaft.reduction.modes
    if fidelity is not None:
        return fidelity.n_modes
    return DEFAULT_MODES


def fe_material(engine) -> tuple[float, float, float]:
    """(E [Pa], ν, ρ [kg/m³]) of the engine's ``[materials.crankshaft]``, or one line naming
    what is missing."""
    mat = engine.materials.get("crankshaft") if engine.materials else None
    if mat is None or mat.youngs_modulus is None or mat.poisson_ratio is None:
        raise EngineSpecError(
            "materials.crankshaft: density, youngs_modulus and poisson_ratio are needed "
            "for the finite-element model"
        )
    return mat.youngs_modulus, mat.poisson_ratio, mat.density


def has_fe_material(engine) -> bool:
    """Whether the engine file gives the crankshaft's elastic constants (E, ν)."""
    try:
        fe_material(engine)
    except EngineSpecError:
        return False
    return True


def fe_matrices(
    mesh,
    youngs_modulus: float,
    poisson_ratio: float,
    density: float,
    *,
    precision: str = "double",
    what: str = "the crankshaft mesh",
):
    """Stiffness K [N/m] and mass M [kg] of the tet10 `mesh` [m] of an isotropic material
    (E [Pa], ν, ρ [kg/m³]; :func:`~cranktrain.flex.assembly.assemble`), after refusing a
    mesh whose assembly and factor (in `precision`: ``"double"`` for the reduction,
    ``"single"`` for a modal analysis alone) cannot fit in memory (one
    :class:`~cranktrain.errors.SolverError` naming `what`)."""
    from cranktrain.flex.assembly import assemble
    from cranktrain.flex.footprint import check_fe_memory

    check_fe_memory(mesh.n_nodes, mesh.n_cells, precision=precision, what=what)
    return assemble(mesh, youngs_modulus, poisson_ratio, density)


def reduced_crankshaft(
    mesh,
    geometry,
    material,
    options,
    *,
    matrices: Callable[[], tuple],
    spider: dict[str, str] | None = None,
    shared_factor: Callable[[], object] | None = None,
    release: Callable[[], None] | None = None,
    say: Callable[[str], None] | None = None,
    **reduction,
):
    """The Craig-Bampton reduced crankshaft of `mesh` on its standard interfaces
    (:func:`~cranktrain.flex.reduction.crankshaft_interfaces.crankshaft_interfaces` with
    `spider`, default the `options`' ``spider``; `geometry` the ``[crankshaft]`` section, or
    None for a user mesh) with the load path of `options` (``[crankshaft.reduction]``).

    matrices : returns (K, M) of `mesh` (:func:`fe_matrices`), called once the interfaces
        and the load path are accepted (a bad spider is refused before any assembly).
    shared_factor : returns the free-free factor of ``K + s M`` already made for the modes;
        used when every interface is an averaging spider, else `release` is called first
        (a rigid spider's reduction factorises its own matrix).
    reduction : to :func:`~cranktrain.flex.reduction.crankshaft_body.reduce_crankshaft`
        (``n_modes``, ``damping``, ``provenance``, ``precision``, ...).
    """
    from cranktrain.flex.reduction.crankshaft_body import reduce_crankshaft
    from cranktrain.flex.reduction.crankshaft_interfaces import (
        bearing_load_options,
        crankshaft_interfaces,
    )

    interfaces = crankshaft_interfaces(
        mesh, options.spider_map if spider is None else spider, geometry
    )
    bearing_load_options(interfaces, options)  # a load path the spiders cannot carry: now
    if say is not None:
        say(
            "interfaces: "
            + ", ".join(f"{i.name} ({len(i.nodes)} nodes, {i.kind})" for i in interfaces)
        )
    shared = shared_factor is not None and all(i.kind == "average" for i in interfaces)
    if not shared and release is not None:
        release()
    K, M = matrices()
    return reduce_crankshaft(
        mesh,
        K,
        M,
        interfaces,
        material,
        options,
        shifted=shared_factor() if shared else None,
        **reduction,
    )
