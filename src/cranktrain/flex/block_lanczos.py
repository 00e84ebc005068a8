"""Shift-invert block Lanczos for the eigenpairs of ``K x = λ M x`` nearest a shift: the
crankshaft's free-free modes and its clustered fixed-interface modes.

The Lanczos recurrence runs on the operator ``OP = (K - σ M)⁻¹ M``, self-adjoint in the
``M`` inner product, with a block of ``b`` vectors per step: ``U = OP V_j``, a three-term
step against ``V_{j-1}`` and ``V_j``, one full block Gram-Schmidt pass against every stored
block (full reorthogonalisation), and Cholesky QR twice in the ``M`` inner product for the
next block.  The Ritz values ``θ`` of the block tridiagonal matrix give ``λ = σ + 1/θ``; a pair
is converged when ``‖B_j y_last‖ ≤ tol · θ`` (ARPACK's criterion).  No restarts: the basis
grows until the wanted pairs converge.  Without an explicit `max_dim` it starts with room for
:func:`basis_limit` vectors and, if the pairs have not converged there, keeps growing (the same
Krylov space, enlarged: nothing is recomputed) up to :data:`GROWTH` times that, as far as the
memory allows, before it gives up: a crankshaft of sixteen alike throws has clusters of more
than sixteen fixed-interface modes, and its 12 lowest needed 480 vectors where the first limit
was 240 (the pairs are the same whatever the limit or the block size, to 1e-15).

Why by hand: ARPACK (``scipy.sparse.linalg.eigsh``) works with one vector.  The fixed-interface
spectrum of a crankshaft held at every journal and pin comes in clusters of six modes within
1e-4 of each other (the six webs are alike), which a single-vector Krylov space resolves only
slowly: 94 solves for 30 modes of the 192k-node crankshaft with ARPACK, against 23 block solves
of six right-hand sides here, and a six-column solve with the sparse factor costs 2.5-2.8 times
a one-column one (it reads the factor once).  Measured on that crankshaft after the free-free
stage, as in ``cranktrain run``, in both orders, it was faster than ARPACK with eigenvalues
equal to 3e-15.  The free-free modes are not clustered, but the block solves still win: 17
six-column solves against ARPACK's 62 one-column ones (same factor, alternating; frequencies
equal to 6e-12; ``benchmarks/modes.py``).  SciPy's ``lobpcg`` is a
block method but converges at the rate of the block's spectral gap, and no other maintained
SciPy-level library offers a block Lanczos.

Reference: G. H. Golub, R. Underwood, "The block Lanczos method for computing eigenvalues",
Mathematical Software III (1977) 361-377; R. G. Grimes, J. G. Lewis, H. D. Simon, "A shifted
block Lanczos algorithm for solving sparse symmetric generalized eigenproblems", SIAM J. Matrix
Anal. Appl. 15 (1994) 228-272.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.linalg import LinAlgError, cholesky, eigh, solve_triangular
from scipy.linalg.blas import dgemm

from cranktrain.errors import SolverError


def _m_orthonormalise(U: np.ndarray, MU: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``U = Q R`` with ``Qᵀ M Q = I`` (Cholesky QR; `MU` is ``M U``): returns Q, M Q, R."""
    G = U.T @ MU
    R = cholesky(0.5 * (G + G.T), lower=False)
    Ri = solve_triangular(R, np.eye(R.shape[0]), lower=False)
    return U @ Ri, MU @ Ri, R


def basis_limit(k: int, block: int = 6) -> int:
    """First basis limit of :func:`block_lanczos` for `k` pairs [vectors]: its memory is
    ``8 n`` bytes per vector."""
    return max(8 * k, 40 * block)


#: How far :func:`block_lanczos` enlarges its basis beyond :func:`basis_limit` before it gives
#: up (doubling the room each time).
GROWTH = 4


