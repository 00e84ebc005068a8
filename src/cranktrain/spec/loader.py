"""Load and validate an engine file (TOML) into an :class:`~cranktrain.spec.engine.Engine`.

The schema is documented in ``docs/engine-file.md``.  Every problem is raised as one
:class:`~cranktrain.errors.EngineSpecError` naming the field, before any analysis runs.
Optional analysis sections (``[crankshaft]``, ``[torsion]``, ``[design]``, ...) are parsed by
the module ``cranktrain.spec.<section>`` (function ``parse(table, engine)``), which sees the
already-validated core engine.
"""

from __future__ import annotations

import hashlib
import importlib
import itertools
import math
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path
from types import MappingProxyType

from cranktrain.errors import EngineSpecError
from cranktrain.spec.balance_shaft import parse_balance_shafts
from cranktrain.spec.engine import (
    CYCLES,
    LAYOUTS,
    Counterweight,
    Criteria,
    CsvTrace,
    Cylinder,
    Engine,
    GaussianModel,
    Material,
    Operating,
    OperatingPoint,
    Piston,
    Rod,
    WiebeModel,
)
from cranktrain.spec.plausibility import LIMITS, MAX_SPEEDS, bounds
from cranktrain.spec.reader import Table
from cranktrain.units import parse_quantity

#: Optional sections and the spec module that parses each.
SECTIONS = ("crankshaft", "bearings", "torsion", "design", "durability", "dynamics")
#: Sections that name files relative to the engine file (their parser takes ``base_dir``).
_FILE_SECTIONS = ("durability",)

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
_CYLINDER_KEYS = ("bore", "compression_ratio", "position", "firing_angle")


def example_names() -> list[str]:
    """Names of the bundled example engines."""
    folder = resources.files("cranktrain.examples")
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def example_path(name: str) -> Path:
    """Path of a bundled example engine file."""
    if name not in example_names():
        raise EngineSpecError(
            f"no bundled example {name!r} (available: {', '.join(example_names())})"
        )
    return Path(str(resources.files("cranktrain.examples") / f"{name}.toml"))


