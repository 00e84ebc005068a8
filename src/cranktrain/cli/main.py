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
import sys

from cranktrain import __version__
from cranktrain.errors import CranktrainError
from cranktrain.memory import avoid_huge_pages

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMANDS = [
    "run",
    "check",
    "example",
    "rigid",
    "design",
    "mesh",
    "modes",
    "convergence",
    "reduce",
    "torsion",
    "dynamics",
    "m53",
    "sn_fit",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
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


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    avoid_huge_pages()  # NumPy's huge-page requests are the slow path here (cranktrain.memory)
    try:
        status = args.func(args)
    except CranktrainError as exc:
        print(f"cranktrain {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`: not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print(f"cranktrain {args.command}: interrupted", file=sys.stderr)
        return 130
    return int(status or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
