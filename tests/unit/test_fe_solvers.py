"""The factorisation wrappers solve symmetric systems to round-off, once factorised."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from cranktrain.errors import SolverError
from cranktrain.flex.solvers import PardisoFactor, choose_solver, factorize, upper_triangle


def _laplacian(n=400, shift=0.01):
    return sp.diags([-1.0, 2.0 + shift, -1.0], [-1, 0, 1], shape=(n, n), format="csr")


@pytest.mark.parametrize("method", ["pardiso", "pardiso-single", "superlu"])
def test_solves_to_round_off(method):
    A = _laplacian()
    b = np.random.default_rng(0).standard_normal((A.shape[0], 3))
    with factorize(A, method) as f:
        x = f.solve(b)
        x1 = f.solve(b[:, 0])
    np.testing.assert_allclose(A @ x, b, atol=1e-9 * np.abs(b).max())
    np.testing.assert_allclose(x1, x[:, 0], rtol=1e-9, atol=1e-12)


def test_indefinite_matrix_falls_back_to_bunch_kaufman():
    A = (_laplacian() - 0.5 * sp.identity(400)).tocsr()
    f = factorize(A, "pardiso", positive_definite=True)
    assert f.mtype == -2
    b = np.ones(400)
    np.testing.assert_allclose(A @ f.solve(b), b, atol=1e-9)


def test_errors_and_choices():
    A = _laplacian()
    f = PardisoFactor(A)
    f.free()
    with pytest.raises(SolverError, match="freed"):
        f.solve(np.ones(400))
    with pytest.raises(SolverError, match="empty row"):
        PardisoFactor(sp.csr_matrix((3, 3)))
    assert choose_solver(1000).method == "pardiso"
    assert choose_solver(5_000_000).method == "pardiso-single"
    assert choose_solver(5_000_000).shift_frequency > 0
    with pytest.raises(ValueError):
        choose_solver(10, "magic")


def test_analysis_sizes_the_factor_before_computing_it():
    from cranktrain.flex.solvers import analyse

    A = _laplacian()
    f = analyse(A)
    assert f.peak_memory > 0
    with pytest.raises(SolverError, match="freed"):
        f.solve(np.ones(400))  # analysed, not yet factorised
    b = np.ones(400)
    np.testing.assert_allclose(A @ f.factorise().solve(b), b, atol=1e-9)
    f.free()
    assert choose_solver(10, factor_memory=2e9, memory_limit=1e9).method == "pardiso-single"
    assert choose_solver(10**7, factor_memory=1e9, memory_limit=2e9).method == "pardiso"


def test_memory_lean_path_is_chosen_when_the_factor_does_not_fit():
    """``auto`` with a memory limit below PARDISO's factor estimate switches to the
    single-precision factor (+300 Hz shift, refined solves); the modes are the same."""
    from cranktrain.flex.assembly import assemble
    from cranktrain.flex.modal import solve_modes
    from cranktrain.geometry.gmsh_session import mesh_shaft

    mesh = mesh_shaft(0.03, 0.3, 0.012, curved=False)
    K, M = assemble(mesh, 206e9, 0.3, 7850.0)
    lam, _, fast = solve_modes(K, M, 10)
    lam_lean, phi_lean, lean = solve_modes(K, M, 10, memory_limit=1.0)
    assert (fast, lean) == ("pardiso", "pardiso-single")
    # elastic frequencies agree far below the discretisation error (Lanczos tol 1e-8)
    f, f_lean = np.sqrt(lam[6:]), np.sqrt(lam_lean[6:])
    np.testing.assert_allclose(f_lean, f, rtol=1e-8)
    # and the shapes are eigenvectors: relative residual of K phi = lam M phi
    r = K @ phi_lean[:, 6:] - (M @ phi_lean[:, 6:]) * lam_lean[6:]
    assert np.max(np.linalg.norm(r, axis=0) / np.linalg.norm(K @ phi_lean[:, 6:], axis=0)) < 1e-5


def test_single_precision_solve_near_an_eigenvalue_switches_to_gmres_refinement():
    """A shift 1e-5 from an eigenvalue (cond ≈ 1.6e9): one single-precision solve has a
    relative error far above 1/2, so plain refinement cannot contract; GMRES-based refinement
    (Carson & Higham 2018) must still reach the double-precision answer.  Reference: SciPy's
    SuperLU in double precision."""
    import scipy.sparse.linalg as spla

    n = 2000
    lam10 = 2.0 - 2.0 * np.cos(10 * np.pi / (n + 1))  # 10th eigenvalue of tridiag(-1, 2, -1)
    A = (_laplacian(n, 0.0) - lam10 * (1 + 1e-5) * sp.identity(n)).tocsr()
    b = np.random.default_rng(0).standard_normal(n)
    reference = spla.spsolve(A.tocsc(), b)
    with factorize(A, "pardiso-single", positive_definite=False) as f:
        one_step = f._solve_raw(b)
        assert np.linalg.norm(one_step - reference) / np.linalg.norm(reference) > 0.5
        x = f.solve(b)
        assert f.krylov_refinement
    # backward error at the solver's target, and forward error within cond·eps64 ≈ 3.5e-7,
    # the accuracy any backward-stable double-precision solve (the reference too) can have
    backward = np.linalg.norm(A @ x - b) / (abs(A).sum(axis=1).max() * np.linalg.norm(x))
    assert backward < 1e-12
    np.testing.assert_allclose(x, reference, rtol=0, atol=1e-6 * np.abs(reference).max())


def test_mass_operator_uses_the_scalar_mass_only_when_it_is_exact():
    """``M = M_s ⊗ I₃`` (node-major DOFs) is multiplied through ``M_s``; any other matrix as it
    is.  Reference: SciPy's sparse product ``M @ x``."""
    from cranktrain.flex.solvers import mass_operator

    rng = np.random.default_rng(3)
    Ms = sp.random(50, 50, density=0.1, random_state=4) + sp.identity(50)
    Ms = (Ms + Ms.T).tocsr()
    M = sp.kron(Ms, sp.identity(3)).tocsr()
    coupled = M.tolil()
    coupled[0, 1] = coupled[1, 0] = 0.1  # couples two components: not separable
    other = M.tolil()
    other[1, 1] += 1.0  # y component differs from x
    x = rng.standard_normal((150, 4))
    for matrix, scalar in [(M, True), (coupled.tocsr(), False), (other.tocsr(), False)]:
        op = mass_operator(matrix)
        assert op.scalar is scalar
        for v in (x, x[:, 0], np.asfortranarray(x)):
            np.testing.assert_allclose(op @ v, matrix @ v, rtol=1e-14, atol=1e-14)


