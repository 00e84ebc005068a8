"""Order harmonics of the cylinder torques and their phasing by firing angle.

Convention: a torque is :math:`T(\\theta) = \\Re \\sum_q T_q e^{i q \\theta}` with θ the crank
angle [rad] of throw 1 from top (:mod:`cranktrain.spec.engine`) and q the engine order (revolutions⁻¹; multiples of
0.5 in a four-stroke).  The order-0 coefficient is the mean torque.  A cylinder firing φ_c
later than cylinder 1 has :math:`T_c(\\theta) = T_1(\\theta - \\varphi_c)`, hence
:math:`T_{c,q} = T_{1,q}\\,e^{-i q \\varphi_c}`.

The harmonic analysis is a direct DFT at the requested orders (an (N, orders) matrix product)
rather than an FFT: it works for any number of samples per cycle, needs no bin bookkeeping,
and is exact for a band-limited periodic signal.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = [
    "engine_cylinder_harmonics",
    "major_orders",
    "node_excitation",
    "order_harmonics",
    "phase_by_firing",
    "phase_vector_sum",
]


def _orders_of_cycle(orders: np.ndarray, cycle: float) -> None:
    per_cycle = orders * cycle / (2 * np.pi)
    if np.any(np.abs(per_cycle - np.round(per_cycle)) > 1e-9):
        raise ValueError(
            f"orders must be multiples of {2 * np.pi / cycle:g} for a cycle of {np.degrees(cycle):g}° "
            "(a periodic signal has no other harmonics)"
        )


def order_harmonics(torque, crank_angle, orders, *, cycle: float = 4 * np.pi) -> np.ndarray:
    """Complex order coefficients :math:`T_q` of torques sampled uniformly over one cycle.

    Parameters
    ----------
    torque : array (..., N)
        Torque over one cycle [N m] (e.g. dims (cylinder, crank_angle)).  A last sample
        duplicating the first (θ_N = θ_0 + cycle) is dropped.
    crank_angle : array (N,)
        Uniformly spaced crank angles [rad] of the samples.
    orders : array (orders,)
        Engine orders ≥ 0 wanted; multiples of 2π/cycle.
    cycle : float
        Length of one cycle [rad]: 4π (720°) four-stroke, 2π two-stroke.

    Returns
    -------
    complex array (..., orders)

    Examples
    --------
    >>> th = np.radians(np.arange(0, 720, 1.0))
    >>> t = 10 + 3 * np.cos(1.5 * th - 0.2)
    >>> c = order_harmonics(t, th, [0, 1.5])
    >>> np.allclose(c, [10, 3 * np.exp(-0.2j)])
    True
    """
    torque = np.asarray(torque, float)
    theta = np.asarray(crank_angle, float)
    orders = np.atleast_1d(np.asarray(orders, float))
    if theta.ndim != 1 or theta.size != torque.shape[-1]:
        raise ValueError("crank_angle must be 1-D with one angle per torque sample")
    if theta.size > 1 and np.isclose(theta[-1] - theta[0], cycle, rtol=0, atol=1e-9 * cycle):
        theta, torque = theta[:-1], torque[..., :-1]
    n = theta.size
    step = cycle / n
    if n < 2 or np.max(np.abs(np.diff(theta) - step)) > 1e-6 * step:
        raise ValueError(f"crank_angle must sample one cycle ({np.degrees(cycle):g}°) uniformly")
    if np.any(orders < 0):
        raise ValueError("orders must be non-negative")
    _orders_of_cycle(orders, cycle)
    if np.any(orders * step >= np.pi):
        raise ValueError(
            f"order {orders.max():g} is above the Nyquist order of {np.pi / step:g} for this sampling"
        )
    basis = np.exp(-1j * theta[:, None] * orders[None, :])  # (N, orders)
    coef = torque @ basis * (2.0 / n)
    coef[..., orders == 0] *= 0.5
    return coef


def engine_cylinder_harmonics(
    engine, speeds, orders, resolution: float = 1.0, *, misfire: int | None = None
) -> np.ndarray:
    """Order harmonics of every cylinder's rigid crank-train torque at many speeds.

    The torque is :math:`\\sum_j w_j(\\omega) G_{c,j}(\\theta) + \\omega^2 H_c(\\theta)`
    (:func:`cranktrain.core.rigid.cylinder_torque_terms`: gas torque of each pressure
    operating point, inertia torque at unit speed), and the harmonics are linear, so

    .. math:: T_{c,q}(\\omega) = \\sum_j w_j(\\omega)\\, G_{c,j,q} + \\omega^2 H_{c,q}

    with the pressure's speed weights :math:`w_j`
    (:func:`cranktrain.core.pressure.speed_weights`).  Equal to
    :func:`order_harmonics` of ``rigid_analysis(engine, speeds)["cylinder_torque"]`` to
    round-off, at the cost of one rigid speed per operating point and a (speed, point) by
    (point, cylinder × order) product, instead of the rigid analysis at every speed.

    Parameters
    ----------
    engine : Engine
        Push-rod pistons (as :func:`cranktrain.core.rigid.rigid_analysis`).
    speeds : array (speed,)
        Crank speeds [rad/s], positive.
    orders : array (order,)
        Engine orders, multiples of 2π / cycle angle, below the grid's Nyquist order.
    resolution : float
        Crank-angle step of the torque samples [deg].
    misfire : int, optional
        Cylinder number (``Cylinder.index``, 1-based) that misfires: its gas torque is that of
        the motored pressure (compression and expansion only,
        :func:`cranktrain.core.pressure.motored_source_pressure`); the others fire.

    Returns
    -------
    complex array (speed, cylinder, order) [N m]
    """
    from cranktrain.core.pressure import speed_weights
    from cranktrain.core.rigid import cylinder_torque_terms
    from cranktrain.errors import CranktrainError

    speeds = np.atleast_1d(np.asarray(speeds, float))
    if speeds.ndim != 1 or not speeds.size or not np.all(np.isfinite(speeds) & (speeds > 0)):
        raise CranktrainError("speeds: need one or more positive, finite crank speeds [rad/s]")
    motored = ()
    if misfire is not None:
        numbers = [c.index for c in engine.cylinders]
        if misfire not in numbers:
            raise CranktrainError(
                f"misfire: no cylinder {misfire} (cylinders are {', '.join(map(str, numbers))})"
            )
        motored = (misfire,)
    point_speeds, gas, inertia, theta_deg = cylinder_torque_terms(
        engine, resolution, motored=motored
    )
    theta = np.radians(theta_deg)
    cycle = engine.cycle_angle
    gas_h = order_harmonics(gas, theta, orders, cycle=cycle)  # (point, cylinder, order)
    inertia_h = order_harmonics(inertia, theta, orders, cycle=cycle)  # (cylinder, order)
    weights = speed_weights(point_speeds, speeds)  # (speed, point)
    return np.tensordot(weights, gas_h, axes=1) + speeds[:, None, None] ** 2 * inertia_h


def phase_by_firing(harmonics, orders, firing_angles) -> np.ndarray:
    """Coefficients of each cylinder from those of cylinder 1 (identical cylinders).

    Parameters
    ----------
    harmonics : complex array (..., orders)
        Order coefficients of cylinder 1's torque [N m].
    orders : array (orders,)
    firing_angles : array (cylinder,)
        Crank angle of each cylinder's firing TDC [rad] (``Cylinder.firing_angle``).

    Returns
    -------
    complex array (..., cylinder, orders): :math:`T_{c,q} = T_q e^{-i q \\varphi_c}`.
    """
    h = np.asarray(harmonics, complex)
    phase = np.exp(-1j * np.outer(np.asarray(firing_angles, float), np.asarray(orders, float)))
    return h[..., None, :] * phase


def node_excitation(
    cylinder_harmonics, n_dof: int, cylinder_nodes: Sequence[int] | Mapping[int, int]
) -> np.ndarray:
    """Place cylinder order coefficients on the model's inertias.

    Parameters
    ----------
    cylinder_harmonics : complex array (..., cylinder, orders)
    n_dof : int
        Number of inertias of the model.
    cylinder_nodes : sequence (cylinder,) of inertia indices, or mapping cylinder -> inertia
        Where each cylinder's torque acts (several cylinders may share one inertia).

    Returns
    -------
    complex array (..., orders, n_dof)
    """
    h = np.asarray(cylinder_harmonics, complex)
    if isinstance(cylinder_nodes, Mapping):
        pairs = sorted(cylinder_nodes.items())
        cyl = [c for c, _ in pairs]
        nodes = [n for _, n in pairs]
    else:
        nodes = list(cylinder_nodes)
        cyl = list(range(len(nodes)))
    if len(cyl) != h.shape[-2]:
        raise ValueError(f"{h.shape[-2]} cylinders of harmonics but {len(cyl)} excited inertias")
    out = np.zeros((*h.shape[:-2], h.shape[-1], n_dof), complex)
    for c, node in zip(cyl, nodes, strict=True):
        out[..., :, node] += h[..., c, :]
    return out


def phase_vector_sum(shape_at_cylinders, firing_angles, orders) -> np.ndarray:
    """Vector sum of each order's cylinder phase vectors weighted by a mode's amplitudes.

    .. math:: S_q = \\sum_c \\phi_c\\, e^{-i q \\varphi_c}

    |S_q| / Σ|φ_c| near 1 means all cylinders work together on that mode at that order
    (a dangerous order); near 0 they cancel.

    Parameters
    ----------
    shape_at_cylinders : array (..., cylinder)
        Mode shape amplitudes at the cylinders' inertias (one mode, or (modes, cylinder)).
    firing_angles : array (cylinder,) [rad]
    orders : array (orders,)

    Returns
    -------
    complex array (..., orders)
    """
    phi = np.asarray(shape_at_cylinders, float)
    phase = np.exp(-1j * np.outer(np.asarray(firing_angles, float), np.asarray(orders, float)))
    return phi @ phase


def major_orders(firing_angles, orders, tol: float = 1e-9) -> np.ndarray:
    """Boolean mask of the major orders: all cylinders' phase vectors coincide
    (|Σ_c e^{-iqφ_c}| = number of cylinders), e.g. multiples of 1.5 in an inline-3 four-stroke."""
    firing = np.asarray(firing_angles, float)
    s = np.abs(np.exp(-1j * np.outer(firing, np.asarray(orders, float))).sum(axis=0))
    return s >= firing.size * (1 - tol)