def resolve_engine_path(name_or_path: str | Path) -> Path:
    """A file path as given, or the bundled example of that name."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    if str(name_or_path) in example_names():
        return example_path(str(name_or_path))
    if path.suffix == ".toml" or "/" in str(name_or_path):
        raise EngineSpecError(f"engine file {str(name_or_path)!r} does not exist")
    raise EngineSpecError(
        f"{str(name_or_path)!r} is neither an engine file nor a bundled example "
        f"(available: {', '.join(example_names())})"
    )


def load_engine(name_or_path: str | Path, *, warn: bool = True) -> Engine:
    """Read an engine file (or a bundled example by name) into a validated :class:`Engine`.

    Every error is one :class:`~cranktrain.errors.EngineSpecError` naming the field.  With
    `warn`, values that are possible but unusual (often a unit slip) each give a
    :class:`~cranktrain.errors.PlausibilityWarning` naming the value and its usual range
    (:mod:`cranktrain.spec.plausibility`).

    Examples
    --------
    >>> engine = load_engine("three-cylinder")
    >>> len(engine.cylinders), engine.cycle
    (3, 'four-stroke')
    """
    path = resolve_engine_path(name_or_path)
    try:
        raw_bytes = path.read_bytes()
    except OSError as exc:
        raise EngineSpecError(f"cannot read engine file {path}: {exc.strerror}") from None
    try:
        data = tomllib.loads(raw_bytes.decode("utf-8"))
    except UnicodeDecodeError:
        raise EngineSpecError(f"{path}: not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise EngineSpecError(f"{path}: invalid TOML ({exc})") from None
    except RecursionError:  # tomllib recurses into nested arrays and inline tables
        raise EngineSpecError(
            f"{path}: invalid TOML (arrays or tables nested too deeply)"
        ) from None
    engine = parse_engine(data, base_dir=path.parent)
    engine = replace(
        engine,
        source_path=str(path.resolve()),
        source_hash=hashlib.sha256(raw_bytes).hexdigest(),
        inputs_hash=_inputs_hash(raw_bytes, engine.referenced_files),
    )
    if warn:
        from cranktrain.spec.plausibility import warn_implausible

        warn_implausible(engine)
    return engine


def _inputs_hash(engine_bytes: bytes, files: tuple[str, ...]) -> str:
    """SHA-256 of the engine file and of the content of every file it refers to."""
    h = hashlib.sha256(engine_bytes)
    for name in files:
        try:
            content = Path(name).read_bytes()
        except OSError as exc:
            raise EngineSpecError(f"cannot read {name}: {exc.strerror}") from None
        h.update(b"\0" + name.encode() + b"\0" + hashlib.sha256(content).digest())
    return h.hexdigest()


def parse_engine(data: dict, base_dir: Path | str = ".") -> Engine:
    """Validate a TOML document (already parsed to a dict) into an :class:`Engine`."""
    top = Table(data)
    name = top.string("name", "engine")
    description = top.string("description", "")
    layout = top.string("layout", choices=LAYOUTS)
    cycle = top.string("cycle", choices=CYCLES)
    crankcase = top.quantity(
        "crankcase_pressure", "pressure", 101325.0, **bounds("crankcase_pressure")
    )
    pitch = top.quantity("cylinder_pitch", "length", None, positive=True, **bounds("pitch"))
    defaults = top.table("defaults", {})

    cyl_tables = top.tables("cylinder")
    if not cyl_tables:
        raise EngineSpecError("cylinder: at least one [[cylinder]] table is required")
    if len(cyl_tables) > 1 and pitch is None and any(not c.has("position") for c in cyl_tables):
        raise EngineSpecError(
            "cylinder_pitch: required when cylinders do not give their own position"
        )

    cylinders = []
    for i, ct in enumerate(cyl_tables):
        cylinders.append(_parse_cylinder(ct, defaults, i, pitch or 0.0, layout))
    _check_defaults_used(defaults, cyl_tables, layout)
    _check_throws(cylinders, layout)

    firing_order = _parse_firing_order(top, len(cylinders))
    cycle_angle = 4 * math.pi if cycle == "four-stroke" else 2 * math.pi
    cylinders = _assign_firing_angles(cylinders, firing_order, cycle_angle, cyl_tables)
    if not top.has("firing_order"):  # explicit firing angles give the order
        firing_order = _order_of_angles(cylinders, cycle_angle)
    _check_firing_order(cylinders, firing_order, cycle_angle)

    counterweights = tuple(_parse_counterweight(t) for t in top.tables("counterweight", []))
    bearings = top.quantities("main_bearing_positions", "length", None, **bounds("position"))
    if bearings is None:
        bearings = _default_bearings(cylinders, pitch)
    if len(bearings) < 2:
        raise EngineSpecError("main_bearing_positions: at least two main bearings are needed")
    if any(b2 <= b1 for b1, b2 in itertools.pairwise(bearings)):
        raise EngineSpecError("main_bearing_positions: positions must increase strictly")
    lo, hi = bearings[0], bearings[-1]
    for c in cylinders:
        if not lo <= c.position <= hi:
            raise EngineSpecError(
                f"cylinder[{c.index}].position: {c.position:g} m lies outside the main bearings "
                f"({lo:g} m to {hi:g} m)"
            )
    for i, cw in enumerate(counterweights):  # on a web, or on the pulley or flywheel near an end
        if not lo - (hi - lo) <= cw.position <= hi + (hi - lo):
            raise EngineSpecError(
                f"counterweight[{i + 1}].position: {cw.position:g} m lies far outside the "
                f"crankshaft (main bearings {lo:g} m to {hi:g} m; at most their span beyond them)"
            )
    balance_shafts = parse_balance_shafts(top, lo, hi)
    if balance_shafts and layout == "opposed-piston":
        raise EngineSpecError(
            "balance_shaft: not supported for opposed-piston engines (their balance is the "
            "two-piston model's, docs/opposed-piston.md)"
        )
    flywheel = top.quantity("flywheel_inertia", "inertia", 0.0, **bounds("inertia"))
    crank_inertia = top.quantity("crankshaft_inertia", "inertia", 0.0, **bounds("inertia"))

    operating = _parse_operating(top.table("operating", {}))
    pressure, pressure_fields = _parse_pressure(
        top.table("pressure"), Path(base_dir), operating, cycle_angle
    )
    materials = _parse_materials(top.table("materials", {}))
    criteria = _parse_criteria(top.table("criteria", {}))

    section_tables = {s: top.table(s) for s in SECTIONS if top.has(s)}
    top.done()

    engine = Engine(
        name=name,
        layout=layout,
        cycle=cycle,
        cylinders=tuple(cylinders),
        firing_order=firing_order,
        counterweights=counterweights,
        main_bearing_positions=tuple(bearings),
        flywheel_inertia=flywheel,
        crankshaft_inertia=crank_inertia,
        crankcase_pressure=crankcase,
        pressure=pressure,
        materials=MappingProxyType(materials),
        operating=operating,
        criteria=criteria,
        description=description,
        balance_shafts=balance_shafts,
    )
    _check_absolute_pressure(engine, pressure_fields)
    sections = {}
    for sname, table in section_tables.items():
        try:
            module = importlib.import_module(f"cranktrain.spec.{sname}")
        except ModuleNotFoundError:
            raise EngineSpecError(
                f"{sname}: this section is not supported by this version of cranktrain"
            ) from None
        if sname in _FILE_SECTIONS:
            sections[sname] = module.parse(table, engine, base_dir=Path(base_dir))
        elif sname == "bearings":  # sizes default to the [crankshaft] parsed before it
            sections[sname] = module.parse(table, engine, sections.get("crankshaft"))
        else:
            sections[sname] = module.parse(table, engine)
        table.done()
    criteria = _durability_criteria(criteria, sections.get("durability"), data.get("criteria", {}))
    return replace(engine, criteria=criteria, sections=MappingProxyType(sections))


def _durability_criteria(criteria: Criteria, durability, given: dict) -> Criteria:
    """``[criteria]`` with the survival probability and design life a ``[durability]`` section
    gives (one place for each: giving one in both sections is an error)."""
    if durability is None:
        return criteria
    moved = {}
    for key, value in (
        ("survival_probability", durability.survival_probability),
        ("cycles", durability.cycles),
    ):
        if value is None:
            continue
        if key in given:
            raise EngineSpecError(
                f"durability.{key}: also given in [criteria]; give it in one place"
            )
        moved[key] = value
    return replace(criteria, **moved)


# ---------------------------------------------------------------------------- cylinders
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


def _parse_cylinder(ct: Table, defaults: Table, i: int, pitch: float, layout: str) -> Cylinder:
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


def _check_defaults_used(defaults: Table, cyl_tables: list[Table], layout: str) -> None:
    defaults._used |= set(_CYLINDER_KEYS + _PISTON_KEYS)
    defaults.done()


def _piston_field(c: Cylinder, j: int, key: str, layout: str) -> str:
    """Field name of a piston's key as the user wrote it (``cylinder[2].piston[1].throw``)."""
    if layout == "opposed-piston":
        return f"cylinder[{c.index}].piston[{j + 1}].{key}"
    return f"cylinder[{c.index}].{key}"


