"""The unit load cases of the classification societies' FE guidance for crankshaft fillet SCFs.

IACS UR M53 Appendix III ("Guidance for calculation of stress concentration factors in the
web fillet radii of crankshafts by utilising the finite element method") loads one crank
bay, cut at the two main-bearing centre planes (:mod:`cranktrain.geometry.crank_bay`), in
three ways (§3).  Each end face is tied rigidly to a master node on the crankshaft axis (its
surface warp suppressed), here a rigid spider of :mod:`cranktrain.flex.reduction.interfaces`:

``torsion`` (§3.1)
    a torque about the axis at one end face;
``bending`` (§3.2, "pure bending", the four-point bending of the strain-gauge tests)
    a bending moment at one end face about the normal of the throw's crank plane, so that
    the moment is the same in every cross-section and the web bends about its width;
``shear`` (§3.3, "bending with shear force", three-point bending)
    a force along the crank (radially outwards) on the crankpin, the two end faces simply
    supported.  The guidance applies it at a node on the pin axis tied to the pin's cross
    section without suppressing its warp; here it is a uniform traction on the crankpin's
    bearing surface (consistent nodal forces, no added stiffness), which carries the same
    resultant through the same point.

The front end face's master node is held (six DOFs); the loads are applied at the rear one.
For ``shear`` the rear master carries the simply-supported reaction ``-F (z_F - z_A)/L``
computed from statics, so that the held front master takes exactly the other support's
reaction and no moment: stresses equal those of the statically determinate beam of the
guidance's figure, displacements differ by a rigid motion.  All cases share one sparse
Cholesky factor.  Loads are unit loads (1 N·m, 1 N): stresses are per unit load.

Hand-written: the load cases are the guidance's, applied with this package's spiders and
solvers; no library sets them up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cranktrain.errors import MeshError
from cranktrain.geometry.mesh import Mesh
from cranktrain.spec.crankshaft_geometry import CrankshaftGeometry

#: Load-case kinds, in the order :func:`solve_load_cases` builds them.
KINDS = ("torsion", "bending", "shear")


@dataclass(frozen=True)
class LoadCase:
    """One unit load case: ``kind`` in :data:`KINDS`; ``throw`` the 0-based throw of the bay it
    refers to (bending plane, loaded pin; None for torsion)."""

    kind: str
    throw: int | None = None

    @property
    def name(self) -> str:
        return self.kind if self.throw is None else f"{self.kind}_{self.throw + 1}"


@dataclass(frozen=True)
class BayLoadCases:
    """Nodal stresses of the fillets of one bay under the unit load cases.

    Attributes
    ----------
    mesh : Mesh
        The bay's mesh.
    cases : tuple of LoadCase
    displacement : (3 n, k) array
        Node-major displacements per unit load [m/N or m/(N m)], one column per case.
    fillets : dict str -> int array
        Fillet node sets: ``journal_1``, ``journal_2`` (front, rear), ``pin_<k>_front`` and
        ``pin_<k>_rear`` (nose-side and flywheel-side end of the bay's crankpin ``k``,
        1-based in the bay).
    stress : dict str -> (m, 6, k) array
        Nodal-averaged stresses [Pa per unit load] at the nodes of each fillet set, FE Voigt
        order ``(xx, yy, zz, yz, xz, xy)`` (:mod:`cranktrain.flex.stress`).
    ends : (2, 3) array
        Master nodes of the front and rear end faces (journal centres on the axis) [m].
    shear_point : dict int -> float
        Axial position [m] of the resultant of each ``shear`` case's crankpin force.
    """

    mesh: Mesh
    cases: tuple[LoadCase, ...]
    displacement: np.ndarray
    fillets: dict
    stress: dict
    ends: np.ndarray
    shear_point: dict

    def case_index(self, kind: str, throw: int | None = None) -> int:
        return self.cases.index(LoadCase(kind, throw))


def crank_direction(throw_angle: float) -> np.ndarray:
    """Unit vector from the main axis to the pin of a throw at angle ``ψ`` (crank frame at
    ``θ = 0``, :mod:`cranktrain.spec.crankshaft`)."""
    return np.array([math.sin(throw_angle), math.cos(throw_angle), 0.0])


def bending_axis(throw_angle: float) -> np.ndarray:
    """Unit normal of the crank plane (the plane of main axis and pin axis): the axis of the
    web's bending moment in the ``bending`` case, ``e_c × e_z``."""
    return np.cross(crank_direction(throw_angle), [0.0, 0.0, 1.0])


