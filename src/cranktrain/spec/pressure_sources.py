"""The ``[pressure]`` table of an engine file: the cylinder-pressure source of each operating
point, a Wiebe heat-release model, a measured CSV trace or a Gaussian sum, with their
checks (kind and sign of every key, the CSV file read once, the gas exchange in order, no
negative absolute pressure).  The models themselves are in :mod:`cranktrain.core.wiebe` and
:mod:`cranktrain.core.pressure`.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

from cranktrain.errors import EngineSpecError
from cranktrain.spec.engine import (
    CsvTrace,
    Engine,
    GaussianModel,
    Operating,
    OperatingPoint,
    WiebeModel,
)
from cranktrain.spec.plausibility import bounds
from cranktrain.spec.reader import Table
from cranktrain.units import parse_quantity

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


def parse_pressure(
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
    from cranktrain.core.pressure_trace import read_pressure_csv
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


def check_absolute_pressure(engine: Engine, fields: tuple[str, ...]) -> None:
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
