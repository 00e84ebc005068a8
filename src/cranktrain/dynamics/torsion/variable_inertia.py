"""Angle-dependent reciprocating inertia: forced response of the linearised periodic system.

A throw carrying a piston group and rod has the kinetic energy
:math:`\\tfrac12 J(\\theta)\\dot\\theta^2` with :math:`J(\\theta) = J_0 + m_{rec}(ds/d\\theta)^2`
(two-mass rod: the small-end share reciprocates, the big-end share rotates).  Lagrange's
equation of the throw is :math:`J\\ddot\\theta + \\tfrac12 J'(\\theta)\\dot\\theta^2 = T`.
Linearising about the steady rotation :math:`\\theta = \\Omega t + \\varphi` gives

.. math::

    \\underbrace{\\tfrac12 \\Omega^2 J'(\\Omega t)}_{\\text{inertia torque (excitation)}}
    + \\frac{d}{dt}\\bigl(J(\\Omega t)\\,\\dot\\varphi\\bigr)
    + \\tfrac12\\Omega^2 J''(\\Omega t)\\,\\varphi = T - T_{shaft}(\\varphi).

The first term is the reciprocating inertia torque at constant speed (orders 1, 2, 3, ... of
the crank speed); the rigid crank-train torque that excites the torsional model already holds it
exactly.  The mean part :math:`\\bar J` of the second term is the constant inertia share of the
usual lumped model (:func:`.model.reciprocating_inertia`).  What the mean model drops is the
*parametric* part: with :math:`J - \\bar J = \\sum_{p\\ne0} G_p e^{ip\\Omega t}` and
:math:`\\varphi = \\sum_q X_q e^{iq\\Omega t}`, the two periodic terms couple the response orders
r and q = r − p:

.. math::

    Z(r\\Omega) X_r - \\tfrac12 \\Omega^2 \\sum_{q \\ne r} (r^2 + q^2)\\, G_{r-q}\\, X_q = F_r ,

a Hill (harmonic balance) system, linear in X and solved directly for all orders at once per
speed.  It gives the *secondary resonances* (a natural frequency met by an order shifted by a
harmonic of J) and the shift of the primary ones that the mean-inertia model misses (Ker Wilson,
*Practical Solution of Torsional Vibration Problems*, Chapman & Hall, on variable inertia;
Pasricha & Carnegie, J. Sound Vib., 1976; Hestermann & Stone, Proc. IMechE Part C, 1995, a
review of secondary inertia effects in the torsional vibration of reciprocating engines).

Assumptions (stated in ``docs/theory.md``): small vibration about the constant mean speed;
the static twist (order 0) and its parametric coupling are dropped, and so is the dependence of
the gas torque on the vibratory angle; the rod is its two-mass equivalent.

Hand-written: the Hill matrix is a few lines on top of the model's dynamic stiffness; no
torsion library models variable inertia.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from cranktrain.dynamics.torsion.model import TorsionModel

_CHUNK_ENTRIES = 4_000_000  # complex entries per batched solve (64 MB)

__all__ = [
    "engine_inertia_fluctuation",
    "inertia_fluctuation",
    "variable_inertia_response",
]


def inertia_fluctuation(inertia, crank_angle, orders, *, period: float = 2 * np.pi) -> np.ndarray:
    """Two-sided Fourier coefficients G_p of a sampled inertia J(θ) (its mean excluded).

    Parameters
    ----------
    inertia : array (N,)
        J(θ) [kg m²] sampled uniformly over one period of θ.
    crank_angle : array (N,)
        The angles θ [rad] of the samples.
    orders : array (P,)
        Positive orders p (multiples of 2π/period) wanted.
    period : float
        Period of J in crank angle [rad] (2π for a slider-crank).

    Returns
    -------
    complex array (P,): :math:`J(\\theta) = \\bar J + \\sum_p (G_p e^{ip\\theta} + \\bar G_p e^{-ip\\theta})`.
    """
    from cranktrain.dynamics.torsion.excitation import order_harmonics

    return 0.5 * order_harmonics(inertia, crank_angle, orders, cycle=period)


def engine_inertia_fluctuation(
    engine,
    nodes: Mapping[int, int],
    *,
    max_order: int = 12,
    samples: int = 1440,
    rtol: float = 1e-4,
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Fluctuating reciprocating inertia of every piston of an engine, per model inertia.

    Parameters
    ----------
    engine : cranktrain.spec.Engine
    nodes : mapping cylinder index (0-based) -> index of the model inertia carrying it
    max_order : int
        Highest harmonic p of J(θ) kept.
    samples : int
        Crank-angle samples per revolution for the harmonic analysis.
    rtol : float
        Harmonics above the last one larger than `rtol` × the largest are dropped (they decay
        like λ^p; fewer harmonics make a narrower Hill band).

    Returns
    -------
    dict node -> (orders p (P,), G_p (P,) complex), phased on the common crank angle θ
    (θ = 0: throw 1 at top); each piston contributes
    :math:`m_{rec}\\,(ds/d\\theta)^2` at its local angle θ − ψ − γ (throw and axis angles).
    """
    from cranktrain.core.forces import unit_motion

    p = np.arange(1, max_order + 1, dtype=float)
    theta = 2 * np.pi * np.arange(samples) / samples
    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for c, cyl in enumerate(engine.cylinders):
        node = nodes[c]
        for pst in cyl.pistons:
            phi = theta - pst.throw_angle - pst.axis_angle
            v = unit_motion(pst, phi).velocity  # ds/dθ [m/rad]
            g = inertia_fluctuation(pst.reciprocating_mass * v**2, theta, p)
            if node in out:
                out[node] = (p, out[node][1] + g)
            else:
                out[node] = (p, g)
    for node, (pp, g) in out.items():
        big = np.abs(g) > rtol * np.max(np.abs(g))
        last = int(np.nonzero(big)[0][-1]) + 1 if np.any(big) else 1
        out[node] = (pp[:last], g[:last])
    return out


