"""Time integration of the flexible crank train: generalized-α, fixed step, minimal coordinates.

The unknowns are the free reduced coordinates of :class:`~.model.CrankTrainModel` (rods and
pistons are eliminated exactly, ideal supports remove coordinates), so the problem is an ODE
``r(q, q̇, q̈, t) = 0`` with a configuration- and time-dependent mass matrix, not a DAE.  It is
stiff (elastic modes far above the engine orders), so an implicit, second-order scheme with
controllable high-frequency dissipation is used: the generalized-α method
(:mod:`.generalized_alpha`, shared with the free-rotation solver :mod:`.drive`), the tangent
``M_e + γ' C_e + β' K_e`` from the model's linearisation.

Hand-written because no library integrates this residual (exudyn would, but it is a test-only
peer, and its own model of rods/pistons would not be the one we verify against).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from cranktrain.dynamics.multibody.bearings import OcvirkBearing, RigidSupport
from cranktrain.dynamics.multibody.generalized_alpha import integrate_steps, parameters
from cranktrain.dynamics.multibody.model import CrankTrainModel
from cranktrain.errors import SolverError


@dataclass(frozen=True)
class TimeResult:
    """Time history of the free coordinates expanded to all coordinates.

    t : (N,) [s]; q, qd, qdd : (N, n) full reduced coordinates and derivatives;
    periodicity : max change of q between the last two cycles relative to max |q|, or nan;
    newton_iterations : (N-1,) iterations per step.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    periodicity: float
    newton_iterations: np.ndarray
    steps_per_cycle: int


def _point_residual(model: CrankTrainModel, q: np.ndarray, qd: np.ndarray):
    """``(t, q, q̇, q̈) -> free rows of model.residual`` at one instant, for free coordinates.

    Performance only: the residual of a single instant costs a few hundred small NumPy calls
    in the vectorised :meth:`~.model.CrankTrainModel.residual` (its broadcasting pays off over
    many instants, not one), which dominated the step time.  This evaluates the same equations
    with three matrix products for the linear part, one stacked product for all crankpins and
    plain floats for the rods and pistons (:func:`~.slider_crank.slider_state` written out).
    It is used only where it reproduces ``model.residual`` (checked here at a perturbed state
    to 1e-10 of the row scale); anything it does not cover (film bearings, a model whose
    residual has other terms) falls back to the general evaluation.
    """
    f = model.free
    full = model.expand

    def general(t, q, qd, qdd):
        return model.residual([t], full(q), full(qd), full(qdd))[0, f]

    c = model.matrices
    if c.film or model.has_flexible_rods or type(model).residual is not CrankTrainModel.residual:
        return general
    w = float(model.omega)
    ix = np.ix_(f, f)
    M, C, K = c.M[ix], c.C[ix], c.K[ix]
    f0 = np.asarray(c.f, dtype=float)[f]
    g = float(model.gravity)
    trans = np.asarray(model.body.translation, dtype=float)[f]  # (n_free, 3)
    B = np.vstack([pin[0][:, f] for pin in c.pins]) if c.pins else np.zeros((0, f.size))
    BT = np.ascontiguousarray(B.T)
    pins = []
    for k, cyl in enumerate(model.cylinders):
        sl = cyl.slider
        E = sl.axes
        pins.append(
            (
                float(c.pins[k][1][0]),
                float(c.pins[k][1][1]),
                float(E[0, 0]),
                float(E[0, 1]),
                float(E[1, 0]),
                float(E[1, 1]),
                float(sl.rod_length),
                float(sl.rod_cg / sl.rod_length),
                float(sl.rod_mass),
                float(sl.rod_inertia),
                float(sl.piston_mass),
                float(sl.pin_offset),
                float(getattr(sl, "linkage_sign", 1.0)),
                cyl.gas_force,
            )
        )

    def fast(t, q, qd, qdd):
        th = w * t
        cs, sn = math.cos(th), math.sin(th)
        r = M @ qdd + C @ qd + K @ q - f0
        if g:
            r = r - trans @ np.array([-g * sn, -g * cs, 0.0])  # R^T (0, -g)
        if not pins:
            return r
        u, ud, udd = B @ q, B @ qd, B @ qdd
        forces = np.empty(2 * len(pins))
        for k, (X, Y, eax, eay, ebx, eby, L, kk, mr, Ir, mp, d, sg, gas) in enumerate(pins):
            px, py = X + u[2 * k], Y + u[2 * k + 1]  # turning frame
            vx, vy = ud[2 * k] - w * py, ud[2 * k + 1] + w * px
            ax = udd[2 * k] - 2 * w * ud[2 * k + 1] - w * w * px
            ay = udd[2 * k + 1] + 2 * w * ud[2 * k] - w * w * py
            # block frame: rotate by theta
            pbx, pby = cs * px - sn * py, sn * px + cs * py
            vbx, vby = cs * vx - sn * vy, sn * vx + cs * vy
            abx, aby = cs * ax - sn * ay, sn * ax + cs * ay
            pb = pbx * ebx + pby * eby
            aa, ab = abx * eax + aby * eay, abx * ebx + aby * eby
            vb = vbx * ebx + vby * eby
            wv = d - pb
            h = math.sqrt(L * L - wv * wv)
            tt = sg * wv / h
            hdd = tt * ab - sg * (L * L / h**3) * vb * vb
            sdd = aa + hdd
            bdd = ab / h - (wv / h**3) * vb * vb
            ga, gb = -g * eay, -g * eby
            fr_a = mr * (ga - (aa + kk * hdd))
            fr_b = mr * (gb - (1.0 - kk) * ab)
            qs = -float(gas(th)) + mp * ga - mp * sdd if gas is not None else mp * ga - mp * sdd
            Fa = fr_a + qs
            Fb = fr_a * kk * tt + fr_b * (1.0 - kk) - Ir * bdd / h + qs * tt
            Fx, Fy = Fa * eax + Fb * ebx, Fa * eay + Fb * eby
            forces[2 * k] = cs * Fx + sn * Fy  # R^T F, turning frame
            forces[2 * k + 1] = -sn * Fx + cs * Fy
        return r - BT @ forces

    rng = np.random.default_rng(0)
    t_chk = 0.37 * (model.period if np.isfinite(model.period) else 1.0)
    scale = max(np.max(np.abs(q)), 1e-6)
    args = [
        np.asarray(q, dtype=float) + scale * rng.standard_normal(f.size),
        np.asarray(qd, dtype=float) + w * scale * rng.standard_normal(f.size),
        w * w * scale * rng.standard_normal(f.size),
    ]
    try:
        ref, got = general(t_chk, *args), fast(t_chk, *args)
    except (ValueError, TypeError, IndexError, ZeroDivisionError):
        return general
    row_scale = np.abs(M) @ np.abs(args[2]) + np.abs(K) @ np.abs(args[0]) + np.abs(ref) + 1e-300
    if np.all(np.abs(got - ref) <= 1e-10 * np.max(row_scale)):
        return fast
    return general


