"""Throughput of the chaos indicators and the strobe map in the regions users run, with the
Taylor steps per orbit-period that explain the differences.

Run ``python benchmarks/region_throughput.py`` (a few minutes on a shared machine; ``--reps``
rounds, interleaved). It rewrites the section "Throughput by region" of benchmarks/RESULTS.md.

Regions (double precision, SIMD batches, one thread, compile cache warm):

* "benchmark": the 16 x 8 map of ``indicator_throughput.py`` (theta in [0.3, 2.8], P_theta in
  [-0.05, 0.05]) at omega = omega0, alpha = 0.3, 100 periods: orbits near the symmetry line;
* "tutorial": the chaos tutorial's quick grid (32 x 20, theta in [0.1, 3.0], P_theta in
  [-0.5, 0.5]) at the same rod, 60 periods: it reaches the fast bounces near the poles;
* "explorer": the explorer's default map (48 orbits on a grid over its full view) at
  omega = 0.6 omega0, alpha = 0.1, 300 periods, FLI/MEGNO (its "colour by") and the strobe
  map itself (grid method, the explorer's).

Orbit-periods per CPU second, and Taylor steps per orbit-period from the results' ``steps``
(the indicators integrate the tangent system too, so their steps are not the map's).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import load, write_section  # noqa: E402
from validation._common import md_table  # noqa: E402

SECTION = "Throughput by region"


def explorer_seeds() -> np.ndarray:
    """The explorer's default page seeds (48 orbits, as its seed grid lays them over its full
    view): cell centres of 10 columns over theta in [0.15, pi - 0.15] and 5 rows over
    P_theta in [-0.3, 0.3], row by row, the first 48."""
    t0, t1, p0, p1 = 0.15, math.pi - 0.15, -0.3, 0.3
    th = t0 + (t1 - t0) * (np.arange(10) + 0.5) / 10
    pp = p0 + (p1 - p0) * (np.arange(5) + 0.5) / 5
    tt, qq = np.meshgrid(th, pp)
    return np.c_[tt.ravel(), qq.ravel()][:48]


def regions() -> list[tuple[str, str, kt.Rod, np.ndarray, int]]:
    res = kt.Rod.paper(omega_ratio=1.0, alpha=0.3)
    a = np.array([(t, p) for p in np.linspace(-0.05, 0.05, 8)
                  for t in np.linspace(0.3, 2.8, 16)])
    b = np.array([(t, p) for p in np.linspace(-0.5, 0.5, 20)
                  for t in np.linspace(0.1, 3.0, 32)])
    ex = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    c = explorer_seeds()
    return [("benchmark (16 x 8, P_theta in [-0.05, 0.05], omega0, alpha 0.3)", "indicators",
             res, a, 100),
            ("chaos tutorial (32 x 20, theta in [0.1, 3.0], P_theta in [-0.5, 0.5])",
             "indicators", res, b, 60),
            ("explorer default (48 orbits, 0.6 omega0, alpha 0.1), FLI/MEGNO", "indicators",
             ex, c, 300),
            ("explorer default, strobe map (grid method)", "strobe", ex, c, 300)]


def run(kind: str, rod: kt.Rod, x: np.ndarray, n: int) -> tuple[float, float, int]:
    t = time.process_time()
    if kind == "indicators":
        r = kt.indicators(rod, x, n, threads=1)
    else:
        r = kt.strobe(rod, x, n, method="grid", threads=1)
    cpu = time.process_time() - t
    ok = np.asarray(r.status) == "ok"
    return cpu, float(np.sum(np.asarray(r.steps)[ok]) / (ok.sum() * n)), int(ok.sum())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "RESULTS.md")
    args = ap.parse_args()
    regs = regions()
    for _, kind, rod, x, _n in regs:  # compile
        run(kind, rod, x[:4], 2)
    la0 = load()
    times: dict[int, list[float]] = {i: [] for i in range(len(regs))}
    steps: dict[int, float] = {}
    okn: dict[int, int] = {}
    for _ in range(args.reps):
        for i, (_, kind, rod, x, n) in enumerate(regs):
            cpu, spp, k = run(kind, rod, x, n)
            times[i].append(cpu)
            steps[i], okn[i] = spp, k
    rows = []
    for i, (name, _kind, _, x, n) in enumerate(regs):
        med = statistics.median(times[i])
        rows.append((name, f"{len(x)} x {n}", f"{len(x) * n / med:.3g}", f"{steps[i]:.0f}",
                     f"{okn[i]}/{len(x)}", f"{min(times[i]):.2f}-{max(times[i]):.2f}"))
    text = (f"Produced by `python benchmarks/region_throughput.py`; load average at start"
            f" {la0}, at end {load()}. Double, SIMD batches, one thread, median CPU time of"
            f" {args.reps} interleaved rounds. Steps per orbit-period are Taylor steps of the"
            " orbits that completed, divided by their periods.\n\n"
            + md_table(["region", "orbits x periods", "orbit-periods per CPU s",
                        "Taylor steps per orbit-period", "completed", "CPU s"], rows)
            + "\n\nThe cost of an orbit-period follows its steps: orbits that swing out to the"
            " poles (large |P_theta|, the tutorial's grid) take several times the steps of"
            " those near the symmetry line, so a throughput is only quoted with its region.\n")
    print(text)
    write_section(SECTION, text, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
