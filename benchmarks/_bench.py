"""Shared pieces of the issue-16 benchmarks: interleaved timing and one section of
benchmarks/RESULTS.md rewritten in place (the other sections are left as they are)."""

from __future__ import annotations

import os
import re
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

RESULTS = Path(__file__).resolve().parent / "RESULTS.md"


def load() -> str:
    """The machine's load averages, as `uptime` prints them."""
    a, b, c = os.getloadavg()
    return f"{a:.2f}, {b:.2f}, {c:.2f}"


def interleaved(fns: dict[Any, Callable[[], Any]], reps: int, *, cpu: bool = False
                ) -> dict[Any, list[float]]:
    """Times of ``reps`` rounds, each calling every function once in turn after one untimed
    warm-up round, so a change of the machine's load hits every entry alike. ``cpu``: process
    CPU seconds instead of wall seconds (single-threaded work on a shared machine: other
    sessions' processes then do not count)."""
    clock = time.process_time if cpu else time.perf_counter
    for fn in fns.values():
        fn()
    out: dict[Any, list[float]] = {k: [] for k in fns}
    for _ in range(reps):
        for k, fn in fns.items():
            t0 = clock()
            fn()
            out[k].append(clock() - t0)
    return out


def med(xs: list[float]) -> float:
    return statistics.median(xs)


def write_section(title: str, body: str, path: Path = RESULTS) -> None:
    """Replace the top-level section ``# title`` of ``path`` (up to the next top-level
    heading) with ``body``, or append it."""
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    block = f"# {title}\n\n{body.strip()}\n\n"
    pat = re.compile(rf"^# {re.escape(title)}\n.*?(?=^# |\Z)", re.S | re.M)
    if pat.search(text):
        text = pat.sub(lambda _: block, text, count=1)
    else:
        text = text.rstrip("\n") + "\n\n" + block
    path.write_text(text.rstrip("\n") + "\n", encoding="utf-8")
