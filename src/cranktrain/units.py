"""Physical quantities at the edges: parse ``"74 mm"``, ``"120 bar"``, ``"3800 rpm"`` to SI floats.

A quantity string has a restricted grammar, checked before anything is evaluated::

    quantity := number [unit]
    number   := [+-] digits [. digits] [e [+-] digits]       (ASCII digits)
    unit     := name [exponent] { (" " | "*" | "/") name [exponent] }
    exponent := ("^" | "**") [-] digit                         (one digit: m^2, kg m**-3)

so ``"9**9**9 mm"`` or ``"(2**1000) mm"`` are refused instead of being evaluated, and the
magnitude is bounded (:data:`MAX_MAGNITUDE`) before the unit conversion, which therefore
never overflows.  The unit names and their sizes come from `pint`; this module fixes the SI
target unit of each physical dimension we accept and turns every problem into one
:class:`~cranktrain.errors.EngineSpecError` naming the field.  Plain numbers are taken as SI
already and are bounded alike.

Building pint's registry costs about a second, more than a whole ``cranktrain rigid`` or
``check`` command needs otherwise.  A unit engine files use most (:data:`COMMON_UNITS`:
``mm``, ``deg``, ``bar``, ``rpm``, ``kg m^2``, ...) is therefore converted with pint's own
conversion factor written out, which gives the same float as pint (``value × factor``;
``tests/unit/test_units_fast_path.py`` checks every entry against pint); any other unit, and
every error, goes through pint.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Sequence

from cranktrain.errors import EngineSpecError

#: SI unit (as pint understands it) of each kind of quantity the engine file accepts.
SI_UNITS: dict[str, str] = {
    "length": "m",
    "area": "m**2",
    "volume": "m**3",
    "mass": "kg",
    "inertia": "kg*m**2",
    "unbalance": "kg*m",
    "angle": "rad",
    "speed": "rad/s",
    "angular_acceleration": "rad/s**2",
    "pressure": "Pa",
    "stress": "Pa",
    "force": "N",
    "torque": "N*m",
    "time": "s",
    "density": "kg/m**3",
    "stiffness": "N/m",
    "torsional_stiffness": "N*m/rad",
    "torsional_damping": "N*m*s/rad",
    "damping": "N*s/m",
    "viscosity": "Pa*s",
    "energy": "J",
    "frequency": "Hz",
    "dimensionless": "dimensionless",
}

#: Kinds whose unit must name an angle (pint takes the radian as dimensionless).
ANGULAR_KINDS = ("speed", "angular_acceleration")
#: Examples of units for each of :data:`ANGULAR_KINDS`, for error messages.
_ANGULAR_UNITS = {
    "speed": "rpm, rad/s, deg/s or rps",
    "angular_acceleration": "rpm/s, rad/s^2 or deg/s^2",
}

#: Largest magnitude accepted, of the number as written and of its SI value: no quantity of a
#: crank train comes near it (a Young's modulus is 2e11 Pa, a rigid bearing 1e10 N/m), and
#: products of a few such values stay far from the float range (1.8e308).
MAX_MAGNITUDE = 1e15
#: Smallest non-zero magnitude accepted (SI), for the same reason at the other end.
MIN_MAGNITUDE = 1e-15
#: Longest quantity string accepted [characters].
MAX_LENGTH = 80

_NUMBER = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_NAME = r"(?:[A-Za-z_µμ°Ω%][A-Za-z_0-9µμ°Ω]*)"
_FACTOR = rf"{_NAME}(?:(?:\^|\*\*)-?[0-9])?"
_UNIT = rf"{_FACTOR}(?:(?:\s*[*/]\s*|\s+){_FACTOR})*"
_QUANTITY = re.compile(rf"({_NUMBER})\s*({_UNIT})?")
_WORDS = re.compile(r"[+-]?(nan|inf|infinity)\b", re.IGNORECASE)


#: Units of the fast path: spelling -> (SI unit of :data:`SI_UNITS` it converts to, factor to
#: it).  The factors are those pint computes (``pint.Quantity(1, unit).to(si).magnitude``).
COMMON_UNITS: dict[str, tuple[str, float]] = {
    "m": ("m", 1.0),
    "cm": ("m", 1e-2),
    "mm": ("m", 1e-3),
    "um": ("m", 1e-6),
    "mm^2": ("m**2", 1e-6),
    "mm^3": ("m**3", 1e-9),
    "kg": ("kg", 1.0),
    "g": ("kg", 1e-3),
    "kg m": ("kg*m", 1.0),
    "kg*m": ("kg*m", 1.0),
    "g mm": ("kg*m", 1e-6),
    "kg mm": ("kg*m", 1e-3),
    "kg m^2": ("kg*m**2", 1.0),
    "kg*m^2": ("kg*m**2", 1.0),
    "rad": ("rad", 1.0),
    "deg": ("rad", math.pi / 180),
    "rad/s": ("rad/s", 1.0),
    "rpm": ("rad/s", 2 * math.pi / 60),
    "rpm/s": ("rad/s**2", 2 * math.pi / 60),
    "rad/s^2": ("rad/s**2", 1.0),
    "Pa": ("Pa", 1.0),
    "kPa": ("Pa", 1e3),
    "bar": ("Pa", 1e5),
    "MPa": ("Pa", 1e6),
    "GPa": ("Pa", 1e9),
    "N": ("N", 1.0),
    "kN": ("N", 1e3),
    "N m": ("N*m", 1.0),
    "N*m": ("N*m", 1.0),
    "s": ("s", 1.0),
    "ms": ("s", 1e-3),
    "kg/m^3": ("kg/m**3", 1.0),
    "N/m": ("N/m", 1.0),
    "N m/rad": ("N*m/rad", 1.0),
    "N m s/rad": ("N*m*s/rad", 1.0),
    "N s/m": ("N*s/m", 1.0),
    "Pa s": ("Pa*s", 1.0),
    "mPa s": ("Pa*s", 1e-3),
    "J": ("J", 1.0),
    "kJ": ("J", 1e3),
    "Hz": ("Hz", 1.0),
}


def _common_factor(unit: str, kind: str) -> float | None:
    """Size of `unit` in the SI unit of `kind` if `unit` is one of :data:`COMMON_UNITS` of
    this kind (spaces normalised), else None (pint decides)."""
    si, factor = COMMON_UNITS.get(" ".join(unit.split()), (None, 0.0))
    return factor if si == SI_UNITS[kind] else None


@functools.cache
def registry():
    """The package's pint UnitRegistry (created on first use, shared afterwards)."""
    import pint

    ureg = pint.UnitRegistry()
    ureg.define("rpm_ = revolution / minute")  # alias; pint already knows ``rpm``
    return ureg