def end_faces(mesh: Mesh, tolerance: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
    """Nodes of the planar end faces at the smallest and largest ``z`` of the mesh."""
    z = mesh.nodes[:, 2]
    front = np.flatnonzero(z <= z.min() + tolerance)
    rear = np.flatnonzero(z >= z.max() - tolerance)
    if front.size < 3 or rear.size < 3:
        raise MeshError("the bay mesh has no planar end faces at its axial ends")
    return front, rear


def fillet_sets(mesh: Mesh, geometry: CrankshaftGeometry) -> dict[str, np.ndarray]:
    """The bay's fillet node sets, each crankpin's split at its mid-length (see
    :class:`BayLoadCases`)."""
    out = {}
    for j in (1, 2):
        nodes = mesh.node_sets.get(f"fillet_journal_{j}")
        if nodes is None or nodes.size == 0:
            raise MeshError(f"the bay mesh has no fillet_journal_{j} node set")
        out[f"journal_{j}"] = np.asarray(nodes)
    for t in geometry.throws:
        nodes = mesh.node_sets.get(f"fillet_pin_{t.index + 1}")
        if nodes is None or nodes.size == 0:
            raise MeshError(f"the bay mesh has no fillet_pin_{t.index + 1} node set")
        nodes = np.asarray(nodes)
        z = mesh.nodes[nodes, 2]
        out[f"pin_{t.index + 1}_front"] = nodes[z < t.position]
        out[f"pin_{t.index + 1}_rear"] = nodes[z > t.position]
    return out


def pin_traction_loads(mesh: Mesh, nodes: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Consistent nodal forces (3 n,) [N] of a uniform traction ``force / area`` on the
    boundary faces of node set `nodes` (the crankpin's bearing surface)."""
    from cranktrain.flex.surface_load import boundary_faces, face_quadrature

    faces = boundary_faces(mesh.cells, nodes, mesh.n_nodes)
    if faces.size == 0:
        raise MeshError("the crankpin surface has no boundary faces")
    centre = mesh.nodes[nodes].mean(axis=0)
    _points, shape, area = face_quadrature(mesh.nodes, faces, lambda x: x - centre)
    dA = np.linalg.norm(area, axis=-1)  # (F, Q)
    traction = np.asarray(force, dtype=float) / dA.sum()
    weights = np.einsum("qa,fq->fa", shape, dA)  # ∫ N_a dA
    out = np.zeros((mesh.n_nodes, 3))
    np.add.at(out, faces.reshape(-1), weights.reshape(-1, 1) * traction)
    return out.reshape(-1)


def solve_load_cases(
    mesh: Mesh,
    geometry: CrankshaftGeometry,
    youngs_modulus: float,
    poisson_ratio: float,
    recovery: str = "nodal",
) -> BayLoadCases:
    """Solve the guidance's unit load cases on the mesh of one bay (module docstring).

    Parameters
    ----------
    mesh : Mesh
        Tet10 mesh of :func:`cranktrain.geometry.crank_bay.bay_geometry` (planar end faces at
        the journal centres; node sets ``fillet_journal_1/2``, ``fillet_pin_<k>``, ``pin_<k>``).
    geometry : CrankshaftGeometry
        The bay's geometry (throw angles and pin positions).
    youngs_modulus, poisson_ratio : float
        Isotropic material [Pa], [-].
    recovery : {"nodal", "membrane"}
        How the fillet nodes' stresses are recovered: nodal averaging
        (:func:`cranktrain.flex.stress.nodal_stress`) or the membrane coating
        (:func:`cranktrain.flex.surface_stress.membrane_stress`).

    Returns
    -------
    BayLoadCases
        Cases ``torsion``, then ``bending`` and ``shear`` for every throw of the bay.
    """
    import scipy.sparse as sp

    from cranktrain.flex.crankshaft_fe import fe_matrices
    from cranktrain.flex.reduction.interfaces import Interface, spider_system
    from cranktrain.flex.solvers import factorize
    from cranktrain.flex.stress import nodal_stress

    # the mass is not used: any density
    K = fe_matrices(mesh, youngs_modulus, poisson_ratio, 1.0, what="the one-bay mesh")[0]
    front, rear = end_faces(mesh)
    z = mesh.nodes[:, 2]
    ends = np.array([[0.0, 0.0, z.min()], [0.0, 0.0, z.max()]])
    spiders = spider_system(
        mesh.nodes,
        [
            Interface("end_front", front, "rigid", reference=ends[0]),
            Interface("end_rear", rear, "rigid", reference=ends[1]),
        ],
    )
    T = spiders.transform
    cases = [LoadCase("torsion")]
    for t in geometry.throws:
        cases += [LoadCase("bending", t.index), LoadCase("shear", t.index)]
    n_x = T.shape[1]
    rhs = np.zeros((n_x, len(cases)))
    rear_dofs = spiders.reference_slice(1)
    shear_point = {}
    span = ends[1, 2] - ends[0, 2]
    for k, case in enumerate(cases):
        load = np.zeros(6)
        if case.kind == "torsion":
            load[5] = 1.0
        elif case.kind == "bending":
            load[3:] = bending_axis(geometry.throws[case.throw].throw_angle)
        else:
            pin = geometry.throws[case.throw]
            direction = crank_direction(pin.throw_angle)
            f = pin_traction_loads(mesh, mesh.node_sets[f"pin_{pin.index + 1}"], direction)
            f3 = f.reshape(-1, 3)
            z_force = float((f3 @ direction) @ z / (f3 @ direction).sum())
            shear_point[case.throw] = z_force
            rhs[:, k] += T.T @ f
            load[:3] = -direction * (z_force - ends[0, 2]) / span
        rhs[rear_dofs, k] += load
    free = np.ones(n_x, dtype=bool)
    free[spiders.reference_slice(0)] = False
    Kx = (T.T @ K @ T).tocsr()
    keep = np.flatnonzero(free)
    factor = factorize(sp.csr_matrix(Kx[keep][:, keep]), what="the one-bay stiffness")
    try:
        x = np.zeros((n_x, len(cases)))
        x[keep] = np.asarray(factor.solve(rhs[keep])).reshape(keep.size, len(cases))
    finally:
        factor.free()
    u = np.asarray(T @ x)
    sets = fillet_sets(mesh, geometry)
    ids = np.unique(np.concatenate(list(sets.values())))
    if recovery == "membrane":
        from cranktrain.flex.surface_stress import membrane_stress

        stress_all = membrane_stress(mesh.nodes, mesh.cells, u, youngs_modulus, poisson_ratio, ids)
    else:
        stress_all = nodal_stress(mesh.nodes, mesh.cells, u, youngs_modulus, poisson_ratio, ids)
    stress = {name: stress_all[np.searchsorted(ids, nodes)] for name, nodes in sets.items()}
    return BayLoadCases(mesh, tuple(cases), u, sets, stress, ends, shear_point)
