"""Sparse-matrix times dense-array products on MKL's threaded sparse BLAS.

SciPy multiplies a CSR matrix with a vector or a block of vectors on one thread.  The
eigen-solves multiply the mass matrix with a Lanczos vector about 180 times per solve, and the
reduction multiplies the stiffness and the mass with the whole basis; the 2-core machines this
project is measured on then leave one core idle.  MKL's inspector-executor sparse BLAS
(``mkl_sparse_d_mm``) runs the same product on all cores.  MKL is already loaded for PARDISO
(through :mod:`pypardiso`), so this costs no dependency.  On the 192k-node crankshaft (scalar
consistent mass, 5.0M nonzeros, 2 cores) it is several times faster than SciPy for one vector,
for 30 of them and for the stiffness (45M nonzeros) times the reduction's 84 basis vectors
(``benchmarks/sparse_products.py``).

Written here because it is four MKL calls through ctypes (create, hint, optimise, multiply),
as :class:`cranktrain.flex.solvers.PardisoFactor` is for PARDISO; no maintained Python package
offers a handle that is analysed once and reused.  Without MKL, or for matrices with 64-bit
indices, :class:`SparseProduct` falls back to SciPy with the same results (to round-off).
"""

from __future__ import annotations

import ctypes
import functools

import numpy as np
import scipy.sparse as sp

# mkl_spblas.h enumerations
_INDEX_BASE_ZERO = 0
_NON_TRANSPOSE = 10
_MATRIX_TYPE_GENERAL = 20
_FILL_MODE_FULL = 42
_DIAG_NON_UNIT = 50
_ROW_MAJOR = 101


class _Descr(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("mode", ctypes.c_int), ("diag", ctypes.c_int)]


_GENERAL = _Descr(_MATRIX_TYPE_GENERAL, _FILL_MODE_FULL, _DIAG_NON_UNIT)


@functools.cache
def mkl_library():
    """The MKL runtime library that :mod:`pypardiso` loads (``None`` when unavailable)."""
    try:
        import pypardiso
    except ImportError:  # pragma: no cover - pypardiso is a runtime dependency
        return None
    lib = getattr(pypardiso.PyPardisoSolver(), "libmkl", None)
    if lib is None or not hasattr(lib, "mkl_sparse_d_mm"):  # pragma: no cover
        return None
    lib.mkl_sparse_d_create_csr.restype = ctypes.c_int
    lib.mkl_sparse_d_mm.restype = ctypes.c_int
    lib.mkl_sparse_d_mm.argtypes = [
        ctypes.c_int,  # operation
        ctypes.c_double,  # alpha
        ctypes.c_void_p,  # matrix handle
        _Descr,
        ctypes.c_int,  # dense layout
        ctypes.c_void_p,  # x
        ctypes.c_int,  # columns
        ctypes.c_int,  # ldx
        ctypes.c_double,  # beta
        ctypes.c_void_p,  # y
        ctypes.c_int,  # ldy
    ]
    lib.mkl_sparse_destroy.argtypes = [ctypes.c_void_p]
    return lib


class SparseProduct:
    """``A @ x`` for one CSR matrix and many dense (n,) or (n, k) arrays, threaded.

    Parameters
    ----------
    matrix : scipy.sparse matrix (m, n)
        Any real sparse matrix; converted to CSR with sorted indices (kept, not copied when it
        already is one).
    calls : int
        Expected number of products: above zero MKL analyses the matrix once for repeated
        products with `columns` columns (``mkl_sparse_optimize``, a few tens of MB for a mass
        matrix) before the first one.
    columns : int
        Columns of the typical `x` (for the analysis).

    Notes
    -----
    The product is row-major: a Fortran-ordered `x` is copied to C order first, and the
    result is C-ordered.  Call :meth:`close` (or use a ``with`` block) to release MKL's handle
    early.
    """

    def __init__(self, matrix, *, calls: int = 0, columns: int = 1) -> None:
        a = sp.csr_matrix(matrix, dtype=np.float64)
        if not a.has_sorted_indices:
            a = a.sorted_indices()
        self.shape = a.shape
        self._scipy = a
        self._handle = None
        lib = mkl_library()
        if lib is None or max(a.nnz, *a.shape) >= 2**31:
            return
        self._indptr = np.ascontiguousarray(a.indptr, dtype=np.int32)
        self._indices = np.ascontiguousarray(a.indices, dtype=np.int32)
        self._data = np.ascontiguousarray(a.data)
        handle = ctypes.c_void_p()
        status = lib.mkl_sparse_d_create_csr(
            ctypes.byref(handle),
            _INDEX_BASE_ZERO,
            ctypes.c_int(a.shape[0]),
            ctypes.c_int(a.shape[1]),
            self._indptr[:-1].ctypes.data_as(ctypes.c_void_p),
            self._indptr[1:].ctypes.data_as(ctypes.c_void_p),
            self._indices.ctypes.data_as(ctypes.c_void_p),
            self._data.ctypes.data_as(ctypes.c_void_p),
        )
        if status != 0:  # pragma: no cover - MKL refused the matrix: SciPy does it
            return
        self._lib, self._handle = lib, handle
        if calls > 0:
            lib.mkl_sparse_set_mm_hint(
                handle, _NON_TRANSPOSE, _GENERAL, _ROW_MAJOR, ctypes.c_int(columns), calls
            )
            lib.mkl_sparse_optimize(handle)

    def __matmul__(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        m, n = self.shape
        if x.shape[0] != n or x.ndim not in (1, 2):
            raise ValueError(f"cannot multiply a {self.shape} matrix with an array {x.shape}")
        if self._handle is None or x.size == 0:
            return np.asarray(self._scipy @ x)
        k = 1 if x.ndim == 1 else x.shape[1]
        # row-major only: MKL's column-major product was about three times slower for the
        # same (576k, 84) block (measured), far more than the copy
        x = np.ascontiguousarray(x)
        y = np.empty((m,) if x.ndim == 1 else (m, k))
        status = self._lib.mkl_sparse_d_mm(
            _NON_TRANSPOSE, 1.0, self._handle, _GENERAL, _ROW_MAJOR, x.ctypes.data, k, k, 0.0,
            y.ctypes.data, k,
        )  # fmt: skip
        if status != 0:  # pragma: no cover - MKL refused the product: SciPy does it
            return np.asarray(self._scipy @ x)
        return y

    def close(self) -> None:
        """Release MKL's handle (the SciPy matrix stays usable)."""
        if getattr(self, "_handle", None) is not None:
            self._lib.mkl_sparse_destroy(self._handle)
            self._handle = None

    def __enter__(self) -> SparseProduct:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        self.close()


def matmul(matrix, x) -> np.ndarray:
    """One threaded product ``matrix @ x`` (dense `x`, (n,) or (n, k)); see
    :class:`SparseProduct`."""
    with SparseProduct(matrix) as product:
        return product @ x
