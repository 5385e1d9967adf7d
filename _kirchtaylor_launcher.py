"""The ``kirchtaylor`` console script: the command line, with Ctrl-C handled from the first
instant.

# NOTE: importing the package takes ~1.3 s (heyoka, numpy, mpmath); a Ctrl-C in that time
# used to end in a traceback, because the command line's own handler is not there yet. This
# module imports nothing of the package until it is inside the handler.
"""

from __future__ import annotations

import sys


def main() -> int:
    """Run ``kirchtaylor.cli.main``; an interrupt at any moment is one line and exit 130."""
    try:
        from kirchtaylor.cli import main as cli_main
    except BaseException as exc:
        # a library's import may wrap the interrupt in an error of its own (heyoka does)
        if _interrupted(exc):
            print("kirchtaylor: interrupted", file=sys.stderr)
            return 130
        raise
    try:
        return cli_main()
    except KeyboardInterrupt:
        print("kirchtaylor: interrupted", file=sys.stderr)
        return 130


def _interrupted(exc: BaseException | None) -> bool:
    """Whether ``exc`` is, or was caused by, a KeyboardInterrupt."""
    seen = 0
    while exc is not None and seen < 20:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc, seen = exc.__cause__ or exc.__context__, seen + 1
    return False


if __name__ == "__main__":
    raise SystemExit(main())
