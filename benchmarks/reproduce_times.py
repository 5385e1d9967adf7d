"""The main job's wall time, cold (empty heyoka JIT cache) and warm, per stage.

Run ``python benchmarks/reproduce_times.py`` (about 6 minutes; ``--quick`` runs only the
quick job once and writes nothing); it rewrites the section "Main job times" of
benchmarks/RESULTS.md.

Each run is ``kirchtaylor reproduce [--quick] --workers W --no-progress`` in a fresh process.
heyoka keeps its on-disk JIT cache under ``$XDG_CACHE_HOME/heyoka``
(``heyoka.llvm_state.get_diskcache_path()``): a cold run gets an empty folder as
``XDG_CACHE_HOME``, so every integrator is compiled, and matplotlib keeps its own font cache
through ``MPLCONFIGDIR`` (otherwise the cold run would also time matplotlib rebuilding its
font list). A warm run (2 workers only) reuses the folder of the cold run before it. Wall
times of the whole command (imports included) and each stage's own time from the job's
timings.json; medians over the repeats.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks._bench import load, write_section  # noqa: E402
from validation._common import md_table  # noqa: E402


def one_run(quick: bool, workers: int, cache: Path, mpl: Path) -> dict[str, object]:
    out = Path(tempfile.mkdtemp(prefix="kt-repro-"))
    env = {**os.environ, "XDG_CACHE_HOME": str(cache), "MPLCONFIGDIR": str(mpl)}
    cmd = [sys.executable, "-m", "kirchtaylor", "reproduce", "--out", str(out),
           "--no-progress", "--workers", str(workers)] + (["--quick"] if quick else [])
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)  # the job and its stage workers
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    timings = json.loads((out / "timings.json").read_text())
    verdict = res.stdout.strip().splitlines()[-1].split(";")[0]
    return {"wall": wall, "cpu": cpu, "timings": timings, "verdict": verdict}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reps", type=int, default=2)
    args = ap.parse_args(argv)
    mpl = Path(tempfile.gettempdir()) / "kt-bench-mpl"
    mpl.mkdir(exist_ok=True)
    # (job, workers, also time a warm run after the cold one)
    plan = ([("quick", 2, True)] if args.quick else
            [("quick", 2, True), ("quick", 1, False), ("full", 2, True), ("full", 1, False)])
    load0 = load()
    results: dict[tuple[str, int, str], list[dict[str, object]]] = {}
    for _ in range(1 if args.quick else args.reps):
        for job, w, warm in plan:
            cache = Path(tempfile.mkdtemp(prefix="kt-cold-cache-"))
            for temp in ("cold", "warm") if warm else ("cold",):
                r = one_run(job == "quick", w, cache, mpl)
                results.setdefault((job, w, temp), []).append(r)
                print(job, w, temp, f"{r['wall']:.1f} s wall, {r['cpu']:.1f} s CPU", r["verdict"],
                      os.getloadavg()[0], flush=True)
    stages: list[str] = []
    for rs in results.values():
        for k in rs[0]["timings"]:  # type: ignore[attr-defined]
            if k not in stages and k != "total":
                stages.append(k)
    rows = []
    for (job, w, temp), rs in results.items():
        walls = [float(r["wall"]) for r in rs]  # type: ignore[arg-type]
        per = [statistics.median(float(r["timings"].get(s, float("nan")))  # type: ignore
                                 for r in rs) for s in stages]
        verdicts = sorted({str(r["verdict"]) for r in rs})
        cpus = [float(r["cpu"]) for r in rs]  # type: ignore[arg-type]
        rows.append((job, w, temp, f"{statistics.median(walls):.1f}",
                     f"{min(walls):.1f}-{max(walls):.1f}", f"{statistics.median(cpus):.1f}",
                     *(f"{v:.1f}" for v in per),
                     " / ".join(verdicts)))
    if args.quick:
        print(rows)
        return 0
    body = (f"Produced by `python benchmarks/reproduce_times.py`; load average at start {load0},"
            f" at end {load()} ({os.cpu_count()} cores); {args.reps} repeats, medians."
            " Seconds. Wall: the whole command in a fresh process, imports included. Stage"
            " columns: each stage's own time (with 2 workers the stages overlap, so they add"
            " up to more than the wall time).\n\n"
            + md_table(["job", "workers", "heyoka cache", "wall (s)", "wall range (s)",
                        "CPU (s)", *stages, "verdicts"], rows)
            + "\n\nTargets (issue 16): cold full run < 30 s on 2 cores, cold --quick < 15 s,"
            " with the same verdicts.")
    write_section("Main job times", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
