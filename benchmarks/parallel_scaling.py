"""Scaling of strobe maps over 2 workers: threads against processes, event and grid.

Run ``python benchmarks/parallel_scaling.py`` (about 5 minutes; ``--quick`` for a smoke run
that writes nothing); it rewrites the section "Parallel scaling" of benchmarks/RESULTS.md.

Work: 64 orbits x 400 periods (about 0.2 s per worker with two), then x 2000 periods, of the
paper's rod (omega = 0.6 omega0, alpha = 0.1, theta(0)
in [0.5, 2.6], double, SIMD batches). Wall time, median of interleaved rounds; the process
pools are started and warmed (their integrators compiled) before timing, as a long session
would. Speed-up = time with one worker / time with two, the same kind of worker; "same
points" compares the two-worker map with the one-thread map bit for bit. The bare heyoka
counterpart is ``hy.ensemble_propagate_until_batch`` with the strobe event, 1 and 2 workers
(threads, heyoka's own), in the same rounds.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import interleaved, load, med, write_section  # noqa: E402
from benchmarks.strobe_throughput import (  # noqa: E402
    bare_event_ensemble_batch,
    bare_grid_ensemble_batch,
    bare_pars,
    build,
)
from validation._common import md_table  # noqa: E402


def _worker_cpu(pool: ProcessPoolExecutor) -> float:
    """CPU seconds used so far by the pool's worker processes (from /proc)."""
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in list(pool._processes):  # noqa: SLF001 - the pool's own pids, read only
        with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
            f = fh.read().rsplit(")", 1)[1].split()
        total += (int(f[11]) + int(f[12])) / tick
    return total


def with_cpu(fn: Any, pool: ProcessPoolExecutor | None, log: list[float]) -> Any:
    """``fn`` that also appends the CPU seconds per wall second it used (this process and,
    with a pool, its workers): about 2 when two workers really ran side by side."""
    def run() -> Any:
        c0 = time.process_time() + (_worker_cpu(pool) if pool else 0.0)
        t0 = time.perf_counter()
        out = fn()
        wall = time.perf_counter() - t0
        log.append((time.process_time() + (_worker_cpu(pool) if pool else 0.0) - c0) / wall)
        return out
    return run


def measure(rod: kt.Rod, init: np.ndarray, n_per: int, pools: dict[int, Any],
            reps: int) -> list[tuple[Any, ...]]:
    """The table's rows for ``n_per`` periods of the orbits ``init``."""
    n_orb, period = init.shape[0], rod.period
    rows: list[tuple[Any, ...]] = []
    tas = {k: build(k, n_per, period, bare_pars(rod)) for k in ("batch", "batch-event")}
    grid = np.arange(n_per + 1) * period
    fns: dict[Any, Any] = {}
    cpu: dict[Any, list[float]] = {}
    for method in ("event", "grid"):
        for w in (1, 2):
            fns[(method, "threads", w)] = with_cpu(lambda m=method, w=w: kt.strobe(
                rod, init, n_per, method=m, threads=w), None,
                cpu.setdefault((method, "threads", w), []))
            fns[(method, "processes", w)] = with_cpu(lambda m=method, w=w: kt.strobe(
                rod, init, n_per, method=m, executor=pools[w], block=n_orb // (2 * w)),
                pools[w], cpu.setdefault((method, "processes", w), []))
        for w in (1, 2):
            fns[(method, "bare heyoka ensemble", w)] = (
                (lambda w=w: bare_event_ensemble_batch(tas["batch-event"], init, n_per,
                                                       period, w))
                if method == "event" else
                (lambda w=w: bare_grid_ensemble_batch(tas["batch"], init, grid, w)))
    times = interleaved(fns, reps)
    ref = {m: kt.strobe(rod, init, n_per, method=m, threads=1).points
           for m in ("event", "grid")}
    for method in ("event", "grid"):
        for kind in ("threads", "processes", "bare heyoka ensemble"):
            t1, t2 = med(times[(method, kind, 1)]), med(times[(method, kind, 2)])
            same = "-"
            if kind != "bare heyoka ensemble":
                two = (kt.strobe(rod, init, n_per, method=method, threads=2)
                       if kind == "threads" else
                       kt.strobe(rod, init, n_per, method=method, executor=pools[2],
                                 block=n_orb // 4))
                same = "yes" if np.array_equal(two.points, ref[method],
                                               equal_nan=True) else "NO"
            c1, c2 = cpu.get((method, kind, 1)), cpu.get((method, kind, 2))
            # CPU seconds spent on the work with 2 workers against 1: 1.00 = no
            # overhead from running in parallel
            eff = "-" if c1 is None or c2 is None else (
                f"{t1 * med(c1[1:]) / (t2 * med(c2[1:])):.2f}")
            rows.append((n_per, method, kind, f"{n_orb * n_per / t1:.3g}",
                         f"{n_orb * n_per / t2:.3g}", f"{t1 / t2:.2f}", same,
                         f"{min(times[(method, kind, 2)]):.2f}-"
                         f"{max(times[(method, kind, 2)]):.2f}",
                         "-" if c2 is None else f"{med(c2[1:]):.2f}", eff))
            print(rows[-1])
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reps", type=int, default=None)
    args = ap.parse_args(argv)
    n_orb, lengths = (16, (40,)) if args.quick else (64, (400, 2000))
    reps = args.reps or (2 if args.quick else 5)
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    init = np.c_[np.linspace(0.5, 2.6, n_orb), np.zeros(n_orb)]
    load0 = load()
    ctx = mp.get_context("forkserver")
    pools = {w: ProcessPoolExecutor(w, mp_context=ctx) for w in (1, 2)}
    try:
        for w, ex in pools.items():  # start and compile in every worker
            for method in ("event", "grid"):
                kt.strobe(rod, init[: 4 * w], 2, method=method, executor=ex, block=4)
        rows = [r for n_per in lengths for r in measure(rod, init, n_per, pools, reps)]
    finally:
        for ex in pools.values():
            ex.shutdown()
    if args.quick:
        return 0
    body = (f"Produced by `python benchmarks/parallel_scaling.py`; load average at start {load0},"
            f" at end {load()} ({os.cpu_count()} cores). Work: {n_orb} orbits x"
            f" {' or '.join(map(str, lengths))} periods"
            f" (SIMD batches), median wall time of {reps} interleaved rounds.\n\n"
            + md_table(["periods", "method", "workers", "1 worker (orbit-periods/s)",
                        "2 workers (orbit-periods/s)", "speed-up", "same points as 1 thread",
                        "2-worker times (s)", "CPU s per wall s, 2 workers",
                        "CPU of 1 worker / CPU of 2"], rows)
            + "\n\nThe last column (CPU seconds of this process and its workers per wall"
            " second, median over the timed rounds) says how much of the two cores the"
            " two workers got: about 2 when the machine was free; below that, other work"
            " took the rest, and the speed-up measures the machine, not the code. The"
            " last column compares the CPU seconds the same work took with one worker and"
            " with two: 1.00 means running in parallel added no work, so on two free cores"
            " the speed-up would be about twice that column.")
    write_section("Parallel scaling", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
