"""Craig-Bampton reduction with interface reference points, and the Craig-Chang transform.

Given node-major ``K``, ``M`` (3 DOFs per node, free-free), node coordinates and interfaces
(:mod:`cranktrain.flex.reduction.interfaces`), the reduced basis in the spider coordinates
``x = [u_i, r]`` is

.. math::

    V = \\begin{bmatrix} \\Psi & \\Phi \\\\ I & 0 \\end{bmatrix}, \\qquad
    \\begin{bmatrix} K_{ii} & A_i^T \\\\ A_i & 0 \\end{bmatrix}
    \\begin{bmatrix} \\Psi \\\\ \\Lambda \\end{bmatrix} =
    -\\begin{bmatrix} K_{ib} \\\\ A_b \\end{bmatrix},

with ``Phi`` the lowest fixed-interface modes ``K_ii phi = omega^2 M_ii phi`` subject to
``A_i phi = 0`` (all reference points held).  The full-DOF shapes are ``U = T V`` and the
reduced matrices ``K_r = U^T K U``, ``M_r = U^T M U``.  The constraint modes ``Psi`` contain
every rigid-body motion exactly (a rigid motion is a static solution), so the reduced body's
six free-free rigid modes and its inertia equal the full mesh's.  One sparse factorisation of
the (saddle-point, if averaging interfaces exist) interior matrix serves both the constraint
modes and the shift-invert block Lanczos iteration (at shift 0: held interfaces make ``K_ii``
regular).

Reference: R. R. Craig, M. C. C. Bampton, "Coupling of substructures for dynamic analyses",
AIAA J. 6 (1968) 1313-1319; R. R. Craig, C.-J. Chang, NASA CR-2781 (1977) for the
orthonormalised (Craig-Chang) basis in which each reduced coordinate has a frequency.

Hand-written because the interface handling (rigid and averaging spiders on plain sparse
matrices) and the single factorisation are not offered by any SciPy-level library.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg import eigh

from cranktrain.errors import SolverError
from cranktrain.flex.block_lanczos import block_lanczos
from cranktrain.flex.reduction.interfaces import DOF_NAMES, Interface, SpiderSystem, spider_system
from cranktrain.flex.solvers import mass_operator, upper_triangle
from cranktrain.flex.sparse_products import matmul

#: Number of rigid-body modes of a free 3-D body.
N_RIGID = 6
#: Below this many unknowns SciPy's single-threaded SuperLU is used: PARDISO's threads cost
#: more than they save on small systems (measured 3x slower wall time on a shared machine).
SMALL_SYSTEM = 20_000


@dataclass(frozen=True, eq=False)
class ModalDamping:
    """Damping of the reduced body.

    Parameters
    ----------
    ratio : float or array, optional
        Critical damping ratio of every elastic free-free mode of the reduced body (scalar),
        or one per elastic mode.  Rigid-body modes are undamped.
    mass_factor, stiffness_factor : float
        Rayleigh terms ``alpha M_r + beta K_r`` [1/s], [s], added to the modal part.
    """

    ratio: float | np.ndarray | None = None
    mass_factor: float = 0.0
    stiffness_factor: float = 0.0


@dataclass(frozen=True, eq=False)
class CraigBamptonBasis:
    """Result of :func:`craig_bampton`.

    Attributes
    ----------
    shapes : (3 n, n_q) array
        Full-DOF displacement of each reduced coordinate (node-major) [m per unit q].
    stiffness, mass : (n_q, n_q) arrays
        Reduced matrices [N/m ... ] and [kg ...] (units follow the coordinate).
    interface_map : (6 k, n_q) array
        Reference-point DOFs as functions of the reduced coordinates, ``r = B q``.
    frequencies : (n_q,) array
        Free-free frequencies of the reduced body [Hz] (rigid ones ~0).
    fixed_interface_frequencies : (n_modes,) array
        Frequencies of the fixed-interface modes kept [Hz].
    coordinate_names : tuple of str
    orthonormal : bool
        True after the Craig-Chang transform (``M_r = I``, ``K_r`` diagonal).
    spiders : SpiderSystem
    """

    shapes: np.ndarray
    stiffness: np.ndarray
    mass: np.ndarray
    interface_map: np.ndarray
    frequencies: np.ndarray
    fixed_interface_frequencies: np.ndarray
    coordinate_names: tuple
    orthonormal: bool
    spiders: SpiderSystem


def _factorise(matrix: sp.spmatrix, spd: bool):
    """One factorisation for the constraint modes and the Lanczos iteration.

    SPD interior stiffness: PARDISO Cholesky (:func:`cranktrain.flex.solvers.factorize`),
    refused before the numeric factorisation when its memory estimate exceeds the memory
    available.
    Small systems: SuperLU.  Saddle-point matrix (averaging interfaces): PARDISO's general real LU (``mtype=11``, with
    its default scaling and weighted matching), refined in double precision against the
    matrix.  The symmetric-indefinite factor without matching returned wrong solutions
    (relative residual ~1e5) for two or more averaging interfaces: measured.
    """
    from cranktrain.flex.solvers import available_memory, factorize

    if matrix.shape[0] < SMALL_SYSTEM:
        return _Refined(matrix, factorize(matrix, "superlu"))
    if not spd:
        return _Refined(matrix, _GeneralLU(matrix))
    return factorize(
        matrix,
        "pardiso",
        positive_definite=True,
        memory_limit=available_memory(),
        what=f"Craig-Bampton reduction of {matrix.shape[0]:,} interior DOF",
    )


class _GeneralLU:
    """PARDISO real non-symmetric LU through pypardiso (factorised once)."""

    def __init__(self, matrix: sp.spmatrix):
        try:
            from pypardiso import PyPardisoSolver
        except ImportError:  # pragma: no cover - pypardiso is a runtime dependency
            self._solver = None
            self._lu = spla.splu(sp.csc_matrix(matrix))
            return
        self._lu = None
        self._matrix = sp.csr_matrix(matrix, copy=True)
        self._matrix.sort_indices()
        self._solver = PyPardisoSolver(mtype=11)
        try:
            self._solver.factorize(self._matrix)
        except Exception as exc:
            raise SolverError(f"sparse LU factorisation failed: {exc}") from exc

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self._lu is not None:  # pragma: no cover
            return self._lu.solve(b)
        return self._solver.solve(self._matrix, np.asarray(b, dtype=float))

    def free(self) -> None:
        if self._solver is not None:
            self._solver.free_memory(everything=True)


class _Refined:
    """Iterative refinement ``x += F^{-1}(b - A x)`` around an approximate factor ``F``."""

    def __init__(self, matrix: sp.spmatrix, factor, steps: int = 4, tolerance: float = 1e-12):
        self.matrix = sp.csr_matrix(matrix)
        self.factor = factor
        self.steps = steps
        self.tolerance = tolerance

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.asarray(b, dtype=float)
        x = self.factor.solve(b)
        norm_b = np.maximum(np.linalg.norm(b, axis=0), 1e-300)
        for _ in range(self.steps):
            r = b - self.matrix @ x
            if np.all(np.linalg.norm(r, axis=0) <= self.tolerance * norm_b):
                break
            x = x + self.factor.solve(r)
        return x

    def free(self) -> None:
        self.factor.free()


def craig_bampton(
    stiffness: sp.spmatrix,
    mass: sp.spmatrix,
    coordinates: np.ndarray,
    interfaces: list[Interface],
    n_modes: int | None = None,
    cutoff: float | None = None,
    orthonormalise: bool = False,
    tolerance: float = 1e-9,
) -> CraigBamptonBasis:
    """Craig-Bampton reduction of a free-free FE body to interface reference points.

    Parameters
    ----------
    stiffness, mass : (3 n, 3 n) sparse
        Free-free stiffness [N/m] and consistent mass [kg], node-major DOFs.
    coordinates : (n, 3) array
        Node coordinates [m] (body frame).
    interfaces : list of Interface
        Reference points; at least one (together they must hold the body).
    n_modes : int, optional
        Number of fixed-interface normal modes.
    cutoff : float, optional
        Keep all fixed-interface modes up to this frequency [Hz] (used when ``n_modes`` is
        None).  For accurate free-free frequencies up to ``f`` keep modes to about 1.5-2 f.
    orthonormalise : bool
        Apply the Craig-Chang transform: reduced coordinates become the free-free modes of
        the reduced body (six rigid ones about the centre of mass first, mass-normalised).
    tolerance : float
        Relative tolerance of the Lanczos iteration (1e-9: reduced frequencies equal to
        5e-13 and stress modes to 5e-10 of those at 1e-10, 40k-node crankshaft).

    Returns
    -------
    CraigBamptonBasis
    """
    if n_modes is None and cutoff is None:
        raise SolverError("craig_bampton: give n_modes or cutoff")
    if n_modes is not None and n_modes < 0:
        raise SolverError(f"craig_bampton: n_modes must be >= 0, got {n_modes}")
    coordinates = np.asarray(coordinates, dtype=float)
    n_full = 3 * len(coordinates)
    if stiffness.shape != (n_full, n_full) or mass.shape != (n_full, n_full):
        raise SolverError(
            f"K {stiffness.shape} and M {mass.shape} do not match {len(coordinates)} nodes x 3 DOFs"
        )
    K = sp.csr_matrix(stiffness)
    M = sp.csr_matrix(mass)
    spiders = spider_system(coordinates, interfaces)
    free = spiders.free_dofs
    n_i = free.size
    n_b = spiders.n_reference
    Tb = spiders.transform[:, n_i:]  # (3n, n_b): slave rows only
    A = spiders.constraints
    n_c = A.shape[0]
    # a large Cholesky factor reads the upper triangle only
    Kii = K[free][:, free] if n_c or n_i < SMALL_SYSTEM else upper_triangle(K, free)
    Mii = M[free][:, free]
    Kib = (K @ Tb)[free]
    if n_c:
        # scale the constraint rows to the stiffness (the multipliers absorb the factor):
        # unscaled, PARDISO's pivot perturbation costs 6 digits of accuracy
        alpha = np.abs(Kii.diagonal()).mean() / abs(A).max()
        Ai = alpha * A[:, :n_i]
        Ab = alpha * A[:, n_i:].toarray()
        # explicit zero diagonal: PARDISO's symmetric storage needs every diagonal entry
        zero = sp.coo_matrix((np.zeros(n_c), (np.arange(n_c), np.arange(n_c))), shape=(n_c, n_c))
        system = sp.bmat([[Kii, Ai.T], [Ai, zero]], format="csr")
        factor = _factorise(system, spd=False)
    else:
        Ab = np.zeros((0, n_b))
        factor = _factorise(Kii, spd=True)
    try:
        # column-major right-hand sides, as the factor reads them (no copy in the solve; note
        # that a CSC's toarray() is column-major, so (-Kib).T.toarray().T would be row-major)
        rhs = np.asfortranarray(np.vstack([(-Kib).toarray(), -Ab])) if n_c else (-Kib).toarray("F")
        psi = factor.solve(rhs)[:n_i]
        if not np.all(np.isfinite(psi)):
            raise SolverError("craig_bampton: interfaces do not hold the body (singular K_ii)")
        phi, omega2 = _fixed_interface_modes(factor, Mii, n_i, n_c, n_modes, cutoff, tolerance)
    finally:
        factor.free()
    n_m = phi.shape[1]
    U = np.zeros((n_full, n_b + n_m))
    U[free, :n_b] = psi
    U[free, n_b:] = phi
    tb = sp.coo_matrix(Tb)
    tb.sum_duplicates()
    U[tb.row, tb.col] += tb.data  # the slave rows, without a dense (3 n, n_b) copy of Tb
    Kr = U.T @ matmul(K, U)
    Mr = U.T @ matmul(M, U)
    Kr = 0.5 * (Kr + Kr.T)
    Mr = 0.5 * (Mr + Mr.T)
    B = np.hstack([np.eye(n_b), np.zeros((n_b, n_m))])
    names = [f"{itf.name}.{d}" for itf in spiders.interfaces for d in DOF_NAMES]
    names += [f"fixed_mode_{j + 1}" for j in range(n_m)]
    f_fixed = np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi)
    if orthonormalise:
        Z, lam = _craig_chang(Kr, Mr, spiders, coordinates, M)
        U = U @ Z
        Kr = np.diag(lam)
        Mr = np.eye(lam.size)
        B = B @ Z
        names = [f"rigid_{j + 1}" for j in range(N_RIGID)]
        names += [f"mode_{j + 1}" for j in range(lam.size - N_RIGID)]
        freq = np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)
    else:
        lam = eigh(Kr, Mr, eigvals_only=True)
        freq = np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)
    return CraigBamptonBasis(
        shapes=U,
        stiffness=Kr,
        mass=Mr,
        interface_map=B,
        frequencies=freq,
        fixed_interface_frequencies=f_fixed,
        coordinate_names=tuple(names),
        orthonormal=orthonormalise,
        spiders=spiders,
    )


def _fixed_interface_modes(factor, Mii, n_i, n_c, n_modes, cutoff, tolerance):
    """Lowest fixed-interface modes (mass-normalised) by shift-invert block Lanczos at shift 0
    (:mod:`cranktrain.flex.block_lanczos`: the held interfaces make ``K_ii`` regular, and the
    spectrum of a crankshaft held at every journal and pin comes in clusters of six)."""

    def solve(b):
        # column-major, as the factor reads it; with averaging interfaces the saddle-point
        # system's constraint rows are zero and its multipliers are dropped
        rhs = np.zeros((n_i + n_c, b.shape[1]), order="F")
        rhs[:n_i] = b
        return factor.solve(rhs)[:n_i]

    mass = mass_operator(Mii).matmat

    def modes(k):
        return block_lanczos(
            solve,
            mass,
            n_i,
            k,
            tol=tolerance,
            dimension=n_i - n_c,  # the constrained space
            start_in_range=n_c > 0,  # a random start block would break the constraints
        )

    # n_i - n_c is the dimension of the constrained space
    limit = n_i - n_c - 1
    if n_modes is not None:
        k = int(n_modes)
        if k == 0:
            return np.zeros((n_i, 0)), np.zeros(0)
        if k > limit:
            raise SolverError(
                f"craig_bampton: {k} fixed-interface modes asked, the model has {limit}"
            )
        lam, vec = modes(k)
    else:
        target = (2 * np.pi * cutoff) ** 2
        k = 12
        while True:
            k = min(k, limit)
            lam, vec = modes(k)
            if lam.max() > target or k == limit:
                break
            k *= 2
        keep = lam <= target
        lam, vec = lam[keep], vec[:, keep]
    # the vectors are M-orthonormal (block_lanczos); fix the sign (largest component
    # positive) for reproducibility
    idx = np.argmax(np.abs(vec), axis=0)
    vec *= np.sign(vec[idx, np.arange(vec.shape[1])])
    return vec, lam


def rigid_motions(coordinates: np.ndarray, origin: np.ndarray | None = None) -> np.ndarray:
    """(3 n, 6) full-DOF rigid motions: unit translations x, y, z, then unit rotations about
    axes x, y, z through `origin` (default the coordinate origin) [m, m/rad]."""
    coordinates = np.asarray(coordinates, dtype=float)
    d = coordinates - (np.zeros(3) if origin is None else np.asarray(origin, dtype=float))
    n = len(d)
    R = np.zeros((n, 3, 6))
    R[:, :, :3] = np.eye(3)
    R[:, 0, 4], R[:, 0, 5] = d[:, 2], -d[:, 1]
    R[:, 1, 3], R[:, 1, 5] = -d[:, 2], d[:, 0]
    R[:, 2, 3], R[:, 2, 4] = d[:, 1], -d[:, 0]
    return R.reshape(3 * n, 6)


def rigid_coordinates(
    spiders: SpiderSystem, n_q: int, origin: np.ndarray | None = None
) -> np.ndarray:
    """(n_q, 6) Craig-Bampton coordinates of the six rigid motions of :func:`rigid_motions`.

    Each reference point moves with the body and the fixed-interface modal coordinates are 0.
    """
    q = np.zeros((n_q, 6))
    for k, itf in enumerate(spiders.interfaces):
        q[6 * k : 6 * k + 3] = rigid_motions(itf.reference[None, :], origin)
        q[6 * k + 3 : 6 * k + 6, 3:] = np.eye(3)
    return q


def _craig_chang(Kr, Mr, spiders, coordinates, M):
    """Orthonormal reduced basis: rigid modes about the centre of mass (principal axes), then
    the elastic free-free modes of the reduced body, all ``M_r``-normalised."""
    n_q = Kr.shape[0]
    lam, Z = eigh(Kr, Mr)
    elastic = Z[:, N_RIGID:]
    # canonical rigid basis: translations and rotations about principal axes at the c.o.m.
    q_rig = rigid_coordinates(spiders, n_q)
    m_rig = q_rig.T @ Mr @ q_rig
    mass = np.trace(m_rig[:3, :3]) / 3.0
    com = np.array([m_rig[1, 5], m_rig[2, 3], m_rig[0, 4]]) / mass
    q_rig = rigid_coordinates(spiders, n_q, origin=com)
    m_rig = q_rig.T @ Mr @ q_rig
    _, axes = np.linalg.eigh(m_rig[3:, 3:])
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]
    rot = q_rig[:, 3:] @ axes
    rigid = np.hstack([q_rig[:, :3], rot])
    rigid = rigid / np.sqrt(np.einsum("ij,ij->j", rigid, Mr @ rigid))
    Z = np.hstack([rigid, elastic])
    lam = np.concatenate([np.zeros(N_RIGID), lam[N_RIGID:]])
    return Z, lam


def damping_matrix(basis: CraigBamptonBasis, damping: ModalDamping | None) -> np.ndarray:
    """Reduced viscous damping matrix ``C_r`` [N s/m ...] for `damping` (zeros if None).

    Modal part: ``C = M_r Z diag(2 zeta_j omega_j) Z^T M_r`` over the elastic free-free modes
    ``Z`` of the reduced body (``Z^T M_r Z = I``), so each such mode has ratio ``zeta_j``.
    """
    Kr, Mr = basis.stiffness, basis.mass
    n_q = Kr.shape[0]
    C = np.zeros((n_q, n_q))
    if damping is None:
        return C
    if damping.ratio is not None:
        lam, Z = eigh(Kr, Mr)
        n_el = n_q - N_RIGID
        ratio = (
            np.broadcast_to(np.asarray(damping.ratio, dtype=float), (n_el,))
            if np.ndim(damping.ratio) == 0
            else np.asarray(damping.ratio, dtype=float)
        )
        if ratio.shape != (n_el,) or np.any(ratio < 0):
            raise SolverError(
                f"modal damping: need one non-negative ratio or {n_el} (one per elastic mode)"
            )
        omega = np.sqrt(np.maximum(lam[N_RIGID:], 0.0))
        MZ = Mr @ Z[:, N_RIGID:]
        C += (MZ * (2.0 * ratio * omega)) @ MZ.T
    C += damping.mass_factor * Mr + damping.stiffness_factor * Kr
    return 0.5 * (C + C.T)
