"""Reduced flexible connecting rod in the minimal-coordinate crank train (planar, chord frame).

Frame and coordinates
---------------------
The rod is any reduced body (:class:`~cranktrain.flex.reduction.body.ReducedBody`) with two
interface reference points, the big-end (BE) and small-end (SE) bore centres, whose eye axes
are parallel to the mesh ``z`` axis.  Its floating frame is the **chord frame**: origin at the
BE reference point, ``x`` towards the SE reference point, ``z`` along the eye axes.  Relative
to it the BE reference point does not move (``u = 0``, and no rotation about the chord), the SE
reference point moves only along the chord, and the eyes stay square to the rod plane (the
pins hold them), so the rod's coordinates are

``x = [u, rz_BE, rz_SE, eta_1 ... eta_m]``

with ``u`` the chord stretch (SE ``ux`` in chord axes, positive lengthening) [m], the in-plane
rotations of the two eyes relative to the chord [rad] (free: ideal revolute joints) and the
fixed-interface modes ``eta`` of the Craig-Bampton basis.  The rod's rigid motion is then
still the slider-crank kinematics of :mod:`.slider_crank`, with the chord length
``l = L + u`` instead of ``L``: with crankpin coordinates ``p_a, p_b`` along the cylinder axes,

.. math::
    w = \\delta - p_b,\\quad l \\sin\\psi = w,\\quad l\\cos\\psi = \\sigma\\sqrt{l^2 - w^2},
    \\quad s = p_a + l\\cos\\psi,\\quad \\varphi = \\varphi_a + \\psi,

``phi`` the chord's angle in block axes and ``phi_a`` the angle of the cylinder axis ``e_a``.

Equations
---------
A material point at chord coordinates ``rho = X + U x`` is at ``p + A(phi) rho``.  Newton-Euler
for the unconstrained coordinates ``(p, phi, x)`` of the rod, with ``a~ = p̈ - g`` and the rod's
floating-frame invariants (:mod:`.bodies`: ``T_r = Uᵀ M E``, ``G``, ``M_c``, ``f_c``,
``s = Uᵀ M S X``, ``J(x) = J_0 + 2 f_cᵀ x + xᵀ M_c x``, first moment ``c = c_0 + T_rᵀ x``):

.. math::
    R_p &= m\\,\\tilde a + A\\,[T_r^T \\ddot x + \\ddot\\varphi\\, S c - \\dot\\varphi^2 c
           + 2\\dot\\varphi\\, S T_r^T \\dot x],\\\\
    R_\\varphi &= (s + G x/2)^T \\ddot x + 2\\dot\\varphi (f_c + M_c x)^T \\dot x
           + \\ddot\\varphi\\, J(x) + (S c)^T A^T \\tilde a,\\\\
    R_x &= M_r \\ddot x + \\dot\\varphi\\, G \\dot x + \\ddot\\varphi (s + G x/2)
           - \\dot\\varphi^2 (f_c + M_c x) + T_r A^T \\tilde a + D_r \\dot x + K_r x,\\\\
    R_s &= m_p (\\ddot s - g_a) + F_{gas}.

The slider constraint makes ``phi`` and the piston position ``s`` functions of ``(p, u)``;
virtual power with the consistent virtual velocities (``δφ = φ_p·δp + φ_u δu``,
``δs = s_p·δp + s_u δu``, ``φ_p = -e_b / (l cos ψ)``, ``φ_u = -sin ψ / (l cos ψ)``,
``s_p = e_a + tan ψ e_b``, ``s_u = 1 / cos ψ``) eliminates them exactly:

* the rod's rows: ``R_x + e_u (φ_u R_φ + s_u R_s) = 0``;
* the force of the rod on the crankpin (the big-end interface reaction, block axes):
  ``F = -(R_p + φ_p R_φ + s_p R_s)``.

With ``x = 0`` and no elastic coordinates this is :func:`~.slider_crank.slider_state` (the rigid
rod); the tests check that limit.  The bore's side force and the ideal pins do no work.
Planar: the rod's out-of-plane deformation (bending about the chord, twist) is held, as the
rigid rod's axial (z) force and big-end moments are not modelled either.

Hand-written: a few dozen vectorised lines on the reduction's invariants; no library offers
this elimination, and exudyn (the test-only peer) is what it is checked against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cranktrain.dynamics.multibody.slider_crank import SliderCrank
from cranktrain.errors import SolverError


@dataclass(frozen=True, eq=False)
class FlexibleRod:
    """A reduced connecting rod in its chord frame (see the module docstring).

    Attributes
    ----------
    length : float
        L, undeformed chord (BE to SE reference point) [m].
    mass : float
        m [kg].
    first_moment : (2,)
        c_0 = ∫ rho X dV in chord axes (x, y) [kg m].
    spin_inertia : float
        J_0, polar moment of inertia about the BE reference point (z) [kg m²].
    mass_matrix, stiffness, damping : (n, n)
        M_r, K_r, D_r in the rod coordinates.
    gyroscopic, centrifugal : (n, n)
        G = 2 Uᵀ M S U, M_c = Uᵀ M P U.
    centrifugal_load, spin_momentum : (n,)
        f_c = Uᵀ M P X, s = Uᵀ M S X [kg m].
    translation : (n, 2)
        Uᵀ M E (x, y) [kg].
    coordinate_names : tuple of str
    coordinate_scale : (n,)
        Largest node displacement per unit coordinate [m per unit] (finite-difference steps).
    basis : (n_reduced, n)
        Reduced-body coordinates per rod coordinate (recovery: ``q_body = basis @ x``).
    frame : (3, 3)
        Rows: chord axes in mesh coordinates.
    origin : (3,)
        BE reference point in mesh coordinates [m].
    """

    length: float
    mass: float
    first_moment: np.ndarray
    spin_inertia: float
    mass_matrix: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gyroscopic: np.ndarray
    centrifugal: np.ndarray
    centrifugal_load: np.ndarray
    spin_momentum: np.ndarray
    translation: np.ndarray
    coordinate_names: tuple
    coordinate_scale: np.ndarray
    basis: np.ndarray
    frame: np.ndarray
    origin: np.ndarray

    @property
    def n(self) -> int:
        return self.mass_matrix.shape[0]

    @property
    def centre_of_gravity(self) -> float:
        """Distance of the undeformed rod's CG from the big end along the chord [m]."""
        return float(self.first_moment[0] / self.mass)

    @property
    def inertia_about_cg(self) -> float:
        """Polar moment of inertia about the CG (z) [kg m²]."""
        c = self.first_moment / self.mass
        return float(self.spin_inertia - self.mass * (c @ c))

    def stiffened(self, factor: float) -> FlexibleRod:
        """The same rod with its stiffness scaled by `factor` (limit tests)."""
        import dataclasses

        return dataclasses.replace(self, stiffness=self.stiffness * factor)

    def with_damping(self, damping: np.ndarray) -> FlexibleRod:
        import dataclasses

        return dataclasses.replace(self, damping=np.asarray(damping, dtype=float))

    def rigid_slider(self, piston_mass: float, area: float, **kwargs) -> SliderCrank:
        """The rigid slider with this rod's length, mass, CG and inertia (for comparisons)."""
        return SliderCrank(
            rod_length=self.length,
            rod_mass=self.mass,
            rod_cg=self.centre_of_gravity,
            rod_inertia=self.inertia_about_cg,
            piston_mass=piston_mass,
            area=area,
            **kwargs,
        )


