"""Entry point of the ``cranktrain`` command.

Each subcommand lives in its own module ``cranktrain.cli.<name>`` exposing
``register(subparsers) -> argparse.ArgumentParser``; the parser's ``func`` default is called
with the parsed arguments and returns an exit status.  Heavy imports happen inside ``func`` so
that ``--help`` stays fast.  Any :class:`~cranktrain.errors.CranktrainError` is printed as one
line on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import math
import sys
import warnings

from cranktrain import __version__
from cranktrain.errors import CranktrainError
from cranktrain.memory import avoid_huge_pages

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMANDS = [
    "run",
    "check",
    "example",
    "rigid",
    "balance_shaft",
    "design",
    "mesh",
    "modes",
    "convergence",
    "reduce",
    "torsion",
    "dynamics",
    "durability",
    "m53",
    "scf",
    "sn_fit",
]


def _finite_float(text: str) -> float:
    """``type=float`` of every option: a finite number (``nan`` and ``inf`` are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


class Parser(argparse.ArgumentParser):
    """The command's parser: bad options are one line (``cranktrain rigid: error: argument
    --resolution: 'nan' is not a finite number (see cranktrain rigid --help)``), exit status 2,
    and every ``type=float`` option takes finite numbers only."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.register("type", float, _finite_float)

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="cranktrain",
        description=(
            "Engine crank-train dynamics and crankshaft durability. "
            "ENGINE is a TOML engine file or the name of a bundled example "
            "(see `cranktrain example --list`). Values in engine files accept units, "
            'e.g. "74 mm", "120 bar", "3800 rpm"; results are written in SI units.'
        ),
    )
    parser.add_argument("--version", action="version", version=f"cranktrain {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(f"cranktrain.cli.{name}").register(sub)
    return parser


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _show_warning(command: str):
    """``warnings.showwarning`` of the command: one line per warning, ``cranktrain check:
    warning: <message>`` (the category named unless it is one of cranktrain's own)."""

    def show(message, category, filename, lineno, file=None, line=None):
        own = (category.__module__ or "").startswith("cranktrain")
        text = _one_line(message) if own else f"{category.__name__}: {_one_line(message)}"
        print(f"cranktrain {command}: warning: {text}", file=file or sys.stderr)

    return show


def _os_error(exc: OSError) -> str:
    """One line for a failed file operation: the path(s) and the reason."""
    names = [n for n in (exc.filename, exc.filename2) if n is not None]
    reason = exc.strerror or _one_line(exc)
    if names:
        return f"{' -> '.join(map(str, names))}: {reason}"
    return _one_line(exc)


def main(argv: list[str] | None = None) -> int:
    """Run one command.  Exit status 0 on success, 2 for bad input (one line naming the field
    on stderr), 1 when the machine refuses (a full disk, a permission, too little memory: one
    line naming the path), 130 when interrupted."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # a bad option (one line printed, status 2), --help, --version
        return int(exc.code or 0)
    avoid_huge_pages()  # NumPy's huge-page requests are the slow path here (cranktrain.memory)
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning(args.command)
        try:
            status = args.func(args)
        except CranktrainError as exc:
            print(f"cranktrain {args.command}: error: {_one_line(exc)}", file=sys.stderr)
            return 2
        except BrokenPipeError:  # output piped into e.g. `head`: not an error
            import os

            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 0
        except KeyboardInterrupt:
            print(f"cranktrain {args.command}: interrupted", file=sys.stderr)
            return 130
        except OSError as exc:  # disk full, permission denied, ...: nothing half-written stays
            print(f"cranktrain {args.command}: error: {_os_error(exc)}", file=sys.stderr)
            return 1
        except MemoryError:
            print(
                f"cranktrain {args.command}: error: out of memory (a coarser resolution or "
                "fidelity needs less)",
                file=sys.stderr,
            )
            return 1
    return int(status or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
