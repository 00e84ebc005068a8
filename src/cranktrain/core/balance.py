"""Mass balance of a crank train: free (shaking) forces and moments on the block and their orders.

The free force on the block is the sum of the d'Alembert forces of every moving mass,
``F = -Σ m a`` (gas forces are internal: they push on the head and, through the piston, rod and
crankshaft, on the main bearings, and only their torque reaction leaves the block).  At constant
speed it scales with ``ω²``.  Pistons move along their bores; a rigid rod's centre of gravity
moves on ``(1 − k) r_C + k r_P`` (``k = c/L``), so the rod's free force is exactly that of its
two-mass equivalent; throws' unbalanced masses and counterweights rotate with the crank.  Free
moments about the block ``x`` and ``y`` axes (pitch and yaw) are taken about a reference point on
the crankshaft axis at ``reference_position`` (default: the middle of the cylinders); for an order
whose free force vanishes the moment does not depend on that choice.

Orders are harmonics of the crank angle: a function sampled over one working cycle
(4π for a four-stroke engine) has orders 0.5, 1, 1.5, ...; inertia forces of rigid parts only
have integer orders.  A planar force harmonic traces an ellipse; its amplitude here is the
semi-major axis, the largest magnitude it reaches.

Balance shafts (``[[balance_shaft]]`` of the engine file) turn in the block at ``n`` × crank
speed (``n`` = ±1, ±2; negative: counter-rotating); each eccentric mass of unbalance ``U = m e``
at phase ``β`` puts the centrifugal force ``U (n ω)²`` along ``(-sin(nθ − β), cos(nθ − β))`` on
the block through the shaft's bearings, a pure order ``|n|`` that rotates with the crank
(``n > 0``) or against it.  :func:`balance_summary` gives the free forces and moments by order
with and without the shafts, and the shafts' bearing loads; :func:`cranktrain.core.balance_shaft_sizing.size_balance_shaft`
sizes a shaft to cancel one rotating component of an order's free force or moment.  In the complex
notation ``z = x + i y`` a planar harmonic of order ``q`` is ``A₊ e^{iqθ} + A₋ e^{-iqθ}``: a
circle turning with the crank of radius ``|A₊|`` plus one turning against it of radius
``|A₋|``, whose ellipse has the semi-major axis ``|A₊| + |A₋|``; a shaft at ``n = +q`` can cancel
``A₊``, one at ``n = −q`` ``A₋`` (a line, e.g. a reciprocating force, needs both: a Lanchester
pair).  The shafts load the block, not the crankshaft: main-bearing loads and the flexible
models do not see them.

Hand-written (not a library) because it is a few vectorised lines on top of the exact kinematics;
the textbook closed forms it must reproduce are checked in ``tests/analytic``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cranktrain.core.bearings import crank_direction
from cranktrain.core.forces import cylinder_frame, unit_motion
from cranktrain.spec.engine import Engine


def default_reference_position(engine: Engine) -> float:
    """Middle of the cylinders along the crankshaft [m]."""
    pos = [c.position for c in engine.cylinders]
    return 0.5 * (min(pos) + max(pos))


def free_inertia_loads(
    engine: Engine, theta, reference_position: float | None = None, motions=None
):
    """Free force and pitch/yaw moment on the block at unit crank speed (1 rad/s).

    Parameters
    ----------
    engine : Engine
    theta : array_like, shape (n,)
        Crank angle [rad].
    reference_position : float, optional
        Axial position [m] of the moment reference point (default: middle of the cylinders).
    motions : sequence of SliderCrankMotion, optional
        Unit-speed motions of every piston (cylinders in order, their pistons in order) over
        `theta`, if already computed.

    Returns
    -------
    force, moment : ndarray, shape (2, n)
        Block ``(x, y)`` force [N/(rad/s)²] and moment ``(M_x, M_y)`` [N m/(rad/s)²]; multiply by
        ``omega**2``.
    """
    theta = np.asarray(theta, dtype=float)
    z_ref = default_reference_position(engine) if reference_position is None else reference_position
    loads = []  # (force (2, n), axial position)
    j = 0
    for cyl in engine.cylinders:
        for p in cyl.pistons:
            a_vec, _ = cylinder_frame(p.axis_angle)
            if motions is None:
                motion = unit_motion(p, theta - p.throw_angle - p.axis_angle)
            else:
                motion = motions[j]
            j += 1
            s_dd = -motion.acceleration  # along a
            a_pin = a_vec[:, None] * s_dd
            a_crankpin = -p.crank_radius * crank_direction(theta, p.throw_angle)
            k = p.rod.cg_from_big_end / p.rod.length
            a_rod = (1.0 - k) * a_crankpin + k * a_pin
            loads.append((-p.piston_group_mass * a_pin - p.rod.mass * a_rod, cyl.position))
            if p.rotating_mass > 0:
                loads.append((-p.rotating_mass * a_crankpin, cyl.position))
    for cw in engine.counterweights:
        loads.append((cw.mass * cw.radius * crank_direction(theta, cw.angle), cw.position))
    return _resultant(loads, z_ref, theta.size)


def _resultant(loads, z_ref: float, n: int):
    """Force ``Σ f`` and pitch/yaw moment ``Σ (z − z_ref) ẑ × f`` of planar forces `loads`
    (pairs of a ``(2, n)`` block force and its axial position [m])."""
    force = np.zeros((2, n))
    moment = np.zeros((2, n))
    for f, z in loads:
        dz = z - z_ref
        force = force + f
        moment = moment + np.stack([-dz * f[1], dz * f[0]])
    return force, moment


def balance_shaft_loads(engine: Engine, theta, reference_position: float | None = None):
    """Force and pitch/yaw moment of the engine's balance shafts on the block at unit crank speed.

    Same frames, reference point and units as :func:`free_inertia_loads` (multiply by
    ``omega**2``): each eccentric mass gives ``U n² (-sin(nθ − β), cos(nθ − β))``.
    """
    theta = np.asarray(theta, dtype=float)
    z_ref = default_reference_position(engine) if reference_position is None else reference_position
    loads = [
        (
            m.unbalance
            * shaft.speed_ratio**2
            * crank_direction(shaft.speed_ratio * theta, m.phase),
            m.position,
        )
        for shaft in engine.balance_shafts
        for m in shaft.masses
    ]
    return _resultant(loads, z_ref, theta.size)


def block_loads(
    engine: Engine, theta, reference_position: float, include_shafts: bool = True, motions=None
):
    """Free force and moment on the block at unit crank speed (:func:`free_inertia_loads`, with
    its `motions`), with the balance shafts' (:func:`balance_shaft_loads`) added when
    `include_shafts`."""
    force, moment = free_inertia_loads(engine, theta, reference_position, motions)
    if include_shafts and engine.balance_shafts:
        s_force, s_moment = balance_shaft_loads(engine, theta, reference_position)
        force, moment = force + s_force, moment + s_moment
    return force, moment


@dataclass(frozen=True)
class ShaftLoad:
    """The load of a balance shaft on one of its bearings (``where = "bearing"``) or, for a
    shaft without ``bearing_positions``, the centrifugal force of one eccentric mass
    (``where = "mass"``) [N]: a force of constant magnitude turning with the shaft."""

    shaft: str
    where: str
    position: float
    force: float


def balance_shaft_bearing_loads(engine: Engine, omega: float) -> tuple[ShaftLoad, ...]:
    """Loads [N] of every balance shaft at crank speed `omega`.

    Each mass's centrifugal force is ``U (n ω)²``; a shaft with two bearings at ``z_A < z_B``
    (a rigid beam on two supports) loads them with ``Σ F_k (z_B − z_k)/(z_B − z_A)`` and
    ``Σ F_k (z_k − z_A)/(z_B − z_A)``, the sums taken as vectors (complex amplitudes: all its
    masses turn together, so each load has a constant magnitude).  Without bearing positions the
    force at each mass is given.
    """
    w2 = float(omega) ** 2
    out = []
    for k, shaft in enumerate(engine.balance_shafts):
        name = shaft.name or f"shaft {k + 1}"
        n2 = shaft.speed_ratio**2
        forces = [m.unbalance * n2 * w2 * np.exp(-1j * m.phase) for m in shaft.masses]
        if not shaft.bearing_positions:
            for m, f in zip(shaft.masses, forces, strict=True):
                out.append(ShaftLoad(name, "mass", m.position, float(abs(f))))
            continue
        za, zb = shaft.bearing_positions
        fa = sum(f * (zb - m.position) for m, f in zip(shaft.masses, forces, strict=True))
        fb = sum(f * (m.position - za) for m, f in zip(shaft.masses, forces, strict=True))
        out.append(ShaftLoad(name, "bearing", za, float(abs(fa) / (zb - za))))
        out.append(ShaftLoad(name, "bearing", zb, float(abs(fb) / (zb - za))))
    return tuple(out)


def order_spectrum(signal, cycle_angle: float, axis: int = -1):
    """Complex harmonic amplitudes of a periodic signal on a uniform grid over one cycle.

    ``signal(θ) = c_0 + Re Σ_j c_j exp(i q_j θ)`` with orders ``q_j = j 2π / cycle_angle``.

    Returns
    -------
    orders : ndarray, shape (n_orders,)
    amplitudes : complex ndarray, the signal's shape with `axis` replaced by ``n_orders``
    """
    signal = np.asarray(signal, dtype=float)
    n = signal.shape[axis]
    spec = np.fft.rfft(signal, axis=axis) / n
    spec = np.moveaxis(spec, axis, -1)
    spec[..., 1:] *= 2.0
    if n % 2 == 0:
        spec[..., -1] /= 2.0  # Nyquist term is real and not doubled
    orders = np.arange(spec.shape[-1]) * 2.0 * np.pi / cycle_angle
    return orders, np.moveaxis(spec, -1, axis)


def ellipse_amplitude(cx, cy):
    """Semi-major axis of the ellipse traced by ``Re((cx, cy) e^{iφ})`` (largest magnitude)."""
    cx = np.asarray(cx)
    cy = np.asarray(cy)
    return np.sqrt(0.5 * (np.abs(cx) ** 2 + np.abs(cy) ** 2 + np.abs(cx**2 + cy**2)))


def load_order_amplitudes(force, moment, cycle_angle: float):
    """Orders and semi-major amplitudes of a planar force and moment ``(2, ..., n)`` over one
    cycle (:func:`vector_order_amplitudes` of each): ``orders, force_amp, moment_amp``."""
    orders, f_amp = vector_order_amplitudes(force[0], force[1], cycle_angle)
    _, m_amp = vector_order_amplitudes(moment[0], moment[1], cycle_angle)
    return orders, f_amp, m_amp


def vector_order_amplitudes(vx, vy, cycle_angle: float, axis: int = -1):
    """Orders and semi-major amplitudes of a planar periodic vector signal (see :func:`order_spectrum`)."""
    orders, cx = order_spectrum(vx, cycle_angle, axis)
    _, cy = order_spectrum(vy, cycle_angle, axis)
    amp = ellipse_amplitude(cx, cy)
    # the mean (order 0) is a constant vector, not an ellipse
    zero = np.take(cx, [0], axis=axis), np.take(cy, [0], axis=axis)
    mean = np.hypot(np.abs(zero[0]), np.abs(zero[1]))
    amp = np.concatenate([mean, np.delete(amp, 0, axis=axis)], axis=axis)
    return orders, amp


@dataclass(frozen=True)
class OrderBalance:
    """One order of the free forces and moments: amplitudes [N], [N m] and whether balanced.

    ``force`` and ``moment`` are the crank train's own; ``residual_force`` and
    ``residual_moment`` include the balance shafts (the same values for an engine without them).
    """

    order: float
    force: float
    moment: float
    force_balanced: bool
    moment_balanced: bool
    residual_force: float | None = None
    residual_moment: float | None = None
    residual_force_balanced: bool | None = None
    residual_moment_balanced: bool | None = None


@dataclass(frozen=True)
class BalanceSummary:
    """Free forces and pitch/yaw moments by order at one speed.

    ``force_scale`` = Σ m_rec R ω² and ``moment_scale`` = force_scale × the cylinders' axial
    spread are the magnitudes against which an order counts as balanced (residual below
    ``rtol`` times the scale).
    """

    speed: float
    reference_position: float
    orders: tuple[OrderBalance, ...]
    force_scale: float
    moment_scale: float
    rtol: float
    shaft_loads: tuple[ShaftLoad, ...] = ()
    has_shafts: bool = False

    def order(self, q: float) -> OrderBalance:
        for o in self.orders:
            if abs(o.order - q) < 1e-9:
                return o
        raise KeyError(f"order {q} not in the summary")

    @property
    def primary_force(self) -> float:
        return self.order(1.0).force

    @property
    def secondary_force(self) -> float:
        return self.order(2.0).force

    @property
    def primary_moment(self) -> float:
        return self.order(1.0).moment

    @property
    def secondary_moment(self) -> float:
        return self.order(2.0).moment

    def table(self) -> str:
        """A plain-text table, one line per order."""
        rpm = self.speed * 60.0 / (2.0 * np.pi)
        lines = [
            f"free forces and moments at {rpm:.0f} rpm (moments about z = {self.reference_position * 1e3:.1f} mm)",
            f"{'order':>6} {'force [N]':>12} {'':>10} {'moment [N m]':>13} {'':>10}",
        ]
        if self.has_shafts:
            lines[0] += "; residual: with the balance shafts"
            lines[1] += f" {'residual [N]':>13} {'':>10} {'residual [N m]':>15} {'':>10}"
        for o in self.orders:
            fb = "balanced" if o.force_balanced else "FREE"
            mb = "balanced" if o.moment_balanced else "FREE"
            line = f"{o.order:>6.1f} {o.force:>12.4g} {fb:>10} {o.moment:>13.4g} {mb:>10}"
            if self.has_shafts:
                rfb = "balanced" if o.residual_force_balanced else "FREE"
                rmb = "balanced" if o.residual_moment_balanced else "FREE"
                line += f" {o.residual_force:>13.4g} {rfb:>10} {o.residual_moment:>15.4g} {rmb:>10}"
            lines.append(line)
        for load in self.shaft_loads:
            what = "bearing" if load.where == "bearing" else "eccentric mass"
            lines.append(
                f"balance shaft {load.shaft}: {what} at z = {load.position * 1e3:.1f} mm, "
                f"rotating load {load.force:.4g} N"
            )
        return "\n".join(lines)


#: An order counts as balanced when its free force (moment) is at most this share of
#: :func:`balance_scales`: ``cranktrain rigid``'s table and the report's balance table.
BALANCE_RTOL = 1e-6


def balance_scales(engine: Engine, omega: float) -> tuple[float, float]:
    """The force scale Σ m_rec R ω² [N] and the moment scale [N m] (the force scale times the
    cylinders' axial spread, at least the largest crank radius) against which an order counts
    as balanced (:data:`BALANCE_RTOL`)."""
    w2 = float(omega) ** 2
    pos = [c.position for c in engine.cylinders]
    f_scale = w2 * sum(
        p.reciprocating_mass * p.crank_radius for c in engine.cylinders for p in c.pistons
    )
    m_scale = f_scale * max(
        max(pos) - min(pos), max(c.pistons[0].crank_radius for c in engine.cylinders)
    )
    return f_scale, m_scale


def balance_summary(
    engine: Engine,
    omega: float,
    max_order: float = 4.0,
    n_theta: int = 720,
    rtol: float = BALANCE_RTOL,
    reference_position: float | None = None,
) -> BalanceSummary:
    """Free forces and moments by order (0.5, 1, 1.5, ... for four-stroke) at crank speed `omega`.

    Examples
    --------
    >>> from cranktrain.spec import load_engine
    >>> s = balance_summary(load_engine("three-cylinder"), 400.0)
    >>> s.order(1.0).force_balanced, s.order(1.0).moment_balanced
    (True, False)
    """
    cycle = engine.cycle_angle
    theta = np.arange(n_theta) * cycle / n_theta
    z_ref = default_reference_position(engine) if reference_position is None else reference_position
    w2 = float(omega) ** 2

    def amplitudes(include_shafts: bool):
        force, moment = block_loads(engine, theta, z_ref, include_shafts)
        return load_order_amplitudes(force * w2, moment * w2, cycle)

    orders, f_amp, m_amp = amplitudes(False)
    rf_amp, rm_amp = amplitudes(True)[1:] if engine.balance_shafts else (f_amp, m_amp)
    f_scale, m_scale = balance_scales(engine, omega)
    items = []
    step = 2.0 * np.pi / cycle
    for j, q in enumerate(orders):
        if q == 0 or q > max_order + 1e-9:
            continue
        items.append(
            OrderBalance(
                order=float(round(q / step) * step),
                force=float(f_amp[j]),
                moment=float(m_amp[j]),
                force_balanced=bool(f_amp[j] <= rtol * f_scale),
                moment_balanced=bool(m_amp[j] <= rtol * m_scale),
                residual_force=float(rf_amp[j]),
                residual_moment=float(rm_amp[j]),
                residual_force_balanced=bool(rf_amp[j] <= rtol * f_scale),
                residual_moment_balanced=bool(rm_amp[j] <= rtol * m_scale),
            )
        )
    return BalanceSummary(
        speed=float(omega),
        reference_position=z_ref,
        orders=tuple(items),
        force_scale=f_scale,
        moment_scale=m_scale,
        rtol=rtol,
        shaft_loads=balance_shaft_bearing_loads(engine, omega),
        has_shafts=bool(engine.balance_shafts),
    )
