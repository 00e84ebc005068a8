"""Surface stress of a tet10 mesh by a membrane coating: plane stress from the surface strain.

At a traction-free surface the stress is plane, ``σ·n = 0``, and it is fixed by the strain in
the surface's tangent plane alone: with ``P = I − n nᵀ`` the tangential strain
``ε_t = P sym(∇_t u) P`` (the derivatives of the displacement along the surface, from the
6-node boundary face, no derivative along the normal) gives

.. math:: \\sigma = \\frac{E}{1+\\nu}\\Big(\\varepsilon_t
          + \\frac{\\nu}{1-\\nu}\\,\\operatorname{tr}(\\varepsilon_t)\\,P\\Big),

evaluated at the six nodes of every boundary face and averaged at a node over its faces,
weighted by their area.  It is the surface-stress reading of fatigue post-processors (a thin
"coating" of plane-stress elements); the nodal averaging of :mod:`cranktrain.flex.stress`
also uses the normal derivative, the least accurate one at a fillet surface.  Linear in the
displacements, so it applies to any number of fields (e.g. stress modes) at once.

Measured over fillet refinement (``benchmarks/fillet_stress_recovery.py``, ``docs/fatigue.md``):
it halves the node-to-node scatter of the fillet stress against nodal averaging and, at fillet
elements of 0.7 r and finer, the crank-bay bending factor stays within 0.2 % from level to
level where nodal averaging moves by 2 %.

Hand-written because no FE library here evaluates stresses on boundary faces of a tet10 mesh
(scikit-fem is a test-only dependency); the faces and their shape functions are
:mod:`cranktrain.flex.surface_load`'s.
"""

from __future__ import annotations

import numpy as np

from cranktrain.flex.stress import VOIGT_COMPONENTS
from cranktrain.flex.surface_load import boundary_faces, tri6_shape

#: Recoveries of the fillet surface stress: nodal averaging (:func:`cranktrain.flex.stress.nodal_stress`)
#: and the membrane coating of this module.
RECOVERIES = ("nodal", "membrane")

#: The six nodes (c0, c1, c2, m01, m12, m02) of a 6-node face in its (ξ, η).
_FACE_POINTS = ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5))
#: Tensor indices of the Voigt components, in :data:`VOIGT_COMPONENTS` order.
_VOIGT = tuple(("xyz".index(c[0]), "xyz".index(c[1])) for c in VOIGT_COMPONENTS)


def membrane_stress(
    nodes: np.ndarray,
    cells: np.ndarray,
    u: np.ndarray,
    youngs_modulus: float,
    poisson_ratio: float,
    ids: np.ndarray,
) -> np.ndarray:
    """Membrane-coating stress at the surface nodes `ids`.

    Parameters
    ----------
    nodes : (n, 3) array
        Node coordinates [m].
    cells : (m, 10) int array
        Tet10 connectivity (gmsh/meshio order, as :mod:`cranktrain.flex.surface_load`).
    u : (3 n, k) array
        Displacement fields [m], node-major DOFs.
    youngs_modulus, poisson_ratio : float
        [Pa], [-].
    ids : (s,) int array
        Boundary nodes at which the stress is wanted (each on at least one boundary face).

    Returns
    -------
    (s, 6, k) array
        Stress [Pa] in Voigt order :data:`~cranktrain.flex.stress.VOIGT_COMPONENTS`.
    """
    nodes = np.asarray(nodes, dtype=float)
    ids = np.asarray(ids, dtype=np.int64)
    u = np.asarray(u, dtype=float)
    if u.ndim == 1:
        u = u[:, None]
    n, k = len(nodes), u.shape[1]
    where = np.full(n, -1)
    where[ids] = np.arange(ids.size)
    faces = boundary_faces(cells, np.arange(n), n)
    faces = faces[(where[faces] >= 0).any(axis=1)]
    d = np.array([np.stack(tri6_shape(*p)[1:], axis=1) for p in _FACE_POINTS])  # (p, a, 2)
    x, ue = nodes[faces], u.reshape(-1, 3, k)[faces]  # (f, a, 3), (f, a, 3, k)
    a = np.einsum("paj,fai->fpij", d, x)  # tangent vectors as columns (f, p, 3, 2)
    dual = np.einsum("fpij,fpjk->fpik", a, np.linalg.inv(np.einsum("fpij,fpik->fpjk", a, a)))
    grad = np.einsum("paj,faiz,fpmj->fpimz", d, ue, dual)  # tangential du_i/dx_m
    normal = np.cross(a[..., 0], a[..., 1])
    area = np.linalg.norm(normal, axis=-1)
    normal = normal / area[..., None]
    P = np.eye(3) - normal[..., :, None] * normal[..., None, :]
    eps = np.einsum("fpij,fpjlz,fplm->fpimz", P, 0.5 * (grad + grad.transpose(0, 1, 3, 2, 4)), P)
    tr = np.einsum("fpiiz->fpz", eps)
    nu = poisson_ratio
    sig = youngs_modulus / (1 + nu) * (eps + nu / (1 - nu) * tr[:, :, None, None, :] * P[..., None])
    voigt = np.stack([sig[..., i, j, :] for i, j in _VOIGT], axis=-2)  # (f, p, 6, k)
    rows = where[faces].ravel()
    ok = rows >= 0
    out = np.zeros((ids.size, 6, k))
    np.add.at(out, rows[ok], (voigt * area[..., None, None]).reshape(-1, 6, k)[ok])
    weight = np.bincount(rows[ok], area.ravel()[ok], ids.size)
    if np.any(weight == 0):
        from cranktrain.errors import MeshError

        raise MeshError("membrane stress: a requested node lies on no boundary face")
    return out / weight[:, None, None]
