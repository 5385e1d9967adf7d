"""Memory of long streamed strobe runs: peak RSS of kt.run_strobe against run length.

Run ``python benchmarks/run_memory.py`` (tens of minutes: the 10^7-period run dominates;
``--quick`` for a smoke run that writes nothing, ``--lengths`` to choose); it rewrites the
section "Streamed-run memory" of benchmarks/RESULTS.md.

Every run is a fresh process: it imports kirchtaylor, compiles the integrator with a
1-period warm-up (so the compiler's own peak is in the baseline), notes its resident set
(VmRSS) and peak (VmHWM), then streams the run to an HDF5 file in /tmp, sampling VmRSS at
every commit, and reports the peak at the end. Flat memory: the peak after the run equals
the baseline peak plus at most the chunk buffers, whatever the length.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _vm(key: str) -> float:
    """A /proc/self/status entry in MiB."""
    with open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024
    raise KeyError(key)


def child(n_periods: int, n_orbits: int, chunk: int, method: str) -> None:
    import h5py  # noqa: F401  (imported by the first commit: part of the baseline)
    import numpy as np

    import kirchtaylor as kt

    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    x0 = np.c_[np.linspace(1.9, 2.2, n_orbits), np.zeros(n_orbits)]
    d = tempfile.mkdtemp(prefix="kt-mem-")
    path = os.path.join(d, "run.h5")
    kt.strobe(rod, x0, 1, method=method, threads=1)  # compile
    base_rss, base_hwm = _vm("VmRSS"), _vm("VmHWM")
    samples: list[tuple[int, float]] = []
    every = max(1, n_periods // chunk // 20)
    count = [0]

    def cb(done: int, total: int) -> None:
        count[0] += 1
        if count[0] % every == 0 or done == total:
            samples.append((done, _vm("VmRSS")))

    t0 = time.perf_counter()
    s = kt.run_strobe(path, rod, x0, n_periods, chunk=chunk, method=method, threads=1,
                      callback=cb)
    wall = time.perf_counter() - t0
    size = os.path.getsize(path) / 2**20
    os.remove(path)
    os.rmdir(d)
    print(json.dumps({"n_periods": n_periods, "n_orbits": n_orbits, "chunk": chunk,
                      "method": method, "completed": s.completed, "status": s.status,
                      "base_rss": base_rss, "base_hwm": base_hwm, "peak": _vm("VmHWM"),
                      "rss_end": _vm("VmRSS"), "samples": samples, "wall": wall,
                      "file_mib": size}))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--child", nargs=4, default=None, metavar=("N", "ORBITS", "CHUNK",
                                                               "METHOD"))
    ap.add_argument("--lengths", default=None,
                    help="comma-separated N:orbits pairs, e.g. 10000:4,10000000:1")
    args = ap.parse_args(argv)
    if args.child:
        n, orb, ch, m = args.child
        child(int(n), int(orb), int(ch), m)
        return 0
    plan = args.lengths or ("200:4,2000:4" if args.quick else
                            "100000:4,1000000:4,100000:1,1000000:1,10000000:1")
    from benchmarks._bench import load, write_section
    from validation._common import md_table

    load0 = load()
    rows: list[tuple[object, ...]] = []
    raw = []
    for item in plan.split(","):
        n, orb = (int(v) for v in item.split(":"))
        out = subprocess.run([sys.executable, __file__, "--child", str(n), str(orb), "1000",
                              "grid"], capture_output=True, text=True, check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        raw.append(r)
        rss = [v for _, v in r["samples"]]
        rows.append((f"{n:.0e}", orb, f"{r['wall']:.0f}", f"{r['file_mib']:.1f}",
                     f"{r['base_rss']:.1f}", f"{r['base_hwm']:.1f}",
                     f"{min(rss):.1f}-{max(rss):.1f}", f"{r['peak']:.1f}",
                     f"{r['peak'] - r['base_hwm']:+.1f}"))
        print(rows[-1], flush=True)
    if args.quick:
        return 0
    body = (f"Produced by `python benchmarks/run_memory.py`; load average at start {load0}, at"
            f" end {load()}. kt.run_strobe, paper's rod at omega = 0.6 omega0, alpha = 0.1,"
            " main-island orbits, grid method (the bulk method; the event method holds the"
            " same buffers), chunk = 1000 periods, one thread; one fresh process per row."
            " MiB throughout.\n\n"
            + md_table(["periods", "orbits", "wall (s)", "file (MiB)",
                        "RSS after compile", "peak after compile", "RSS during the run",
                        "peak at the end", "peak growth"], rows)
            + "\n\nThe points are written chunk by chunk and nothing per period is kept in"
            " memory: the chunk buffer is orbits x chunk x 2 doubles (64 kB for 4 orbits)."
            " peak growth = peak at the end - peak after compile; compare it between lengths"
            " (what grows with the run) rather than with zero (the first commit allocates"
            " HDF5's and h5py's buffers once).")
    write_section("Streamed-run memory", body)
    Path(tempfile.gettempdir(), "kt-run-memory.json").write_text(json.dumps(raw))
    return 0


if __name__ == "__main__":
    sys.exit(main())
