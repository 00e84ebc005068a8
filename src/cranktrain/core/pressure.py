"""Cylinder pressure over the working cycle: measured traces (CSV), the Wiebe model, Gaussian sums.

Conventions: ``alpha`` [rad] is the crank angle relative to a cylinder's own firing TDC; the
cylinder fires at the engine crank angle ``theta = cylinder.firing_angle``, so
``alpha = theta - firing_angle``.  Every trace is periodic in the cycle angle ``C`` (``4π``
four-stroke, ``2π`` two-stroke) and is stored on ``[-C/2, C/2)``.  Pressures are absolute [Pa].

Entry points for the rigid crank train: :func:`cylinder_pressure` (one cylinder, any angles)
and :func:`gas_pressure_traces` (all cylinders on a common ``theta`` grid).  Between the
engine file's operating points the pressure is interpolated linearly in speed; outside them
the nearest point is used.  Nothing is cached: a CSV source is read at each call.

CSV format (``docs/pressure.md``): one row per sample, crank angle in degrees relative to
firing TDC in one column and absolute pressure in another (unit declared in the engine file);
separators ``,``, ``;``, tab or spaces; lines starting with ``#`` are comments and one header
line before the data is allowed.  The decimal separator is ``.`` or ``,`` (declared, or taken
from the file when only one reading fits it: a decimal comma needs ``;``, tab or spaces
between the columns); a file that fits neither, or mixes them, is refused.  Angles may lie in
any window of one cycle (``-360..360``, ``0..720``) and are wrapped periodically.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cranktrain.core.gaussian_fit import periodic_gaussian_sum
from cranktrain.core.kinematics import slider_crank
from cranktrain.core.wiebe import wiebe_pressure
from cranktrain.errors import PressureDataError
from cranktrain.spec.engine import CsvTrace, Cylinder, Engine, GaussianModel, WiebeModel

#: Resampling methods of :func:`resample_periodic`.
METHODS = ("cubic", "linear")

#: Fewest samples accepted for one cycle in a CSV file.
MIN_ROWS = 8

_SPLIT = re.compile(r"[,;\s]+")
_SPLIT_NO_COMMA = re.compile(r"[;\s]+")
#: Column separators that make a comma a decimal comma.
_SEPARATORS = (";", "\t")


def wrap_angle(alpha, cycle_angle: float) -> np.ndarray:
    """Crank angles wrapped into ``[-C/2, C/2)`` [rad]."""
    half = cycle_angle / 2.0
    return np.mod(np.asarray(alpha, dtype=float) + half, cycle_angle) - half


@dataclass(frozen=True)
class PressureTrace:
    """Absolute cylinder pressure over one cycle.

    alpha : crank angle relative to firing TDC [rad], strictly increasing, within ``[-C/2, C/2)``.
    pressure : absolute pressure at ``alpha`` [Pa].
    cycle_angle : ``C`` [rad], ``4π`` (four-stroke) or ``2π`` (two-stroke).
    source : where the trace came from (file path or model name), for messages.
    """

    alpha: np.ndarray
    pressure: np.ndarray
    cycle_angle: float = 4.0 * math.pi
    source: str = ""

    def __post_init__(self) -> None:
        alpha = np.array(self.alpha, dtype=float)
        pressure = np.array(self.pressure, dtype=float)
        if alpha.ndim != 1 or alpha.shape != pressure.shape or alpha.size < 2:
            raise PressureDataError(
                f"{self.source or 'pressure trace'}: alpha and pressure must be 1-D of equal length >= 2"
            )
        if np.any(np.diff(alpha) <= 0):
            raise PressureDataError(
                f"{self.source or 'pressure trace'}: angles must increase strictly"
            )
        if alpha[-1] - alpha[0] >= self.cycle_angle:
            raise PressureDataError(
                f"{self.source or 'pressure trace'}: angles span more than one cycle"
            )
        alpha.flags.writeable = False
        pressure.flags.writeable = False
        object.__setattr__(self, "alpha", alpha)
        object.__setattr__(self, "pressure", pressure)

    def __call__(self, alpha, method: str = "cubic") -> np.ndarray:
        """Pressure [Pa] at any crank angles ``alpha`` [rad] (periodic resampling)."""
        return resample_periodic(self.alpha, self.pressure, alpha, self.cycle_angle, method)

    @property
    def peak_pressure(self) -> float:
        """Largest sampled pressure [Pa]."""
        return float(np.max(self.pressure))

    @property
    def peak_angle(self) -> float:
        """Crank angle of the largest sampled pressure [rad]."""
        return float(self.alpha[int(np.argmax(self.pressure))])


def resample_periodic(x, y, alpha, period: float, method: str = "cubic") -> np.ndarray:
    """Periodic interpolation of samples ``y(x)`` (one period, ``x`` increasing) at ``alpha``.

    ``method="cubic"``: periodic cubic spline (:class:`scipy.interpolate.CubicSpline`,
    ``bc_type="periodic"``), exact for trigonometric data to O(h^4); ``"linear"``: periodic
    piecewise linear (never overshoots, use for coarse data with sharp features).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    if method == "linear":
        return np.interp(alpha, x, y, period=period)
    from scipy.interpolate import CubicSpline  # slow to import: only for measured traces

    spline = CubicSpline(np.append(x, x[0] + period), np.append(y, y[0]), bc_type="periodic")
    return spline(x[0] + np.mod(alpha - x[0], period))


