"""Measured cylinder-pressure traces: the CSV file of one operating point read into a periodic
trace, its resampling, and writing one.

Conventions as :mod:`cranktrain.core.pressure`: ``alpha`` [rad] relative to the cylinder's
firing TDC, periodic in the cycle angle ``C`` and stored on ``[-C/2, C/2)``; absolute
pressures [Pa].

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

from cranktrain.errors import PressureDataError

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
