"""Where the event method's time goes, against a bare heyoka integration in the same run.

Run ``python benchmarks/event_cost.py`` (about 3 minutes; ``--quick`` for a smoke run that
writes nothing); it rewrites the section "Event method cost" of benchmarks/RESULTS.md.

Work: the issue's 16 orbits x 500 periods of the paper's rod (omega = 0.6 omega0,
alpha = 0.1, theta(0) in [0.5, 2.6], P_theta = 0, double, tol = eps), scalar and SIMD batch,
one thread. Every entry is timed in interleaved rounds (CPU seconds of this process: the
work is single-threaded and the machine is shared) and the median is quoted as microseconds
per orbit-period and as a ratio to the bare ``propagate_until`` without any event, the
floor of what any method can cost. The bare variants add one thing at a time:

* a never-zero event linear in s (``0.5 + 1e-6 s``): heyoka's per-step event detection
  with next to no Taylor coefficients to compute;
* a never-zero event with the strobe event's Taylor coefficients (``0.5 + 0.25 sin(w s/2)``);
* the strobe event ``sin(w s / 2)`` with a callback that does nothing: adds the root
  finding in the steps that hold a strobe time and one Python call per strobe time;
* ``sin(w s)`` restricted to upward crossings (the same zeros; its argument is the one the
  profile already computes, so heyoka can share its Taylor coefficients);
* the callback evaluating the dense output at ``k T`` inside the call (kirchtaylor before
  issue 16);
* the callback recording only the time, with the dense output of the whole chunk from
  heyoka's continuous output, evaluated once (kirchtaylor after issue 16).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

import heyoka as hy
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
# an older kirchtaylor to time instead (the "before" rows): a folder holding its package
_OTHER = os.environ.get("KIRCHTAYLOR_BENCH_PACKAGE")
if _OTHER:
    sys.path.insert(0, _OTHER)

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import interleaved, load, med, write_section  # noqa: E402
from benchmarks.strobe_throughput import LANES, _groups, bare_pars, bare_system  # noqa: E402
from validation._common import md_table  # noqa: E402


class Noop:
    def __call__(self, ta: Any, t: Any, d_sgn: Any, lane: int = 0) -> None:
        pass


class DenseInCallback:
    """The dense output at k T inside the callback (scalar and batch)."""

    def __init__(self) -> None:
        self.period, self.out = 1.0, np.zeros((0, LANES, 2))

    def __call__(self, ta: Any, t: Any, d_sgn: Any, lane: int | None = None) -> None:
        k = round(t / self.period)
        if 1 <= k <= self.out.shape[0]:
            if lane is None:
                self.out[k - 1, 0] = ta.update_d_output(k * self.period)[:2]
            else:
                times = np.array(ta.time, dtype=float)
                times[lane] = k * self.period
                self.out[k - 1, lane] = ta.update_d_output(times)[:2, lane]


class TimeOnly:
    """Records the event time and lane; the points come from the continuous output."""

    def __init__(self) -> None:
        self.hits: list[Any] = []

    def __call__(self, ta: Any, t: Any, d_sgn: Any, lane: int = 0) -> None:
        self.hits.append((t, lane))


def events() -> dict[str, tuple[Any, dict[str, Any], Any]]:
    w = hy.par[3]
    return {
        "never-zero linear event": (0.5 + 1e-6 * hy.time, {}, Noop),
        "never-zero event, sin(w s/2) coefficients": (0.5 + 0.25 * hy.sin(w * hy.time / 2), {},
                                                      Noop),
        "sin(w s/2), callback does nothing": (hy.sin(w * hy.time / 2), {}, Noop),
        "sin(w s), upward only, callback does nothing": (
            hy.sin(w * hy.time), {"direction": hy.event_direction.positive}, Noop),
        "sin(w s/2), dense output in the callback": (hy.sin(w * hy.time / 2), {},
                                                     DenseInCallback),
        "sin(w s/2), time-only callback + continuous output": (hy.sin(w * hy.time / 2), {},
                                                               TimeOnly),
    }


def build(batch: bool, pars: list[float], ev: Any = None) -> Any:
    kw: dict[str, Any] = {}
    if ev is not None:
        expr, opts, cb = ev
        kw["nt_events"] = [(hy.nt_event_batch if batch else hy.nt_event)(expr, cb(), **opts)]
    if batch:
        return hy.taylor_adaptive_batch(bare_system(), np.ones((2, LANES)),
                                        pars=np.repeat(np.array(pars)[:, None], LANES, 1), **kw)
    return hy.taylor_adaptive(bare_system(), [1.0, 0.0], pars=pars, **kw)


def bare_run(ta: Any, batch: bool, init: np.ndarray, n_per: int, period: float,
             mode: str) -> None:
    """All orbits from s = 0 over n_per periods: "until", "c_output" (with an event), "plain"
    or "plain-grid" (without)."""
    grid = np.arange(n_per + 1) * period
    cb = None if mode.startswith("plain") else ta.nt_events[0].callback
    if isinstance(cb, DenseInCallback):
        cb.period, cb.out = period, np.full((n_per, LANES, 2), np.nan)
    if batch:
        g2 = np.repeat(grid, LANES).reshape(-1, LANES)
        for g in _groups(init):
            ta.set_time(0.0)
            ta.state[:] = init[g].T
            if mode.endswith("grid"):
                ta.propagate_grid(g2)
            elif mode == "c_output":
                cb.hits.clear()
                co = ta.propagate_until(n_per * period, c_output=True)[0]
                co(g2[1:-1])
            else:
                ta.propagate_until(n_per * period)
        return
    for x in init:
        ta.time = 0.0
        ta.state[:] = x
        if mode.endswith("grid"):
            ta.propagate_grid(grid)
        elif mode == "c_output":
            cb.hits.clear()
            co = ta.propagate_until(n_per * period, c_output=True)[4]
            co(grid[1:-1])
        else:
            ta.propagate_until(n_per * period)


def measure(batch: bool, rod: kt.Rod, init: np.ndarray, n_per: int, reps: int
            ) -> dict[str, list[float]]:
    """CPU times of every variant, scalar or batch, in interleaved rounds."""
    period, pars = rod.period, bare_pars(rod)
    base = build(batch, pars)
    fns: dict[str, Any] = {
        "bare propagate_until, no event": lambda: bare_run(base, batch, init, n_per, period,
                                                           "plain"),
        "bare propagate_grid": lambda: bare_run(base, batch, init, n_per, period,
                                                "plain-grid"),
    }
    for name, ev in events().items():
        ta = build(batch, pars, ev)
        mode = "c_output" if ev[2] is TimeOnly else "until"
        fns["bare + " + name] = (lambda ta=ta, mode=mode:
                                 bare_run(ta, batch, init, n_per, period, mode))
    for method in ("event", "grid"):
        fns[f"kt.strobe(method={method!r})"] = (
            lambda method=method: kt.strobe(rod, init, n_per, method=method, batch=batch,
                                            threads=1))
    return interleaved(fns, reps, cpu=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reps", type=int, default=None)
    ap.add_argument("--json", type=Path, default=None, help="also dump the raw times here")
    ap.add_argument("--before", type=Path, default=None,
                    help="raw times (--json) of a run with KIRCHTAYLOR_BENCH_PACKAGE set to"
                         " the code before issue 16, quoted beside this run")
    args = ap.parse_args(argv)
    n_orb, n_per = (4, 50) if args.quick else (16, 500)
    reps = args.reps or (2 if args.quick else 7)
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    init = np.c_[np.linspace(0.5, 2.6, n_orb), np.zeros(n_orb)]
    load0 = load()
    tables, raw = {}, {}
    for batch in (False, True):
        times = measure(batch, rod, init, n_per, reps)
        raw["batch" if batch else "scalar"] = times
        floor = med(times["bare propagate_until, no event"])
        grid_kt = med(times["kt.strobe(method='grid')"])
        rows = [(k, f"{med(v) * 1e6 / (n_orb * n_per):.2f}", f"{med(v) / floor:.2f}",
                 f"{med(v) / grid_kt:.2f}", f"{min(v):.3f}-{max(v):.3f}")
                for k, v in times.items()]
        tables[batch] = rows
        for r in rows:
            print(("batch " if batch else "scalar ") + " | ".join(r))
    if args.json:
        args.json.write_text(json.dumps({**raw, "load": f"{load0} -> {load()}",
                                         "commit": os.environ.get("KIRCHTAYLOR_BENCH_COMMIT",
                                                                  "?")}),
                             encoding="utf-8")
    if args.quick or _OTHER:
        return 0
    sm_e = kt.strobe(rod, init, n_per, method="event", threads=1)
    sm_g = kt.strobe(rod, init, n_per, method="grid", threads=1)
    body = [
        f"Produced by `python benchmarks/event_cost.py`; load average at start {load0}, at end"
        f" {load()} (2 cores). Work: {n_orb} orbits x {n_per} periods, paper's rod at"
        " omega = 0.6 omega0, alpha = 0.1, double, tol = eps, one thread. Median CPU time of"
        f" {reps} interleaved rounds, in microseconds per orbit-period; ratios to the bare"
        " heyoka integration without an event (the floor) and to kirchtaylor's grid method in"
        " the same run.", ""]
    for batch in (False, True):
        body += [f"## {'SIMD batch' if batch else 'Scalar'} ({LANES if batch else 1} lanes)", "",
                 md_table(["what", "us / orbit-period", "/ bare integration",
                           "/ kt grid", "CPU times (s)"], tables[batch]), ""]
    if args.before:
        old = json.loads(args.before.read_text(encoding="utf-8"))
        rows = []
        for tag, label in (("scalar", "scalar"), ("batch", "SIMD batch")):
            for name, t in ((f"before (commit {old.get('commit', '?')})", old[tag]),
                            ("after (this run)", raw[tag])):
                ev, gr = med(t["kt.strobe(method='event')"]), med(t["kt.strobe(method='grid')"])
                fl = med(t["bare propagate_until, no event"])
                rows.append((label, name, f"{ev * 1e6 / (n_orb * n_per):.2f}",
                             f"{gr * 1e6 / (n_orb * n_per):.2f}", f"{ev / gr:.2f}",
                             f"{ev / fl:.2f}"))
        body += ["## Before and after", "",
                 "Each row's ratios are taken within its own run (the before run timed the"
                 f" code before issue 16 the same way; load average then {old.get('load')}).",
                 "", md_table(["mode", "code", "kt event (us / orbit-period)",
                               "kt grid (us / orbit-period)", "event / grid",
                               "event / bare integration"], rows), ""]
    body += [f"Event and grid strobe points of this run (batch): largest difference"
             f" {float(np.nanmax(np.abs(sm_e.points - sm_g.points))):.1e}.", ""]
    write_section("Event method cost", "\n".join(body))
    return 0


if __name__ == "__main__":
    sys.exit(main())