# ---------------------------------------------------------------------------- CSV files
def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def read_pressure_csv(
    path,
    cycle_angle: float = 4.0 * math.pi,
    *,
    angle_column: int = 0,
    pressure_column: int = 1,
    pressure_scale: float = 1.0,
    decimal: str | None = None,
) -> PressureTrace:
    """Read a measured cylinder-pressure trace.

    Parameters
    ----------
    path : str or Path
        CSV file: crank angle [deg] relative to firing TDC and absolute pressure per row.
    cycle_angle : float
        ``4π`` (four-stroke) or ``2π`` (two-stroke) [rad]; the file must cover one such cycle.
    angle_column, pressure_column : int
        Zero-based column numbers.
    pressure_scale : float
        Factor from the file's pressure unit to Pa (1e5 for bar).
    decimal : {".", ",", None}
        Decimal separator; None takes it from the file: a comma inside a column (columns
        separated by ``;``, tab or spaces) is a decimal comma, else the point is.

    Returns
    -------
    PressureTrace
        Sorted, wrapped into ``[-C/2, C/2)``; a sample exactly one cycle after another (the
        closing point of a ``-360..360`` file) is dropped.

    Raises
    ------
    PressureDataError
        One line naming the file (and the row, counted from 1 over all lines) for a missing,
        unreadable or empty file, a non-numeric, NaN or infinite value, a negative pressure,
        duplicate angles, angles that do not cover exactly one cycle, or numbers whose decimal
        separator is not the declared one or is ambiguous (points and commas mixed).
    """
    name = str(path)
    where = f"pressure file {name}"
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise PressureDataError(f"{where}: does not exist") from None
    except OSError as exc:
        raise PressureDataError(f"{where}: cannot be read ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise PressureDataError(f"{where}: not a UTF-8 text file") from None
    need = max(angle_column, pressure_column) + 1
    lines = []  # (line number, stripped text) of the data lines
    header_seen = False
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if (
            not lines
            and not header_seen
            and not any(_number(f) is not None for f in _SPLIT.split(stripped) if f)
        ):
            header_seen = True  # a header line: no number in it at all
            continue
        lines.append((lineno, stripped))
    if not lines:
        raise PressureDataError(f"{where}: no data rows (empty file)")
    separator, decimal = _csv_format(lines, decimal, where)
    rows: list[int] = []
    angles: list[float] = []
    pressures: list[float] = []
    for lineno, stripped in lines:
        fields = _fields(stripped, separator)
        if len(fields) < need:
            raise PressureDataError(
                f"{where}: row {lineno}: expected at least {need} columns, found {len(fields)}"
            )
        values = [_decimal_number(fields[i], decimal) for i in (angle_column, pressure_column)]
        for label, col, v in (
            ("angle", angle_column, values[0]),
            ("pressure", pressure_column, values[1]),
        ):
            if v is None:
                shown = fields[col] if len(fields[col]) <= 20 else fields[col][:20] + "..."
                raise PressureDataError(f"{where}: row {lineno}: {label} {shown!r} is not a number")
            if math.isnan(v):
                raise PressureDataError(f"{where}: row {lineno}: {label} is NaN")
            if not math.isfinite(v):
                raise PressureDataError(f"{where}: row {lineno}: {label} is infinite")
        p = values[1] * pressure_scale
        if abs(values[0]) > 1e6:
            raise PressureDataError(
                f"{where}: row {lineno}: angle {values[0]:g} deg is implausibly large"
            )
        if not math.isfinite(p):
            raise PressureDataError(
                f"{where}: row {lineno}: pressure {values[1]:g} overflows when scaled to Pa"
            )
        if p < 0:
            raise PressureDataError(
                f"{where}: row {lineno}: negative pressure {values[1]:g} (pressures must be absolute)"
            )
        rows.append(lineno)
        angles.append(values[0])
        pressures.append(p)
    return _trace_from_samples(
        np.radians(angles), np.array(pressures), np.array(rows), cycle_angle, where
    )


def _fields(line: str, separator: re.Pattern) -> list[str]:
    """The columns of one line."""
    return [f for f in separator.split(line) if f]


def _decimal_number(text: str, decimal: str) -> float | None:
    """A number written with the `decimal` separator (None if it is not one)."""
    if decimal == ",":
        if "." in text:
            return None
        text = text.replace(",", ".", 1)
    elif "," in text:
        return None
    return _number(text)


def _csv_format(lines: list[tuple[int, str]], decimal: str | None, where: str) -> tuple:
    """Column separator (a pattern) and decimal separator of the data `lines`.

    Commas separate the columns when the first data line has no ``;`` or tab and splits into
    numbers at its commas; the columns are then split at any of ``,``, ``;`` and whitespace
    and the decimal separator is the point.  Otherwise the columns are split at ``;`` and
    whitespace, and a comma inside a column is a decimal comma: declared, or taken from the
    file when its numbers have commas and no points (points and commas together are refused
    as ambiguous: a thousands separator, or two conventions mixed)."""
    lineno, first = lines[0]
    if (
        not any(s in first for s in _SEPARATORS)
        and "," in first
        and all(_number(f.strip()) is not None for f in first.split(","))
    ):
        if decimal == ",":
            raise PressureDataError(
                f"{where}: row {lineno}: decimal = ',' needs ';', tab or spaces between the "
                "columns, the file separates them with ','"
            )
        return _SPLIT, "."
    comma = point = None
    for n, line in lines:
        for f in _fields(line, _SPLIT_NO_COMMA):
            if "," in f and comma is None:
                comma = (n, f)
            if "." in f and point is None:
                point = (n, f)
    if decimal == "." and comma is not None:
        raise PressureDataError(
            f"{where}: row {comma[0]}: {comma[1][:20]!r} has a decimal comma, but the engine "
            "file declares decimal = '.'"
        )
    if decimal is None and comma is not None and point is not None:
        raise PressureDataError(
            f"{where}: decimal separator ambiguous: row {point[0]} has {point[1][:20]!r}, row "
            f"{comma[0]} has {comma[1][:20]!r}; declare decimal = '.' or ',' in the engine file"
        )
    return _SPLIT_NO_COMMA, decimal or ("," if comma is not None else ".")


def _trace_from_samples(alpha, pressure, rows, cycle_angle: float, where: str) -> PressureTrace:
    """Sort, check coverage and duplicates, wrap into ``[-C/2, C/2)``."""
    cycle_deg = math.degrees(cycle_angle)
    if alpha.size < MIN_ROWS:
        raise PressureDataError(
            f"{where}: only {alpha.size} data rows; one cycle needs at least {MIN_ROWS}"
        )
    order = np.argsort(alpha, kind="stable")
    alpha, pressure, rows = alpha[order], pressure[order], rows[order]
    tol = 1e-9 * cycle_angle
    steps = np.diff(alpha)
    dup = np.nonzero(steps <= tol)[0]
    if dup.size:
        k = int(dup[0])
        raise PressureDataError(
            f"{where}: rows {min(rows[k], rows[k + 1])} and {max(rows[k], rows[k + 1])} have the same "
            f"angle {math.degrees(alpha[k]):g} deg"
        )
    span = alpha[-1] - alpha[0]
    if span > cycle_angle + tol:
        raise PressureDataError(
            f"{where}: angles {math.degrees(alpha[0]):g} to {math.degrees(alpha[-1]):g} deg span more than "
            f"one {cycle_deg:g} deg cycle"
        )
    if span >= cycle_angle - tol:  # closing sample of the period: drop it
        alpha, pressure, rows, steps = alpha[:-1], pressure[:-1], rows[:-1], steps[:-1]
        span = alpha[-1] - alpha[0]
    gap = cycle_angle - span
    if gap > 2.0 * float(np.median(steps)) + tol:
        raise PressureDataError(
            f"{where}: angles {math.degrees(alpha[0]):g} to {math.degrees(alpha[-1]):g} deg do not cover a full "
            f"{cycle_deg:g} deg cycle (gap of {math.degrees(gap):g} deg)"
        )
    wrapped = wrap_angle(alpha, cycle_angle)
    order = np.argsort(wrapped, kind="stable")
    wrapped, pressure = wrapped[order], pressure[order]
    if np.any(np.diff(wrapped) <= 0):  # only possible through rounding at the wrap point
        raise PressureDataError(f"{where}: angles coincide after wrapping into one cycle")
    return PressureTrace(alpha=wrapped, pressure=pressure, cycle_angle=cycle_angle, source=where)


def write_pressure_csv(
    path,
    trace: PressureTrace,
    *,
    unit: str = "bar",
    scale: float = 1e5,
    comment: str = "",
    digits: int = 6,
) -> None:
    """Write a trace in the CSV format read by :func:`read_pressure_csv`.

    ``scale`` is the size of ``unit`` in Pa; ``comment`` lines are written with ``# ``.
    """
    lines = [f"# {c}" for c in comment.splitlines()] if comment else []
    lines.append(f"crank_angle_deg,pressure_{unit}")
    for a, p in zip(np.degrees(trace.alpha), trace.pressure / scale, strict=True):
        lines.append(f"{a:.10g},{p:.{digits}g}")
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


# ---------------------------------------------------------------------------- cylinder
def cylinder_volume(cylinder: Cylinder, alpha) -> np.ndarray:
    """Cylinder volume [m³] at crank angles ``alpha`` [rad] relative to its firing TDC.

    .. math:: V = V_c + A \\sum_k x_k(\\theta - \\psi_k - \\gamma_k),\\quad \\theta = \\theta_f + \\alpha,
              \\quad V_c = V_s / (\\varepsilon - 1)

    with the exact slider-crank piston positions ``x_k`` (one piston, or both pistons of an
    opposed-piston cylinder), bore area ``A`` and ``V_s`` the sum of the pistons' swept volumes.
    A cylinder with a pull-rod piston (opposed-piston outer piston) takes its volume from
    :class:`cranktrain.core.opposed.model.OpposedGeometry`, which knows both linkages.
    """
    alpha = np.asarray(alpha, dtype=float)
    if any(p.linkage == "pull" for p in cylinder.pistons):
        from cranktrain.core.opposed.model import geometry_from_cylinder

        p1 = cylinder.pistons[0]  # the model's angle is the inner piston's local crank angle
        return geometry_from_cylinder(cylinder).volume(
            cylinder.firing_angle + alpha - p1.throw_angle - p1.axis_angle
        )
    x = np.zeros_like(alpha)
    for p in cylinder.pistons:
        phi = cylinder.firing_angle + alpha - p.throw_angle - p.axis_angle
        x = x + slider_crank(phi, p.crank_radius, p.rod.length, 1.0, p.pin_offset).position
    return cylinder.clearance_volume + cylinder.area * x


def _cylinder(engine: Engine, cylinder_index: int) -> Cylinder:
    for c in engine.cylinders:
        if c.index == cylinder_index:
            return c
    raise ValueError(
        f"no cylinder {cylinder_index!r} (cylinders are numbered 1..{len(engine.cylinders)})"
    )


def source_pressure(
    engine: Engine, cylinder: Cylinder, source, alpha, method: str = "cubic"
) -> np.ndarray:
    """Absolute pressure [Pa] of one pressure source (one operating point) at ``alpha`` [rad]."""
    cycle = engine.cycle_angle
    if isinstance(source, WiebeModel):
        return wiebe_pressure(source, alpha, lambda a: cylinder_volume(cylinder, a), cycle)
    if isinstance(source, CsvTrace):
        trace = read_pressure_csv(
            source.path,
            cycle,
            angle_column=source.angle_column,
            pressure_column=source.pressure_column,
            pressure_scale=source.pressure_scale,
            decimal=source.decimal,
        )
        return trace(alpha, method)
    if isinstance(source, GaussianModel):
        values = periodic_gaussian_sum(
            wrap_angle(alpha, cycle), source.a, source.b, source.c, cycle, source.offset
        )
        if source.quantity == "gas_force":
            return values / cylinder.area + engine.crankcase_pressure
        return values
    raise TypeError(f"unknown pressure source {type(source).__name__}")


#: Polytropic exponent of the motored trace of a measured or fitted pressure source.
MOTORED_EXPONENT = 1.35


def motored_source_pressure(
    engine: Engine, cylinder: Cylinder, source, alpha, method: str = "cubic"
) -> np.ndarray:
    r"""Absolute pressure [Pa] of a misfiring (motored) cylinder at ``alpha`` [rad]: compression
    and expansion without combustion.

    A Wiebe source is evaluated with ``heat_release = 0`` and its compression exponent for the
    expansion and the (now heat-free) combustion interval too, so that the closed part of the
    cycle is one reversible polytrope through TDC (no net work; its gas exchange, and so its
    pumping loop, stay).  Any other source (measured trace, Gaussian fit) has no model of its
    compression, so its pressure at the compression's BDC (α = −π), p_BDC, is compressed and
    re-expanded polytropically, :math:`p = p_{BDC}(V(-\pi)/V(\alpha))^{1.35}` on
    [−π, π], and held at p_BDC over the gas exchange (four-stroke)."""
    import dataclasses

    if isinstance(source, WiebeModel):
        n_c = source.polytropic_compression
        motored = dataclasses.replace(source, heat_release=0.0, polytropic_expansion=n_c, gamma=n_c)
        return source_pressure(engine, cylinder, motored, alpha, method)
    alpha = np.asarray(alpha, dtype=float)
    cycle = engine.cycle_angle
    p_bdc = float(source_pressure(engine, cylinder, source, np.array([-math.pi]), method)[0])
    v_bdc = float(cylinder_volume(cylinder, np.array([-math.pi]))[0])
    w = wrap_angle(alpha, cycle)
    p = p_bdc * (v_bdc / cylinder_volume(cylinder, w)) ** MOTORED_EXPONENT
    return np.where(np.abs(w) <= math.pi, np.maximum(p, p_bdc), p_bdc)


def speed_weights(point_speeds, speed) -> np.ndarray:
    """Weights (n_speed, n_points) interpolating linearly in speed between operating points,
    constant (nearest point) outside their range.  Speeds [rad/s]."""
    pts = np.asarray(point_speeds, dtype=float)
    s = np.atleast_1d(np.asarray(speed, dtype=float))
    eye = np.eye(pts.size)
    return np.stack([np.interp(s, pts, eye[j]) for j in range(pts.size)], axis=-1)


def cylinder_pressure(
    engine: Engine, cylinder_index: int, speed, alpha, *, method: str = "cubic", motored=False
) -> np.ndarray:
    """Absolute cylinder pressure [Pa] of one cylinder.

    Parameters
    ----------
    engine : Engine
    cylinder_index : int
        Cylinder number as in ``Cylinder.index`` (1-based, as in the firing order).
    speed : float or array_like
        Crank speed [rad/s]; pressures are interpolated linearly between the engine file's
        operating points and held constant outside them.
    alpha : array_like
        Crank angles relative to this cylinder's firing TDC [rad] (periodic in the cycle angle).
    method : {"cubic", "linear"}
        Periodic resampling of CSV traces.
    motored : bool
        The cylinder misfires: its motored pressure (:func:`motored_source_pressure`).
        Otherwise a cylinder whose ``combustion_scale`` ``s`` is not 1 has
        ``p_motored + s (p - p_motored)``: its pressure rise over the motored trace scaled
        (cylinder-to-cylinder variation, a weak cylinder; ``s = 0`` is the misfire).

    Returns
    -------
    numpy.ndarray
        Shape of ``alpha`` for a scalar speed, else ``(n_speed, *alpha.shape)``.

    Examples
    --------
    >>> from cranktrain.spec import load_engine
    >>> engine = load_engine("three-cylinder")
    >>> p = cylinder_pressure(engine, 1, 3800 * np.pi / 30, np.radians([-180.0, 0.0]))
    >>> bool(p[0] == 1e5), bool(p[1] > 20e5)
    (True, True)
    """
    cyl = _cylinder(engine, cylinder_index)
    alpha = np.asarray(alpha, dtype=float)
    points = engine.pressure
    weights = speed_weights([op.speed for op in points], speed)  # (n_speed, n_points)
    used = np.nonzero(np.any(weights != 0.0, axis=0))[0]
    source = motored_source_pressure if motored else source_pressure
    values = np.stack([source(engine, cyl, points[j].source, alpha, method) for j in used])
    if not motored and cyl.combustion_scale != 1.0:
        base = np.stack(
            [motored_source_pressure(engine, cyl, points[j].source, alpha, method) for j in used]
        )
        values = base + cyl.combustion_scale * (values - base)
    out = np.tensordot(weights[:, used], values, axes=(1, 0))
    return out[0] if np.ndim(speed) == 0 else out


def gas_pressure_traces(
    engine: Engine, speed, theta, *, method: str = "cubic", motored=()
) -> np.ndarray:
    """Absolute pressures [Pa] of all cylinders on an engine crank-angle grid.

    ``theta`` [rad] is the crank angle (throw 1 from top, :mod:`cranktrain.spec.engine`); cylinder ``k``
    (row ``k - 1``) sees ``alpha = theta - firing_angle_k``.  Returns ``(n_cylinder, n_theta)``
    for a scalar ``speed`` [rad/s], else ``(n_speed, n_cylinder, n_theta)``.  Cylinders whose
    ``index`` is in `motored` misfire (:func:`motored_source_pressure`).
    """
    theta = np.asarray(theta, dtype=float)
    rows = [
        cylinder_pressure(
            engine,
            c.index,
            speed,
            theta - c.firing_angle,
            method=method,
            motored=c.index in motored,
        )
        for c in engine.cylinders
    ]
    return np.stack(rows, axis=-2)


def pressure_trace(
    engine: Engine, cylinder_index: int, speed: float, n: int = 7200
) -> PressureTrace:
    """The cylinder pressure at one speed [rad/s] as a :class:`PressureTrace` on ``n`` uniform
    angles over one cycle (e.g. to write it with :func:`write_pressure_csv` or to fit it)."""
    cycle = engine.cycle_angle
    alpha = -cycle / 2 + cycle * np.arange(n) / n
    p = cylinder_pressure(engine, cylinder_index, speed, alpha)
    return PressureTrace(
        alpha=alpha,
        pressure=p,
        cycle_angle=cycle,
        source=f"{engine.name} cylinder {cylinder_index}",
    )


def indicated_work(engine: Engine, cylinder_index: int, speed: float, n: int = 7200) -> float:
    """Indicated work per cycle ``∮ p dV`` [J] of one cylinder (periodic trapezoidal rule on
    ``n`` uniform angles; ``dV/dalpha`` by central differences of the exact volume)."""
    cyl = _cylinder(engine, cylinder_index)
    cycle = engine.cycle_angle
    alpha = -cycle / 2 + cycle * np.arange(n) / n
    h = 1e-6
    dv = (cylinder_volume(cyl, alpha + h) - cylinder_volume(cyl, alpha - h)) / (2 * h)
    p = cylinder_pressure(engine, cylinder_index, speed, alpha)
    return float(np.sum(p * dv) * cycle / n)


def imep(engine: Engine, cylinder_index: int, speed: float, n: int = 7200) -> float:
    """Indicated mean effective pressure [Pa]: indicated work / swept volume."""
    return (
        indicated_work(engine, cylinder_index, speed, n)
        / _cylinder(engine, cylinder_index).swept_volume
    )
