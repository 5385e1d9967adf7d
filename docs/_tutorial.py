"""Helpers of the executed pages (imported by their hidden first block; docs/hooks.py puts
this folder on sys.path): a matplotlib figure becomes an image of the page, rows become a
Markdown table, and FULL says whether the full or the quick variant of a study runs."""

from __future__ import annotations

import base64
import io
import os
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

#: The repository's root (the pages read its files wherever mkdocs is started from).
ROOT = Path(__file__).resolve().parent.parent

#: ``KIRCHTAYLOR_DOCS_FULL=1 mkdocs build`` runs the full studies; the default (and CI) the
#: quick ones, which keep the site's build to about a minute.
FULL = os.environ.get("KIRCHTAYLOR_DOCS_FULL", "") == "1"


def helpers(out: Callable[[str], None]) -> tuple[Callable[..., None], Callable[..., None]]:
    """``show(fig, alt)`` and ``table(header, rows)`` writing through ``out``. markdown-exec
    gives every block its own captured ``print``, so the page passes a function that looks
    ``print`` up when it is called."""

    def show(fig: Any, alt: str) -> None:
        """Write ``fig`` as an inline PNG (the page's figure) and close it."""
        import matplotlib.pyplot as plt

        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        data = base64.b64encode(buf.getvalue()).decode("ascii")
        out(f'<img alt="{alt}" src="data:image/png;base64,{data}" style="max-width:100%"/>\n')

    def table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
        """Write a Markdown table."""
        lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
        lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
        out("\n".join(lines) + "\n")

    return show, table