def test_threaded_sparse_product_equals_scipy():
    """:class:`SparseProduct` (MKL's threaded sparse BLAS) against SciPy's single-threaded
    product, for vectors and C- and Fortran-ordered blocks, rectangular and unsorted CSR
    matrices (round-off: 1e-14)."""
    from cranktrain.flex.sparse_products import SparseProduct, matmul, mkl_library

    assert mkl_library() is not None  # pypardiso's MKL: the threaded path is the one tested
    rng = np.random.default_rng(5)
    A = sp.random(300, 200, density=0.05, random_state=6, format="csr")
    unsorted = A.copy()
    unsorted.indices = unsorted.indices.copy()
    for i in range(unsorted.shape[0]):  # reverse each row's entries
        lo, hi = unsorted.indptr[i], unsorted.indptr[i + 1]
        unsorted.indices[lo:hi] = unsorted.indices[lo:hi][::-1]
        unsorted.data[lo:hi] = unsorted.data[lo:hi][::-1]
    unsorted.has_sorted_indices = False
    X = rng.standard_normal((200, 7))
    for matrix in (A, unsorted, A.tocsc()):
        with SparseProduct(matrix, calls=10, columns=7) as product:
            assert product._handle is not None
            for v in (X, np.asfortranarray(X), X[:, 2], X[:, :0]):
                y = product @ v
                np.testing.assert_allclose(y, A @ v, rtol=1e-14, atol=1e-14)
                assert y.shape == (300, *v.shape[1:])
        np.testing.assert_allclose(matmul(matrix, X), A @ X, rtol=1e-14, atol=1e-14)
    with pytest.raises(ValueError, match="cannot multiply"):
        SparseProduct(A) @ np.ones(300)


def test_upper_triangle_of_a_principal_submatrix_equals_scipy_slicing():
    # reference: SciPy's fancy indexing and scipy.sparse.triu
    rng = np.random.default_rng(3)
    A = sp.random(400, 400, density=0.05, random_state=4, format="csr")
    A = (A + A.T).tocsr()
    index = np.sort(rng.choice(400, 250, replace=False))
    for idx, ref in ((None, A), (index, A[index][:, index])):
        got = upper_triangle(A, idx)
        assert got.has_sorted_indices
        assert abs(got - sp.triu(ref)).max() == 0 and got.nnz == sp.triu(ref).nnz
    upper = upper_triangle(A)
    assert np.shares_memory(upper_triangle(upper).data, upper.data)  # no copy
    with pytest.raises(ValueError, match="increasing"):
        upper_triangle(A, index[::-1])
    with pytest.raises(ValueError, match="square"):
        upper_triangle(A[:300])
    with pytest.raises(SolverError, match="square"):
        PardisoFactor(A[:300])