def initial_state(model: CrankTrainModel, t0: float = 0.0, dt: float | None = None):
    """Rigid trajectory plus quasi-static deflection at ``t0``: free (q, q̇) with q̇ from a
    central difference of the quasi-static solution, so start-up transients stay small.
    With film bearings: :func:`film_start` (journals centred)."""
    if model.matrices.film:
        return film_start(model, t0, dt)
    if model.omega == 0:
        q = model.quasi_static([t0])[0]
        return q, np.zeros_like(q)
    h = dt if dt is not None else 1e-3 * model.period
    qs = model.quasi_static(np.array([t0 - h, t0, t0 + h]))
    return qs[1], (qs[2] - qs[0]) / (2 * h)


def film_start(
    model: CrankTrainModel, t0: float = 0.0, dt: float | None = None, max_eccentricity: float = 0.0
):
    """Initial free (q, q̇) for a model with film bearings: the quasi-static state of the
    same crank train with the film journals held (rigid supports), each film journal at
    rest in the block, placed on its support reaction's static short-bearing eccentricity
    (:meth:`OcvirkBearing.static_eccentricity`) scaled down to at most
    ``max_eccentricity`` (default 0: centred), with the shaft's quasi-static shape
    recomputed around the journals.

    The plain quasi-static state (q̇ = 0 in the turning frame) would make every journal
    whirl synchronously in its bearing, where the π-film carries almost nothing.  Centred
    journals pick their load up through the squeeze film within a few degrees; starting
    near the clearance makes the first Newton iterations fail at usual steps.
    """
    brs = tuple(
        RigidSupport(b.reference, axial=b.axial_stiffness > 0)
        if isinstance(b, OcvirkBearing)
        else b
        for b in model.bearings
    )
    held = dataclasses.replace(model, bearings=brs)
    b = model.body
    if model.omega == 0:
        q = held.expand(held.quasi_static([t0]))[0, model.free]
        return q, np.zeros_like(q)
    h = dt if dt is not None else 1e-3 * model.period
    ts = np.array([t0 - h, t0, t0 + h])
    qs = held.expand(held.quasi_static(ts))
    z = np.zeros(model.n)
    r = held.residual([t0], qs[1], z, z)[0]
    R0 = model.rotation(np.array([model.theta(t0)]))[0]
    films = []
    for br in model.bearings:
        if not isinstance(br, OcvirkBearing):
            continue
        kx, ky = (b.dof_index(br.reference, c) for c in ("ux", "uy"))
        if kx is None or ky is None:
            raise SolverError(f"film bearing at {br.reference} needs physical coordinates")
        load = -(R0 @ np.array([r[kx], r[ky]]))  # force of the journal on the bearing
        e = br.static_eccentricity(load, model.omega)
        eps = np.hypot(*e) / br.clearance
        if eps > max_eccentricity:  # near the clearance the film is too stiff to start
            e *= max_eccentricity / eps
        films.append((kx, ky, e))
    hf = held.free
    for i, t in enumerate(ts):
        R = model.rotation(np.array([model.theta(t)]))[0]
        for kx, ky, e in films:
            qs[i, kx], qs[i, ky] = R.T @ e  # at rest in the block
        for _ in range(2):  # the shaft's quasi-static shape with the journals displaced
            rr = held.residual([t], qs[i], z, z)[0, hf]
            _, _, Ke = held.linearisation([t], qs[i], z, z)
            qs[i, hf] -= np.linalg.solve(Ke[0][np.ix_(hf, hf)], rr)
    return qs[1, model.free], (qs[2, model.free] - qs[0, model.free]) / (2 * h)


