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
from cranktrain.spec.cylinders import check_defaults_used, check_throws, parse_cylinder
from cranktrain.spec.engine import (
    CYCLES,
    LAYOUTS,
    Counterweight,
    Criteria,
    Engine,
    Material,
    Operating,
)
from cranktrain.spec.firing_order import (
    assign_firing_angles,
    check_firing_order,
    order_of_angles,
    parse_firing_order,
)
from cranktrain.spec.plausibility import MAX_SPEEDS, bounds
from cranktrain.spec.pressure_sources import check_absolute_pressure, parse_pressure
from cranktrain.spec.reader import Table

#: Optional sections and the spec module that parses each.
SECTIONS = ("crankshaft", "bearings", "torsion", "design", "durability", "dynamics")
#: Sections that name files relative to the engine file (their parser takes ``base_dir``).
_FILE_SECTIONS = ("durability",)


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
        cylinders.append(parse_cylinder(ct, defaults, i, pitch or 0.0, layout))
    check_defaults_used(defaults, cyl_tables, layout)
    check_throws(cylinders, layout)

    firing_order = parse_firing_order(top, len(cylinders))
    cycle_angle = 4 * math.pi if cycle == "four-stroke" else 2 * math.pi
    cylinders = assign_firing_angles(cylinders, firing_order, cycle_angle, cyl_tables)
    if not top.has("firing_order"):  # explicit firing angles give the order
        firing_order = order_of_angles(cylinders, cycle_angle)
    check_firing_order(cylinders, firing_order, cycle_angle)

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
    pressure, pressure_fields = parse_pressure(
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
    check_absolute_pressure(engine, pressure_fields)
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


# ---------------------------------------------------------------------------- crankshaft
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
