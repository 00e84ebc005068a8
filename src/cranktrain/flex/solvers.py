"""Sparse direct factorisations for shift-invert eigen-solves and repeated linear solves.

:class:`PardisoFactor` factorises a symmetric sparse matrix once with Intel MKL PARDISO
(through the library handle that :mod:`pypardiso` loads) and then solves for any number of
right-hand sides.  Hand-written around pypardiso's ctypes binding because its convenience
``solve`` hashes and re-checks the matrix on every call, works on the full (non-symmetric)
matrix and enables iterative refinement by default; inside ``eigsh`` that doubled the time
(measured, see ``docs/crankshaft-geometry.md``).  Here the upper triangle is passed once
(zero-based indices, no copies per solve), the factor is kept, and refinement is off for
the double-precision factor.

Choices, measured on a 2-core machine for the 3-throw crankshaft (158k and 617k DOF):
double-precision Cholesky (``mtype=2``) is the fast path (4-5× faster than SuperLU, less
than half its memory); a single-precision factor with iterative refinement (``precision=
"single"``) roughly halves the factor memory for meshes that do not fit, at ~3× the time, and
needs a shift of a few hundred Hz (it is then indefinite: ``mtype=-2``).  SuperLU
(:func:`factorize` with ``method="superlu"``) stays available as the dependency-free
reference.
"""

from __future__ import annotations

import contextlib
import ctypes
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from cranktrain.errors import SolverError

#: PARDISO matrix types used here.
REAL_SPD = 2
REAL_SYMMETRIC_INDEFINITE = -2

_ERRORS = {
    -1: "input inconsistent",
    -2: "not enough memory",
    -3: "reordering problem",
    -4: "zero pivot, numerical factorisation problem (matrix not positive definite?)",
    -5: "unclassified internal error",
    -6: "reordering failed",
    -7: "diagonal matrix is singular",
    -8: "32-bit integer overflow problem",
    -9: "not enough memory for out-of-core",
    -10: "error opening out-of-core files",
    -11: "read/write error with out-of-core files",
    -12: "wrong pardiso_64 call",
}


def _mkl_pardiso():
    """The ``pardiso`` entry point of MKL, loaded by pypardiso (import deferred)."""
    try:
        import pypardiso
    except ImportError as exc:  # pragma: no cover - pypardiso is a runtime dependency
        raise SolverError("the PARDISO solver needs the 'pypardiso' package") from exc
    holder = pypardiso.PyPardisoSolver()
    return holder._mkl_pardiso, holder._pt_type


def upper_triangle(matrix, index: np.ndarray | None = None) -> sp.csr_matrix:
    """Upper triangle (diagonal included) of a square sparse matrix, or of its principal
    submatrix ``A[index][:, index]`` (`index` increasing), as sorted CSR.

    Built with one boolean mask on the CSR arrays: ``scipy.sparse.triu`` goes through COO
    (on a 9.5M-nonzero stiffness 183 MB of temporaries, against 108 MB), and the submatrix is never formed whole (the interior stiffness of a 576k-DOF
    crankshaft: 0.27 GB instead of 0.5 GB for ``A[index][:, index]`` plus as much again for
    ``A[index]``).  A matrix that is already upper triangular comes back as it is (no copy).
    """
    a = sp.csr_matrix(matrix)
    n = a.shape[0]
    if a.shape != (n, n):
        raise ValueError(f"upper_triangle: matrix must be square, got {a.shape}")
    if not a.has_canonical_format:
        a = a.copy()
        a.sum_duplicates()  # also sorts the indices
    if index is None:
        size, pos = n, None
        rows = np.repeat(np.arange(n, dtype=a.indices.dtype), np.diff(a.indptr))
        cols = a.indices
        keep = cols >= rows
        if keep.all():
            return a
    else:
        index = np.asarray(index)
        if index.size > 1 and np.any(np.diff(index) <= 0):
            raise ValueError("upper_triangle: index must be increasing")
        size = index.size
        new = np.full(n, -1, dtype=np.int64)
        new[index] = np.arange(size)
        starts, lengths = a.indptr[index], np.diff(a.indptr)[index]
        # positions of the kept rows' entries in the CSR arrays, row by row
        pos = np.arange(int(lengths.sum())) + np.repeat(
            starts - np.concatenate([[0], np.cumsum(lengths)[:-1]]), lengths
        )
        rows = np.repeat(np.arange(size), lengths)
        cols = new[a.indices[pos]]
        keep = cols >= rows  # also drops the columns outside `index` (-1)
        pos = pos[keep]
    indptr = np.zeros(size + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows[keep], minlength=size), out=indptr[1:])
    data = a.data[keep] if pos is None else a.data[pos]
    kind = np.int32 if max(size, int(indptr[-1])) < 2**31 else np.int64
    return sp.csr_matrix(
        (data, cols[keep].astype(kind, copy=False), indptr.astype(kind)), shape=(size, size)
    )