def _check_throws(cylinders: list[Cylinder], layout: str) -> None:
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


def _tdc_tolerance(p: Piston) -> float:
    """How far [rad] a firing angle may lie from ``throw_angle + axis_angle``: 0.1 deg, plus the
    shift of the dead centre by a pin offset (``asin(e / (L + R))``)."""
    return math.radians(0.1) + abs(math.asin(p.pin_offset / (p.rod.length + p.crank_radius)))


def _order_of_angles(cylinders: list[Cylinder], cycle_angle: float) -> tuple[int, ...]:
    """Cylinders by firing angle, from cylinder 1 on (explicit firing angles, no firing_order)."""
    fa1 = cylinders[0].firing_angle
    return tuple(
        c.index
        for c in sorted(cylinders, key=lambda c: ((c.firing_angle - fa1) % cycle_angle, c.index))
    )


def _check_firing_order(cylinders: list[Cylinder], order: tuple[int, ...], cycle: float) -> None:
    """The firing order (from cylinder 1 on) lists the cylinders by increasing firing angle."""
    fa = {c.index: c.firing_angle for c in cylinders}
    k = order.index(1)
    seq = order[k:] + order[:k]
    rel = [(fa[i] - fa[1]) % cycle for i in seq]
    for a, b, i, j in zip(rel, rel[1:], seq, seq[1:], strict=False):
        if b < a - 1e-9:
            raise EngineSpecError(
                f"firing_order: {list(order)} has cylinder {j} (firing at "
                f"{math.degrees(fa[j] - fa[1]):g} deg) after cylinder {i} (at "
                f"{math.degrees(fa[i] - fa[1]):g} deg); "
                "list the cylinders in the order of their firing angles"
            )


