"""The flexible crank train at prescribed constant speed: residual, linearisation, outputs.

Formulation (why minimal coordinates)
-------------------------------------
Unknowns are the reduced crankshaft coordinates ``q`` of a :class:`FlexibleBody` in the
crank-fixed frame turning at ``theta = omega t`` (see :mod:`.bodies`).  Rods and pistons are
rigid and, once the crankpin centre is known, have no freedom left (:mod:`.slider_crank`), so
they are eliminated *exactly* through their kinematics instead of being carried as bodies
with index-3 constraints: no constraint drift, no Lagrange multipliers, no index reduction, and
the coordinates are the same for the time-domain and the periodic solver.  Ideal supports
(rigid bearings, the drive at the flywheel) hold single reference-point DOFs of the
Craig-Bampton body, which are coordinates themselves; they are removed and their reactions
recovered from the equation rows of the removed DOFs.  The residual is

.. math::
    r(q, \\dot q, \\ddot q, t) = M_r \\ddot q + (D_r + \\omega G + C_b)\\dot q
      + (K_r - \\omega^2 M_c + K_b)\\,q - \\omega^2 f_c - f_g(t)
      - \\sum_{pins} B_p^T R(\\theta)^T F_p(p, \\dot p, \\ddot p, t) - f_{film} = 0,

with ``p = R(theta) (X_p + B_p q)`` the crankpin centre in block axes.  The prescribed speed
holds the flywheel reference point's twist ``rz`` at zero in the turning frame; the reaction
there is the torque the crank train delivers to the flywheel (with the opposite sign).

Free crank rotation (flywheel inertia and a load torque, :mod:`.drive`): the frame then turns
at the flywheel's angle ``theta(t)`` with speed ``omega(t)`` and acceleration ``alpha(t)``;
:meth:`CrankTrainModel.residual_at` evaluates the same rows with these as arrays.  Lagrange's
equations of the floating-frame kinetic energy add the Euler term
``alpha (s + G q / 2)`` (``s = U^T M S X``, :mod:`.bodies`) to the elastic rows, and every
pin, film and spring force uses the instantaneous speed and acceleration.

Flexible connecting rods (:mod:`.flexible_rod`): a :class:`Cylinder` with a ``rod``
(:class:`~.flexible_rod.FlexibleRod`, a reduced body in its chord frame) adds the rod's
coordinates after the crankshaft's, ``q = [q_crank, x_rod_1, ...]``.  The rod's rigid motion
stays the slider-crank kinematics (chord length ``L + u``), its rows are the floating-frame
equations with the slider constraint eliminated exactly, and the crankpin force is the
big-end interface reaction.  Rigid rods (``rod=None``, the default) are unchanged.

Not modelled: axial rod forces and big-end moments (planar rods).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from cranktrain.dynamics.multibody.bearings import OcvirkBearing, RigidSupport, SpringDamperBearing
from cranktrain.dynamics.multibody.bodies import FlexibleBody
from cranktrain.dynamics.multibody.flexible_rod import (
    FlexibleRod,
    check_rod_slider,
    rod_energy,
    rod_state,
)
from cranktrain.dynamics.multibody.slider_crank import SliderCrank, slider_energy, slider_state
from cranktrain.errors import SolverError

_S = np.array([[0.0, -1.0], [1.0, 0.0]])


@dataclass(frozen=True, eq=False)
class Cylinder:
    """A rod and piston on the crankpin reference point ``pin``; ``gas_force(theta)`` [N]
    (vectorised, positive pushing the piston down) for crank angle theta [rad].

    ``rod``: a reduced flexible rod (:class:`~.flexible_rod.FlexibleRod`); its chord must equal
    ``slider.rod_length`` and it replaces the slider's rigid-rod mass, CG and inertia (the
    slider still gives the cylinder axis, pin offset, linkage, piston mass and area).  None:
    the rigid rod of ``slider``.
    """

    slider: SliderCrank
    pin: str
    gas_force: Callable[[np.ndarray], np.ndarray] | None = None
    name: str = ""
    rod: FlexibleRod | None = None


@dataclass(frozen=True, eq=False)
class ModelMatrices:
    """The constant parts of a :class:`CrankTrainModel`'s equations at its speed ``omega``,
    over all its coordinates (the crankshaft's reduced coordinates, then each flexible rod's),
    in SI units; built once with the model.

    The residual of the model is ``M q̈ + C q̇ + K q - f`` plus the rods', pistons' and
    films' forces (:meth:`CrankTrainModel.residual`).

    Attributes
    ----------
    n : int
        Number of coordinates.
    rods : tuple
        Per cylinder, the coordinate indices of its flexible rod (None: rigid rod).
    fixed, free : int arrays
        Coordinates removed by rigid supports and the drive's twist, and the others.
    M, C, K : (n, n) arrays
        Mass, damping (structural + ``omega`` × gyroscopic + bearing) and stiffness (elastic −
        ``omega²`` × centrifugal softening + bearing) in the turning frame.
    f : (n,) array
        Centrifugal load ``omega²`` × the body's centrifugal load vector.
    Knorm : (n, n) array
        Elastic plus bearing stiffness without the speed terms (the scale of convergence
        tests).
    Kb, Kb0, Kbw : (n_body, n_body) arrays
        Bearing stiffness in the turning frame (``Kb0 + omega Kbw``), its static part and the
        coefficient of ``omega`` (damping turned by the frame).
    Cb : (n_body, n_body) array
        Bearing damping.
    springs, film : tuples of (bearing, B)
        Spring-damper and film bearings with the (2, n) rows ``B`` picking their reference
        point's ``ux, uy``.
    pins : tuple of (B, X)
        Per cylinder, the (2, n) rows of its crankpin's ``ux, uy`` and the pin's undeformed
        ``x, y`` position [m] in the crank frame.
    """

    n: int
    rods: tuple
    fixed: np.ndarray
    free: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    f: np.ndarray
    Knorm: np.ndarray
    Kb: np.ndarray
    Kb0: np.ndarray
    Kbw: np.ndarray
    Cb: np.ndarray
    springs: tuple
    film: tuple
    pins: tuple


@dataclass(frozen=True, eq=False)
class CrankTrainModel:
    """Crankshaft (reduced flexible body), rods, pistons and main bearings at constant speed.

    Parameters
    ----------
    body : FlexibleBody
    omega : float
        Crank speed [rad/s] (>= 0; 0 gives the static problem).
    cylinders : sequence of Cylinder
    bearings : sequence of RigidSupport | SpringDamperBearing | OcvirkBearing
    drive : str
        Reference point held at zero twist (prescribed speed), normally the flywheel flange.
    free_end : str, optional
        Reference point whose twist relative to the drive is reported (the nose).
    gravity : float
        g [m/s²] along block -y, 0 to ignore.
    """

    body: FlexibleBody
    omega: float
    cylinders: Sequence[Cylinder]
    bearings: Sequence
    drive: str
    free_end: str | None = None
    gravity: float = 0.0
    matrices: ModelMatrices = field(init=False, repr=False)

    def __post_init__(self) -> None:
        b = self.body
        n = b.n
        rods, n_total = [], n
        for cyl in self.cylinders:
            if cyl.rod is None:
                rods.append(None)
                continue
            check_rod_slider(cyl.rod, cyl.slider, cyl.name or cyl.pin)
            rods.append(np.arange(n_total, n_total + cyl.rod.n))
            n_total += cyl.rod.n

        def pad(a):
            """Crankshaft vectors, rows (k, n) or square (n, n) matrices to all coordinates."""
            a = np.asarray(a, dtype=float)
            if a.ndim == 2 and a.shape == (n, n):
                out = np.zeros((n_total, n_total))
                out[:n, :n] = a
                return out
            out = np.zeros((*a.shape[:-1], n_total))
            out[..., :n] = a
            return out

        fixed = []
        kb = np.zeros((n, n))
        kbw = np.zeros((n, n))  # coefficient of omega in the bearing stiffness
        cb = np.zeros((n, n))
        springs, films = [], []
        for br in self.bearings:
            bx, by, bz = (b.dof(br.reference, c) for c in ("ux", "uy", "uz"))
            if isinstance(br, RigidSupport):
                comps = ("ux", "uy", "uz") if br.axial else ("ux", "uy")
                for c in comps:
                    k = b.dof_index(br.reference, c)
                    if k is None:
                        raise SolverError(
                            f"rigid support at {br.reference}.{c} needs a physical coordinate"
                        )
                    fixed.append(k)
            elif isinstance(br, SpringDamperBearing):
                kb += br.radial_stiffness * (np.outer(bx, bx) + np.outer(by, by))
                kb += br.axial_stiffness * np.outer(bz, bz)
                cb += br.radial_damping * (np.outer(bx, bx) + np.outer(by, by))
                cb += br.axial_damping * np.outer(bz, bz)
                kbw += br.radial_damping * (np.outer(by, bx) - np.outer(bx, by))
                springs.append((br, pad(np.stack([bx, by]))))
            elif isinstance(br, OcvirkBearing):
                kb += br.axial_stiffness * np.outer(bz, bz)
                films.append((br, pad(np.stack([bx, by]))))
            else:
                raise SolverError(f"unknown bearing type {type(br).__name__}")
        k = b.dof_index(self.drive, "rz")
        if k is None:
            raise SolverError(f"drive {self.drive}.rz needs a physical coordinate")
        fixed.append(k)
        fixed = np.unique(fixed)
        w = self.omega
        knorm = pad(b.stiffness + kb)
        for cyl, idx in zip(self.cylinders, rods, strict=True):
            if idx is not None:
                knorm[np.ix_(idx, idx)] = cyl.rod.stiffness
        matrices = ModelMatrices(
            n=n_total,
            rods=tuple(rods),
            Knorm=knorm,
            fixed=fixed,
            free=np.setdiff1d(np.arange(n_total), fixed),
            M=pad(b.mass),
            C=pad(b.damping + w * b.gyroscopic + cb),
            K=pad(b.stiffness - w * w * b.centrifugal + kb + w * kbw),
            Kb=kb + w * kbw,
            Kb0=kb,
            Kbw=kbw,
            Cb=cb,
            springs=tuple(springs),
            film=tuple(films),
            f=pad(w * w * b.centrifugal_load),
            pins=tuple(
                (
                    pad(np.stack([b.dof(c.pin, "ux"), b.dof(c.pin, "uy")])),
                    b.reference_positions[b.reference(c.pin), :2].copy(),
                )
                for c in self.cylinders
            ),
        )
        object.__setattr__(self, "matrices", matrices)  # frozen: set once, here

    # ------------------------------------------------------------------ basics
    @property
    def n(self) -> int:
        """Number of coordinates: the crankshaft's, then each flexible rod's."""
        return self.matrices.n

    @property
    def has_flexible_rods(self) -> bool:
        return any(c.rod is not None for c in self.cylinders)

    def rod_coordinates(self, k: int) -> np.ndarray | None:
        """Indices of cylinder k's flexible-rod coordinates in the full vector (None: rigid)."""
        return self.matrices.rods[k]

    @property
    def free(self) -> np.ndarray:
        """Indices of the unknown coordinates."""
        return self.matrices.free

    @property
    def fixed(self) -> np.ndarray:
        return self.matrices.fixed

    @property
    def period(self) -> float:
        """Time of one crank revolution [s] (inf at zero speed)."""
        return np.inf if self.omega == 0 else 2 * np.pi / self.omega

    def theta(self, t: np.ndarray) -> np.ndarray:
        return self.omega * np.asarray(t, dtype=float)

    def expand(self, q_free: np.ndarray) -> np.ndarray:
        """Full coordinate array (..., n) from free ones (..., n_free), zeros at held DOFs."""
        q_free = np.asarray(q_free, dtype=float)
        out = np.zeros((*q_free.shape[:-1], self.n))
        out[..., self.free] = q_free
        return out

    @staticmethod
    def rotation(theta: np.ndarray) -> np.ndarray:
        """Rotation matrices (N, 2, 2) from the crank frame to block axes at crank angles
        `theta` [rad]."""
        c, s = np.cos(theta), np.sin(theta)
        return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (N, 2, 2)

    def pin_kinematics(self, k: int, R, q, qd, qdd, omega=None, alpha=None):
        """Crankpin centre, velocity and acceleration in block axes, (N, 2) each; ``omega``
        and ``alpha`` (N,) for a varying speed (default: the model's constant speed)."""
        B, X = self.matrices.pins[k]
        w = self.omega if omega is None else np.asarray(omega, dtype=float)[:, None]
        u, ud, udd = q @ B.T, qd @ B.T, qdd @ B.T
        pr = X + u
        p = np.einsum("tij,tj->ti", R, pr)
        v = np.einsum("tij,tj->ti", R, ud + w * pr @ _S.T)
        arel = udd + 2 * w * ud @ _S.T - w * w * pr
        if alpha is not None:
            arel = arel + np.asarray(alpha, dtype=float)[:, None] * pr @ _S.T
        a = np.einsum("tij,tj->ti", R, arel)
        return p, v, a

    def cylinder_state(self, k: int, p, v, a, q, qd, qdd, gas, gravity: float = 0.0):
        """Rod and piston state of cylinder k for crankpin (p, v, a) in block axes (N, 2):
        :class:`~.slider_crank.SliderState` (rigid rod) or :class:`~.flexible_rod.RodState`
        (its ``rows`` are the rod's equations at the coordinates ``rod_coordinates(k)``)."""
        cyl = self.cylinders[k]
        if cyl.rod is None:
            return slider_state(cyl.slider, p, v, a, gas, gravity)
        i = self.matrices.rods[k]
        return rod_state(
            cyl.rod, cyl.slider, p, v, a, q[..., i], qd[..., i], qdd[..., i], gas, gravity
        )

    def gas(self, cyl: Cylinder, theta: np.ndarray) -> np.ndarray:
        """Gas force [N] of `cyl` at crank angles `theta` [rad] (zeros without one)."""
        if cyl.gas_force is None:
            return np.zeros_like(theta)
        return np.asarray(cyl.gas_force(theta), dtype=float) * np.ones_like(theta)

    def _gravity_load(self, R) -> np.ndarray:
        if not self.gravity:
            return 0.0
        g_block = np.array([0.0, -self.gravity])
        g_body = np.einsum("tji,j->ti", R, g_block)  # R^T g
        g3 = np.concatenate([g_body, np.zeros((len(R), 1))], axis=1)
        out = np.zeros((len(R), self.n))
        out[:, : self.body.n] = g3 @ self.body.translation.T
        return out

    def _film(self, R, q, qd, omega=None, torque: bool = False):
        """Generalized film forces (N, n); with ``torque`` also their moment about the crank
        axis on the crankshaft (N,) [N m].  ``omega`` (N,) for a varying speed."""
        out = 0.0
        tau = 0.0
        w = self.omega if omega is None else np.asarray(omega, dtype=float)
        wc = w if omega is None else w[:, None]
        for br, B in self.matrices.film:
            u, ud = q @ B.T, qd @ B.T
            e = np.einsum("tij,tj->ti", R, u)
            v = np.einsum("tij,tj->ti", R, ud + wc * u @ _S.T)
            fb = br.force(e, v, w)
            out = out + np.einsum("tji,tj->ti", R, fb) @ B
            if torque:
                tau = tau + e[:, 0] * fb[:, 1] - e[:, 1] * fb[:, 0]
        return (out, tau) if torque else out

    # ------------------------------------------------------------------ residual
    def residual(self, t, q, qd, qdd) -> np.ndarray:
        """Full residual rows (N, n) for full coordinate arrays (N, n) at times t (N,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
        c = self.matrices
        theta = self.theta(t)
        R = self.rotation(theta)
        r = qdd @ c.M.T + qd @ c.C.T + q @ c.K.T - c.f
        r = r - self._gravity_load(R)
        for k, cyl in enumerate(self.cylinders):
            p, v, a = self.pin_kinematics(k, R, q, qd, qdd)
            st = self.cylinder_state(k, p, v, a, q, qd, qdd, self.gas(cyl, theta), self.gravity)
            f_rot = np.einsum("tji,tj->ti", R, st.force)
            r = r - f_rot @ c.pins[k][0]
            if cyl.rod is not None:
                r[:, c.rods[k]] += st.rows
        if c.film:
            r = r - self._film(R, q, qd)
        return r

    def residual_at(self, theta, omega, alpha, q, qd, qdd):
        """Rows at a varying speed: the full residual (N, n) and the external torque about
        the crank axis on the crankshaft (N,) [N m] (rods, spring and film bearings).

        Parameters
        ----------
        theta, omega, alpha : (N,) arrays
            Angle [rad] of the turning frame (the flywheel's), its speed [rad/s] and
            acceleration [rad/s²].
        q, qd, qdd : (N, n) arrays
            Full coordinates and their derivatives relative to the turning frame.
        """
        theta, omega, alpha = (
            np.atleast_1d(np.asarray(a, dtype=float)) for a in (theta, omega, alpha)
        )
        q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
        c, b = self.matrices, self.body
        if self.gravity and b.first_moment is None:
            raise SolverError(
                "gravity with a free crank rotation needs the body's first moment of mass"
            )
        w, al = omega[:, None], alpha[:, None]
        R = self.rotation(theta)
        nb = b.n
        qb, qdb, qddb = q[:, :nb], qd[:, :nb], qdd[:, :nb]
        rb = qddb @ b.mass.T + qdb @ (b.damping + c.Cb).T + w * (qdb @ b.gyroscopic.T)
        rb = rb + qb @ (b.stiffness + c.Kb0).T + w * (qb @ c.Kbw.T)
        rb = rb - w * w * (qb @ b.centrifugal.T + b.centrifugal_load)
        rb = rb + al * (b.spin_momentum + 0.5 * qb @ b.gyroscopic.T)
        r = np.zeros((len(theta), self.n))
        r[:, :nb] = rb
        tau = np.zeros(len(theta))
        if self.gravity:
            r = r - self._gravity_load(R)
            # weight moment on the crankshaft about the axis, (x F_y - y F_x) summed over its
            # mass: -g (R (m c + Eᵀ M U q))_x with gravity along block -y
            moment = b.first_moment[None, :2] + qb @ b.translation[:, :2]
            tau -= self.gravity * np.einsum("tj,tj->t", R[:, 0, :], moment)
        for k, cyl in enumerate(self.cylinders):
            p, v, a = self.pin_kinematics(k, R, q, qd, qdd, omega, alpha)
            gas = self.gas(cyl, theta)
            st = self.cylinder_state(k, p, v, a, q, qd, qdd, gas, self.gravity)
            F = st.force
            r = r - np.einsum("tji,tj->ti", R, F) @ c.pins[k][0]
            if cyl.rod is not None:
                r[:, c.rods[k]] += st.rows
            tau += p[:, 0] * F[:, 1] - p[:, 1] * F[:, 0]
        for br, B in c.springs:
            u, ud = q @ B.T, qd @ B.T
            fs = -br.radial_damping * (ud + w * u @ _S.T) - br.radial_stiffness * u
            tau += u[:, 0] * fs[:, 1] - u[:, 1] * fs[:, 0]
        if c.film:
            ff, tf = self._film(R, q, qd, omega, torque=True)
            r = r - ff
            tau += tf
        return r, tau

    def linear_parts(self, t, q, qd, qdd, step: float = 1e-7):
        """Structured tangent: constant (M, C, K) and, per crankpin, ``(B, dM, dC, dK)`` with
        (N, 2, 2) blocks so that ``dr/dq̈ = M + Σ Bᵀ dM B`` etc. (film bearings excluded).

        The slider mass is exact; the slider's position and velocity derivatives are central
        differences (relative step `step` of the crank radius scale), accurate to ~1e-8
        relative, which Newton and the Krylov solver tolerate.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
        c = self.matrices
        theta = self.theta(t)
        R = self.rotation(theta)
        RT = np.swapaxes(R, 1, 2)
        RS = R @ _S
        w = self.omega
        parts = []
        for k, cyl in enumerate(self.cylinders):
            B, X = c.pins[k]
            gas = self.gas(cyl, theta)
            if cyl.rod is not None:
                parts.append(self._rod_parts(k, R, q, qd, qdd, gas, step))
                continue
            p, v, a = self.pin_kinematics(k, R, q, qd, qdd)
            hp = step * max(np.linalg.norm(X), 1e-3)
            hv = hp * max(w, 1.0)
            # one vectorised call: unperturbed, then ±p_x, ±p_y, ±v_x, ±v_y
            dP = np.zeros((9, 1, 2))
            dV = np.zeros((9, 1, 2))
            dP[1, 0, 0], dP[2, 0, 0], dP[3, 0, 1], dP[4, 0, 1] = hp, -hp, hp, -hp
            dV[5, 0, 0], dV[6, 0, 0], dV[7, 0, 1], dV[8, 0, 1] = hv, -hv, hv, -hv
            st = slider_state(cyl.slider, p + dP, v + dV, a + 0 * dP, gas, self.gravity)
            Ja = -st.mass[0]
            fo = st.force
            Jp = np.stack([(fo[1] - fo[2]) / (2 * hp), (fo[3] - fo[4]) / (2 * hp)], axis=-1)
            Jv = np.stack([(fo[5] - fo[6]) / (2 * hv), (fo[7] - fo[8]) / (2 * hv)], axis=-1)
            dK = -(RT @ (Jp @ R + w * Jv @ RS - w * w * Ja @ R))
            dC = -(RT @ (Jv @ R + 2 * w * Ja @ RS))
            dM = -(RT @ Ja @ R)
            parts.append((B, dM, dC, dK))
        return (c.M, c.C, c.K), parts

    def _rod_parts(self, k, R, q, qd, qdd, gas, step):
        """``(B, dM, dC, dK)`` of a flexible-rod cylinder: local coordinates ``z`` = crankpin
        displacement (turning frame, 2) then the rod's; central differences of the local
        contribution in one vectorised call (exact in the accelerations, where it is affine)."""
        c = self.matrices
        cyl = self.cylinders[k]
        rod = cyl.rod
        Bp, X = c.pins[k]
        idx = c.rods[k]
        sel = np.zeros((idx.size, self.n))
        sel[np.arange(idx.size), idx] = 1.0
        B = np.vstack([Bp, sel])
        m = B.shape[0]
        w = self.omega
        z, zd, zdd = q @ B.T, qd @ B.T, qdd @ B.T
        h = np.empty(m)
        h[:2] = step * max(np.linalg.norm(X), 1e-3)
        h[2:] = step * rod.length / rod.coordinate_scale
        hv = h * max(w, 1.0)
        ha = hv * max(w, 1.0)
        P = 1 + 6 * m
        Z, ZD, ZDD = (np.broadcast_to(y, (P, *y.shape)).copy() for y in (z, zd, zdd))
        for j in range(m):
            Z[1 + 2 * j, :, j] += h[j]
            Z[2 + 2 * j, :, j] -= h[j]
            ZD[1 + 2 * m + 2 * j, :, j] += hv[j]
            ZD[2 + 2 * m + 2 * j, :, j] -= hv[j]
            ZDD[1 + 4 * m + 2 * j, :, j] += ha[j]
            ZDD[2 + 4 * m + 2 * j, :, j] -= ha[j]
        pr = X + Z[..., :2]
        p = np.einsum("tij,ptj->pti", R, pr)
        v = np.einsum("tij,ptj->pti", R, ZD[..., :2] + w * pr @ _S.T)
        arel = ZDD[..., :2] + 2 * w * ZD[..., :2] @ _S.T - w * w * pr
        a = np.einsum("tij,ptj->pti", R, arel)
        st = rod_state(
            rod, cyl.slider, p, v, a, Z[..., 2:], ZD[..., 2:], ZDD[..., 2:], gas, self.gravity
        )
        g = np.concatenate([-np.einsum("tji,ptj->pti", R, st.force), st.rows], axis=-1)

        def diff(first, hs):
            cols = [(g[first + 2 * j] - g[first + 1 + 2 * j]) / (2 * hs[j]) for j in range(m)]
            return np.stack(cols, axis=-1)  # (N, m rows, m cols)

        return B, diff(1 + 4 * m, ha), diff(1 + 2 * m, hv), diff(1, h)

    def linearisation(self, t, q, qd, qdd, step: float = 1e-7):
        """Dense tangent matrices of the full residual: dr/dq̈, dr/dq̇, dr/dq, each (N, n, n)
        (see :meth:`linear_parts`; film-bearing derivatives by central differences)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
        c = self.matrices
        N, n = len(t), self.n
        w = self.omega
        (M0, C0, K0), parts = self.linear_parts(t, q, qd, qdd, step)
        Me = np.broadcast_to(M0, (N, n, n)).copy()
        Ce = np.broadcast_to(C0, (N, n, n)).copy()
        Ke = np.broadcast_to(K0, (N, n, n)).copy()
        for B, dM, dC, dK in parts:
            BT = B.T
            Me += BT @ (dM @ B)
            Ce += BT @ (dC @ B)
            Ke += BT @ (dK @ B)
        if c.film:
            R = self.rotation(self.theta(t))
            h = step * 1e-3
            hv = h * max(w, 1.0)
            cols = np.flatnonzero(np.any(np.vstack([B for _, B in c.film]) != 0, axis=0))
            for i in cols:
                dq = np.zeros(n)
                dq[i] = h
                Ke[:, :, i] -= (self._film(R, q + dq, qd) - self._film(R, q - dq, qd)) / (2 * h)
                dq[i] = hv
                Ce[:, :, i] -= (self._film(R, q, qd + dq) - self._film(R, q, qd - dq)) / (2 * hv)
        return Me, Ce, Ke

    # ------------------------------------------------------------------ static
    def quasi_static(self, t, iterations: int = 8, tol: float = 1e-11) -> np.ndarray:
        """Quasi-static free coordinates (N, n_free): the elastic equilibrium at each instant
        with velocities and accelerations of the *rigid* motion only (q̇ = q̈ = 0)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        f = self.free
        q = np.zeros((len(t), self.n))
        z = np.zeros_like(q)
        for _ in range(iterations):
            r = self.residual(t, q, z, z)[:, f]
            _, _, Ke = self.linearisation(t, q, z, z)
            dq = -np.linalg.solve(Ke[:, f][:, :, f], r[..., None])[..., 0]
            q[:, f] += dq
            if np.max(np.abs(dq)) <= tol * max(np.max(np.abs(q)), 1e-30):
                break
        return q[:, f]

    # ------------------------------------------------------------------ energy
    def energy(self, t, q, qd) -> np.ndarray:
        r"""Energy function of the model [J]: the crankshaft's Jacobi integral in the turning
        frame plus the block-frame kinetic (and weight) energy of rods and pistons,

        .. math:: E^* = \tfrac12 \dot q^T M_r \dot q + \tfrac12 q^T (K_r + K_b - \omega^2 M_c) q
                  - \omega^2 f_c^T q + \sum T_{slider},

        which obeys ``dE*/dt = -omega * tau_rods + P_gas - P_damping`` exactly for the model's
        equations (:meth:`rod_torque`).  (``E* = E - omega L_z`` with the block-frame energy E
        and the crankshaft's angular momentum L_z; the linear floating-frame model balances
        this function exactly, not E itself, whose balance misses the second-order moments
        ``F × u`` of the loads on the deflected shaft.)
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        q, qd = np.atleast_2d(q), np.atleast_2d(qd)
        b, w = self.body, self.omega
        qb, qdb = q[:, : b.n], qd[:, : b.n]
        e = 0.5 * np.einsum("ti,ij,tj->t", qdb, b.mass, qdb)
        e += 0.5 * np.einsum(
            "ti,ij,tj->t", qb, b.stiffness + self.matrices.Kb - w * w * b.centrifugal, qb
        )
        e -= w * w * qb @ b.centrifugal_load
        R = self.rotation(self.theta(t))
        z = np.zeros_like(q)
        for k, cyl in enumerate(self.cylinders):
            p, v, a = self.pin_kinematics(k, R, q, qd, z)
            st = self.cylinder_state(k, p, v, a, q, qd, z, 0.0, self.gravity)
            if cyl.rod is None:
                e += slider_energy(cyl.slider, st, p, v, self.gravity)
            else:
                i = self.matrices.rods[k]
                e += rod_energy(cyl.rod, cyl.slider, st, v, q[:, i], qd[:, i], self.gravity)
        return e

    def rod_torque(self, t, q, qd, qdd) -> np.ndarray:
        """Torque of the rods' forces about the crank axis [N m], sum of (p × F)_z."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
        theta = self.theta(t)
        R = self.rotation(theta)
        tau = np.zeros(len(t))
        for k, cyl in enumerate(self.cylinders):
            p, v, a = self.pin_kinematics(k, R, q, qd, qdd)
            gas = self.gas(cyl, theta)
            F = self.cylinder_state(k, p, v, a, q, qd, qdd, gas, self.gravity).force
            tau += p[:, 0] * F[:, 1] - p[:, 1] * F[:, 0]
        return tau
