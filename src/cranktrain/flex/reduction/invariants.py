"""Inertia invariants of a reduced flexible body (floating frame of reference).

With body-frame position ``x`` of a material point, mode shapes ``phi_k`` (columns of the
reduced basis ``U``) and the consistent mass matrix ``M = M_s (x) I_3`` (scalar mass matrix
``M_s`` expanded to three components, as every consistent mass of an isotropic density is),
the volume integrals of the floating-frame equations become exact quadratic forms in the
nodal values, because the FE interpolation of ``x`` (isoparametric tet10) and of ``phi``
share the shape functions:

.. math::

    m = \\int \\rho\\,dV = 1^T M_s 1, \\qquad
    \\mathbf{c}\\,m = \\int \\rho\\,\\mathbf{x}\\,dV, \\qquad
    J = \\int \\rho\\,(|\\mathbf{x}|^2 I - \\mathbf{x}\\mathbf{x}^T)\\,dV,

    S_k = \\int \\rho\\,\\boldsymbol\\phi_k\\,dV, \\qquad
    R_k = \\int \\rho\\,\\mathbf{x} \\times \\boldsymbol\\phi_k\\,dV, \\qquad
    J^{(1)}_k = \\int \\rho\\,(2\\,\\mathbf{x}\\cdot\\boldsymbol\\phi_k I
        - \\mathbf{x}\\boldsymbol\\phi_k^T - \\boldsymbol\\phi_k\\mathbf{x}^T)\\,dV,

    P_{ij,kl} = \\int \\rho\\,\\phi_{k,i}\\,\\phi_{l,j}\\,dV,

so that the inertia tensor at modal coordinates ``q`` is
``J(q) = J + sum_k J1_k q_k + sum_kl (q_k q_l)(tr(P_kl) I - P_kl)`` and ``M_r = sum_i P_ii``.
Names follow Shabana, *Dynamics of Multibody Systems* (ch. 5: "inertia shape integrals");
the SID standard of Wallrapp calls them ``I1 ... I9``.  The reference point of ``x`` is the
origin of the mesh coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from cranktrain.errors import SolverError
from cranktrain.flex.sparse_products import matmul

_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0


@dataclass(frozen=True, eq=False)
class InertiaInvariants:
    """Inertia invariants (SI units; ``q`` dimensionless per unit of its coordinate).

    Attributes
    ----------
    mass : float
        [kg]
    first_moment : (3,) array
        ``m c`` [kg m] about the mesh origin.
    inertia : (3, 3) array
        Inertia tensor about the mesh origin [kg m^2].
    modal_translation : (3, n_q) array
        ``S_k`` [kg].
    modal_rotation : (3, n_q) array
        ``R_k`` [kg m].
    inertia_first_order : (n_q, 3, 3) array
        ``J1_k`` [kg m].
    modal_product : (3, 3, n_q, n_q) array
        ``P_ij,kl`` [kg].
    """

    mass: float
    first_moment: np.ndarray
    inertia: np.ndarray
    modal_translation: np.ndarray
    modal_rotation: np.ndarray
    inertia_first_order: np.ndarray
    modal_product: np.ndarray

    @property
    def centre_of_mass(self) -> np.ndarray:
        """[m] in mesh coordinates."""
        return self.first_moment / self.mass

    def inertia_at(self, q: np.ndarray) -> np.ndarray:
        """Inertia tensor [kg m^2] about the mesh origin for modal coordinates `q`."""
        q = np.asarray(q, dtype=float)
        pq = np.einsum("ijkl,k,l->ij", self.modal_product, q, q)
        return (
            self.inertia
            + np.einsum("kij,k->ij", self.inertia_first_order, q)
            + (np.trace(pq) * np.eye(3) - pq)
        )


def scalar_mass(mass: sp.spmatrix) -> sp.csr_matrix:
    """The scalar mass matrix ``M_s`` of a node-major ``M = M_s (x) I_3``.

    Raises
    ------
    SolverError
        If `mass` does not have that structure (relative mismatch above 1e-12).
    """
    M = sp.csr_matrix(mass)
    ms = M[0::3][:, 0::3]
    scale = abs(ms).max() or 1.0
    for a in range(3):
        for b in range(3):
            block = M[a::3][:, b::3]
            ref = ms if a == b else 0 * ms
            if (block - ref).nnz and abs(block - ref).max() > 1e-12 * scale:
                raise SolverError(
                    "mass matrix is not a scalar mass expanded to 3 components (node-major DOFs): "
                    f"block ({a},{b}) differs"
                )
    return ms.tocsr()


def inertia_invariants(
    mass: sp.spmatrix, coordinates: np.ndarray, shapes: np.ndarray
) -> InertiaInvariants:
    """Inertia invariants of a body with full-DOF mode shapes `shapes`.

    Parameters
    ----------
    mass : (3 n, 3 n) sparse
        Consistent mass matrix [kg], node-major.
    coordinates : (n, 3) array
        Node coordinates [m].
    shapes : (3 n, n_q) array
        Reduced basis, node-major.
    """
    ms = scalar_mass(mass)
    x = np.asarray(coordinates, dtype=float)
    n = len(x)
    phi = np.asarray(shapes, dtype=float).reshape(n, 3, -1)
    n_q = phi.shape[2]
    msx = ms @ x  # (n, 3)
    m = float(np.ones(n) @ ms @ np.ones(n))
    first = msx.sum(axis=0)
    xx = x.T @ msx  # (3, 3): int rho x_i x_j
    inertia = np.trace(xx) * np.eye(3) - xx
    msphi = matmul(ms, phi.reshape(n, 3 * n_q)).reshape(n, 3, n_q)
    s = msphi.sum(axis=0)  # (3, n_q)
    p = np.einsum("ni,njk->ijk", x, msphi)  # int rho x_i phi_j,k
    r = np.einsum("aij,ijk->ak", _EPS, p)
    tr = np.einsum("iik->k", p)
    j1 = 2.0 * tr[:, None, None] * np.eye(3) - p.transpose(2, 0, 1) - p.transpose(2, 1, 0)
    flat = phi.transpose(1, 2, 0).reshape(3 * n_q, n)  # rows (i, k)
    prod = (flat @ msphi.reshape(n, 3 * n_q)).reshape(3, n_q, 3, n_q)
    prod = prod.transpose(0, 2, 1, 3)  # (i, j, k, l)
    return InertiaInvariants(
        mass=m,
        first_moment=first,
        inertia=inertia,
        modal_translation=s,
        modal_rotation=r,
        inertia_first_order=j1,
        modal_product=prod,
    )