def _rotate_invariants(inv, Q: np.ndarray, b: np.ndarray):
    """Invariants about the point b, in the axes whose rows are Q (mesh coordinates)."""
    m = float(inv.mass)
    mc = np.asarray(inv.first_moment, dtype=float)
    S = np.asarray(inv.modal_translation, dtype=float)  # (3, n)
    R = np.asarray(inv.modal_rotation, dtype=float) - np.cross(b, S.T).T
    bS = b @ S
    # J1_k about b: ∫ 2 (x-b)·φ I - (x-b) φᵀ - φ (x-b)ᵀ
    J1 = np.asarray(inv.inertia_first_order, dtype=float) - (
        2 * bS[:, None, None] * np.eye(3)
        - b[None, :, None] * S.T[:, None, :]
        - S.T[:, :, None] * b[None, None, :]
    )
    J = np.asarray(inv.inertia, dtype=float)
    J = J - (2 * (b @ mc) * np.eye(3) - np.outer(b, mc) - np.outer(mc, b))
    J = J + m * ((b @ b) * np.eye(3) - np.outer(b, b))
    P = np.asarray(inv.modal_product, dtype=float)  # (3, 3, n, n)
    return {
        "mass": m,
        "first_moment": Q @ (mc - m * b),
        "inertia": Q @ J @ Q.T,
        "translation": Q @ S,
        "rotation": Q @ R,
        "first_order": np.einsum("ia,kab,jb->kij", Q, J1, Q),
        "product": np.einsum("ia,jb,abkl->ijkl", Q, Q, P),
    }


