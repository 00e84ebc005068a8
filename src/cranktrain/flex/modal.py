"""Modal analysis of the elastic crankshaft: lowest modes, free-free or supported, classified.

Eigenproblem ``K φ = ω² M φ`` solved by shift-invert block Lanczos
(:mod:`cranktrain.flex.block_lanczos`) on one sparse factorisation of ``K - σ M``
(:mod:`cranktrain.flex.solvers`).  A small negative shift ``σ = -(2π · 10 Hz)²`` keeps
``K - σ M`` positive definite for a free-free body, so the six rigid-body modes come out at
~0 Hz and one Cholesky factor serves the run.

Classification (crankshaft axis ``z``): every mode shape is fitted, slab by slab along the
axis, by a rigid motion of each slab (least squares weighted by the lumped nodal masses).
Its kinetic energy splits into

* ``torsion``: slab rotations about ``z``;
* ``bending_x`` / ``bending_y``: slab translations along ``x`` / ``y`` with the rotations
  about ``y`` / ``x`` that go with them;
* ``axial``: slab translations along ``z``;
* ``local``: what the rigid slab motions do not explain (web, counterweight, flange modes).

A mode is ``rigid-body`` when ≥ 99 % of its mass-norm lies in the span of the six rigid-body
vectors; otherwise it is named after its largest energy share, or ``local`` when no share
reaches 50 %.  ``bending`` modes report the plane containing the axis and the dominant
lateral direction (angle from ``+x`` towards ``+y``).  Effective modal masses (participation
of the six rigid-body motions about the centre of gravity) are reported as further evidence:
they are zero for elastic modes of a free-free body and meaningful for supported ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from cranktrain.errors import MeshError, SolverError
from cranktrain.flex.block_lanczos import basis_limit, block_lanczos
from cranktrain.flex.solvers import choose_solver, factorize, mass_operator
from cranktrain.flex.sparse_products import matmul
from cranktrain.geometry.mesh import Mesh

#: Energy shares in a classification, in this order.
MOTIONS = ("torsion", "bending_x", "bending_y", "axial", "local")
#: Directions of effective modal mass (translations, then rotations about the CG).
DIRECTIONS = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class Support:
    """A boundary condition on a node set.

    ``kind="fixed"`` clamps all three displacement components of the set's nodes;
    ``kind="radial"`` adds springs of total radial stiffness `stiffness` [N/m] (equal in every
    radial direction, distributed equally over the nodes: ``2 k / n`` per node along the
    node's radial direction from the ``z`` axis through `axis_point`).
    """

    node_set: str
    kind: str = "radial"
    stiffness: float = 0.0
    axis_point: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in ("fixed", "radial"):
            raise ValueError(f"support kind must be 'fixed' or 'radial', got {self.kind!r}")
        if self.kind == "radial" and not self.stiffness > 0:
            raise ValueError(f"radial support on {self.node_set!r} needs a positive stiffness")


@dataclass(frozen=True, eq=False)
class Modes:
    """Result of :func:`modal_analysis`.

    Attributes
    ----------
    frequencies : ndarray (k,)
        Natural frequencies [Hz] (``√|ω²| / 2π``; rigid-body modes are ~0).
    eigenvalues : ndarray (k,)
        ω² [rad²/s²] as computed (rigid-body values may be slightly negative).
    shapes : ndarray (n_dofs, k)
        Mass-normalised mode shapes (``φᵀ M φ = 1``), DOF ``3 node + component``; clamped
        DOF are zero.
    mode_type : tuple of str
        ``rigid-body``, ``torsion``, ``bending``, ``axial`` or ``local``.
    energy_fractions : ndarray (k, 5)
        Kinetic-energy shares over :data:`MOTIONS`.
    bending_plane : ndarray (k,)
        Angle [rad] in [0, π) of the dominant lateral displacement from ``+x`` towards ``+y``
        (NaN unless bending).
    effective_mass : ndarray (k, 6)
        Effective modal mass [kg] (x, y, z) and inertia [kg m²] (rx, ry, rz about the CG).
    rigid_fraction : ndarray (k,)
        Share of the mass-norm in the rigid-body subspace.
    mass, center_of_gravity
        Total mass [kg] and CG [m] of the mesh.
    supports : tuple of Support
    solver : str
        Factorisation used.
    """

    frequencies: np.ndarray
    eigenvalues: np.ndarray
    shapes: np.ndarray
    mode_type: tuple[str, ...]
    energy_fractions: np.ndarray
    bending_plane: np.ndarray
    effective_mass: np.ndarray
    rigid_fraction: np.ndarray
    mass: float
    center_of_gravity: np.ndarray
    supports: tuple[Support, ...] = ()
    solver: str = ""
    timings: dict = field(default_factory=dict)

    @property
    def n_modes(self) -> int:
        return len(self.frequencies)

    def elastic(self) -> np.ndarray:
        """Indices of the modes that are not rigid-body modes."""
        return np.array([i for i, t in enumerate(self.mode_type) if t != "rigid-body"], dtype=int)


# ---------------------------------------------------------------------- eigen-solve
def solve_modes(
    K: sp.spmatrix,
    M: sp.spmatrix,
    n_modes: int,
    *,
    method: str = "auto",
    shift_frequency: float | None = None,
    tol: float = 1e-8,
    memory_limit: float | None = None,
    shifted=None,
) -> tuple[np.ndarray, np.ndarray, str]:
    """Lowest `n_modes` eigenpairs of ``K φ = λ M φ`` by shift-invert Lanczos.

    Parameters
    ----------
    K, M : sparse (n, n)
        Symmetric stiffness and mass (M positive definite).
    n_modes : int
        Number of modes (including rigid-body modes).
    method : str
        ``auto``, ``pardiso``, ``pardiso-single`` or ``superlu`` (see
        :func:`cranktrain.flex.solvers.choose_solver`).  ``auto`` runs PARDISO's analysis of
        the double-precision factor first and takes the memory-lean single-precision factor
        when that one would not fit in `memory_limit`.
    shift_frequency : float, optional
        Shift [Hz]; negative means ``σ = -(2π f)²``.  Default from the method.
    tol : float
        Relative accuracy of the Ritz values of the shift-inverted operator (ARPACK's
        criterion, :func:`~cranktrain.flex.block_lanczos.block_lanczos`); 1e-8 gives the
        frequencies to about 1e-11.
    memory_limit : float, optional
        Memory [bytes] the factor may use in ``auto`` mode (default: all of the memory
        available now).
    shifted : ShiftedStiffness, optional
        An existing factor of ``K + s M`` (:mod:`cranktrain.flex.shifted_stiffness`), used at
        its shift ``σ = -s`` and left for its owner to free (`method` and `shift_frequency`
        are then ignored).

    Returns
    -------
    eigenvalues : ndarray (k,)
        ω² [rad²/s²], ascending.
    shapes : ndarray (n, k)
        M-orthonormal eigenvectors.
    method : str
        Factorisation actually used.
    """
    from cranktrain.flex.solvers import analyse

    n = K.shape[0]
    if not 0 < n_modes < n:
        raise SolverError(f"number of modes must be between 1 and {n - 1}, got {n_modes}")
    if shifted is not None:
        vals, vecs = block_lanczos(
            shifted.solve, mass_operator(M).matmat, n, n_modes, sigma=-shifted.shift, tol=tol
        )
        return (*_signed(vals, vecs), shifted.method)
    factor = None
    if method == "auto":
        choice = choose_solver(n, "pardiso")
        f_shift = choice.shift_frequency if shift_frequency is None else shift_frequency
        sigma = np.sign(f_shift) * (2.0 * np.pi * f_shift) ** 2
        if sigma < 0:  # K - σM is SPD: size the Cholesky factor before computing it
            # no name kept for K - σM: the factor holds its upper triangle, and the full
            # matrix (0.5 GB at 576k DOF) is freed before the numeric factorisation
            factor = analyse(_shifted(K, M, sigma))
            # the Lanczos basis and the shapes will live next to the factor (the matrices are
            # already allocated, so the available memory read below has them taken off)
            extra = 8.0 * n * (min(n, basis_limit(n_modes)) + n_modes)
            choice = choose_solver(
                n, "auto", factor_memory=factor.peak_memory + extra, memory_limit=memory_limit
            )
            if choice.method == "pardiso":
                factor.factorise()
            else:
                double = factor.peak_memory
                factor.free()
                factor = None
                _check_single_precision_fits(K, double, extra)
        else:
            choice = choose_solver(n, "auto")
    else:
        choice = choose_solver(n, method)
    if factor is None:
        f_shift = choice.shift_frequency if shift_frequency is None else shift_frequency
        if method == "auto" and choice.method == "pardiso-single":
            f_shift = max(f_shift, choice.shift_frequency)  # refinement diverges near 0 Hz
        sigma = np.sign(f_shift) * (2.0 * np.pi * f_shift) ** 2
        factor = factorize(_shifted(K, M, sigma), choice.method, positive_definite=sigma < 0)
    try:
        # blocks of six vectors: a six-column solve reads the factor once, at 2.5-2.8 times
        # the cost of one column; measured on the 192k-node crankshaft (30 modes, same factor,
        # alternating): 29.0-35.6 s against 36.0-41.8 s for ARPACK (eigsh, 61 vectors, 62
        # solves), frequencies equal to 6e-12
        vals, vecs = block_lanczos(
            factor.solve, mass_operator(M).matmat, n, n_modes, sigma=sigma, tol=tol
        )
    finally:
        factor.free()
    return (*_signed(vals, vecs), choice.method)


def _signed(vals: np.ndarray, vecs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs (ascending, M-orthonormal) with each vector's largest component positive,
    for reproducibility."""
    big = np.argmax(np.abs(vecs), axis=0)
    vecs *= np.sign(vecs[big, np.arange(vecs.shape[1])])
    return vals, vecs


def _check_single_precision_fits(K: sp.spmatrix, double: float, extra: float) -> None:
    """Refuse the memory-lean path when it cannot fit either: its factor takes a share of
    PARDISO's double-precision estimate `double` [bytes], and it keeps ``K - σM`` (12 bytes per
    nonzero) for the refinement next to the Lanczos vectors (`extra` [bytes])."""
    from cranktrain.flex.footprint import SINGLE_PRECISION_SHARE, require_memory

    require_memory(
        SINGLE_PRECISION_SHARE * double + 12.0 * K.nnz + extra,
        f"modes of {K.shape[0]:,} DOF: the factor",
        detail=f" in single precision with the Lanczos vectors ({double / 1e9:.1f} GB in double)",
    )


def _shifted(K: sp.spmatrix, M: sp.spmatrix, sigma: float) -> sp.csr_matrix:
    """``K - σ M`` as CSR."""
    return (K - sigma * M).tocsr() if sigma else sp.csr_matrix(K)


# ---------------------------------------------------------------------- supports
def _apply_supports(mesh: Mesh, K: sp.spmatrix, supports: Sequence[Support]):
    """Stiffness with radial springs added, and the free DOF after clamping."""
    free = np.ones(mesh.n_dofs, dtype=bool)
    extra = []
    for s in supports:
        idx = mesh.node_set(s.node_set)
        if idx.size == 0:
            raise MeshError(f"support node set {s.node_set!r} is empty")
        if s.kind == "fixed":
            free[mesh.dofs(idx)] = False
            continue
        rel = mesh.nodes[idx, :2] - np.asarray(s.axis_point)
        r = np.linalg.norm(rel, axis=1)
        if np.any(r <= 0):
            raise MeshError(f"support {s.node_set!r}: nodes on the axis have no radial direction")
        e = np.column_stack([rel / r[:, None], np.zeros(len(idx))])
        kn = 2.0 * s.stiffness / len(idx)
        blocks = kn * np.einsum("ni,nj->nij", e, e)
        rows = (3 * idx[:, None, None] + np.arange(3)[None, :, None]).repeat(3, axis=2)
        cols = rows.transpose(0, 2, 1)
        extra.append(sp.coo_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())), shape=K.shape))
    if extra:
        K = (K + sum(extra[1:], extra[0])).tocsr()
    return K, np.flatnonzero(free)