class PardisoFactor:
    """A PARDISO factorisation of a real symmetric sparse matrix, computed once.

    Parameters
    ----------
    matrix : scipy.sparse matrix, shape (n, n)
        Symmetric matrix (full or upper triangle); only the upper triangle is used.
    mtype : int
        :data:`REAL_SPD` (Cholesky) or :data:`REAL_SYMMETRIC_INDEFINITE` (Bunch-Kaufman).
    precision : {"double", "single"}
        Precision of the stored factor.  Single precision halves the factor memory; each
        solve is then refined in double precision against the original matrix
        (``x += A32⁻¹ (b - A x)``) until the relative residual is below `tolerance`.
    refinement : int
        Maximum refinement steps of a single-precision solve.
    tolerance : float
        Normwise backward-error target ``‖b - A x‖ / (‖A‖∞ ‖x‖ + ‖b‖)`` of a single-precision
        solve (refinement also stops when the error stagnates below 1e-9, at round-off).
    analyse_only : bool
        Run only PARDISO's analysis (ordering and symbolic factorisation): the memory the
        factor will need is then known (:attr:`peak_memory`) before any is spent; call
        :meth:`factorise` to compute the numeric factor.

    Notes
    -----
    Call :meth:`free` (or use the object as a context manager) to release the factor early;
    otherwise it is freed when the object is garbage-collected.
    """

    def __init__(
        self,
        matrix,
        *,
        mtype: int = REAL_SPD,
        precision: str = "double",
        refinement: int = 30,
        tolerance: float = 1e-12,
        analyse_only: bool = False,
    ) -> None:
        if precision not in ("double", "single"):
            raise ValueError(f"precision must be 'double' or 'single', got {precision!r}")
        if matrix.shape[0] != matrix.shape[1]:
            raise SolverError(f"matrix must be square, got {matrix.shape}")
        upper = upper_triangle(matrix)
        n = upper.shape[0]
        if np.any(np.diff(upper.indptr) == 0):
            raise SolverError("matrix has an empty row (a DOF without stiffness or mass)")
        self.n = n
        self.mtype = int(mtype)
        self.precision = precision
        self._dtype = np.float32 if precision == "single" else np.float64
        self._data = np.ascontiguousarray(upper.data, dtype=self._dtype)
        self._full = sp.csr_matrix(matrix) if precision == "single" else None
        self._norm_a = None
        self.refinement = int(refinement)
        self.tolerance = float(tolerance)
        self._ia = np.ascontiguousarray(upper.indptr, dtype=np.int32)
        self._ja = np.ascontiguousarray(upper.indices, dtype=np.int32)
        if upper.nnz >= 2**31:
            raise SolverError("matrix too large for 32-bit PARDISO indices")
        self._pardiso, pt_type = _mkl_pardiso()
        self._pt = np.zeros(64, dtype=pt_type[1])
        self._pt_ctype = pt_type[0]
        self._perm = np.zeros(0, dtype=np.int32)
        self.iparm = np.zeros(64, dtype=np.int32)
        ip = self.iparm
        ip[0] = 1  # no solver defaults: use the values below
        ip[1] = 3  # parallel (OpenMP) nested-dissection reordering
        ip[7] = 0  # no refinement inside PARDISO (single precision is refined in solve())
        ip[9] = 8 if self.mtype == REAL_SYMMETRIC_INDEFINITE else 13  # pivot perturbation 1e-8
        indefinite = self.mtype == REAL_SYMMETRIC_INDEFINITE
        ip[10] = 1 if indefinite else 0  # symmetric scaling ...
        ip[12] = 1 if indefinite else 0  # ... and weighted matching: robust Bunch-Kaufman pivots
        ip[17] = -1  # report nonzeros in factor
        ip[20] = 1  # Bunch-Kaufman pivoting for indefinite matrices
        ip[23] = 1  # parallel factorisation
        ip[26] = 0  # no matrix checker
        ip[27] = 1 if precision == "single" else 0
        ip[34] = 1  # zero-based indices
        # variable-block (VBSR) storage of the factor's supernodes for the double-precision
        # Cholesky: node-major tet10 matrices are 3 x 3 blocks; measured at 591k DOF: peak
        # memory 3.93 instead of 4.62 GB and a faster factorisation, same solve time
        ip[36] = -80 if (self.mtype == REAL_SPD and precision == "double") else 0
        self.refinement_steps = 0  # steps used by the last single-precision solve
        self.krylov_refinement = False  # ... and whether it needed GMRES corrections
        # set before the call: a failed phase still leaves PARDISO memory for free() to release
        self._analysed, self._factored = True, False
        self._call(
            11 if analyse_only else 12, np.zeros(1, self._dtype), np.zeros(1, self._dtype), 1
        )
        self._factored = not analyse_only

    # ------------------------------------------------------------------ internals
    def _call(self, phase: int, b: np.ndarray, x: np.ndarray, nrhs: int) -> None:
        err = ctypes.c_int32(0)
        i32 = ctypes.POINTER(ctypes.c_int32)
        f64 = ctypes.c_void_p
        self._pardiso(
            self._pt.ctypes.data_as(ctypes.POINTER(self._pt_ctype)),
            ctypes.byref(ctypes.c_int32(1)),
            ctypes.byref(ctypes.c_int32(1)),
            ctypes.byref(ctypes.c_int32(self.mtype)),
            ctypes.byref(ctypes.c_int32(phase)),
            ctypes.byref(ctypes.c_int32(self.n)),
            self._data.ctypes.data_as(f64),
            self._ia.ctypes.data_as(i32),
            self._ja.ctypes.data_as(i32),
            self._perm.ctypes.data_as(i32),
            ctypes.byref(ctypes.c_int32(nrhs)),
            self.iparm.ctypes.data_as(i32),
            ctypes.byref(ctypes.c_int32(0)),
            b.ctypes.data_as(f64),
            x.ctypes.data_as(f64),
            ctypes.byref(err),
        )
        if err.value != 0:
            raise SolverError(
                f"PARDISO phase {phase} failed: error {err.value} "
                f"({_ERRORS.get(err.value, 'unknown')})"
            )

    # ------------------------------------------------------------------ public
    def factorise(self) -> PardisoFactor:
        """Numeric factorisation after an ``analyse_only`` construction (no-op otherwise)."""
        if not self._analysed:
            raise SolverError("factorisation was freed")
        if not self._factored:
            self._call(22, np.zeros(1, self._dtype), np.zeros(1, self._dtype), nrhs=1)
            self._factored = True
        return self

    @property
    def factor_nonzeros(self) -> int:
        """Nonzeros of the factor (iparm 18), a proxy for its memory (8 or 4 bytes each)."""
        return int(self.iparm[17])

    @property
    def peak_memory(self) -> int:
        """PARDISO's peak memory estimate of analysis + factorisation [bytes]."""
        return 1024 * int(max(self.iparm[14], self.iparm[15] + self.iparm[16]))

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve ``A x = b`` for one (n,) or several (n, k) right-hand sides."""
        if not self._factored:
            raise SolverError("factorisation was freed")
        b = np.asarray(b, dtype=np.float64)
        if b.shape[0] != self.n:
            raise ValueError(f"right-hand side has {b.shape[0]} rows, matrix has {self.n}")
        if self.precision == "double":
            return self._solve_raw(b)
        if self._norm_a is None:
            self._norm_a = float(abs(self._full).sum(axis=1).max())  # ‖A‖∞
        x = np.zeros_like(b)
        r = b.copy()
        norm_b = np.linalg.norm(b, axis=0)
        previous, krylov = np.inf, self.krylov_refinement  # once needed, keep GMRES
        for step in range(1, self.refinement + 1):
            x += self._gmres_correction(r) if krylov else self._solve_raw(r)
            r = b - self._full @ x
            # normwise backward error: the residual is only known to ~eps64 ‖A‖ ‖x‖
            scale = self._norm_a * np.linalg.norm(x, axis=0) + norm_b
            error = float(np.max(np.linalg.norm(r, axis=0) / np.where(scale > 0, scale, 1.0)))
            if error <= self.tolerance or (error <= 1e-9 and error > 0.5 * previous):
                self.refinement_steps = step  # converged, or stagnant at round-off
                self.krylov_refinement = krylov
                return x
            # plain refinement contracts by ~ cond(A) eps32 per step; when that is not
            # below 1/2 (a shift close to an eigenvalue), correct with GMRES instead
            krylov = krylov or error > 0.5 * previous
            previous = error
        raise SolverError(
            f"single-precision solve did not reach backward error "
            f"{self.tolerance:g} in {self.refinement} refinement steps "
            "(raise the shift or use the double-precision factor)"
        )

    def _gmres_correction(self, r: np.ndarray) -> np.ndarray:
        """Correction ``d ≈ A⁻¹ r`` by GMRES preconditioned with the single-precision factor,
        to a relative residual of 1e-6 (GMRES-based iterative refinement, Carson & Higham,
        SIAM J. Sci. Comput. 40 (2018) A817): converges where plain refinement stalls,
        because the preconditioned operator is the identity plus a few outlying eigenvalues
        from the modes near the shift."""
        precond = spla.LinearOperator((self.n, self.n), matvec=self._solve_raw, dtype=np.float64)
        columns = r.reshape(self.n, -1)
        d = np.empty_like(columns)
        for j in range(columns.shape[1]):
            d[:, j], _ = spla.gmres(
                self._full,
                columns[:, j],
                rtol=1e-6,
                atol=0.0,
                restart=30,
                maxiter=3,
                M=precond,
            )
        return d.reshape(r.shape)

    def _solve_raw(self, b: np.ndarray) -> np.ndarray:
        nrhs = 1 if b.ndim == 1 else b.shape[1]
        # PARDISO reads and writes column-major (n, nrhs) blocks: a Fortran-ordered `b` goes
        # in without a copy and the solution comes back Fortran-ordered (a few hundred MB for
        # the Craig-Bampton constraint modes)
        bf = np.asfortranarray(b, dtype=self._dtype)
        x = np.empty_like(bf, order="F")
        self._call(33, bf, x, nrhs)
        return x.astype(np.float64, copy=False)

    def free(self) -> None:
        """Release PARDISO's internal memory."""
        if getattr(self, "_analysed", False):
            self._factored = self._analysed = False
            with contextlib.suppress(SolverError, ImportError):
                self._call(-1, np.zeros(1, self._dtype), np.zeros(1, self._dtype), nrhs=1)

    def __enter__(self) -> PardisoFactor:
        return self

    def __exit__(self, *exc) -> None:
        self.free()

    def __del__(self) -> None:
        self.free()