def variable_inertia_response(
    model: TorsionModel,
    speed,
    orders,
    excitation,
    fluctuation: Mapping[int, tuple[np.ndarray, np.ndarray]],
    *,
    extra_orders: int | None = None,
) -> np.ndarray:
    """Steady-state response with angle-dependent inertias (linearised, Hill system).

    Parameters
    ----------
    model : TorsionModel
        Holds the *mean* inertias (as for :func:`.forced.forced_response`).
    speed : array (S,)
        Crank speeds Ω [rad/s].
    orders : array (O,)
        Engine orders q > 0 of the excitation (and of the returned response), multiples of a
        common step (0.5 for a four-stroke).
    excitation : complex array (O, n) or (S, O, n)
        Torque amplitudes F [N m], ``Re{F e^{iqΩt}}`` (the rigid crank-train torque, which holds
        the inertia torque ½Ω²J′ already).
    fluctuation : mapping inertia index -> (p (P,), G_p (P,) complex)
        Two-sided coefficients of the inertia fluctuation J − J̄ of each inertia
        (:func:`inertia_fluctuation`, :func:`engine_inertia_fluctuation`); p multiples of the
        order step.
    extra_orders : int, optional
        Harmonics retained above the highest requested order, in order steps (default: the
        highest p, i.e. one coupling step).

    Returns
    -------
    complex array (S, O, n): X [rad], with the same convention as :func:`.forced.forced_response`
    (with an empty `fluctuation` the two agree).
    """
    speed = np.atleast_1d(np.asarray(speed, float))
    orders = np.atleast_1d(np.asarray(orders, float))
    n = model.n_dof
    f = np.broadcast_to(np.asarray(excitation, complex), (speed.size, orders.size, n))
    if np.any(orders <= 0):
        raise ValueError("orders must be positive")
    step = _common_step(
        np.concatenate([orders, *[np.asarray(p, float) for p, _ in fluctuation.values()]])
    )
    k_req = np.rint(orders / step).astype(int)
    p_max = max((int(np.rint(np.max(p) / step)) for p, _ in fluctuation.values()), default=0)
    k_max = int(k_req.max()) + (p_max if extra_orders is None else int(extra_orders))
    # coupling steps (in order steps) split the harmonics into independent classes
    steps = [int(np.rint(pp / step)) for p, _ in fluctuation.values() for pp in np.atleast_1d(p)]
    g = math.gcd(*steps) if steps else 2 * k_max + 1
    ks_all = np.concatenate([-np.arange(k_max, 0, -1), np.arange(1, k_max + 1)])
    out = np.zeros((speed.size, orders.size, n), complex)
    # a class and its negative are solved together (the response at −k is the conjugate one)
    for cls in range(g // 2 + 1):
        in_class = (np.mod(ks_all, g) == cls) | (np.mod(ks_all, g) == (-cls) % g)
        ks = ks_all[in_class]
        wanted = [i for i, k in enumerate(k_req) if k % g in (cls, (-cls) % g)]
        if not wanted or ks.size == 0:
            continue
        x = _solve_class(model, speed, ks * step, orders, k_req, wanted, f, fluctuation, step)
        out[:, wanted] = x
    return out


def _common_step(values: np.ndarray) -> float:
    """Largest step s with every value an integer multiple of s (values > 0, s ≥ 1/1000)."""
    v = np.asarray(values, float)
    for den in range(1, 1001):
        if np.all(np.abs(v * den - np.rint(v * den)) < 1e-9 * den):
            return 1.0 / den * math.gcd(*np.rint(v * den).astype(int).tolist())
    raise ValueError("orders and inertia harmonics have no common step")


def _solve_class(model, speed, h_orders, orders, k_req, wanted, f, fluctuation, step):
    r"""Hill system of one class of coupled harmonics h_orders (both signs) at every speed.

    :math:`(D + \Omega^2 P^T C P) X = F` with D the block-diagonal dynamic stiffness (one
    (n, n) block per harmonic) and C the coupling of the m inertias with a fluctuating part
    (P selects them), solved by the Woodbury identity: batched (n, n) solves of D for all
    (speed, harmonic) pairs, then one (m·h, m·h) system per speed for the coupled angles
    :math:`Y = PX`: :math:`(I + \Omega^2 P D^{-1} P^T C) Y = P D^{-1} F`.
    """
    n, nh = model.n_dof, h_orders.size
    nodes = sorted(fluctuation)
    m = len(nodes)
    # coupling among the fluctuating inertias: C[(r,a),(q,a)] = -(r² + q²)/2 G_{a, r-q}
    coupling = np.zeros((nh, m, nh, m), complex)
    diff = h_orders[:, None] - h_orders[None, :]
    sq = 0.5 * (h_orders[:, None] ** 2 + h_orders[None, :] ** 2)
    for a, node in enumerate(nodes):
        p, gp = fluctuation[node]
        p = np.atleast_1d(np.asarray(p, float))
        gp = np.atleast_1d(np.asarray(gp, complex))
        for pp, gg in zip(p, gp, strict=True):
            pos = np.isclose(diff, pp, atol=1e-9 * step)
            neg = np.isclose(diff, -pp, atol=1e-9 * step)
            coupling[:, a, :, a] += -sq * (pos * gg + neg * np.conj(gg))
    coupling = coupling.reshape(nh * m, nh * m)
    pos_of = {round(h / step): j for j, h in enumerate(h_orders)}
    cols = [pos_of[int(k_req[i])] for i in wanted]
    neg_cols = [pos_of[-int(k_req[i])] for i in wanted]
    select = np.zeros((n, m))
    select[nodes, np.arange(m)] = 1.0
    out = np.empty((speed.size, len(wanted), n), complex)
    chunk = max(1, _CHUNK_ENTRIES // (nh * n * (n + m + 1) + (nh * m) ** 2))
    absolute = np.abs(h_orders)
    for start in range(0, speed.size, chunk):
        s = speed[start : start + chunk]
        ns = s.size
        # the response is real: the excitation at −q is the conjugate of that at q
        rhs = np.zeros((ns, nh, n, 1 + m), complex)
        forcing = rhs[..., 0]  # a view
        forcing[:, cols] = f[start : start + chunk][:, wanted]
        forcing[:, neg_cols] = np.conj(f[start : start + chunk][:, wanted])
        rhs[..., 1:] = select
        # Z at |ω|, conjugated for negative frequencies (hysteretic damping is odd in ω)
        z = model.dynamic_stiffness(s[:, None] * absolute[None, :])  # (S, nh, n, n)
        z = np.where((h_orders < 0)[None, :, None, None], np.conj(z), z)
        sol = np.linalg.solve(z, rhs)
        x = sol[..., 0]  # D⁻¹F, (S, nh, n)
        if m:
            g = sol[..., 1:]  # D⁻¹Pᵀ, (S, nh, n, m)
            gp = g[:, :, nodes, :]  # P D⁻¹ Pᵀ per harmonic, (S, nh, m, m)
            c4 = coupling.reshape(nh, m, nh * m)
            a = np.einsum("srab,rbq->sraq", gp, c4).reshape(ns, nh * m, nh * m)
            a = (s**2)[:, None, None] * a + np.eye(nh * m)
            y = np.linalg.solve(a, x[:, :, nodes].reshape(ns, nh * m, 1))[..., 0]
            t = (y @ coupling.T).reshape(ns, nh, m)  # C Y
            x = x - (s**2)[:, None, None] * np.einsum("srnb,srb->srn", g, t)
        out[start : start + chunk] = x[:, cols]
    return out
