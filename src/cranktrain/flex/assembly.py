"""Linear-elastic stiffness and consistent mass of a tet10 mesh, assembled into SciPy sparse matrices.

Hand-written, batched per-element kernel rather than scikit-fem's form assembly: it gives
the same matrices to round-off (checked in ``tests/validation/test_fe_peer_skfem.py``)
about 3× faster and with less memory, because

* the stiffness of all cells is one batched product ``Gᵀ W G`` of the stacked shape-function
  gradients (30 × 4 per cell at the 4 stiffness points), from which the isotropic
  ``λ tr ε tr ε + 2 μ ε:ε`` form is contracted without building B or D matrices;
* the mass is ``ρ Σ_q w_q det J_q N_q N_qᵀ``, one matrix product (cells × points) · (points × 100);
* matrices are summed as 3 × 3 node blocks (100 blocks per cell instead of 900 entries),
  with one sort of the node-pair keys reused for K and M, and added up by one compiled
  scatter loop (numba; :mod:`cranktrain.compiled`).

Element: isoparametric 10-node tetrahedron (curved cells allowed), stiffness with the 4-point
rule (C3D10 practice; exact for straight cells), consistent mass with a degree-4 rule
(exact for straight cells).  DOF ordering is node-major: ``3 * node + component``.

.. math::

    K_e = \\int_{V_e} B^T D B \\,dV, \\qquad M_e = \\int_{V_e} \\rho N^T N \\,dV
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cranktrain.compiled import jit
from cranktrain.errors import MeshError
from cranktrain.geometry.mesh import Mesh
from cranktrain.geometry.tet10 import (
    DEFAULT_CHUNK,
    _det3,
    _jacobians,
    _orientation,
    shape_functions,
    shape_gradients,
    tet_rule,
)


def lame(youngs_modulus: float, poisson_ratio: float) -> tuple[float, float]:
    """Lamé constants (λ, μ) [Pa] from E [Pa] and ν."""
    if not youngs_modulus > 0:
        raise ValueError(f"Young's modulus must be positive, got {youngs_modulus}")
    if not -1.0 < poisson_ratio < 0.5:
        raise ValueError(f"Poisson's ratio must lie in (-1, 0.5), got {poisson_ratio}")
    mu = youngs_modulus / (2.0 * (1.0 + poisson_ratio))
    lam = youngs_modulus * poisson_ratio / ((1.0 + poisson_ratio) * (1.0 - 2.0 * poisson_ratio))
    return lam, mu


class _Pattern:
    """Node-pair sparsity of a tet10 mesh: sorted unique (row, col) node pairs and, for each
    cell entry (a, b), its position in that list."""

    def __init__(self, mesh: Mesh) -> None:
        n = mesh.n_nodes
        c = mesh.cells
        key = (c[:, :, None] * n + c[:, None, :]).ravel()
        uniq, self.inverse = np.unique(key, return_inverse=True)
        self.inverse = self.inverse.reshape(mesh.n_cells, 100)
        self.rows = uniq // n
        self.cols = uniq % n
        self.n_nodes = n
        self.indptr = np.searchsorted(self.rows, np.arange(n + 1)).astype(np.int64)

    @property
    def nnz(self) -> int:
        return len(self.rows)


@jit
def _scatter_add(out: np.ndarray, index: np.ndarray, values: np.ndarray) -> None:
    for e in range(index.shape[0]):
        row = index[e]
        for k in range(values.shape[1]):
            out[row, k] += values[e, k]


def _accumulate(out: np.ndarray, inverse: np.ndarray, values: np.ndarray) -> None:
    """``out[inverse] += values``, summing duplicates: one compiled pass over the entries
    (NumPy needs one ``bincount`` per component over the batch's index range; measured faster
    on the 192k-node crankshaft, same matrices to 4e-16)."""
    if values.ndim == 1:
        out, values = out.reshape(-1, 1), values.reshape(-1, 1)
    _scatter_add(out, inverse.ravel(), values)


def assemble(
    mesh: Mesh,
    youngs_modulus: float,
    poisson_ratio: float,
    density: float,
    *,
    chunk: int = DEFAULT_CHUNK,
) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Stiffness and consistent mass matrices of an isotropic linear-elastic tet10 mesh.

    Parameters
    ----------
    mesh : Mesh
        Tet10 mesh, coordinates in metres.
    youngs_modulus : float
        E [Pa].
    poisson_ratio : float
        ν [-].
    density : float
        ρ [kg/m³].
    chunk : int
        Cells per batch (memory bound of the temporaries).

    Returns
    -------
    K, M : scipy.sparse.csr_matrix, shape (3 n, 3 n)
        Symmetric stiffness [N/m] and mass [kg]; DOF ``3 * node + component``
        (component 0, 1, 2 = x, y, z).  Free-free: K has six rigid-body null vectors.

    Examples
    --------
    >>> import numpy as np
    >>> from cranktrain.geometry.mesh import Mesh, tet4_to_tet10
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> nodes, cells = tet4_to_tet10(x, np.array([[0, 1, 2, 3]]))
    >>> K, M = assemble(Mesh(nodes, cells), 1.0, 0.25, 6.0)
    >>> round(float(M.sum()) / 3, 12)  # total mass = ρ V = 6 · 1/6
    1.0
    """
    lam, mu = lame(youngs_modulus, poisson_ratio)
    if not density > 0:
        raise ValueError(f"density must be positive, got {density}")
    pattern = _Pattern(mesh)
    sign = _orientation(mesh)

    pk, wk = tet_rule(2)
    dnk = shape_gradients(pk)  # (4, 10, 3)
    pm, wm = tet_rule(4)
    dnm = shape_gradients(pm)
    nm = shape_functions(pm)
    nn = np.einsum("qa,qb->qab", nm, nm).reshape(len(pm), 100)  # (q, 100)

    kdata = np.zeros((pattern.nnz, 9))
    mdata = np.zeros(pattern.nnz)
    for s in range(0, mesh.n_cells, chunk):
        c = slice(s, s + chunk)
        x = mesh.nodes[mesh.cells[c]]  # (m, 10, 3)
        m = x.shape[0]
        # ---- stiffness
        jac = _jacobians(x, dnk)  # (m, q, 3, 3)
        det = _det3(jac) * sign[c, None]
        if np.any(det <= 0):
            bad = s + int(np.flatnonzero((det <= 0).any(axis=1))[0])
            raise MeshError(f"cell {bad} is inverted or degenerate (Jacobian determinant <= 0)")
        jinv = np.linalg.inv(jac)  # dξ/dx
        g = np.einsum("qaj,mqji->mqai", dnk, jinv, optimize=True)  # dN/dx (m, q, 10, 3)
        g = g.reshape(m, len(wk), 30)
        gw = g * (det * wk)[:, :, None]
        s5 = np.matmul(gw.transpose(0, 2, 1), g).reshape(m, 10, 3, 10, 3)  # [a, i, b, j]
        ke = lam * s5.transpose(0, 1, 3, 2, 4) + mu * s5.transpose(0, 1, 3, 4, 2)
        trace = np.einsum("makbk->mab", s5)
        ke[..., 0, 0] += mu * trace
        ke[..., 1, 1] += mu * trace
        ke[..., 2, 2] += mu * trace
        _accumulate(kdata, pattern.inverse[c], ke.reshape(m * 100, 9))
        # ---- mass
        detm = _det3(_jacobians(x, dnm)) * sign[c, None]
        me = density * ((detm * wm) @ nn)  # (m, 100)
        _accumulate(mdata, pattern.inverse[c], me.ravel())

    n = pattern.n_nodes
    K = sp.bsr_matrix(
        (kdata.reshape(-1, 3, 3), pattern.cols, pattern.indptr), shape=(3 * n, 3 * n)
    ).tocsr()
    M = _repeat_components(mdata, pattern.cols, pattern.indptr, n)
    K.sort_indices()
    M.sort_indices()
    return K, M


def _repeat_components(data: np.ndarray, cols: np.ndarray, indptr: np.ndarray, n: int):
    """``M_s ⊗ I₃`` as CSR (node-major DOFs) from the CSR arrays of the scalar matrix ``M_s``:
    row ``3 i + a`` holds row ``i`` of ``M_s`` at columns ``3 j + a``.  Index arithmetic in
    place of ``scipy.sparse.kron`` (which was slow at 131k nodes, measured)."""
    lengths = np.diff(indptr)
    row = np.repeat(np.arange(n), lengths)
    offset = np.arange(data.size) - indptr[row]
    new_indptr = np.zeros(3 * n + 1, dtype=np.int64)
    np.cumsum(np.repeat(lengths, 3), out=new_indptr[1:])
    new_data = np.empty(3 * data.size)
    new_cols = np.empty(3 * data.size, dtype=np.int64)
    for a in range(3):
        pos = 3 * indptr[row] + a * lengths[row] + offset
        new_data[pos] = data
        new_cols[pos] = 3 * cols + a
    return sp.csr_matrix((new_data, new_cols, new_indptr), shape=(3 * n, 3 * n))
