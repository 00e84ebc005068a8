"""Options and helpers shared by several subcommands (speeds, quiet, output paths, safe file
names from user strings)."""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

from cranktrain.errors import EngineSpecError
from cranktrain.spec.crankshaft_reduction import MAX_MODES
from cranktrain.spec.plausibility import LIMITS, MAX_SPEEDS
from cranktrain.units import parse_quantity


def add_engine_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "engine",
        metavar="ENGINE",
        help="engine file (TOML) or bundled example name, e.g. three-cylinder",
    )


def add_quiet_argument(
    parser: argparse.ArgumentParser,
    help: str = "no progress bars (also off when stderr is not a terminal)",
) -> None:
    parser.add_argument("-q", "--quiet", action="store_true", help=help)


def add_speed_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--speed",
        action="append",
        metavar="RPM",
        help="engine speed in rpm (a number, or with units: '3800 rpm'); repeat for several",
    )
    parser.add_argument(
        "--speeds",
        metavar="START:STOP:STEP",
        help="speed range in rpm, inclusive of STOP when it lies on the step grid, e.g. 1000:4000:50",
    )


def add_modes_argument(p, *, minimum: int = 1, extra: str = "", short: bool = False) -> None:
    """``--modes N`` with one meaning everywhere: the modes of the free-free modal analysis
    (rigid-body modes included) and the fixed-interface modes of the reduction; default the
    engine file's ``[crankshaft.reduction] modes``, else the ``--fidelity`` preset's, else
    24 (:func:`cranktrain.flex.crankshaft_fe.mode_count`); `short` adds ``-n``."""
    p.add_argument(
        *(("-n",) if short else ()),
        "--modes",
        type=bounded(int, minimum, MAX_MODES),
        default=None,
        metavar="N",
        help="number of modes: of the modal analysis (rigid-body modes included) and "
        "fixed-interface modes of the reduction (default: [crankshaft.reduction] modes, else "
        f"the --fidelity preset's, else 24){extra}",
    )


def bounded(
    kind: type = float, low: float | None = None, high: float | None = None, *, above=False
):
    """An argparse ``type``: a finite `kind` (float or int) in ``[low, high]`` (``(low, high]``
    with `above`), else a one-line error naming the option."""

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {'a whole number' if kind is int else 'a number'}"
            ) from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
        if low is not None and (value < low or (above and value == low)):
            raise argparse.ArgumentTypeError(
                f"{text!r} must be {'more than' if above else 'at least'} {low:g}"
            )
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"{text!r} must be at most {high:g}")
        return value

    parse.__name__ = kind.__name__  # argparse names the type in "invalid <type> value"
    return parse


def parse_speed(text: str, field: str = "--speed") -> float:
    """A speed given on the command line, in rpm unless units are given; returns rad/s.

    Refused (one line naming `field`): not finite, not positive, or above the fastest engine
    (:data:`~cranktrain.spec.plausibility.LIMITS`)."""
    text = text.strip()
    try:
        rpm = float(text)
    except ValueError:
        omega = parse_quantity(text, "speed", field)
    else:
        if not math.isfinite(rpm):
            raise EngineSpecError(f"{field}: {text!r} is not a finite speed")
        omega = rpm * 2.0 * math.pi / 60.0
    _check_speed(omega, field, text)
    return omega


def parse_length_with_unit(text: str, field: str) -> float:
    """A length given on the command line with its unit (``"82 mm"``), in metres.  A bare
    number is refused: the options that took one meant mm (``dynamics --mesh-size``,
    ``balance-shaft --position``) where ``mesh``/``reduce --size`` mean metres."""
    try:
        float(text)
    except ValueError:
        return parse_quantity(text, "length", field)
    raise EngineSpecError(f"{field}: give the unit, e.g. '{text} mm'")


def _check_speed(omega: float, field: str, shown) -> None:
    highest = LIMITS["speed"][1]
    if not 0.0 < omega <= highest:
        raise EngineSpecError(
            f"{field}: {shown!r} must be a positive speed up to {highest * 30 / math.pi:.0f} rpm"
        )


def speeds_from_args(args: argparse.Namespace) -> list[float] | None:
    """Speeds [rad/s] from ``--speed``/``--speeds``, or None if neither was given (at most
    :data:`~cranktrain.spec.plausibility.MAX_SPEEDS` of them)."""
    speeds: list[float] = []
    for s in args.speed or []:
        speeds.append(parse_speed(s))
    if args.speeds:
        parts = args.speeds.split(":")
        if len(parts) != 3:
            raise EngineSpecError(f"--speeds: expected START:STOP:STEP in rpm, got {args.speeds!r}")
        try:
            start, stop, step = (float(p) for p in parts)
        except ValueError:
            raise EngineSpecError(
                f"--speeds: START:STOP:STEP must be numbers (rpm), got {args.speeds!r}"
            ) from None
        if not all(math.isfinite(v) for v in (start, stop, step)):
            raise EngineSpecError(f"--speeds: START:STOP:STEP must be finite, got {args.speeds!r}")
        if step <= 0 or stop < start or start <= 0:
            raise EngineSpecError(
                f"--speeds: need 0 < START <= STOP and STEP > 0, got {args.speeds!r}"
            )
        _check_speed(stop * math.pi / 30, "--speeds", args.speeds)
        n = math.floor((stop - start) / step + 1e-9) + 1
        if n + len(speeds) > MAX_SPEEDS:
            raise EngineSpecError(
                f"--speeds: {args.speeds!r} gives {n:,} speeds; at most {MAX_SPEEDS} are "
                "allowed (a larger STEP)"
            )
        speeds.extend((start + i * step) * 2.0 * math.pi / 60.0 for i in range(n))
    if len(speeds) > MAX_SPEEDS:
        raise EngineSpecError(f"--speed: {len(speeds)} speeds; at most {MAX_SPEEDS} are allowed")
    return speeds or None


def output_file(text: str, option: str = "-o", suffixes: tuple[str, ...] = (".nc", ".csv")) -> Path:
    """An output file named on the command line: refused (one line) when it names an existing
    folder, lies in a folder that is a file or has another extension than `suffixes`, before
    anything is computed."""
    path = Path(text)
    if path.is_dir() or text.endswith(("/", "\\")):
        raise EngineSpecError(f"{option}: {text!r} is a folder; give a file name")
    if suffixes and path.suffix.lower() not in suffixes:
        raise EngineSpecError(
            f"{option}: {text!r} has an unknown extension (use {' or '.join(suffixes)})"
        )
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise EngineSpecError(f"{option}: {str(parent)!r} is a file, not a folder")
            break
    return path


def output_folder(text: str, option: str = "-o") -> Path:
    """An output folder named on the command line: refused when it (or a parent) is a file."""
    path = Path(text)
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                raise EngineSpecError(f"{option}: {str(p)!r} is a file, not a folder")
            break
    return path


def safe_name(text: str) -> str:
    """`text` made safe as one path component (a file name from a user string such as the
    engine's name): letters, digits, ``.``, ``-`` and ``_`` are kept, anything else becomes
    ``_``; no leading dot; never empty."""
    name = re.sub(r"[^A-Za-z0-9._-]", "_", text).lstrip(".")
    return name[:80] or "_"
