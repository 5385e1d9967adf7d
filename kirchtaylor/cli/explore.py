"""The ``explore`` subcommand: the interactive explorer in the browser (``explore`` extra)."""

from __future__ import annotations

import argparse
from typing import Any


def _port(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, but it is {text!r}") from None
    if not 0 <= v <= 65535:
        raise argparse.ArgumentTypeError(f"must be from 0 to 65535, but it is {text!r}")
    return v


def add_parsers(sub: Any) -> None:
    p = sub.add_parser("explore",
                       help="serve the interactive strobe-map explorer on 127.0.0.1 (needs the"
                            " explore extra)")
    p.add_argument("--port", type=_port, default=0, help="port (default 0: a free one)")
    p.add_argument("--open", action="store_true", help="open the page in a browser")
    p.set_defaults(func=_explore)


def _explore(args: argparse.Namespace) -> int:
    try:
        import bokeh  # noqa: F401
    except ImportError:
        raise ValueError("the explorer needs Bokeh: pip install 'kirchtaylor[explore]'") from None
    from ..jobs.explore import serve

    serve(args.port, open_browser=args.open)
    return 0
