"""The optional ``[bearings]`` section: hydrodynamic main and big-end (crankpin) bearings.

::

    [bearings]
    clearance = "25 um"               # radial clearance of every bearing (default for both below)
    main_clearance = "30 um"          # main bearings: a value or one per journal
    pin_clearance = "25 um"           # big-end bearings: a value or one per crankpin
    main_width = "20 mm"              # default: the [crankshaft] main journal lengths
    pin_width = "22 mm"               # default: the [crankshaft] crankpin lengths
    main_diameter = "48 mm"           # default: the [crankshaft] main journal diameters
    pin_diameter = "42 mm"            # default: the [crankshaft] crankpin diameters
    oil_viscosity = "7 mPa s"         # dynamic viscosity at the operating temperature, or
    # oil_viscosity = ["60 mPa s", "9.5 mPa s", "4.5 mPa s"]   # at three temperatures:
    # oil_viscosity_temperatures = ["40 degC", "100 degC", "150 degC"]
    # oil_temperature = "120 degC"   #   the Vogel law through them, at this temperature
    min_film_thickness = "0.4 um"     # design limit of the minimum oil-film thickness (optional)

Widths and diameters are required when the engine file has no ``[crankshaft]``.  Vogel's law
``mu = a exp(b / (T - c))`` (Vogel 1921; the viscosity-temperature law of engine-bearing codes)
passes exactly through the three points given.  Bearings are plain 360° shells without oil
grooves (:mod:`cranktrain.dynamics.multibody.journal_orbit`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cranktrain.errors import EngineSpecError
from cranktrain.spec.plausibility import LIMITS
from cranktrain.spec.reader import Table


@dataclass(frozen=True)
class BearingGeometry:
    """One plain bearing: diameter, width, radial clearance [m]."""

    diameter: float
    width: float
    clearance: float


@dataclass(frozen=True)
class BearingsSpec:
    """Parsed ``[bearings]`` section, SI units; one geometry per main journal and crankpin."""

    mains: tuple[BearingGeometry, ...]
    pins: tuple[BearingGeometry, ...]
    viscosity: float  #: dynamic viscosity at the operating temperature [Pa s]
    min_film_thickness: float | None = None  #: design limit [m]
    oil_temperature: float | None = None  #: [K], when the viscosity came from Vogel's law


def vogel_viscosity(temperatures, viscosities, temperature: float, field: str) -> float:
    """Viscosity [Pa s] at `temperature` [K] of Vogel's law through three (T [K], mu [Pa s])
    points.  Raises EngineSpecError naming `field` if no Vogel law passes through them
    (viscosity not falling with temperature, or ``c`` not below the temperatures)."""
    from scipy.optimize import brentq

    (t1, t2, t3), (m1, m2, m3) = zip(
        *sorted(zip(temperatures, viscosities, strict=True)), strict=True
    )
    if not (t1 < t2 < t3 and m1 > m2 > m3):
        raise EngineSpecError(f"{field}: viscosity must fall strictly with temperature")
    r = math.log(m1 / m2) / math.log(m2 / m3)

    # ln(m1/m2) / ln(m2/m3) = [1/(t1-c) - 1/(t2-c)] / [1/(t2-c) - 1/(t3-c)] = (t3-c)/(t1-c) x
    # (t2-t1)/(t3-t2): one root c < t1
    def f(c):
        return (t3 - c) / (t1 - c) * (t2 - t1) / (t3 - t2) - r

    lo = t1 - 1e6
    if f(lo) * f(t1 - 1e-9) > 0:
        raise EngineSpecError(f"{field}: no Vogel law mu = a exp(b/(T - c)) fits these values")
    c = brentq(f, lo, t1 - 1e-9, xtol=1e-12)
    b = math.log(m1 / m2) / (1 / (t1 - c) - 1 / (t2 - c))
    if temperature <= c:
        raise EngineSpecError(f"{field}: the temperature is below the Vogel law's pole {c:.1f} K")
    return m2 * math.exp(b * (1 / (temperature - c) - 1 / (t2 - c)))


def _temperature(table: Table, key: str, raw, index: int | None = None) -> float:
    """A temperature [K]: ``"120 degC"`` (or ``°C``) or a quantity in kelvin; `index`: its
    place in the list `key` (named in errors)."""
    f = table.field(key) if index is None else f"{table.field(key)}[{index}]"
    if isinstance(raw, str):
        text = raw.strip()
        for suffix in ("degC", "°C"):
            if text.endswith(suffix):
                from cranktrain.units import parse_quantity

                value = parse_quantity(text[: -len(suffix)].strip(), "dimensionless", f) + 273.15
                break
        else:
            value = _kelvin(text, f)
    else:
        value = _kelvin(raw, f)
    lo, hi = LIMITS["oil_temperature"]
    if not lo <= value <= hi:
        raise EngineSpecError(
            f"{f}: {raw!r} is outside the oil temperatures accepted ({lo:g}-{hi:g} K)"
        )
    return value


def _kelvin(raw, field: str) -> float:
    from cranktrain.units import parse_quantity

    if isinstance(raw, str) and raw.strip().endswith("K"):
        return parse_quantity(raw.strip()[:-1].strip(), "dimensionless", field)
    raise EngineSpecError(f"{field}: give a temperature such as '120 degC' or '393 K', not {raw!r}")


def _per_bearing(
    table: Table, key: str, default, n: int, what: str, missing: str
) -> tuple[float, ...]:
    if isinstance(table.data.get(key), list):
        values = table.quantities(key, "length", positive=True)
        if len(values) != n:
            raise EngineSpecError(f"{table.field(key)}: {len(values)} values for {n} {what}")
        return values
    value = table.quantity(key, "length", None, positive=True)
    if value is not None:
        return (value,) * n
    if default is None:
        raise EngineSpecError(f"{table.field(key)}: required ({missing})")
    return tuple(default)


def parse(table: Table, engine, crankshaft=None) -> BearingsSpec:
    """Entry point used by :func:`cranktrain.spec.load_engine` for ``[bearings]``;
    `crankshaft` is the parsed ``[crankshaft]`` (or None), which gives the default sizes."""
    if engine.layout == "opposed-piston":
        raise EngineSpecError(
            "bearings: not supported for opposed-piston engines (the bearings stage takes its "
            "loads from the slider-crank rigid model)"
        )
    n_main = len(engine.main_bearing_positions)
    n_pin = len(engine.cylinders)
    if crankshaft is not None and len(crankshaft.journals) != n_main:
        crankshaft = None  # journals and main bearings differ: no defaults from it
    clearance = table.quantity("clearance", "length", None, positive=True)
    sizes = {}
    for part, n, what in (("main", n_main, "main bearings"), ("pin", n_pin, "crankpins")):
        if crankshaft is not None:
            items = crankshaft.journals if part == "main" else crankshaft.throws
            width = [x.length for x in items][:n]
            diam = [x.diameter for x in items][:n]
            if len(width) != n:
                width = diam = None
        else:
            width = diam = None
        c_default = None if clearance is None else (clearance,) * n
        no_shaft = "the engine file has no [crankshaft] to take it from"
        sizes[part] = [
            _per_bearing(table, f"{part}_diameter", diam, n, what, no_shaft),
            _per_bearing(table, f"{part}_width", width, n, what, no_shaft),
            _per_bearing(table, f"{part}_clearance", c_default, n, what, "or clearance"),
        ]
    for part in ("main", "pin"):
        d, _, c = sizes[part]
        for i, (di, ci) in enumerate(zip(d, c, strict=True)):
            if ci >= 0.01 * di:
                key = part + "_clearance" if table.has(part + "_clearance") else "clearance"
                raise EngineSpecError(
                    f"{table.field(key)}: {ci * 1e6:.4g} um is 1 % or more of the "
                    f"diameter {di * 1e3:.4g} mm (bearing {i + 1}); radial clearances are "
                    "about 0.05-0.1 %"
                )
    raw = table.data.get("oil_viscosity")
    temperature = None
    if isinstance(raw, list):
        mus = table.quantities(
            "oil_viscosity", "viscosity", positive=True, maximum=LIMITS["oil_viscosity"][1]
        )
        temps = table.raw_list("oil_viscosity_temperatures", None)
        if temps is None or len(temps) != 3 or len(mus) != 3:
            raise EngineSpecError(
                f"{table.field('oil_viscosity')}: a list needs three values and three "
                "oil_viscosity_temperatures (Vogel's law)"
            )
        temps_k = [
            _temperature(table, "oil_viscosity_temperatures", t, i) for i, t in enumerate(temps)
        ]
        t_raw = table.string("oil_temperature", None)
        if t_raw is None:
            raise EngineSpecError(f"{table.field('oil_temperature')}: required with a list")
        temperature = _temperature(table, "oil_temperature", t_raw)
        mu = vogel_viscosity(temps_k, mus, temperature, table.field("oil_viscosity"))
    else:
        mu = table.quantity(
            "oil_viscosity", "viscosity", positive=True, maximum=LIMITS["oil_viscosity"][1]
        )
    limit = table.quantity(
        "min_film_thickness", "length", None, positive=True, maximum=LIMITS["film_thickness"][1]
    )
    mains = tuple(BearingGeometry(*v) for v in zip(*sizes["main"], strict=True))
    pins = tuple(BearingGeometry(*v) for v in zip(*sizes["pin"], strict=True))
    return BearingsSpec(mains, pins, mu, limit, temperature)