def _a(kind: str) -> str:
    """``kind`` with its indefinite article: "a length", "an energy"."""
    return f"{'an' if kind[0] in 'aeiou' else 'a'} {kind}"


def parse_quantity(value, kind: str, field: str = "value") -> float:
    """Convert a number or a string with units to a float in the SI unit of `kind`.

    Parameters
    ----------
    value : float, int or str
        ``38e-3``, ``"38 mm"``, ``"3800 rpm"``; numbers are SI already.  Strings follow the
        grammar of the module docstring.
    kind : str
        A key of :data:`SI_UNITS`.
    field : str
        Field name used in error messages.

    Raises
    ------
    EngineSpecError
        One line naming `field`: not a number or a string, outside the grammar, an unknown
        unit, the wrong dimension, not finite, or a magnitude outside
        [:data:`MIN_MAGNITUDE`, :data:`MAX_MAGNITUDE`] (zero is accepted).

    Examples
    --------
    >>> parse_quantity("74 mm", "length")
    0.074
    >>> round(parse_quantity("3000 rpm", "speed"), 6)
    314.159265
    """
    if kind not in SI_UNITS:
        raise ValueError(f"unknown quantity kind {kind!r}")
    if isinstance(value, bool):
        raise EngineSpecError(f"{field}: expected {_a(kind)}, got a boolean")
    if isinstance(value, int | float):
        try:
            out = float(value)
        except OverflowError:
            raise EngineSpecError(f"{field}: {value!r} is too large") from None
    elif isinstance(value, str):
        out = _parse_string(value, kind, field)
    else:
        raise EngineSpecError(
            f"{field}: expected a number or a string with units for {_a(kind)}, got {type(value).__name__}"
        )
    if not math.isfinite(out):
        raise EngineSpecError(f"{field}: {value!r} is not a finite number")
    _check_magnitude(out, value, field, "in SI units")
    return out


