"""The explorer's map job against the direct `kt.strobe` call, in one process, no browser.

Run ``python benchmarks/explorer_job.py [--reps N]`` (about two minutes). It computes the
explorer's default map (48 orbits x 300 periods at omega/omega0 = 0.62, alpha = 0.1) as the
page's map job does (chunks of 100 periods, in the page's worker thread, cancellable) and by
one direct call, interleaved, wall and CPU seconds, and writes the section "Explorer: the
map job against the direct call" of ``benchmarks/RESULTS.md``. It reaches inside the package
on purpose (the job's pieces and the runner's stop callback are not public):
``benchmarks/explorer.py`` measures the page as a user sees it.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Final

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import write_section  # noqa: E402

HERE = Path(__file__).resolve().parent
#: The explorer's strobe method for maps (the package's bulk method).
METHOD: Final = "grid"


SECTION_JOB = "Explorer: the map job against the direct call"


def measure_job(reps: int) -> tuple[dict[str, tuple[list[float], list[float]]], list[float]]:
    """Wall and CPU seconds of the default map (48 orbits x 300 periods at omega/omega0 =
    0.62) computed as the explorer's map job computes it and by one direct `kt.strobe` call,
    in this process, interleaved; "before" is the job with the stop callback installed at
    every step (as before the slices of `kirchtaylor.engine.runner.SLICE_SECONDS`)."""
    import threading
    from concurrent.futures import ThreadPoolExecutor

    import numpy as np

    from kirchtaylor.engine import runner
    from kirchtaylor.jobs.explore import CHUNK, FULL_VIEW, SWITCH_INTERVAL, seed_grid

    sys.setswitchinterval(SWITCH_INTERVAL)  # as the explorer's server sets it
    rod = kt.Rod.paper(omega_ratio=0.62, alpha=0.1)
    x0 = np.asarray(seed_grid(FULL_VIEW, 48), dtype=float)
    pool = ThreadPoolExecutor(1)  # the page's map lane
    sliced = runner._attempts

    def every_step(spec: Any, stop: Any, ms: int) -> list[tuple[int, dict[str, Any]]]:
        return [(ms, {} if stop is None else runner._stop_callback(stop))]

    def chunks(stoppable: bool) -> Any:
        with runner.cancellable(threading.Event()) if stoppable else _nothing():
            x, out = x0, [x0[:, None]]
            for k in range(0, 300, CHUNK):
                pts = np.asarray(kt.strobe(rod, x, CHUNK, first_period=k,
                                           method=METHOD).points)
                out.append(pts[:, 1:])
                x = pts[:, -1]
            return np.concatenate(out, axis=1)

    def job(before: bool) -> Any:
        runner._attempts = every_step if before else sliced
        try:
            return pool.submit(chunks, True).result()
        finally:
            runner._attempts = sliced

    variants = {
        "one direct kt.strobe call": lambda: kt.strobe(rod, x0, 300, method=METHOD).points,
        "3 calls of 100 periods (the job's chunks)": lambda: chunks(False),
        "the same in the page's worker thread": lambda: pool.submit(chunks, False).result(),
        "the map job, before (stop callback at every step)": lambda: job(True),
        "the map job, after (first 0.08 s of each propagation without it)": lambda: job(False),
    }
    want = variants["one direct kt.strobe call"]()
    for name, fn in variants.items():  # (and warms every thread's integrator)
        if not np.array_equal(fn(), want, equal_nan=True):
            raise RuntimeError(f"{name}: not the direct call's points bit for bit")
    out: dict[str, tuple[list[float], list[float]]] = {k: ([], []) for k in variants}
    load = [os.getloadavg()[0]]
    for _ in range(reps):
        for name, fn in variants.items():
            t, cpu = time.perf_counter(), time.process_time()
            fn()
            out[name][0].append(time.perf_counter() - t)
            out[name][1].append(time.process_time() - cpu)
    load.append(os.getloadavg()[0])
    pool.shutdown()
    return out, load


@contextmanager
def _nothing() -> Iterator[None]:
    yield


def _section_job(r: dict[str, tuple[list[float], list[float]]], load: list[float]) -> str:
    w0, c0 = r["one direct kt.strobe call"]
    lines = [
        f"`python benchmarks/explorer_job.py`: the default map computed the explorer's way"
        " and directly, in one process, interleaved, every variant's points checked equal to"
        f" the direct call's bit for bit; median of {len(w0)} rounds, ratios the medians of"
        " each round's ratio; GIL switch interval 0.2 ms (the explorer's). Load average (1"
        f" min) {load[0]:.1f} at start, {load[1]:.1f} at end, on 2 cores.", "",
        "| variant | wall | / direct | CPU | / direct |", "| --- | --- | --- | --- | --- |"]
    for name, (w, c) in r.items():
        rw = statistics.median(a / b for a, b in zip(w, w0, strict=True))
        rc = statistics.median(a / b for a, b in zip(c, c0, strict=True))
        lines.append(f"| {name} | {statistics.median(w):.3f} s | {rw:.2f} |"
                     f" {statistics.median(c):.3f} s | {rc:.2f} |")
    return "\n".join([*lines, ""])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=9)
    ap.add_argument("--out", type=Path, default=HERE / "RESULTS.md")
    args = ap.parse_args()
    r, load = measure_job(args.reps)
    text = _section_job(r, load)
    print(text)
    write_section(SECTION_JOB, text, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
