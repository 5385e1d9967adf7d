"""The reproduction report as a web page: Markdown rendered by Python-Markdown (with its
tables extension), the PNG figures inlined so that the page stands alone."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

__all__ = ["cell", "markdown_to_html"]

_IMG = re.compile(r'<img alt="([^"]*)" src="([^":]+\.png)" */?>')


def cell(text: object) -> str:
    """``text`` made safe for a Markdown table cell: a ``|`` (as in ``|theta - theta0|``)
    would end the cell, so it is escaped, and a newline would end the row."""
    return str(text).replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")


def markdown_to_html(md: str, folder: Path, title: str = "kirchtaylor report") -> str:
    """A self-contained HTML page of the Markdown ``md``; images named relative to
    ``folder`` are embedded as data URIs.

    Examples
    --------
    >>> page = markdown_to_html("| a | b |\\n|---|---|\\n| \\\\|x\\\\| | **y** |\\n", Path("."))
    >>> "<td>|x|</td>" in page and "<strong>y</strong>" in page
    True
    """
    import markdown

    body = markdown.markdown(md, extensions=["tables"], output_format="html")

    def inline(m: re.Match[str]) -> str:
        path = folder / html.unescape(m.group(2))
        if not path.exists():
            return m.group(0)
        data = base64.b64encode(path.read_bytes()).decode()
        return (f'<img style="max-width:100%" alt="{m.group(1)}"'
                f' src="data:image/png;base64,{data}">')

    body = _IMG.sub(inline, body)
    style = ("body{font-family:sans-serif;max-width:70em;margin:auto}"
             "table{border-collapse:collapse}td,th{border:1px solid #999;padding:4px}")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title><style>{style}</style></head><body>\n{body}\n</body></html>\n")