def _check_magnitude(x: float, shown, field: str, where: str) -> None:
    if x != 0.0 and not MIN_MAGNITUDE <= abs(x) <= MAX_MAGNITUDE:
        raise EngineSpecError(
            f"{field}: {shown!r} is outside the magnitudes accepted ({MIN_MAGNITUDE:g} to "
            f"{MAX_MAGNITUDE:g} {where})"
        )


def _parse_string(text: str, kind: str, field: str) -> float:
    stripped = text.strip()
    if len(stripped) > MAX_LENGTH:
        raise EngineSpecError(f"{field}: {stripped[:20]!r}... is too long for a quantity")
    if _WORDS.match(stripped):
        raise EngineSpecError(f"{field}: {text!r} is not a finite number")
    m = _QUANTITY.fullmatch(stripped)
    if m is None:
        raise EngineSpecError(
            f"{field}: cannot read {text!r} as {_a(kind)}: expected a number and a unit such as "
            "'74 mm' or '1.2e-3 kg m^2' (unit exponents of one digit, no parentheses)"
        )
    number = float(m.group(1))  # the regular expression admits only what float() reads
    if not math.isfinite(number):
        raise EngineSpecError(f"{field}: {text!r} is not a finite number")
    _check_magnitude(number, text, field, "as written")
    unit = m.group(2)
    if unit is None:
        return number
    return number * _si_factor(unit, kind, field, text)


def _si_factor(unit: str, kind: str, field: str, text: str) -> float:
    """Size of `unit` in the SI unit of `kind`: the fast path, else pint (cached per unit and
    kind)."""
    common = _common_factor(unit, kind)
    if common is not None:
        return common
    try:
        return _factor(unit, kind)
    except _UnitError as exc:
        raise EngineSpecError(f"{field}: {exc.args[0].format(text=repr(text))}") from None


class _UnitError(Exception):
    pass


@functools.lru_cache(maxsize=512)
def _factor(unit: str, kind: str) -> float:
    import pint

    ureg = registry()
    try:
        units = ureg.parse_units(unit)
    except pint.errors.UndefinedUnitError as exc:
        raise _UnitError(f"unknown unit in {{text}} ({exc})") from None
    except Exception:  # pint raises many tokenizer errors on garbage
        raise _UnitError(f"cannot read {{text}} as {_a(kind)} with units") from None
    try:
        q = ureg.Quantity(1.0, units)
        if not q._ok_for_muldiv():  # offset units (degC) have no size
            raise _UnitError(f"{{text}}: a unit with an offset ({unit}) is not accepted here")
        if kind in ANGULAR_KINDS and q.to_root_units()._units.get("radian") != 1:
            # radians are dimensionless to pint: "63 Hz" would pass as 63 rad/s, not 63 rev/s
            raise _UnitError(
                f"{{text}} has no angle in its unit: give {_a(kind)} in {_ANGULAR_UNITS[kind]} "
                "(a frequency in Hz or 1/s is ambiguous: revolutions or radians per second)"
            )
        return float(q.to(SI_UNITS[kind]).magnitude)
    except pint.errors.DimensionalityError:
        raise _UnitError(
            f"{{text}} is not {_a(kind)} (expected units convertible to {SI_UNITS[kind]})"
        ) from None


def parse_quantities(values: Sequence, kind: str, field: str = "value") -> list[float]:
    """Parse each item of a list with :func:`parse_quantity`."""
    if isinstance(values, str) or not isinstance(values, Sequence):
        raise EngineSpecError(f"{field}: expected a list of {kind} values")
    return [parse_quantity(v, kind, f"{field}[{i}]") for i, v in enumerate(values)]