def rod_from_reduced(
    reduced, big_end: str = "big_end", small_end: str = "small_end", axis=(0.0, 0.0, 1.0)
) -> FlexibleRod:
    """A :class:`FlexibleRod` from a reduced body with reference points `big_end`, `small_end`.

    Parameters
    ----------
    reduced : ReducedBody
        Craig-Bampton (or Craig-Chang) body of the rod, e.g. from a ``.rbody.h5`` file.
    big_end, small_end : str
        Names of the eye-bore interfaces.
    axis : 3 floats
        Direction of the eye axes (the crank axis) in mesh coordinates.

    Raises
    ------
    SolverError
        Missing interfaces, eyes not perpendicular to `axis`, or interface DOFs that the
        reduced coordinates do not control.
    """
    names = [itf.name for itf in reduced.interfaces]
    for nm in (big_end, small_end):
        if nm not in names:
            raise SolverError(
                f"rod reduced body has no interface {nm!r}; it has {', '.join(names)}"
            )
    kb, ks = names.index(big_end), names.index(small_end)
    xb = np.asarray(reduced.interfaces[kb].reference, dtype=float)
    xs = np.asarray(reduced.interfaces[ks].reference, dtype=float)
    e3 = np.asarray(axis, dtype=float)
    e3 = e3 / np.linalg.norm(e3)
    d = xs - xb
    L = float(np.linalg.norm(d))
    if L <= 0 or abs(d @ e3) > 1e-6 * L:
        raise SolverError(
            f"rod: {small_end} - {big_end} ({d} m) must be a non-zero vector perpendicular to the eye axis {e3}"
        )
    e1 = d / L
    Q = np.array([e1, np.cross(e3, e1), e3])
    B = np.asarray(reduced.interface_map, dtype=float)
    n_red = B.shape[1]
    Bb = B[6 * kb : 6 * kb + 6]
    Bs = B[6 * ks : 6 * ks + 6]
    # interface DOFs in chord axes
    rows = {
        "be_u": Q @ Bb[:3],
        "be_r": Q @ Bb[3:],
        "se_u": Q @ Bs[:3],
        "se_r": Q @ Bs[3:],
    }
    kept = [rows["se_u"][0], rows["be_r"][2], rows["se_r"][2]]
    held = [*rows["be_u"], *rows["be_r"][:2], *rows["se_u"][1:], *rows["se_r"][:2]]
    A = np.vstack(kept + held)  # (12, n_red)
    if np.linalg.matrix_rank(A) < 12:
        raise SolverError("rod: the reduced coordinates do not control the 12 eye DOFs")
    Ainv = np.linalg.pinv(A)
    V_phys = Ainv[:, :3]
    # internal coordinates: an orthonormal basis of the null space of A
    vt = np.linalg.svd(A)[2]
    null = vt[12:].T
    # for Craig-Bampton coordinates (the interface DOFs are coordinates), the null space is
    # spanned by the fixed-interface modes; express it in them when possible
    cb_modes = [j for j in range(n_red) if np.all(np.abs(B[:, j]) < 1e-12)]
    if len(cb_modes) == n_red - 12:
        null = np.eye(n_red)[:, cb_modes]
    V = np.hstack([V_phys, null])
    inv = _rotate_invariants(reduced.invariants, Q, xb)
    P = inv["product"]
    Pv = np.einsum("ijkl,ka,lb->ijab", P, V, V)
    G = 2.0 * (Pv[1, 0] - Pv[0, 1])
    Mc = Pv[0, 0] + Pv[1, 1]
    shapes = np.asarray(reduced.displacement_modes, dtype=float) @ V
    scale = np.max(np.abs(shapes), axis=0)
    mode_names = [f"mode_{j + 1}" for j in range(null.shape[1])]
    D = reduced.damping if reduced.damping is not None else np.zeros((n_red, n_red))
    return FlexibleRod(
        length=L,
        mass=inv["mass"],
        first_moment=inv["first_moment"][:2].copy(),
        spin_inertia=float(inv["inertia"][2, 2]),
        mass_matrix=_sym(V.T @ np.asarray(reduced.mass, dtype=float) @ V),
        stiffness=_sym(V.T @ np.asarray(reduced.stiffness, dtype=float) @ V),
        damping=_sym(V.T @ np.asarray(D, dtype=float) @ V),
        gyroscopic=0.5 * (G - G.T),
        centrifugal=_sym(Mc),
        centrifugal_load=0.5 * np.einsum("kij,ka->aij", inv["first_order"], V)[:, 2, 2],
        spin_momentum=inv["rotation"][2] @ V,
        translation=(inv["translation"][:2] @ V).T.copy(),
        coordinate_names=("stretch", f"{big_end}_rz", f"{small_end}_rz", *mode_names),
        coordinate_scale=np.maximum(scale, 1e-12),
        basis=V,
        frame=Q,
        origin=xb,
    )