class SuperLUFactor:
    """SciPy's SuperLU factorisation with the same interface (reference / fallback)."""

    def __init__(self, matrix) -> None:
        self._lu = spla.splu(sp.csc_matrix(matrix))
        self.n = matrix.shape[0]
        self.precision = "double"

    @property
    def factor_nonzeros(self) -> int:
        return int(self._lu.L.nnz + self._lu.U.nnz)

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self._lu.solve(np.asarray(b, dtype=np.float64))

    def free(self) -> None:
        self._lu = None

    def __enter__(self) -> SuperLUFactor:
        return self

    def __exit__(self, *exc) -> None:
        self.free()


def mass_operator(M: sp.spmatrix, *, calls: int = 200) -> spla.LinearOperator:
    """``M`` for the Lanczos products ``M x``, threaded (:mod:`cranktrain.flex.sparse_products`).

    When ``M`` is a scalar mass repeated on the three displacement components (tet10
    consistent mass, node-major DOFs: ``M = M_s ⊗ I₃``), the operator multiplies the scalar
    mass with the (nodes, 3) array, reading a third of the entries; otherwise ``M`` itself.
    Several times faster than SciPy's product with the scalar mass or with ``M`` on the
    192k-node crankshaft (``benchmarks/sparse_products.py``).  `calls`: expected number of products
    (an eigen-solve of 30 modes takes about 180).  The attribute ``scalar`` tells which form
    was taken.
    """
    from cranktrain.flex.sparse_products import SparseProduct

    M = sp.csr_matrix(M)
    n = M.shape[0]
    scalar = None
    if n % 3 == 0 and M.nnz % 3 == 0:
        scalar = M[0::3, 0::3].tocsr()
        if (
            3 * scalar.nnz != M.nnz
            or (M[1::3, 1::3] != scalar).nnz
            or (M[2::3, 2::3] != scalar).nnz
        ):
            scalar = None
    if scalar is None:
        product = SparseProduct(M, calls=calls)

        def matmat(x):
            return product @ x
    else:
        product = SparseProduct(scalar, calls=calls, columns=3)

        def matmat(x):
            x = np.ascontiguousarray(x, dtype=np.float64)
            k = 1 if x.ndim == 1 else x.shape[1]
            return (product @ x.reshape(n // 3, 3 * k)).reshape(x.shape)

    op = spla.LinearOperator((n, n), matvec=matmat, matmat=matmat, dtype=np.float64)
    op.scalar = scalar is not None
    return op


@dataclass(frozen=True)
class SolverChoice:
    """How to factorise the shifted stiffness: ``method`` in {"pardiso", "pardiso-single",
    "superlu"}, and the shift frequency [Hz] (negative = below zero, ``σ = -(2π f)²``)."""

    method: str
    shift_frequency: float


#: Above this many DOF the default switches to a single-precision factor (memory-lean path)
#: when the factor's memory is not known in advance.
SINGLE_PRECISION_DOFS = 1_200_000
#: Share of the memory available when the factor is about to be computed that PARDISO's
#: estimate of the double-precision factor plus the Lanczos vectors may take before ``auto``
#: falls back to the single-precision factor.  The estimate is an upper bound: at 1.67M DOF it
#: said 17.0 GB while the factorisation and solves added 14.3 GB to the process (peak RSS
#: 20.2 GB with K, M and K - σM).  The single-precision factor is a last resort: its
#: indefinite factorisation (shift above the rigid-body modes) had as many nonzeros (1.87e9
#: against 1.91e9) and took several times longer to compute and to apply.
MEMORY_SHARE = 1.0


def available_memory() -> int:
    """Memory this process can use now [bytes]: what the operating system can give it
    (``MemAvailable`` of ``/proc/meminfo``; elsewhere the free physical pages) plus what it
    holds free in its own heap (:func:`cranktrain.memory.reusable_bytes`)."""
    from cranktrain.memory import reusable_bytes

    return _system_available_memory() + reusable_bytes()


def _system_available_memory() -> int:
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return 1024 * int(line.split()[1])
    except OSError:
        pass
    import os

    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        return 2**62


def choose_solver(
    n_dofs: int,
    method: str = "auto",
    *,
    factor_memory: float | None = None,
    memory_limit: float | None = None,
) -> SolverChoice:
    """The factorisation and shift used by :func:`cranktrain.flex.modal.solve_modes`.

    ``auto``: double-precision PARDISO Cholesky at a shift of -10 Hz, or single-precision
    PARDISO at +300 Hz (a single-precision factor diverges in refinement near the rigid-body
    modes) when the double-precision factor does not fit: `factor_memory` [bytes] (PARDISO's
    estimate after its analysis phase, see :func:`analyse`) above `memory_limit` [bytes]
    (default :data:`MEMORY_SHARE` of :func:`available_memory`).  Without `factor_memory` the
    switch is made above :data:`SINGLE_PRECISION_DOFS` DOF.
    """
    if method == "auto":
        if factor_memory is None:
            lean = n_dofs > SINGLE_PRECISION_DOFS
        else:
            limit = MEMORY_SHARE * available_memory() if memory_limit is None else memory_limit
            lean = factor_memory > limit
        method = "pardiso-single" if lean else "pardiso"
    if method in ("pardiso", "superlu"):
        return SolverChoice(method, -10.0)
    if method == "pardiso-single":
        return SolverChoice(method, 300.0)
    raise ValueError(f"unknown solver method {method!r} (auto, pardiso, pardiso-single, superlu)")


def analyse(matrix) -> PardisoFactor:
    """PARDISO analysis (ordering, symbolic factorisation) of a symmetric positive definite
    matrix without its numeric factorisation: ``analyse(A).peak_memory`` is the memory a
    double-precision Cholesky factor of `A` will need [bytes]; ``.factorise()`` computes it
    without repeating the ordering."""
    return PardisoFactor(matrix, mtype=REAL_SPD, analyse_only=True)


def factorize(
    matrix,
    method: str = "pardiso",
    *,
    positive_definite: bool = True,
    memory_limit: float | None = None,
    what: str = "the factorisation",
):
    """Factorise a symmetric matrix with `method`; returns an object with ``solve(b)`` (one
    or several right-hand sides) and ``free()``.

    ``positive_definite=False`` selects PARDISO's symmetric-indefinite factorisation.
    A Cholesky that hits a non-positive pivot is retried as indefinite.  With `memory_limit`
    [bytes] a PARDISO Cholesky is analysed first and refused (a
    :class:`~cranktrain.errors.SolverError` naming `what`) when PARDISO's estimate of its
    memory exceeds the limit, before any of it is spent.
    """
    if method == "superlu":
        return SuperLUFactor(matrix)
    precision = "single" if method == "pardiso-single" else "double"
    if method not in ("pardiso", "pardiso-single"):
        raise ValueError(f"unknown factorisation method {method!r}")
    if positive_definite:
        checked, factor = memory_limit is not None, None
        try:  # (a constructor that fails leaves its PARDISO memory to the object's __del__)
            factor = PardisoFactor(
                matrix, mtype=REAL_SPD, precision=precision, analyse_only=checked
            )
            if checked:
                from cranktrain.flex.footprint import require_memory

                require_memory(factor.peak_memory, f"{what}: the factor", available=memory_limit)
            return factor.factorise()
        except SolverError as exc:
            if factor is not None:
                factor.free()
            if "-4" not in str(exc):
                raise
    return PardisoFactor(matrix, mtype=REAL_SYMMETRIC_INDEFINITE, precision=precision)
