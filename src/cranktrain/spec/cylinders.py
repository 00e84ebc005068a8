"""The ``[[cylinder]]`` tables of an engine file, with ``[defaults]`` for the keys they leave
out: bore, compression ratio and position of each cylinder, its piston (two, inner and
outer, in an opposed-piston engine) with crank radius or stroke, rod, offset, axis, throw and
masses, and the check that the pistons on one throw share its crank radius and angle.
"""

from __future__ import annotations

import math

from cranktrain.errors import EngineSpecError
from cranktrain.spec.engine import Cylinder, Piston, Rod
from cranktrain.spec.plausibility import LIMITS, bounds
from cranktrain.spec.reader import Table

_PISTON_KEYS = (
    "crank_radius",
    "stroke",
    "rod_length",
    "pin_offset",
    "axis_angle",
    "throw",
    "throw_angle",
    "piston_mass",
    "pin_mass",
    "ring_mass",
    "rod_mass",
    "rod_cg",
    "rod_inertia",
    "rod_small_end_mass",
    "rod_big_end_mass",
    "rotating_mass",
    "name",
    "linkage",
)
_CYLINDER_KEYS = ("bore", "compression_ratio", "position", "firing_angle", "combustion_scale")


class _Merged(Table):
    """A cylinder/piston table that falls back to ``[defaults]`` for missing keys."""

    def __init__(self, own: Table, defaults: Table, keys: tuple[str, ...]) -> None:
        merged = {k: v for k, v in defaults.data.items() if k in keys}
        merged.update(own.data)
        super().__init__(merged, own.path)
        self.own = own

    def done(self, extra_known=()) -> None:
        """Only the cylinder's own keys are checked here; ``[defaults]`` is checked once."""
        self.own._used |= self._used | set(extra_known)
        self.own.done()


def parse_cylinder(ct: Table, defaults: Table, i: int, pitch: float, layout: str) -> Cylinder:
    index = i + 1
    cyl = _Merged(ct, defaults, _CYLINDER_KEYS + _PISTON_KEYS)
    bore = cyl.quantity("bore", "length", positive=True, **bounds("bore"))
    cr = cyl.number("compression_ratio", **bounds("compression_ratio"))
    if cr <= 1.0:
        raise EngineSpecError(
            f"{cyl.field('compression_ratio')}: must be greater than 1, got {cr:g}"
        )
    position = cyl.quantity("position", "length", i * pitch, **bounds("position"))
    firing = cyl.quantity("firing_angle", "angle", None, minimum=-4 * math.pi, maximum=4 * math.pi)
    scale = cyl.number("combustion_scale", 1.0, **bounds("combustion_scale"))
    if layout == "opposed-piston":
        piston_tables = ct.tables("piston")
        if len(piston_tables) != 2:
            raise EngineSpecError(
                f"{ct.field('piston')}: an opposed-piston cylinder needs exactly two [[cylinder.piston]] tables"
            )
        merged = [_Merged(pt, defaults, _PISTON_KEYS) for pt in piston_tables]
        pistons = tuple(
            _parse_piston(m, index, default_axis=math.pi * j, default_name=n, default_linkage=k)
            for j, (m, n, k) in enumerate(
                zip(merged, ("inner", "outer"), ("push", "pull"), strict=True)
            )
        )
        for m in merged:
            m.done()
        cyl.done(extra_known=set(_PISTON_KEYS) | {"piston"})
    else:
        pistons = (_parse_piston(cyl, index, default_axis=0.0, default_name="piston"),)
        cyl.done()
    c = Cylinder(
        index=index,
        bore=bore,
        compression_ratio=cr,
        position=position,
        firing_angle=firing if firing is not None else math.nan,
        pistons=pistons,
        combustion_scale=scale,
    )
    return c


