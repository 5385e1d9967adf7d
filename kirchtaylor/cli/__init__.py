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

from _kirchtaylor_launcher import interrupted as _interrupted

from .._version import __version__
from . import bvp, certify, chaos, chart, core, explore, periodic, sequence
from .args import Parser, check_outputs

_GROUPS = [core, periodic, chaos, explore, chart, certify, sequence, bvp]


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
        check_outputs(args)  # before any work
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"kirchtaylor {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if not _interrupted(exc):
            return _failed(args.command, exc)
        # the interrupt, wrapped by a library in an error of its own
        print(f"kirchtaylor {args.command}: interrupted", file=sys.stderr)
        return 130


def _failed(command: str, exc: Exception) -> int:
    """The one line and exit status of a command that failed."""
    if isinstance(exc, (ValueError, OSError)):  # bad input, or an output not writable
        print(f"kirchtaylor {command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    if isinstance(exc, MemoryError):
        print(f"kirchtaylor {command}: error: out of memory: ask for fewer orbits,"
              " periods or samples", file=sys.stderr)
        return 2
    if os.environ.get("KIRCHTAYLOR_DEBUG"):  # a bug or a library failure: one line too
        raise exc
    print(f"kirchtaylor {command}: internal error ({type(exc).__name__}):"
          f" {_one_line(exc)} (set KIRCHTAYLOR_DEBUG=1 for the traceback)", file=sys.stderr)
    return 3


def _one_line(exc: BaseException) -> str:
    """The first line of an exception's message, cut to 300 characters (a library's message
    can hold a whole signature dump)."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return text if len(text) <= 300 else text[:280] + "..."


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