def _parse_firing_order(top: Table, n: int) -> tuple[int, ...]:
    order = top.integers("firing_order", tuple(range(1, n + 1)))
    if sorted(order) != list(range(1, n + 1)):
        raise EngineSpecError(
            f"firing_order: {list(order)} is not a permutation of the cylinders 1..{n}"
        )
    return tuple(order)


def _assign_firing_angles(cylinders, order, cycle_angle, tables) -> list[Cylinder]:
    """Firing TDC of each cylinder, as a crank angle: cylinder 1 at its TDC ``psi_1 + gamma_1``
    (0 for an upright cylinder 1 on throw 1; a V or boxer engine's cylinder 1 is tilted), then
    each next cylinder in the firing order at its next TDC (a crank angle where its throw lines
    up with its axis) after the previous one.  Explicit ``firing_angle`` values are relative to
    cylinder 1's TDC, as ``docs/engine-file.md`` says."""
    by_index = {c.index: c for c in cylinders}
    explicit = [c for c in cylinders if not math.isnan(c.firing_angle)]
    if explicit and len(explicit) != len(cylinders):
        missing = next(c for c in cylinders if math.isnan(c.firing_angle))
        raise EngineSpecError(
            f"cylinder[{missing.index}].firing_angle: give it for every cylinder or for none"
        )
    first = by_index[1]
    p1 = first.pistons[0]
    base = p1.throw_angle + p1.axis_angle
    if explicit:
        for c in cylinders:  # a cylinder fires at one of its top dead centres
            p = c.pistons[0]
            tdc = p.throw_angle + p.axis_angle - base
            off = math.remainder(c.firing_angle - tdc, 2 * math.pi)
            if abs(off) > _tdc_tolerance(p):
                raise EngineSpecError(
                    f"cylinder[{c.index}].firing_angle: {math.degrees(c.firing_angle):g} deg is not a "
                    f"top dead centre of this cylinder (its TDCs are at "
                    f"{math.degrees(tdc % (2 * math.pi)):g} deg + k 360 deg, from throw_angle and "
                    "axis_angle)"
                )
        return [replace(c, firing_angle=c.firing_angle + base) for c in cylinders]
    if order[0] != 1:
        k = order.index(1)
        order = order[k:] + order[:k]
    angles = {1: 0.0}
    prev = 0.0
    for idx in order[1:]:
        p = by_index[idx].pistons[0]
        tdc = (p.throw_angle + p.axis_angle - base) % (2 * math.pi)
        cand = tdc
        while cand <= prev + 1e-9:
            cand += 2 * math.pi
        angles[idx] = cand
        prev = cand
    if prev >= cycle_angle - 1e-9:
        raise EngineSpecError(
            f"firing_order: {list(order)} does not fit the throw angles within one cycle "
            f"(last cylinder would fire at {math.degrees(prev):.1f} deg)"
        )
    return [replace(c, firing_angle=angles[c.index] + base) for c in cylinders]


def _default_bearings(cylinders, pitch) -> tuple[float, ...]:
    pos = sorted(c.position for c in cylinders)
    half = (pitch or 0.1) / 2
    return tuple(
        [pos[0] - half] + [(a + b) / 2 for a, b in itertools.pairwise(pos)] + [pos[-1] + half]
    )