def _parse_piston(
    t: Table, cyl_index: int, default_axis: float, default_name: str, default_linkage: str = "push"
) -> Piston:
    name = t.string("name", default_name)
    linkage = t.string("linkage", default_linkage, choices=("push", "pull"))
    own = t.own if isinstance(t, _Merged) else t
    if (own.has("crank_radius") and own.has("stroke")) or (
        not own.has("crank_radius")
        and not own.has("stroke")
        and t.has("crank_radius")
        and t.has("stroke")
    ):
        raise EngineSpecError(f"{t.field('stroke')}: give crank_radius or stroke, not both")
    use_stroke = own.has("stroke") or (not own.has("crank_radius") and t.has("stroke"))
    if use_stroke:
        lo, hi = LIMITS["crank_radius"]
        radius = t.quantity("stroke", "length", positive=True, minimum=2 * lo, maximum=2 * hi) / 2
    else:
        radius = t.quantity("crank_radius", "length", positive=True, **bounds("crank_radius"))
    t._used.update({"stroke", "crank_radius"})
    rod_length = t.quantity("rod_length", "length", positive=True, **bounds("rod_length"))
    offset = t.quantity("pin_offset", "length", 0.0)
    if rod_length <= radius:
        raise EngineSpecError(
            f"{t.field('rod_length')}: {rod_length:g} m is not longer than crank_radius {radius:g} m"
        )
    if radius + abs(offset) >= rod_length:
        raise EngineSpecError(
            f"{t.field('pin_offset')}: {offset:g} m is too large: the mechanism cannot pass its dead "
            f"centres unless crank_radius + |pin_offset| < rod_length ({radius:g} + {abs(offset):g} >= {rod_length:g} m)"
        )
    axis = t.quantity("axis_angle", "angle", default_axis)
    throw = t.integer("throw", cyl_index, minimum=1)
    throw_angle = t.quantity("throw_angle", "angle")
    piston_mass = t.quantity("piston_mass", "mass", positive=True, **bounds("mass"))
    pin_mass = t.quantity("pin_mass", "mass", 0.0, **bounds("mass"))
    ring_mass = t.quantity("ring_mass", "mass", 0.0, **bounds("mass"))
    rotating = t.quantity("rotating_mass", "mass", 0.0, **bounds("mass"))
    rod = _parse_rod(t, rod_length)
    return Piston(
        crank_radius=radius,
        rod=rod,
        throw=throw,
        throw_angle=throw_angle,
        axis_angle=axis,
        pin_offset=offset,
        piston_mass=piston_mass,
        pin_mass=pin_mass,
        ring_mass=ring_mass,
        rotating_mass=rotating,
        name=name,
        linkage=linkage,
    )


def _parse_rod(t: Table, length: float) -> Rod:
    if t.has("rod_small_end_mass") or t.has("rod_big_end_mass"):
        small = t.quantity("rod_small_end_mass", "mass", positive=True, **bounds("mass"))
        big = t.quantity("rod_big_end_mass", "mass", positive=True, **bounds("mass"))
        mass = small + big
        cg = length * small / mass
        if t.has("rod_mass") or t.has("rod_cg"):
            raise EngineSpecError(
                f"{t.field('rod_mass')}: give rod_mass and rod_cg, or the two-mass equivalent "
                "rod_small_end_mass and rod_big_end_mass, not both"
            )
        # a two-mass rod has the inertia of its two point masses unless given
        inertia = t.quantity(
            "rod_inertia",
            "inertia",
            small * (length - cg) ** 2 + big * cg**2,
            positive=True,
            **bounds("rod_inertia"),
        )
    else:
        mass = t.quantity("rod_mass", "mass", positive=True, **bounds("mass"))
        cg = t.quantity("rod_cg", "length", positive=True)
        if cg >= length:
            raise EngineSpecError(
                f"{t.field('rod_cg')}: {cg:g} m must lie between the big end and the small end (< rod_length {length:g} m)"
            )
        inertia = t.quantity("rod_inertia", "inertia", positive=True, **bounds("rod_inertia"))
    return Rod(length=length, mass=mass, cg_from_big_end=cg, inertia=inertia)


def check_defaults_used(defaults: Table, cyl_tables: list[Table], layout: str) -> None:
    defaults._used |= set(_CYLINDER_KEYS + _PISTON_KEYS)
    defaults.done()


def _piston_field(c: Cylinder, j: int, key: str, layout: str) -> str:
    """Field name of a piston's key as the user wrote it (``cylinder[2].piston[1].throw``)."""
    if layout == "opposed-piston":
        return f"cylinder[{c.index}].piston[{j + 1}].{key}"
    return f"cylinder[{c.index}].{key}"


def check_throws(cylinders: list[Cylinder], layout: str) -> None:
    """Throw numbers run from 1 without gaps, and every piston on one throw has the same crank
    radius and throw angle (a throw is one crankpin)."""
    seen: dict[int, tuple[Cylinder, int, Piston]] = {}
    for c in cylinders:
        for j, p in enumerate(c.pistons):
            seen.setdefault(p.throw, (c, j, p))
    n = len(seen)
    for c in cylinders:
        for j, p in enumerate(c.pistons):
            if p.throw > n:
                raise EngineSpecError(
                    f"{_piston_field(c, j, 'throw', layout)}: throw {p.throw} does not exist: the "
                    f"engine's {n} throw(s) are numbered 1 to {n} (throw numbers run from 1 "
                    "without gaps)"
                )
            c0, j0, p0 = seen[p.throw]
            first = _piston_field(c0, j0, "", layout).rstrip(".")
            if abs(p.crank_radius - p0.crank_radius) > 1e-9:
                raise EngineSpecError(
                    f"{_piston_field(c, j, 'crank_radius', layout)}: {p.crank_radius * 1e3:g} mm, but "
                    f"throw {p.throw} has {p0.crank_radius * 1e3:g} mm at {first} (one crankpin, "
                    "one crank radius)"
                )
            d = math.remainder(p.throw_angle - p0.throw_angle, 2 * math.pi)
            if abs(d) > 1e-9:
                raise EngineSpecError(
                    f"{_piston_field(c, j, 'throw_angle', layout)}: {math.degrees(p.throw_angle):g} "
                    f"deg, but throw {p.throw} is at {math.degrees(p0.throw_angle):g} deg at {first} "
                    "(one crankpin, one throw angle)"
                )