def _sym(a: np.ndarray) -> np.ndarray:
    return 0.5 * (a + a.T)


@dataclass(frozen=True)
class RodState:
    """Flexible rod and piston for arrays of crankpin and rod states.

    force : (..., 2) force of the rod on the crankpin, block axes [N];
    rows : (..., n) residual of the rod's equations (zero on a solution);
    piston_position, piston_velocity, piston_acceleration : (...) s along e_a [m, m/s, m/s²];
    rod_angle : (...) chord angle phi in block axes [rad];
    rod_angular_velocity, rod_angular_acceleration : (...) [rad/s, rad/s²].
    """

    force: np.ndarray
    rows: np.ndarray
    piston_position: np.ndarray
    piston_velocity: np.ndarray
    piston_acceleration: np.ndarray
    rod_angle: np.ndarray
    rod_angular_velocity: np.ndarray
    rod_angular_acceleration: np.ndarray


def rod_state(
    rod: FlexibleRod,
    slider: SliderCrank,
    position,
    velocity,
    acceleration,
    x,
    xd,
    xdd,
    gas_force=0.0,
    gravity: float = 0.0,
) -> RodState:
    """Exact big-end force and rod rows (see the module docstring).

    Parameters
    ----------
    rod : FlexibleRod
    slider : SliderCrank
        Cylinder axes, pin offset, linkage sign and piston mass (its rod fields are unused).
    position, velocity, acceleration : (..., 2)
        Crankpin centre in block axes [m], [m/s], [m/s²].
    x, xd, xdd : (..., n)
        Rod coordinates and their time derivatives.
    gas_force : array or float
        [N], positive pushing the piston along -e_a.
    gravity : float
        g [m/s²] along block -y.
    """
    E = slider.axes
    ea, eb = E[0], E[1]
    p = np.asarray(position, dtype=float)
    v = np.asarray(velocity, dtype=float)
    a = np.asarray(acceleration, dtype=float)
    x, xd, xdd = (np.asarray(y, dtype=float) for y in (x, xd, xdd))
    sg = slider.linkage_sign
    pa, pb = p @ ea, p @ eb
    va, vb = v @ ea, v @ eb
    aa, ab = a @ ea, a @ eb
    ell = rod.length + x[..., 0]
    ld, ldd = xd[..., 0], xdd[..., 0]
    w = slider.pin_offset - pb
    wd, wdd = -vb, -ab
    lc = sg * np.sqrt(ell * ell - w * w)  # l cos psi
    sn, cs = w / ell, lc / ell
    psd = (wd - ld * sn) / lc
    psdd = (wdd - ldd * sn - 2 * ld * cs * psd + w * psd * psd) / lc
    s = pa + lc
    sd = va + ld * cs - w * psd
    sdd = aa + ldd * cs - 2 * ld * sn * psd - lc * psd * psd - w * psdd
    phi = math.atan2(ea[1], ea[0]) + np.arctan2(w, lc)
    c, si = np.cos(phi), np.sin(phi)
    g = np.array([0.0, -gravity])
    at = a - g
    # A^T at (chord axes)
    al = np.stack([c * at[..., 0] + si * at[..., 1], -si * at[..., 0] + c * at[..., 1]], -1)
    Tr = rod.translation  # (n, 2)
    cm = rod.first_moment + x @ Tr  # (..., 2)
    Sc = np.stack([-cm[..., 1], cm[..., 0]], -1)
    Trd = xd @ Tr
    STrd = np.stack([-Trd[..., 1], Trd[..., 0]], -1)
    phd, phdd = psd, psdd
    body = xdd @ Tr + phdd[..., None] * Sc - (phd * phd)[..., None] * cm + 2 * phd[..., None] * STrd
    Rp = rod.mass * at + np.stack(
        [c * body[..., 0] - si * body[..., 1], si * body[..., 0] + c * body[..., 1]], -1
    )
    sm = rod.spin_momentum + 0.5 * x @ rod.gyroscopic.T
    fcx = rod.centrifugal_load + x @ rod.centrifugal  # symmetric M_c
    Jx = (
        rod.spin_inertia
        + 2 * x @ rod.centrifugal_load
        + np.einsum("...i,...i->...", x, x @ rod.centrifugal)
    )
    Rphi = (
        np.einsum("...i,...i->...", sm, xdd)
        + 2 * phd * np.einsum("...i,...i->...", fcx, xd)
        + phdd * Jx
        + np.einsum("...i,...i->...", Sc, al)
    )
    Rx = (
        xdd @ rod.mass_matrix.T
        + phd[..., None] * (xd @ rod.gyroscopic.T)
        + phdd[..., None] * sm
        - (phd * phd)[..., None] * fcx
        + al @ Tr.T
        + xd @ rod.damping.T
        + x @ rod.stiffness.T
    )
    g_a = g @ ea
    Rs = slider.piston_mass * (sdd - g_a) + np.asarray(gas_force, dtype=float)
    tn = sn / cs
    phi_p = -eb / lc[..., None]
    s_p = ea + tn[..., None] * eb
    phi_u = -sn / lc
    s_u = 1.0 / cs
    force = -(Rp + phi_p * Rphi[..., None] + s_p * Rs[..., None])
    rows = Rx.copy()
    rows[..., 0] += phi_u * Rphi + s_u * Rs
    return RodState(
        force=force,
        rows=rows,
        piston_position=s,
        piston_velocity=sd,
        piston_acceleration=sdd,
        rod_angle=phi,
        rod_angular_velocity=phd,
        rod_angular_acceleration=phdd,
    )


