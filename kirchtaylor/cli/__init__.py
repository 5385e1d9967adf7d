"""The ``kirchtaylor`` command line.

Each group of subcommands lives in a module of this package that adds its parsers (shared
argument types in `args`); errors in the
input are one line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from .._version import __version__
from . import certify, chaos, chart, core, explore, periodic, sequence
from .args import Parser

_GROUPS = [core, periodic, chaos, explore, chart, certify, sequence]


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
        print(f"kirchtaylor {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print(f"kirchtaylor {args.command}: error: out of memory: ask for fewer orbits,"
              " periods or samples", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"kirchtaylor {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug or a library failure: still one line, unless debugging
        if os.environ.get("KIRCHTAYLOR_DEBUG"):
            raise
        print(f"kirchtaylor {args.command}: internal error ({type(exc).__name__}):"
              f" {_one_line(exc)} (set KIRCHTAYLOR_DEBUG=1 for the traceback)",
              file=sys.stderr)
        return 3


def _one_line(exc: BaseException) -> str:
    """The first line of an exception's message, cut to 300 characters (a library's message
    can hold a whole signature dump)."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return text if len(text) <= 300 else text[:280] + "..."


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