def subtract_product(U: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``U - A B`` in place in the column-major `U` (one BLAS call, no temporary)."""
    return dgemm(-1.0, A, B, beta=1.0, c=U, overwrite_c=True)


def block_lanczos(
    solve: Callable[[np.ndarray], np.ndarray],
    mass: Callable[[np.ndarray], np.ndarray],
    n: int,
    k: int,
    *,
    sigma: float = 0.0,
    tol: float = 1e-9,
    block: int = 6,
    max_dim: int | None = None,
    dimension: int | None = None,
    start_in_range: bool = False,
    seed: int = 12345,
) -> tuple[np.ndarray, np.ndarray]:
    """The `k` eigenpairs of ``K x = λ M x`` nearest the shift `sigma` (ARPACK's shift-invert
    ``which="LM"``; with `sigma` below the spectrum, the lowest `k`).

    Parameters
    ----------
    solve : callable
        ``X ↦ (K - σ M)⁻¹ X`` for an (n, b) block (the factorised shifted stiffness).
    mass : callable
        ``X ↦ M X`` for an (n, b) block.
    n : int
        Number of unknowns.
    k : int
        Number of eigenpairs.
    sigma : float
        Shift [the units of λ]; ``K - σ M`` regular (positive definite when σ is below the
        spectrum, as for a Cholesky factor; indefinite otherwise).
    tol : float
        Relative accuracy of the Ritz values of ``OP`` (ARPACK's ``tol``).
    block : int
        Vectors per block (at least the multiplicity of the clusters to be resolved quickly).
    max_dim : int, optional
        Largest basis; more vectors without convergence raise
        :class:`~cranktrain.errors.SolverError`.  Default: :func:`basis_limit`, enlarged by
        doubling up to :data:`GROWTH` times as long as the pairs have not converged and the
        memory (:func:`~cranktrain.flex.footprint.require_memory`) allows.
    dimension : int, optional
        Dimension of the space `solve` maps into (default `n`; less when ``solve`` enforces
        constraints).
    start_in_range : bool
        Apply ``OP`` to the random start block, so that the basis lies in the range of `solve`
        (needed when `solve` enforces constraints; ARPACK does the same).
    seed : int
        Seed of the random start block (results are reproducible).

    Returns
    -------
    eigenvalues : ndarray (k,)
        λ, ascending.
    vectors : ndarray (n, k)
        M-orthonormal eigenvectors (columns).
    """
    dimension = n if dimension is None else int(dimension)
    if not 0 < k < dimension:
        raise SolverError(f"block Lanczos: {k} eigenpairs asked of a {dimension}-dimensional space")
    b = max(1, min(int(block), dimension // 2))
    limit = min(dimension, max_dim or basis_limit(k, b))
    limit -= limit % b
    first = limit
    largest = limit if max_dim else min(dimension - dimension % b, GROWTH * limit)
    X = np.random.default_rng(seed).standard_normal((n, b))
    if start_in_range:
        X = solve(mass(X))
    MX = mass(X)
    X, MX, _ = _m_orthonormalise(X, MX)
    X, MX, _ = _m_orthonormalise(X, MX)
    # the basis as a list of (n, b) column-major blocks rather than one preallocated (n, limit)
    # array: each block is allocated when it is needed, from memory the process has already
    # touched where it can be, whereas the columns of a large fresh array each cost a page fault
    # when first written (a large share of a solve of the 192k-node crankshaft, measured)
    V = [np.asfortranarray(X)]
    T = np.zeros((limit + b, limit + b))  # block tridiagonal projection of OP
    MV, previous = MX, None
    j = 0
    while True:
        lo, m = j * b, (j + 1) * b
        U = np.asfortranarray(solve(MV))
        if previous is not None:
            U = subtract_product(U, V[j - 1], previous.T)
        A = MV.T @ U  # V_jᵀ M U
        U = subtract_product(U, V[j], A)
        MU = np.asfortranarray(mass(U))  # (one copy, not one per block in the products)
        C = np.vstack([dgemm(1.0, Vi, MU, trans_a=True) for Vi in V])  # full reorthogonalisation
        for i, Vi in enumerate(V):  # (rounding, and the blocks before)
            U = subtract_product(U, Vi, C[i * b : (i + 1) * b])
        A += C[lo:m]
        T[lo:m, lo:m] = 0.5 * (A + A.T)
        MU = mass(U)
        try:
            Q, MQ, R1 = _m_orthonormalise(U, MU)
            Q, MQ, R2 = _m_orthonormalise(Q, MQ)
            R = R2 @ R1
        except LinAlgError:  # U is (numerically) in the basis: the space is invariant
            R = np.zeros((b, b))
        T[m : m + b, lo:m] = R
        T[lo:m, m : m + b] = R.T
        theta, Y = eigh(T[:m, :m])
        if m >= k:
            top = np.argsort(np.abs(theta))[::-1][:k]  # nearest the shift
            residual = np.linalg.norm(R @ Y[lo:m, top], axis=0)
            if np.all(residual <= tol * np.abs(theta[top])):
                top = top[np.argsort(sigma + 1.0 / theta[top])]  # ascending λ
                vectors = np.zeros((n, k), order="F")
                for i, Vi in enumerate(V):
                    vectors = dgemm(
                        1.0, Vi, Y[i * b : (i + 1) * b, top], beta=1.0, c=vectors, overwrite_c=True
                    )
                return sigma + 1.0 / theta[top], vectors
        if not R.any():
            break
        if m + b > limit:
            if limit >= largest:
                break
            limit = _enlarged(limit, largest, n)
            T = np.pad(T, (0, limit + b - T.shape[0]))
        V.append(np.asfortranarray(Q))
        MV, previous = MQ, R
        j += 1
    grown = f" (enlarged from {first})" if m > first else ""
    raise SolverError(
        f"block Lanczos: {k} eigenpairs not converged to {tol:g} with {m} vectors{grown}"
    )


def _enlarged(limit: int, largest: int, n: int) -> int:
    """The next basis limit: twice `limit`, at most `largest`, if the memory for the new
    vectors (``8 n`` bytes each) is available."""
    from cranktrain.flex.footprint import require_memory

    new = min(2 * limit, largest)
    require_memory(
        8.0 * n * (new - limit),
        f"block Lanczos: {limit} vectors were not enough; {new} vectors of {n:,} unknowns",
        hint=" (or fewer modes)",
    )
    return new