def _parse_counterweight(t: Table) -> Counterweight:
    cw = Counterweight(
        mass=t.quantity("mass", "mass", positive=True, **bounds("mass")),
        radius=t.quantity("radius", "length", positive=True, **bounds("radius")),
        angle=t.quantity("angle", "angle"),
        position=t.quantity("position", "length", **bounds("position")),
        name=t.string("name", ""),
    )
    t.done()
    return cw


# ---------------------------------------------------------------------------- operating
def _parse_operating(t: Table) -> Operating:
    rated = t.quantity("rated_speed", "speed", positive=True, **bounds("speed"))
    rng = t.quantities("speed_range", "speed", None, positive=True, **bounds("speed"))
    if rng is None:
        rng = (rated, rated)
    if len(rng) != 2 or rng[1] < rng[0]:
        raise EngineSpecError(f"{t.field('speed_range')}: expected [low, high] with low <= high")
    step = t.quantity("speed_step", "speed", "50 rpm", positive=True, **bounds("speed"))
    n = (rng[1] - rng[0]) / step + 1
    if n > MAX_SPEEDS:
        raise EngineSpecError(
            f"{t.field('speed_step')}: {step * 30 / math.pi:.4g} rpm over the speed_range "
            f"{rng[0] * 30 / math.pi:.0f}-{rng[1] * 30 / math.pi:.0f} rpm gives {n:.3g} speeds; "
            f"at most {MAX_SPEEDS} are allowed (a larger step)"
        )
    tmax = t.quantity("max_torque_speed", "speed", None, positive=True, **bounds("speed"))
    t.done()
    return Operating(
        rated_speed=rated,
        speed_min=rng[0],
        speed_max=rng[1],
        speed_step=step,
        max_torque_speed=tmax,
    )


# ---------------------------------------------------------------------------- pressure
#: Keys of the Wiebe model: kind, default (None: required) and the rule its value obeys
#: ("positive", "nonnegative", "exponent": between 1 and 2, or None).
_WIEBE_KEYS = {
    "intake_pressure": ("pressure", "1 bar", "positive"),
    "exhaust_pressure": ("pressure", "1.1 bar", "positive"),
    "polytropic_compression": ("dimensionless", 1.35, "exponent"),
    "polytropic_expansion": ("dimensionless", 1.28, "exponent"),
    "combustion_start": ("angle", "-15 deg", None),
    "combustion_duration": ("angle", "55 deg", "positive"),
    "wiebe_a": ("dimensionless", 5.0, "positive"),
    "wiebe_m": ("dimensionless", 2.0, "nonnegative"),
    "heat_release": ("energy", None, "positive"),
    "gamma": ("dimensionless", 1.35, "exponent"),
}
#: Keys of the other models, checked one by one in the [pressure] table itself.
_CSV_KEYS = ("file", "unit", "angle_column", "pressure_column", "decimal")
_GAUSSIAN_KEYS = ("quantity", "a", "b", "c", "offset")
#: Crank-angle samples per cycle on which a Gaussian pressure model is checked for a negative
#: absolute pressure (0.1 deg in a four-stroke cycle).
_CHECK_SAMPLES = 7200


def _parse_pressure(
    t: Table, base_dir: Path, operating: Operating, cycle_angle: float = 4 * math.pi
) -> tuple[tuple[OperatingPoint, ...], tuple[str, ...]]:
    """The operating points, by speed, and the field name of each (``pressure.point[2]``)."""
    model = t.string("model", choices=("wiebe", "csv", "gaussian"))
    common = {k: v for k, v in t.data.items() if k not in ("model", "point")}
    points = t.tables("point", [])
    t._used.update(common)
    # the table's own keys are checked even where every point overrides them (never used)
    _check_common(Table(common, t.path), model, base_dir)
    if not points:
        points = [Table({"speed": operating.rated_speed}, f"{t.path}.point[1]")]
    out = []
    for pt in points:
        merged = Table({**common, **pt.data}, pt.path)
        speed = merged.quantity("speed", "speed", positive=True, **bounds("speed"))
        if model == "wiebe":
            source = _parse_wiebe(merged, cycle_angle)
        elif model == "csv":
            source = _parse_csv(merged, base_dir, cycle_angle)
        else:
            source = _parse_gaussian(merged)
        merged.done()
        out.append((OperatingPoint(speed=speed, source=source), pt.path))
    out.sort(key=lambda item: item[0].speed)
    if any(b[0].speed == a[0].speed for a, b in itertools.pairwise(out)):
        raise EngineSpecError(f"{t.field('point')}: two operating points have the same speed")
    t.done()
    return tuple(op for op, _ in out), tuple(path for _, path in out)