# ---------------------------------------------------------------------- classification
def rigid_body_vectors(nodes: np.ndarray, center: np.ndarray) -> np.ndarray:
    """Six rigid-body displacement fields (n_dofs, 6): translations x, y, z and small
    rotations about axes x, y, z through `center`."""
    n = len(nodes)
    r = nodes - center
    out = np.zeros((n, 3, 6))
    for i in range(3):
        out[:, i, i] = 1.0
    # rotation about axis a: u = e_a × r
    for a in range(3):
        e = np.zeros(3)
        e[a] = 1.0
        out[:, :, 3 + a] = np.cross(e, r)
    return out.reshape(3 * n, 6)


def _energy(coef: np.ndarray, gram: np.ndarray, ids: list[int]) -> np.ndarray:
    """Kinetic-energy measure of the fitted slab-motion components `ids` (per mode)."""
    cc = coef[ids]
    return np.einsum("ik,ij,jk->k", cc, gram[np.ix_(ids, ids)], cc)


def classify(
    mesh: Mesh,
    M: sp.spmatrix,
    shapes: np.ndarray,
    *,
    n_slabs: int | None = None,
    center: np.ndarray | None = None,
) -> dict[str, np.ndarray | tuple[str, ...]]:
    """Kinetic-energy decomposition and type of each mode (see the module docstring).

    Returns a dict with ``mode_type``, ``energy_fractions`` (k, 5), ``bending_plane`` (k,),
    ``rigid_fraction`` (k,) and ``effective_mass`` (k, 6).
    """
    # nodal masses by diagonal scaling (HRZ): positive, unlike row sums of the tet10 mass
    diag = M.diagonal()[0::3]
    total = float(M.sum()) / 3.0
    lumped = diag * (total / diag.sum())
    cg = (lumped @ mesh.nodes) / total if center is None else np.asarray(center)
    R = rigid_body_vectors(mesh.nodes, cg)
    MR = matmul(M, R)
    # rigid subspace projection (M-orthonormalise R)
    G = R.T @ MR
    L = np.linalg.cholesky(G)
    Q = np.linalg.solve(L, MR.T)  # rows: M-orthonormal rigid basis, applied as Q @ phi
    proj = Q @ shapes  # (6, k)
    Mphi = matmul(M, shapes)
    rigid_fraction = np.sum(proj**2, axis=0) / np.einsum("ik,ik->k", shapes, Mphi)
    gamma = R.T @ Mphi  # participation factors (6, k)
    effective = (gamma**2).T  # with mass-normalised shapes: effective mass/inertia

    # slab-wise rigid fit along z
    z = mesh.nodes[:, 2]
    k = shapes.shape[1]
    if n_slabs is None:
        n_slabs = int(np.clip(round(mesh.n_nodes ** (1 / 3)), 8, 60))
    edges = np.linspace(z.min(), z.max(), n_slabs + 1)
    slab = np.clip(np.searchsorted(edges, z, side="right") - 1, 0, n_slabs - 1)
    u = shapes.reshape(mesh.n_nodes, 3, k)
    energy = np.zeros((k, 5))
    lateral = np.zeros((k, 2, 2))  # second moment of (tx, ty) for the bending plane
    for s in range(n_slabs):
        sel = np.flatnonzero(slab == s)
        if sel.size < 4:
            continue
        m = lumped[sel]
        ms = m.sum()
        c = (m @ mesh.nodes[sel]) / ms
        Rs = rigid_body_vectors(mesh.nodes[sel], c).reshape(sel.size, 3, 6)
        W = np.sqrt(m)[:, None, None]
        A = (Rs * W).reshape(-1, 6)
        b = (u[sel] * W).reshape(-1, k)
        coef, *_ = np.linalg.lstsq(A, b, rcond=None)  # (6, k): tx ty tz rx ry rz
        # energies of the fitted components with the slab's mass and inertia
        Gs = A.T @ A  # 6x6 mass/inertia matrix of the slab (about its centroid)

        energy[:, 0] += _energy(coef, Gs, [5])
        energy[:, 1] += _energy(coef, Gs, [0, 4])
        energy[:, 2] += _energy(coef, Gs, [1, 3])
        energy[:, 3] += _energy(coef, Gs, [2])
        lateral += ms * np.einsum("ik,jk->kij", coef[:2], coef[:2])
    norm = np.einsum("n,nik->k", lumped, u**2)
    explained = energy[:, :4].sum(axis=1)
    energy[:, 4] = np.maximum(norm - explained, 0.0)
    fractions = energy / np.maximum(energy.sum(axis=1, keepdims=True), 1e-300)

    types, planes = [], np.full(k, np.nan)
    for j in range(k):
        if rigid_fraction[j] >= 0.99:
            types.append("rigid-body")
            continue
        f = fractions[j]
        bending = f[1] + f[2]
        shares = {"torsion": f[0], "bending": bending, "axial": f[3], "local": f[4]}
        name = max(shares, key=shares.get)
        if shares[name] < 0.5:
            name = "local"
        types.append(name)
        if name == "bending":
            _w, v = np.linalg.eigh(lateral[j])
            d = v[:, -1]
            planes[j] = float(np.arctan2(d[1], d[0]) % np.pi)
    return {
        "mode_type": tuple(types),
        "energy_fractions": fractions,
        "bending_plane": planes,
        "rigid_fraction": rigid_fraction,
        "effective_mass": effective,
        "mass": float(total),
        "center_of_gravity": cg,
    }