def rod_energy(
    rod: FlexibleRod, slider: SliderCrank, state: RodState, velocity, x, xd, gravity=0.0
):
    """Kinetic, strain and gravitational energy of the rod and piston [J] (energy checks)."""
    v = np.asarray(velocity, dtype=float)
    phd = state.rod_angular_velocity
    c, si = np.cos(state.rod_angle), np.sin(state.rod_angle)
    cm = rod.first_moment + x @ rod.translation
    Sc = np.stack([-cm[..., 1], cm[..., 0]], -1)
    loc = xd @ rod.translation + phd[..., None] * Sc
    vb = np.stack([c * loc[..., 0] - si * loc[..., 1], si * loc[..., 0] + c * loc[..., 1]], -1)
    sm = rod.spin_momentum + 0.5 * x @ rod.gyroscopic.T
    Jx = (
        rod.spin_inertia
        + 2 * x @ rod.centrifugal_load
        + np.einsum("...i,...i->...", x, x @ rod.centrifugal)
    )
    T = 0.5 * rod.mass * np.einsum("...i,...i->...", v, v) + np.einsum("...i,...i->...", v, vb)
    T += 0.5 * np.einsum("...i,...i->...", xd, xd @ rod.mass_matrix.T)
    T += phd * np.einsum("...i,...i->...", xd, sm) + 0.5 * phd * phd * Jx
    T += 0.5 * slider.piston_mass * state.piston_velocity**2
    V = 0.5 * np.einsum("...i,...i->...", x, x @ rod.stiffness.T)
    if gravity:
        raise SolverError("rod energy with gravity is not implemented")
    return T + V