def _check_common(t: Table, model: str, base_dir: Path) -> None:
    """Each key of the ``[pressure]`` table on its own (kind, sign, file present)."""
    for key in t.data:
        if model == "wiebe" and key in _WIEBE_KEYS:
            _wiebe_value(t, key)
        elif model == "csv" and key in _CSV_KEYS:
            _csv_value(t, key, base_dir)
        elif model == "gaussian" and key in _GAUSSIAN_KEYS:
            _gaussian_value(t, key, t.data.get("quantity", "pressure"))


def _wiebe_value(t: Table, key: str) -> float:
    kind, default, rule = _WIEBE_KEYS[key]
    value = t.quantity(
        key,
        kind,
        *(() if default is None else (default,)),
        positive=rule == "positive",
        nonnegative=rule == "nonnegative",
    )
    if rule == "exponent" and not 1.0 < value < 2.0:
        raise EngineSpecError(f"{t.field(key)}: {value:g} is outside (1, 2)")
    return value


def _parse_wiebe(t: Table, cycle_angle: float = 4 * math.pi) -> WiebeModel:
    values = {key: _wiebe_value(t, key) for key in _WIEBE_KEYS}
    values["exhaust_opening"] = t.quantity("exhaust_opening", "angle", None)
    values["blowdown_duration"] = t.quantity("blowdown_duration", "angle", None, positive=True)
    values["valve_overlap"] = t.quantity("valve_overlap", "angle", None, nonnegative=True)
    if cycle_angle < 3 * math.pi and values["valve_overlap"] is not None:
        raise EngineSpecError(
            f"{t.field('valve_overlap')}: a two-stroke cycle has no valve overlap"
        )
    model = WiebeModel(**values)
    # combustion, blow-down and overlap must follow each other (see cranktrain.core.wiebe)
    from cranktrain.core.wiebe import check_gas_exchange
    from cranktrain.errors import PressureDataError

    try:
        check_gas_exchange(model, cycle_angle)
    except PressureDataError as exc:
        key = "combustion_start" if "combustion" in str(exc) else "exhaust_opening"
        raise EngineSpecError(f"{t.field(key)}: {exc}") from None
    return model


def _csv_value(t: Table, key: str, base_dir: Path):
    """One key of a CSV pressure source: the file's absolute path, the unit's size in Pa, a
    column number or the decimal separator."""
    if key == "file":
        path = Path(t.string("file"))
        if not path.is_absolute():
            path = (base_dir / path).resolve()
        if not path.is_file():
            what = "is a folder, not a file" if path.is_dir() else "does not exist"
            raise EngineSpecError(f"{t.field('file')}: pressure file {str(path)!r} {what}")
        return path
    if key == "unit":
        return parse_quantity(f"1 {t.string('unit', 'Pa')}", "pressure", t.field("unit"))
    if key == "decimal":
        return t.string("decimal", None, choices=(".", ","))
    return t.integer(key, 0 if key == "angle_column" else 1, minimum=0, maximum=1000)


def _parse_csv(t: Table, base_dir: Path, cycle_angle: float = 4 * math.pi) -> CsvTrace:
    path = _csv_value(t, "file", base_dir)
    scale = _csv_value(t, "unit", base_dir)
    trace = CsvTrace(
        path=str(path),
        pressure_scale=scale,
        angle_column=_csv_value(t, "angle_column", base_dir),
        pressure_column=_csv_value(t, "pressure_column", base_dir),
        decimal=_csv_value(t, "decimal", base_dir),
    )
    # read it once now so that a bad file is reported before any analysis runs
    from cranktrain.core.pressure import read_pressure_csv
    from cranktrain.errors import PressureDataError

    try:
        read_pressure_csv(
            trace.path,
            cycle_angle,
            angle_column=trace.angle_column,
            pressure_column=trace.pressure_column,
            pressure_scale=scale,
            decimal=trace.decimal,
        )
    except PressureDataError as exc:
        raise EngineSpecError(f"{t.field('file')}: {exc}") from None
    return trace