# ---------------------------------------------------------------------- driver
def modal_analysis(
    mesh: Mesh,
    youngs_modulus: float,
    poisson_ratio: float,
    density: float,
    n_modes: int = 30,
    *,
    supports: Sequence[Support] = (),
    method: str = "auto",
    shift_frequency: float | None = None,
    matrices: tuple[sp.spmatrix, sp.spmatrix] | None = None,
    memory_limit: float | None = None,
    shifted=None,
) -> Modes:
    """Lowest `n_modes` modes of the crankshaft mesh, free-free or supported, classified.

    Parameters
    ----------
    mesh : Mesh
        Tet10 mesh [m].
    youngs_modulus, poisson_ratio, density : float
        E [Pa], ν [-], ρ [kg/m³].
    n_modes : int
        Number of modes computed (free-free: six of them are rigid-body modes).
    supports : sequence of Support
        Empty for free-free; journals on radial springs or fixed otherwise.
    method, shift_frequency
        Eigen-solver options (:func:`solve_modes`).
    matrices : (K, M), optional
        Pre-assembled matrices of `mesh` (skips assembly).
    memory_limit : float, optional
        Memory [bytes] for the factor in ``auto`` mode (:func:`solve_modes`).
    shifted : ShiftedStiffness, optional
        The factor of ``K + s M`` of `matrices` to use (free-free only; :func:`solve_modes`).

    Returns
    -------
    Modes
    """
    import time

    timings = {}
    t0 = time.perf_counter()
    if matrices is None:
        from cranktrain.flex.crankshaft_fe import fe_matrices

        K, M = fe_matrices(
            mesh, youngs_modulus, poisson_ratio, density, precision="single", what="the mesh"
        )
    else:
        K, M = matrices
    timings["assembly"] = time.perf_counter() - t0
    Ks, free = _apply_supports(mesh, K, supports)
    if shifted is not None and (supports or matrices is None):
        raise SolverError("a shared free-free factor needs the free-free matrices it factors")
    t0 = time.perf_counter()
    if free.size < mesh.n_dofs:
        Kf = Ks[free][:, free]
        Mf = M[free][:, free]
        vals, vf, used = solve_modes(
            Kf,
            Mf,
            n_modes,
            method=method,
            shift_frequency=shift_frequency,
            memory_limit=memory_limit,
        )
        vecs = np.zeros((mesh.n_dofs, n_modes))
        vecs[free] = vf
    else:
        vals, vecs, used = solve_modes(
            Ks,
            M,
            n_modes,
            method=method,
            shift_frequency=shift_frequency,
            memory_limit=memory_limit,
            shifted=shifted,
        )
    timings["solve"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    info = classify(mesh, M, vecs)
    timings["classify"] = time.perf_counter() - t0
    freqs = np.sqrt(np.abs(vals)) / (2.0 * np.pi)
    return Modes(
        frequencies=freqs,
        eigenvalues=vals,
        shapes=vecs,
        mode_type=info["mode_type"],
        energy_fractions=info["energy_fractions"],
        bending_plane=info["bending_plane"],
        effective_mass=info["effective_mass"],
        rigid_fraction=info["rigid_fraction"],
        mass=info["mass"],
        center_of_gravity=info["center_of_gravity"],
        supports=tuple(supports),
        solver=used,
        timings=timings,
    )


def modes_dataset(modes: Modes, mesh: Mesh | None = None, *, include_shapes: bool = True):
    """The modes as an :class:`xarray.Dataset` over ``mode`` (1-based), with the mesh summary
    as attrs; shapes as ``shape(mode, node, component)`` when `include_shapes`."""
    import xarray as xr

    k = modes.n_modes
    ds = xr.Dataset(
        {
            "frequency": (
                "mode",
                modes.frequencies,
                {"units": "Hz", "long_name": "natural frequency"},
            ),
            "eigenvalue": (
                "mode",
                modes.eigenvalues,
                {"units": "rad^2/s^2", "long_name": "omega squared"},
            ),
            "mode_type": (
                "mode",
                np.array(modes.mode_type, dtype=str),
                {"long_name": "mode type (rigid-body, torsion, bending, axial, local)"},
            ),
            "energy_fraction": (
                ("mode", "motion"),
                modes.energy_fractions,
                {"units": "1", "long_name": "share of modal kinetic energy by slab motion"},
            ),
            "bending_plane": (
                "mode",
                modes.bending_plane,
                {"units": "rad", "long_name": "bending direction from +x towards +y"},
            ),
            "effective_mass": (
                ("mode", "direction"),
                modes.effective_mass,
                {"units": "kg (x,y,z); kg m^2 (rx,ry,rz)", "long_name": "effective modal mass"},
            ),
            "rigid_fraction": (
                "mode",
                modes.rigid_fraction,
                {"units": "1", "long_name": "share of mode in rigid-body subspace"},
            ),
        },
        coords={
            "mode": ("mode", np.arange(1, k + 1), {"units": "1", "long_name": "mode number"}),
            "motion": list(MOTIONS),
            "direction": list(DIRECTIONS),
        },
        attrs={
            "title": "crankshaft modes",
            "boundary": "free-free"
            if not modes.supports
            else "; ".join(
                f"{s.node_set}:{s.kind}" + (f" {s.stiffness:g} N/m" if s.kind == "radial" else "")
                for s in modes.supports
            ),
            "solver": modes.solver,
            "mass": modes.mass,
            "mass_units": "kg",
            "center_of_gravity": list(map(float, modes.center_of_gravity)),
        },
    )
    if mesh is not None:
        ds.attrs.update(dict(mesh.summary().items()))
        if include_shapes:
            ds["shape"] = (
                ("mode", "node", "component"),
                modes.shapes.T.reshape(k, mesh.n_nodes, 3),
                {"units": "1/sqrt(kg)", "long_name": "mass-normalised mode shape"},
            )
            ds = ds.assign_coords(component=["x", "y", "z"])
    return ds


def modes_from_dataset(ds) -> Modes:
    """The :class:`Modes` of a Dataset written by :func:`modes_dataset` with shapes (the inverse,
    up to supports and timings, which the file does not keep)."""
    k = ds.sizes["mode"]
    return Modes(
        frequencies=ds["frequency"].values,
        eigenvalues=ds["eigenvalue"].values,
        shapes=ds["shape"].values.reshape(k, -1).T,
        mode_type=tuple(str(t) for t in ds["mode_type"].values),
        energy_fractions=ds["energy_fraction"].values,
        bending_plane=ds["bending_plane"].values,
        effective_mass=ds["effective_mass"].values,
        rigid_fraction=ds["rigid_fraction"].values,
        mass=float(ds.attrs["mass"]),
        center_of_gravity=np.asarray(ds.attrs["center_of_gravity"], dtype=float),
        solver=str(ds.attrs.get("solver", "")),
    )
