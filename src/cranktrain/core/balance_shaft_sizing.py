"""Sizing of balance shafts: one order's free force and moment split into the components
turning with and against the crank, and the eccentric masses of a shaft at ``±order`` × crank
speed that cancel one of them (``cranktrain balance-shaft``).

Complex notation as :mod:`cranktrain.core.balance`: with ``z = x + i y`` a planar harmonic of
order ``q`` is ``A₊ e^{iqθ} + A₋ e^{-iqθ}``; a shaft at ``n = +q`` can cancel ``A₊``, one at
``n = −q`` ``A₋``.  Everything scales with ``ω²``, so the unbalances do not depend on the
speed.

Hand-written: a two-by-two complex solve on top of :mod:`cranktrain.core.balance`'s order
spectra; the closed forms it must reproduce are checked in ``tests/analytic``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cranktrain.core.balance import block_loads, default_reference_position, order_spectrum
from cranktrain.errors import CranktrainError
from cranktrain.spec.engine import BalanceShaft, EccentricMass, Engine


def rotating_components(
    engine: Engine,
    order: float,
    *,
    include_shafts: bool = True,
    reference_position: float | None = None,
    n_theta: int = 720,
):
    """Co- and counter-rotating complex amplitudes of one order's free force and moment at unit
    crank speed.

    Returns ``(F₊, F₋, M₊, M₋)``: with ``z = x + i y``, the order's force is
    ``F₊ e^{iqθ} + F₋ e^{-iqθ}`` [N/(rad/s)²] and its moment ``M₊ e^{iqθ} + M₋ e^{-iqθ}``
    [N m/(rad/s)²] (``+``: turning with the crank).  With `include_shafts` the engine's balance
    shafts are included (what remains to cancel).
    """
    cycle = engine.cycle_angle
    theta = np.arange(n_theta) * cycle / n_theta
    z_ref = default_reference_position(engine) if reference_position is None else reference_position
    force, moment = block_loads(engine, theta, z_ref, include_shafts)
    orders, cf = order_spectrum(force, cycle)
    _, cm = order_spectrum(moment, cycle)
    j = int(np.argmin(np.abs(orders - order)))
    if abs(orders[j] - order) > 1e-9 or order <= 0:
        raise CranktrainError(f"order {order:g} is not an order of this engine's cycle")

    def split(c):
        cx, cy = c[0, j], c[1, j]
        return 0.5 * (cx + 1j * cy), 0.5 * (np.conj(cx) + 1j * np.conj(cy))

    return (*split(cf), *split(cm))


@dataclass(frozen=True)
class BalanceShaftSizing:
    """A balance shaft sized by :func:`size_balance_shaft`.

    ``unbalances`` [kg m], ``phases`` [rad] and ``positions`` [m] of its eccentric masses;
    ``force_component`` [N] and ``moment_component`` [N m]: amplitudes at `speed` of the rotating
    component of the order's free force and moment that the shaft cancels (its own force
    ``Σ U (n ω)²`` and moment).  ``target``: ``"force"``, ``"moment"`` or ``"both"``.
    """

    order: float
    target: str
    speed_ratio: int
    positions: tuple[float, ...]
    unbalances: tuple[float, ...]
    phases: tuple[float, ...]
    speed: float
    force_component: float
    moment_component: float
    reference_position: float

    @property
    def shaft(self) -> BalanceShaft:
        """The shaft as an engine-file :class:`~cranktrain.spec.engine.BalanceShaft`."""
        return BalanceShaft(
            speed_ratio=self.speed_ratio,
            masses=tuple(
                EccentricMass(unbalance=u, phase=b, position=z)
                for u, b, z in zip(self.unbalances, self.phases, self.positions, strict=True)
            ),
            name=f"order {self.order:g} {'co' if self.speed_ratio > 0 else 'counter'}-rotating",
        )

    def toml(self) -> str:
        """The ``[[balance_shaft]]`` table of the shaft, for the engine file."""
        lines = [
            "[[balance_shaft]]",
            f'name = "{self.shaft.name}"',
            f"speed_ratio = {self.speed_ratio}",
        ]
        for u, b, z in zip(self.unbalances, self.phases, self.positions, strict=True):
            lines += [
                "[[balance_shaft.mass]]",
                f'unbalance = "{u * 1e3:.9g} kg mm"',
                f'phase = "{np.degrees(b):.6f} deg"',
                f'position = "{z * 1e3:.6g} mm"',
            ]
        return "\n".join(lines)


def size_balance_shaft(
    engine: Engine,
    order: float,
    speed_ratio: int,
    target: str = "moment",
    positions=None,
    *,
    omega: float | None = None,
    include_shafts: bool = True,
    reference_position: float | None = None,
    n_theta: int = 720,
) -> BalanceShaftSizing:
    """Size a balance shaft at `speed_ratio` (``±order``) to cancel the co-rotating
    (``speed_ratio > 0``) or counter-rotating component of `order`'s free force or moment.

    `target`:

    * ``"force"``: one mass at ``positions[0]`` (default: the moment reference point, the middle
      of the cylinders), ``U = |F±| / n²``; it adds the moment of that force about the
      reference point;
    * ``"moment"``: two equal masses half a turn apart at ``positions`` (default: the first and
      last cylinder), a couple that adds no force, ``U = |M±| / (n² |z₂ − z₁|)``;
    * ``"both"``: two masses at ``positions`` that cancel the component of the force and of the
      moment together.

    With `include_shafts` the engine's own balance shafts are counted (what remains to cancel).
    Everything scales with ``ω²``, so the unbalances do not depend on the speed; `omega`
    (default: rated speed) sets the amplitudes reported.

    Examples
    --------
    >>> from cranktrain.spec import load_engine
    >>> e = load_engine("three-cylinder")
    >>> s = size_balance_shaft(e, 1, -1, "moment")
    >>> round(s.moment_component), len(s.unbalances)
    (215, 2)
    """
    if abs(speed_ratio) != order or int(speed_ratio) != speed_ratio:
        raise CranktrainError(
            f"speed ratio {speed_ratio:g}: a shaft that cancels order {order:g} turns at "
            f"+{order:g} or -{order:g} times crank speed"
        )
    if target not in ("force", "moment", "both"):
        raise CranktrainError(f"target {target!r}: expected 'force', 'moment' or 'both'")
    z_ref = default_reference_position(engine) if reference_position is None else reference_position
    pos = [c.position for c in engine.cylinders]
    if positions is None:
        positions = (z_ref,) if target == "force" else (min(pos), max(pos))
    positions = tuple(float(z) for z in positions)
    need = 1 if target == "force" else 2
    if len(positions) != need:
        raise CranktrainError(
            f"positions: a shaft sized for the {target} takes {need} axial position(s), got "
            f"{len(positions)}"
        )
    if need == 2 and positions[0] == positions[1]:
        raise CranktrainError("positions: the two masses need two different axial positions")
    fp, fm, mp, mm = rotating_components(
        engine,
        order,
        include_shafts=include_shafts,
        reference_position=z_ref,
        n_theta=n_theta,
    )
    cf, cm = (fp, mp) if speed_ratio > 0 else (fm, mm)
    q2 = float(order) ** 2
    # a mass of complex unbalance u = U e^{-iβ} at z: force i q² u, moment -(z - z_ref) q² u
    if target == "force":
        u = (1j * cf / q2,)
    elif target == "moment":
        z1, z2 = positions
        u1 = -cm / ((z2 - z1) * q2)
        u = (u1, -u1)
    else:
        z1, z2 = (z - z_ref for z in positions)
        a = np.array([[1j * q2, 1j * q2], [-z1 * q2, -z2 * q2]])
        u = tuple(np.linalg.solve(a, -np.array([cf, cm])))
    w2 = float(engine.operating.rated_speed if omega is None else omega) ** 2
    return BalanceShaftSizing(
        order=float(order),
        target=target,
        speed_ratio=int(speed_ratio),
        positions=positions,
        unbalances=tuple(float(abs(x)) for x in u),
        phases=tuple(float((-np.angle(x)) % (2 * np.pi)) if abs(x) > 0 else 0.0 for x in u),
        speed=float(np.sqrt(w2)),
        force_component=float(abs(cf) * w2),
        moment_component=float(abs(cm) * w2),
        reference_position=z_ref,
    )