def _gaussian_value(t: Table, key: str, quantity: str):
    kind = "force" if quantity == "gas_force" else "pressure"
    if key == "quantity":
        return t.string("quantity", "pressure", choices=("pressure", "gas_force"))
    if key == "a":
        return t.quantities("a", kind)
    if key == "b":
        return t.quantities("b", "angle")
    if key == "c":
        return t.quantities("c", "angle", positive=True)
    return t.quantity("offset", kind, 0.0)


def _parse_gaussian(t: Table) -> GaussianModel:
    quantity = _gaussian_value(t, "quantity", "pressure")
    a, b, c = (_gaussian_value(t, key, quantity) for key in ("a", "b", "c"))
    if not (len(a) == len(b) == len(c)) or not a:
        raise EngineSpecError(f"{t.field('a')}: a, b and c must be non-empty lists of equal length")
    offset = _gaussian_value(t, "offset", quantity)
    return GaussianModel(quantity=quantity, a=a, b=b, c=c, offset=offset)


def _check_absolute_pressure(engine: Engine, fields: tuple[str, ...]) -> None:
    """A Gaussian-sum model gives a positive absolute pressure over the whole cycle (its sum of
    terms can dip below zero where a negative term outweighs the others and the offset)."""
    import numpy as np

    from cranktrain.core.pressure import source_pressure

    alpha = engine.cycle_angle * (np.arange(_CHECK_SAMPLES) / _CHECK_SAMPLES - 0.5)
    for op, field in zip(engine.pressure, fields, strict=True):
        if not isinstance(op.source, GaussianModel):
            continue
        cyls = engine.cylinders if op.source.quantity == "gas_force" else engine.cylinders[:1]
        for cyl in cyls:
            p = source_pressure(engine, cyl, op.source, alpha)
            k = int(np.argmin(p))
            if not p[k] >= 0.0:
                where = f", cylinder {cyl.index}" if len(cyls) > 1 else ""
                raise EngineSpecError(
                    f"{field}: the Gaussian model gives a negative absolute pressure, "
                    f"{p[k] / 1e5:.4g} bar at {math.degrees(alpha[k]):.1f} deg from firing "
                    f"TDC{where} (a, offset: absolute pressures)"
                )


# ---------------------------------------------------------------------------- materials
def _poisson_ratio(mt: Table) -> float | None:
    """``poisson_ratio`` in [0, 0.5): at 0.5 the material is incompressible and its
    finite-element stiffness has no value."""
    nu = mt.number("poisson_ratio", None, minimum=0.0, maximum=0.5)
    if nu is not None and nu >= 0.5:
        raise EngineSpecError(
            f"{mt.field('poisson_ratio')}: {nu} must be less than 0.5 (an incompressible "
            "material has no finite stiffness)"
        )
    return nu


def _parse_materials(t: Table) -> dict[str, Material]:
    out = {}
    for part in list(t.data):
        mt = t.table(part)
        out[part] = Material(
            name=mt.string("name", part),
            density=mt.quantity("density", "density", positive=True),
            youngs_modulus=mt.quantity("youngs_modulus", "stress", None, positive=True),
            poisson_ratio=_poisson_ratio(mt),
            yield_strength=mt.quantity("yield_strength", "stress", None, positive=True),
            tensile_strength=mt.quantity("tensile_strength", "stress", None, positive=True),
            fatigue_limit=mt.quantity("fatigue_limit", "stress", None, positive=True),
        )
        mt.done()
    t.done()
    return out


def _parse_criteria(t: Table) -> Criteria:
    c = Criteria(
        min_safety_factor=t.number("min_safety_factor", None, positive=True),
        survival_probability=t.number("survival_probability", 0.5, minimum=1e-6, maximum=1 - 1e-6),
        cycles=t.number("cycles", 1e7, positive=True),
        max_phase_difference=t.quantity("max_phase_difference", "angle", None, nonnegative=True),
    )
    t.done()
    return c