def check_rod_slider(rod: FlexibleRod, slider: SliderCrank, name: str) -> None:
    """The engine file's rod length must be the reduced rod's chord (else the kinematics,
    and the firing phasing, would silently differ)."""
    if abs(rod.length - slider.rod_length) > 1e-3 * slider.rod_length:
        raise SolverError(
            f"{name}: flexible rod chord {rod.length * 1e3:.3f} mm differs from the engine rod length "
            f"{slider.rod_length * 1e3:.3f} mm"
        )


def reduce_rod_mesh(
    mesh,
    youngs_modulus: float,
    poisson_ratio: float,
    density: float,
    n_modes: int = 6,
    kind: str = "rigid",
    damping_ratio: float | None = None,
    big_end: str = "big_end",
    small_end: str = "small_end",
    references: dict | None = None,
    weights: dict | None = None,
):
    """Craig-Bampton reduction of a rod mesh with node sets `big_end` and `small_end`
    (the bore surfaces): spiders of `kind` ("rigid" or "average") at the bore centres,
    `n_modes` fixed-interface modes.

    `references` maps a set name to its reference point [m] (default: the centroid of the
    set's nodes, which is the bore centre for a uniformly meshed full bore); `weights` maps
    a set name to the node weights of an averaging spider (default 1 each).

    Returns the :class:`~cranktrain.flex.reduction.body.ReducedBody`; build the multibody
    rod with :func:`rod_from_reduced`.
    """
    from cranktrain.flex.crankshaft_fe import fe_matrices
    from cranktrain.flex.reduction.body import reduce_body
    from cranktrain.flex.reduction.craig_bampton import ModalDamping
    from cranktrain.flex.reduction.interfaces import Interface

    for nm in (big_end, small_end):
        if nm not in mesh.node_sets:
            raise SolverError(f"rod mesh has no node set {nm!r} (the {nm.replace('_', '-')} bore)")
    K, M = fe_matrices(mesh, youngs_modulus, poisson_ratio, density, what="the rod mesh")
    itfs = [
        Interface(
            nm,
            mesh.node_sets[nm],
            kind=kind,
            reference=None if nm not in (references or {}) else np.asarray(references[nm], float),
            weights=(weights or {}).get(nm),
        )
        for nm in (big_end, small_end)
    ]
    return reduce_body(
        mesh.nodes,
        mesh.cells,
        K,
        M,
        itfs,
        youngs_modulus,
        poisson_ratio,
        density,
        n_modes=n_modes,
        damping=ModalDamping(ratio=damping_ratio) if damping_ratio else None,
        node_sets=dict(mesh.node_sets),
    )