def integrate(
    model: CrankTrainModel,
    cycles: float,
    steps_per_cycle: int,
    cycle_angle: float = 4 * np.pi,
    rho_inf: float = 0.9,
    q0: np.ndarray | None = None,
    qd0: np.ndarray | None = None,
    t0: float = 0.0,
    newton_tol: float = 1e-9,
    max_iterations: int = 25,
    tangent_interval: int = 1,
    quiet: bool = True,
) -> TimeResult:
    """Integrate ``cycles`` working cycles of ``cycle_angle`` [rad] with a fixed step.

    Parameters
    ----------
    model : CrankTrainModel
        Constant-speed model (omega > 0).
    cycles, steps_per_cycle : float, int
        Duration in cycles and steps per cycle.
    rho_inf : float
        Spectral radius at infinity of the generalized-α scheme.
    q0, qd0 : (n_free,) arrays, optional
        Initial free coordinates and velocities; default :func:`initial_state`.
    newton_tol : float
        Convergence of the Newton correction relative to max(|q̈|, omega² |q|).
    tangent_interval : int
        Re-evaluate the iteration matrix every this many steps (modified Newton; the
        converged solution does not depend on it).

    Returns
    -------
    TimeResult
    """
    if model.omega <= 0:
        raise SolverError("time integration needs a positive speed")
    T = cycle_angle / model.omega
    h = T / steps_per_cycle
    n_steps = round(cycles * steps_per_cycle)
    parameters(rho_inf)  # a bad rho_inf is refused before the initial state is computed
    f = model.free
    if q0 is None or qd0 is None:
        q_init, qd_init = initial_state(model, t0, h)
        q0 = q_init if q0 is None else q0
        qd0 = qd_init if qd0 is None else qd0
    q = np.asarray(q0, dtype=float).copy()
    qd = np.asarray(qd0, dtype=float).copy()
    full = model.expand

    def tangent(t, q, qd, qdd):
        Me, Ce, Ke = model.linearisation([t], full(q), full(qd), full(qdd))
        return Me[0][np.ix_(f, f)], Ce[0][np.ix_(f, f)], Ke[0][np.ix_(f, f)]

    res = _point_residual(model, q, qd)

    Me, _, _ = tangent(t0, q, qd, np.zeros_like(q))
    qdd = np.linalg.solve(Me, -res(t0, q, qd, np.zeros_like(q)))
    ts = t0 + h * np.arange(n_steps + 1)

    def converged(d, q1, qd1, qdd1):
        scale = max(np.max(np.abs(qdd1)), model.omega**2 * np.max(np.abs(q1)), 1e-300)
        return np.max(np.abs(d)) <= newton_tol * scale

    Q, QD, QDD, iters = integrate_steps(
        res,
        tangent,
        converged,
        q,
        qd,
        qdd,
        ts,
        h,
        rho_inf=rho_inf,
        max_iterations=max_iterations,
        refresh=lambda i, _: i % tangent_interval == 0,
        name="generalized-alpha",
        quiet=quiet,
    )
    periodicity = np.nan
    if n_steps >= 2 * steps_per_cycle:
        last = Q[-steps_per_cycle - 1 :]
        prev = Q[-2 * steps_per_cycle - 1 : -steps_per_cycle]
        periodicity = float(np.max(np.abs(last - prev)) / max(np.max(np.abs(last)), 1e-300))
    return TimeResult(
        t=ts,
        q=full(Q),
        qd=full(QD),
        qdd=full(QDD),
        periodicity=periodicity,
        newton_iterations=iters,
        steps_per_cycle=steps_per_cycle,
    )
