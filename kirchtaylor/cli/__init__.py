"""The ``kirchtaylor`` command line.

Each group of subcommands lives in a module of this package that adds its parsers (shared
argument types in `args`); errors in the
input are one line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from .. import __version__
from . import certify, chaos, chart, core, explore, periodic
from .args import Parser

_GROUPS = [core, periodic, chaos, explore, chart, certify]


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="kirchtaylor",
        description="Static shapes of nonhomogeneous Kirchhoff rods (heyoka Taylor integrator)."
        " Start with `kirchtaylor reproduce`.",
    )
    parser.add_argument("--version", action="version", version=f"kirchtaylor {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for group in _GROUPS:
        group.add_parsers(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:  # bad input, or an output that cannot be written
        print(f"kirchtaylor {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"kirchtaylor {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
