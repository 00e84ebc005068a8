"""Consistent nodal forces of a pressure on the boundary faces of a tet10 mesh.

A boundary face of a 10-node tetrahedron is a 6-node (quadratic) triangle: corners
``c0, c1, c2`` and mid-edge nodes ``m01, m12, m02``.  With the quadratic shape functions
``N_a(ξ, η)`` of the face and its (possibly curved) geometry ``x(ξ, η) = Σ N_a x_a``, a
pressure ``p(x)`` [Pa] (positive pressing *on* the surface, i.e. traction ``-p n`` with ``n`` the
outward normal) gives the nodal forces

.. math::  f_a = -\\int_\\Gamma N_a\\, p\\, n \\, dA
               = -\\sum_q w_q\\, N_a(ξ_q, η_q)\\, p(x_q)\\, (x_{,ξ} \\times x_{,η})_q ,

evaluated with Dunavant's seven-point rule (degree 5; D. A. Dunavant, "High degree efficient
symmetrical Gaussian quadrature rules for the triangle", Int. J. Numer. Meth. Eng. 21 (1985)
1129-1148).  The resultant of these forces is the exact integral of ``-p n`` over the
discretised surface for any pressure of degree ≤ 3 in ``ξ, η`` (the area element of a curved
face has degree 2).

Hand-written (as :mod:`cranktrain.flex.stress`): scikit-fem's facet bases would do the
integral, but it is a test-only dependency and numbers DOFs its own way.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cranktrain.errors import MeshError
from cranktrain.geometry.tet10 import TET10_EDGES

#: Corner slots of the four faces of a tet10 cell, oriented so that the 4th corner lies behind.
_FACES = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
_SLOT = {tuple(sorted(e)): 4 + k for k, e in enumerate(TET10_EDGES.tolist())}
#: Slots of the six face nodes (c0, c1, c2, m01, m12, m02) of each of the four faces.
FACE_NODES = np.array(
    [
        [a, b, c, _SLOT[tuple(sorted((a, b)))], _SLOT[tuple(sorted((b, c)))], _SLOT[(a, c)]]
        for a, b, c in _FACES
    ]
)

# Dunavant (1985), degree 5: (ξ, η, weight), weights summing to 1
_A1, _B1, _W1 = 0.059715871789770, 0.470142064105115, 0.132394152788506
_A2, _B2, _W2 = 0.797426985353087, 0.101286507323456, 0.125939180544827
QUADRATURE = np.array(
    [
        [1 / 3, 1 / 3, 0.225],
        [_B1, _B1, _W1],
        [_A1, _B1, _W1],
        [_B1, _A1, _W1],
        [_B2, _B2, _W2],
        [_A2, _B2, _W2],
        [_B2, _A2, _W2],
    ]
)


def boundary_faces(cells: np.ndarray, node_set: np.ndarray, n_nodes: int) -> np.ndarray:
    """The 6-node boundary faces of a tet10 mesh whose six nodes all lie in `node_set`.

    Returns
    -------
    (F, 6) int array
        Node ids ``(c0, c1, c2, m01, m12, m02)`` of each face (faces shared by two cells, i.e.
        interior ones, are left out).
    """
    inside = np.zeros(n_nodes, dtype=bool)
    inside[np.asarray(node_set, dtype=np.int64)] = True
    faces = np.asarray(cells)[:, FACE_NODES].reshape(-1, 6)
    faces = faces[inside[faces].all(axis=1)]
    key = np.sort(faces[:, :3], axis=1)
    _, first, count = np.unique(key, axis=0, return_index=True, return_counts=True)
    return faces[first[count == 1]]


def tri6_shape(xi: float, eta: float):
    """Shape functions of the 6-node triangle and their ξ, η derivatives, each (6,)."""
    l0, l1, l2 = 1.0 - xi - eta, xi, eta
    n = np.array(
        [
            l0 * (2 * l0 - 1),
            l1 * (2 * l1 - 1),
            l2 * (2 * l2 - 1),
            4 * l0 * l1,
            4 * l1 * l2,
            4 * l0 * l2,
        ]
    )
    dxi = np.array([1 - 4 * l0, 4 * l1 - 1, 0.0, 4 * (l0 - l1), 4 * l2, -4 * l2])
    deta = np.array([1 - 4 * l0, 0.0, 4 * l2 - 1, -4 * l1, 4 * l1, 4 * (l0 - l2)])
    return n, dxi, deta


def face_quadrature(
    nodes: np.ndarray, faces: np.ndarray, outward: Callable[[np.ndarray], np.ndarray]
):
    """Quadrature points and weighted outward area vectors of 6-node faces.

    Parameters
    ----------
    nodes : (n, 3) array
        Node coordinates [m].
    faces : (F, 6) int array
        From :func:`boundary_faces`.
    outward : callable
        ``points (..., 3) -> directions (..., 3)`` pointing out of the body (only their sign
        against the face normal is used: the faces of a tet10 mesh are not oriented).

    Returns
    -------
    points : (F, Q, 3) array
        Quadrature points [m].
    shape : (Q, 6) array
        Face shape functions at the points.
    area : (F, Q, 3) array
        ``w_q (x_ξ × x_η)`` pointing outward [m²]: the sum over ``q`` is each face's area vector.
    """
    X = np.asarray(nodes, dtype=float)[faces]  # (F, 6, 3)
    points, shapes, areas = [], [], []
    for xi, eta, w in QUADRATURE:
        n, dxi, deta = tri6_shape(xi, eta)
        x = np.einsum("a,fai->fi", n, X)
        a = 0.5 * w * np.cross(np.einsum("a,fai->fi", dxi, X), np.einsum("a,fai->fi", deta, X))
        sign = np.sign(np.einsum("fi,fi->f", a, outward(x)))
        if np.any(sign == 0):
            raise MeshError("a loaded face is tangent to its outward direction")
        points.append(x)
        shapes.append(n)
        areas.append(a * sign[:, None])
    return np.stack(points, axis=1), np.array(shapes), np.stack(areas, axis=1)


def pressure_loads(
    n_nodes: int,
    faces: np.ndarray,
    shape: np.ndarray,
    area: np.ndarray,
    pressure: np.ndarray,
) -> np.ndarray:
    """Consistent nodal forces [N] of pressures on the faces (module docstring).

    Parameters
    ----------
    n_nodes : int
    faces, shape, area :
        From :func:`boundary_faces` and :func:`face_quadrature`.
    pressure : (F, Q) or (F, Q, k) array
        Pressure [Pa] at the quadrature points, positive pressing on the surface; a trailing
        axis gives several load cases.

    Returns
    -------
    (3 n,) or (3 n, k) array
        Node-major nodal forces.
    """
    p = np.asarray(pressure, dtype=float)
    single = p.ndim == 2
    if single:
        p = p[..., None]
    k = p.shape[-1]
    # f[face, a, i, case] = -sum_q N_a(q) p(q) area_i(q)
    contrib = -np.einsum("qa,fqk,fqi->faik", shape, p, area)
    out = np.zeros((n_nodes, 3, k))
    np.add.at(out, faces.reshape(-1), contrib.reshape(-1, 3, k))
    out = out.reshape(3 * n_nodes, k)
    return out[:, 0] if single else out
