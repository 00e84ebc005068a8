"""The ``[[balance_shaft]]`` tables of an engine file: one or two shafts geared to the crank,
each with one or two eccentric masses (the rigid balance adds their forces,
:mod:`cranktrain.core.balance`; docs/engine-file.md).

.. code-block:: toml

    [[balance_shaft]]
    speed_ratio = -1              # 1, -1, 2 or -2 times crank speed (negative: counter-rotating)
    bearing_positions = ["-41 mm", "205 mm"]   # optional: its two bearings, along the crank axis
    [[balance_shaft.mass]]        # one or two
    unbalance = "8.3 kg mm"       # or mass = "...", radius = "..."
    phase = "210 deg"             # the mass's angle at crank angle 0, as throw_angle
    position = "0 mm"             # along the crank axis, as a cylinder's
"""

from __future__ import annotations

from cranktrain.errors import EngineSpecError
from cranktrain.spec.engine import BalanceShaft, EccentricMass
from cranktrain.spec.plausibility import bounds
from cranktrain.spec.reader import Table

#: Speed ratios a balance shaft may have to the crank (negative: counter-rotating).
BALANCE_SHAFT_RATIOS = (1, -1, 2, -2)
#: Most balance shafts, and most eccentric masses on one shaft.
MAX_BALANCE_SHAFTS = 2
MAX_SHAFT_MASSES = 2


def parse_balance_shafts(top: Table, lo: float, hi: float) -> tuple[BalanceShaft, ...]:
    """The ``[[balance_shaft]]`` tables (at most two); `lo`, `hi`: the outer main bearings."""
    tables = top.tables("balance_shaft", [])
    if len(tables) > MAX_BALANCE_SHAFTS:
        raise EngineSpecError(
            f"balance_shaft: {len(tables)} [[balance_shaft]] tables; at most "
            f"{MAX_BALANCE_SHAFTS} balance shafts are supported"
        )
    return tuple(_parse_balance_shaft(t, lo, hi) for t in tables)


def check_shaft_position(field: str, value: float, lo: float, hi: float) -> None:
    """A balance-shaft position [m] lies along the engine: between the outer main bearings `lo`
    and `hi` [m] or at most their span beyond them; else one line naming `field`."""
    if not lo - (hi - lo) <= value <= hi + (hi - lo):
        raise EngineSpecError(
            f"{field}: {value:g} m lies far outside the engine (main bearings "
            f"{lo:g} m to {hi:g} m; at most their span beyond them)"
        )


def _parse_balance_shaft(t: Table, lo: float, hi: float) -> BalanceShaft:
    name = t.string("name", "")
    ratio = t.number("speed_ratio")
    if ratio not in BALANCE_SHAFT_RATIOS:
        raise EngineSpecError(
            f"{t.field('speed_ratio')}: {t.data['speed_ratio']!r} is not one of 1, -1, 2, -2 "
            "(times crank speed; negative: counter-rotating)"
        )
    mass_tables = t.tables("mass")
    if not 1 <= len(mass_tables) <= MAX_SHAFT_MASSES:
        raise EngineSpecError(
            f"{t.field('mass')}: a balance shaft carries one or two eccentric masses "
            f"([[{t.path.split('[')[0]}.mass]] tables), got {len(mass_tables)}"
        )
    masses = tuple(_parse_eccentric_mass(m, lo, hi) for m in mass_tables)
    bearings = t.quantities("bearing_positions", "length", (), **bounds("position"))
    if bearings:
        if len(bearings) != 2:
            raise EngineSpecError(
                f"{t.field('bearing_positions')}: give the two bearings of the shaft, got "
                f"{len(bearings)} position(s)"
            )
        if bearings[1] <= bearings[0]:
            raise EngineSpecError(
                f"{t.field('bearing_positions')}: positions must increase strictly"
            )
        for i, b in enumerate(bearings):
            check_shaft_position(f"{t.field('bearing_positions')}[{i}]", b, lo, hi)
    t.done()
    return BalanceShaft(
        speed_ratio=int(ratio), masses=masses, bearing_positions=tuple(bearings), name=name
    )


def _parse_eccentric_mass(t: Table, lo: float, hi: float) -> EccentricMass:
    if t.has("unbalance") and (t.has("mass") or t.has("radius")):
        other = "mass" if t.has("mass") else "radius"
        raise EngineSpecError(f"{t.field(other)}: give unbalance or mass and radius, not both")
    if t.has("unbalance"):
        unbalance = t.quantity("unbalance", "unbalance", positive=True, **bounds("unbalance"))
    elif t.has("mass") or t.has("radius"):
        mass = t.quantity("mass", "mass", positive=True, **bounds("mass"))
        radius = t.quantity("radius", "length", positive=True, **bounds("radius"))
        unbalance = mass * radius
    else:
        raise EngineSpecError(
            f"{t.field('unbalance')}: required field is missing (or give mass and radius)"
        )
    phase = t.quantity("phase", "angle")
    position = t.quantity("position", "length", **bounds("position"))
    check_shaft_position(t.field("position"), position, lo, hi)
    t.done()
    return EccentricMass(unbalance=unbalance, phase=phase, position=position)
