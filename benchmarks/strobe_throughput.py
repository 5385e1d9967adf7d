"""Strobe-map throughput: kirchtaylor against a bare heyoka loop and against scipy's DOP853.

Run ``python benchmarks/strobe_throughput.py`` (about 5 minutes); it writes
``benchmarks/RESULTS.md`` beside itself. ``--quick`` runs a small smoke version and writes to
the temporary directory instead. ``--orbits``, ``--periods`` and ``--reps`` change the work.

Work: the paper's rod (omega = 0.6 omega0, alpha = 0.1), ``n`` orbits started on
P_theta = 0 with theta spread over [0.5, 2.6] (island, outer regular and layer orbits),
``N`` periods of the strobe map each; throughput in orbit-periods per second. Every
configuration is timed ``reps`` times after one warm-up run (compilation excluded; the
compile times are measured separately in fresh processes) and the median is reported.

Like is compared with like:

=====================================  ===============================================
kirchtaylor                            bare heyoka (written below, same ODE)
=====================================  ===============================================
grid, threads=1, batch=False           one taylor_adaptive, propagate_grid per orbit
grid, threads=1, batch=True            one taylor_adaptive_batch, propagate_grid
grid, threads=2, batch=False           hy.ensemble_propagate_grid, max_workers=2
grid, threads=2, batch=True            hy.ensemble_propagate_grid_batch, max_workers=2
event, threads=1, batch=False          taylor_adaptive + nt_event callback, propagate_until
event, threads=1, batch=True           taylor_adaptive_batch + nt_event_batch callback
event, threads=2, batch=True           hy.ensemble_propagate_until (batch), max_workers=2
=====================================  ===============================================

scipy's DOP853 (restarted at every strobe time, like validation/work_precision.py) runs
on a few island orbits over 100 periods at the rtol whose error against a real128
reference best matches kirchtaylor's, and is compared with kirchtaylor on that same work.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path
from typing import Any

import heyoka as hy
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import write_section  # noqa: E402
from validation._common import (  # noqa: E402
    diff,
    exact_fp,
    machine_facts,
    md_table,
    scipy_strobe,
)

LANES = hy.recommended_simd_size()


# ----------------------------------------------------------------------- the bare system


def bare_system() -> list[tuple[Any, Any]]:
    """Hamilton's equations of PHYSICS.md written directly in heyoka (no kirchtaylor):
    par = (p_psi, p_phi, force, omega, alpha)."""
    th, p = hy.make_vars("theta", "p_theta")
    a, b, force, w, al = (hy.par[i] for i in range(5))
    e = 1.0 + al * hy.cos(w * hy.time)
    c, s = hy.cos(th), hy.sin(th)
    return [(th, p / e), (p, force * s - (a - b * c) * (b - a * c) / (e * s**3))]


def bare_pars(rod: kt.Rod) -> list[float]:
    q = rod.params
    return [q.p_psi, q.p_phi, q.force, rod.modulus.omega, rod.modulus.alpha]


class Rec:
    """Event callback: the dense output at the strobe time k T (as kirchtaylor does)."""

    def __init__(self, n: int, period: float) -> None:
        self.out = np.full((n, 2), np.nan)
        self.period = period

    def __call__(self, ta: Any, t: float, d_sgn: int) -> None:
        k = round(t / self.period)
        if 1 <= k <= self.out.shape[0]:
            ta.update_d_output(k * self.period)
            self.out[k - 1] = ta.d_output[:2]


class RecBatch(Rec):
    def __init__(self, n: int, period: float) -> None:
        self.out = np.full((n, LANES, 2), np.nan)
        self.period = period

    def __call__(self, ta: Any, t: float, d_sgn: int, lane: int = 0) -> None:
        k = round(t / self.period)
        if 1 <= k <= self.out.shape[0]:
            times = np.array(ta.time, dtype=float)
            times[lane] = k * self.period
            ta.update_d_output(times)
            self.out[k - 1, lane] = ta.d_output[:2, lane]


def _ev() -> Any:
    return hy.sin(hy.par[3] * hy.time / 2)


def build(kind: str, n_per: int, period: float, pars: list[float]) -> Any:
    sysm = bare_system()
    if kind == "scalar":
        return hy.taylor_adaptive(sysm, [1.0, 0.0], pars=pars)
    if kind == "batch":
        return hy.taylor_adaptive_batch(sysm, np.ones((2, LANES)),
                                        pars=np.repeat(np.array(pars)[:, None], LANES, 1))
    if kind == "scalar-event":
        return hy.taylor_adaptive(sysm, [1.0, 0.0], pars=pars,
                                  nt_events=[hy.nt_event(_ev(), Rec(n_per, period))])
    return hy.taylor_adaptive_batch(sysm, np.ones((2, LANES)),
                                    pars=np.repeat(np.array(pars)[:, None], LANES, 1),
                                    nt_events=[hy.nt_event_batch(_ev(), RecBatch(n_per, period))])


def _groups(init: np.ndarray) -> list[np.ndarray]:
    """Orbit indices in SIMD groups, the last padded by repeating its last orbit."""
    out = []
    for j in range(0, len(init), LANES):
        g = np.arange(j, min(j + LANES, len(init)))
        out.append(np.concatenate([g, np.repeat(g[-1:], LANES - g.size)]))
    return out


def bare_grid_scalar(ta: Any, init: np.ndarray, grid: np.ndarray) -> np.ndarray:
    out = np.empty((len(init), grid.size, 2))
    for i, x in enumerate(init):
        ta.time = 0.0
        ta.state[:] = x
        out[i] = ta.propagate_grid(grid)[-1][:, :2]
    return out


def bare_grid_batch(ta: Any, init: np.ndarray, grid: np.ndarray) -> np.ndarray:
    out = np.empty((len(init), grid.size, 2))
    g2 = np.repeat(grid, LANES).reshape(-1, LANES)
    for g in _groups(init):
        ta.set_time(0.0)
        ta.state[:] = init[g].T
        res = ta.propagate_grid(g2)[-1]  # (n_grid, dim, lanes)
        out[g] = np.transpose(res[:, :2, :], (2, 0, 1))
    return out


def bare_grid_ensemble(ta: Any, init: np.ndarray, grid: np.ndarray, workers: int) -> np.ndarray:
    def gen(t: Any, i: int) -> Any:
        t.time = 0.0
        t.state[:] = init[i]
        return t
    res = hy.ensemble_propagate_grid(ta, grid, len(init), gen, max_workers=workers)
    return np.array([r[-1][:, :2] for r in res])


def _batch_generator(init: np.ndarray, groups: list[np.ndarray]) -> Any:
    """An ensemble generator for batch integrators: member ``i`` starts group ``i``."""
    def gen(t: Any, i: int) -> Any:
        t.set_time(0.0)
        t.state[:] = init[groups[i]].T
        return t
    return gen


def bare_grid_ensemble_batch(ta: Any, init: np.ndarray, grid: np.ndarray,
                             workers: int) -> np.ndarray:
    groups = _groups(init)
    gen = _batch_generator(init, groups)
    res = hy.ensemble_propagate_grid_batch(ta, grid, len(groups), gen, max_workers=workers)
    out = np.empty((len(init), grid.size, 2))
    for g, r in zip(groups, res, strict=True):
        out[g] = np.transpose(r[-1][:, :2, :], (2, 0, 1))
    return out


def bare_event_scalar(ta: Any, init: np.ndarray, n_per: int, period: float) -> np.ndarray:
    out = np.empty((len(init), n_per + 1, 2))
    cb = ta.nt_events[0].callback
    for i, x in enumerate(init):
        ta.time = 0.0
        ta.state[:] = x
        cb.out[:] = np.nan
        ta.propagate_until(n_per * period)
        out[i, 0] = x
        out[i, 1:n_per] = cb.out[: n_per - 1]
        out[i, n_per] = ta.state[:2]  # the last strobe time is the end of the run
    return out


def bare_event_batch(ta: Any, init: np.ndarray, n_per: int, period: float) -> np.ndarray:
    out = np.empty((len(init), n_per + 1, 2))
    cb = ta.nt_events[0].callback
    for g in _groups(init):
        ta.set_time(0.0)
        ta.state[:] = init[g].T
        cb.out[:] = np.nan
        ta.propagate_until(n_per * period)
        out[g, 0] = init[g]
        out[g, 1:n_per] = np.transpose(cb.out[: n_per - 1], (1, 0, 2))
        out[g, n_per] = np.asarray(ta.state[:2]).T
    return out


def bare_event_ensemble_batch(ta: Any, init: np.ndarray, n_per: int, period: float,
                              workers: int) -> np.ndarray:
    groups = _groups(init)
    gen = _batch_generator(init, groups)
    res = hy.ensemble_propagate_until_batch(ta, n_per * period, len(groups), gen,
                                            max_workers=workers)
    out = np.empty((len(init), n_per + 1, 2))
    for g, r in zip(groups, res, strict=True):
        t = r[0]
        out[g, 0] = init[g]
        out[g, 1:n_per] = np.transpose(t.nt_events[0].callback.out[: n_per - 1], (1, 0, 2))
        out[g, n_per] = np.asarray(t.state[:2]).T
    return out


# ----------------------------------------------------------------------- measuring


def median_time(fn: Any, reps: int) -> tuple[float, list[float], Any]:
    """Median wall time of ``reps`` calls after one warm-up call, all the wall times, and
    the last result. ``median_time.cpu`` holds the process CPU time per wall second of the
    timed calls (about 2 when two threads really ran side by side)."""
    out = fn()  # warm-up
    times = []
    c0 = time.process_time()
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    median_time.cpu = (time.process_time() - c0) / sum(times)  # type: ignore[attr-defined]
    return statistics.median(times), times, out


COLD = textwrap.dedent("""
    import sys, time
    t0 = time.perf_counter()
    import heyoka as hy
    hy.llvm_state.set_diskcache_enabled({disk})
    import numpy as np
    import kirchtaylor as kt
    sys.path.insert(0, {root!r})
    from benchmarks.strobe_throughput import bare_pars, build
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    t1 = time.perf_counter()
    kt.strobe(rod, [[2.0, 0.0]], 1, method={method!r}, batch={batch}, threads=1)
    t2 = time.perf_counter()
    kt.strobe(rod, [[2.0, 0.0]], 1, method={method!r}, batch={batch}, threads=1)
    t3 = time.perf_counter()
    build({bare!r}, 10, rod.period, bare_pars(rod))
    t4 = time.perf_counter()
    print(t1 - t0, (t2 - t1) - (t3 - t2), t4 - t3)
""")


def cold_times(method: str, batch: bool, disk: bool) -> tuple[float, float, float]:
    """(import time, kirchtaylor first-call compile time, bare heyoka construction time) in
    a fresh process; ``disk``: heyoka's on-disk JIT cache enabled."""
    bare = ("batch" if batch else "scalar") + ("-event" if method == "event" else "")
    code = COLD.format(disk=disk, root=str(ROOT), method=method, batch=batch, bare=bare)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=str(ROOT))
    a, b, c = (float(x) for x in res.stdout.split()[-3:])
    return a, b, c


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small smoke run, written to a temp dir")
    ap.add_argument("--orbits", type=int, default=None)
    ap.add_argument("--periods", type=int, default=None)
    ap.add_argument("--reps", type=int, default=None)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    quick = args.quick
    n_orb = args.orbits or (8 if quick else 64)
    n_per = args.periods or (50 if quick else 1000)
    reps = args.reps or (2 if quick else 5)
    out_path = args.out or (Path(tempfile.gettempdir()) / "kirchtaylor-RESULTS-quick.md"
                            if quick else Path(__file__).resolve().parent / "RESULTS.md")
    facts = machine_facts()
    t_start = time.perf_counter()

    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    period = rod.period
    init = np.c_[np.linspace(0.5, 2.6, n_orb), np.zeros(n_orb)]
    grid = np.arange(n_per + 1) * period
    pars = bare_pars(rod)
    work = n_orb * n_per
    print(f"work: {n_orb} orbits x {n_per} periods, {reps} timed runs each")

    # ---------------------------------------------------------------- kirchtaylor
    def ktrun(method: str, threads: int, batch: bool) -> Any:
        return lambda: kt.strobe(rod, init, n_per, method=method, threads=threads, batch=batch)

    configs = [("grid", 1, False, "scalar grid"), ("grid", 1, True, "batch grid"),
               ("grid", 2, False, "ensemble grid"), ("grid", 2, True, "ensemble batch grid"),
               ("event", 1, False, "scalar event"), ("event", 1, True, "batch event"),
               ("event", 2, True, "ensemble batch event")]
    tas = {k: build(k, n_per, period, pars) for k in
           ("scalar", "batch", "scalar-event", "batch-event")}
    bare_fns = {
        "scalar grid": lambda: bare_grid_scalar(tas["scalar"], init, grid),
        "batch grid": lambda: bare_grid_batch(tas["batch"], init, grid),
        "ensemble grid": lambda: bare_grid_ensemble(tas["scalar"], init, grid, 2),
        "ensemble batch grid": lambda: bare_grid_ensemble_batch(tas["batch"], init, grid, 2),
        "scalar event": lambda: bare_event_scalar(tas["scalar-event"], init, n_per, period),
        "batch event": lambda: bare_event_batch(tas["batch-event"], init, n_per, period),
        "ensemble batch event": lambda: bare_event_ensemble_batch(
            tas["batch-event"], init, n_per, period, 2),
    }
    rows, ratios = [], {}
    steps_total = None
    for method, threads, batch, label in configs:
        # interleave kirchtaylor and bare runs so load changes hit both alike
        t_kt, all_kt, sm = median_time(ktrun(method, threads, batch), reps)
        cpu_kt = median_time.cpu  # type: ignore[attr-defined]
        t_b, all_b, pts_b = median_time(bare_fns[label], reps)
        cpu_b = median_time.cpu  # type: ignore[attr-defined]
        agree = float(np.nanmax(diff(sm.points, pts_b)))
        if steps_total is None:
            steps_total = int(sm.steps.sum())
        ratios[label] = t_b / t_kt
        rows.append((f"{method}, threads={threads}, batch={batch}", label, work / t_kt,
                     work / t_b, f"{t_b / t_kt:.2f}", f"{min(all_kt):.3f}-{max(all_kt):.3f}",
                     f"{min(all_b):.3f}-{max(all_b):.3f}", f"{cpu_kt:.2f} / {cpu_b:.2f}", agree,
                     "ok" if sm.ok else sm.message))
        print(f"{label:22s} kt {work / t_kt:10.0f}/s  bare {work / t_b:10.0f}/s"
              f"  ratio {t_b / t_kt:.2f}  |kt - bare| {agree:.1e}")

    # ---------------------------------------------------------------- accuracy
    isl = np.array([[t, 0.0] for t in ((2.0, 2.1) if quick else
                                        (1.95, 2.0, 2.05, 2.08, 2.1, 2.15, 2.2, 2.25))])
    n_acc = 20 if quick else 100
    ref = np.stack([kt.strobe(rod, [exact_fp(x, hy.real128)], n_acc, fp_type=hy.real128,
                              tol=1e-30, threads=1).points[0] for x in isl])
    acc = {}
    for method in ("event", "grid"):
        sm = kt.strobe(rod, isl, n_acc, method=method)
        acc[method] = float(diff(sm.points, ref).max())
    print(f"island orbits, {n_acc} periods, double vs real128: {acc}")

    # ---------------------------------------------------------------- scipy DOP853
    d_orb = isl[:2]
    d_ref = ref[:2]
    kt_err_tols = {}
    for tol in (None, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14):
        sm = kt.strobe(rod, d_orb, n_acc, tol=tol, threads=1, batch=False)
        kt_err_tols[tol] = float(diff(sm.points, d_ref).max())
    dop = []
    for rtol in (1e-9, 1e-10, 1e-11, 1e-12, 1e-13):
        def run_dop(rtol: float = rtol) -> np.ndarray:
            return np.stack([scipy_strobe(rod, x, n_acc, "DOP853", rtol, 1e-3 * rtol)[0]
                             for x in d_orb])
        t0 = time.perf_counter()
        pts = run_dop()
        t1 = time.perf_counter() - t0
        dop.append((rtol, float(diff(pts, d_ref).max()), t1, run_dop))
        print(f"DOP853 rtol {rtol:.0e}: error {dop[-1][1]:.2e}, {t1:.2f} s")
    kt_default_err = kt_err_tols[None]
    matched = [d for d in dop if d[1] <= kt_default_err]
    best = min(dop, key=lambda d: d[1])
    d_sel = matched[0] if matched else best
    t_dop, _, _ = median_time(d_sel[3], max(3, reps // 2 + 1) if not quick else 1)
    # kirchtaylor on the same work: its default tolerance, and the loosest tolerance at
    # least as accurate as the selected DOP853 run
    t_kt_def, _, _ = median_time(lambda: kt.strobe(rod, d_orb, n_acc, threads=1, batch=False),
                                 reps)
    tol_m = max((t for t in kt_err_tols if t is not None and kt_err_tols[t] <= d_sel[1]),
                default=None)
    t_kt_m, _, _ = median_time(lambda: kt.strobe(rod, d_orb, n_acc, tol=tol_m, threads=1,
                                                 batch=False), reps)
    w_d = len(d_orb) * n_acc

    # ---------------------------------------------------------------- compile times
    cold = {}
    if not quick:
        for method, batch in (("event", False), ("grid", False), ("event", True)):
            for disk in (False, True):
                try:
                    cold[(method, batch, disk)] = cold_times(method, batch, disk)
                except subprocess.CalledProcessError as exc:  # pragma: no cover
                    print("cold-start measurement failed:", exc.stderr[-500:])

    # ---------------------------------------------------------------- write
    lines = [
        "# Strobe-map throughput", "",
        "Produced by `python benchmarks/strobe_throughput.py`"
        f" ({time.perf_counter() - t_start:.0f} s). The machine is shared (see the load"
        " average): numbers are medians of repeated runs, ratios are taken within one run with"
        " kirchtaylor and the bare loop timed back to back.", "",
        "## Machine", "", md_table(["item", "value"], list(facts.items())), "",
        f"## Throughput: {n_orb} orbits x {n_per} periods", "",
        f"The paper's rod, omega = 0.6 omega0, alpha = 0.1; orbits from theta in [0.5, 2.6],"
        f" P_theta = 0; {steps_total} Taylor steps in all (double, tol = eps). Median of {reps}"
        " runs after a warm-up; the range of the timed runs in the min-max columns. ratio ="
        " kirchtaylor throughput / bare heyoka throughput on the same work with the same"
        " method. |kt - bare|: largest difference of the strobe points (same ODE, written"
        " independently). CPU s per wall s: process CPU time over wall time during the timed"
        " runs, about 2 when two threads really ran side by side.", "",
        md_table(["kirchtaylor call", "bare heyoka counterpart", "kirchtaylor (orbit-periods/s)",
                  "bare (orbit-periods/s)", "ratio", "kt times (s)", "bare times (s)",
                  "CPU s per wall s (kt / bare)", "|kt - bare|", "status"], rows), "",
        "## Accuracy", "",
        f"{len(isl)} main-island orbits (theta(0) = {', '.join(f'{t:g}' for t in isl[:, 0])},"
        f" P_theta = 0), {n_acc} periods, double at the default tolerance against real128 at"
        f" tol 1e-30: max error {acc['event']:.2e} (event), {acc['grid']:.2e} (grid).", "",
        "## Against scipy DOP853 at matched accuracy", "",
        f"Work: {len(d_orb)} island orbits x {n_acc} periods, one thread. Errors against the"
        " real128 reference:", "",
        md_table(["solver", "setting", "max error", "time (s)"],
                 [("kirchtaylor", "tol " + ("eps" if t is None else f"{t:.0e}"), e, None)
                  for t, e in kt_err_tols.items()]
                 + [("DOP853", f"rtol {r:.0e}, atol 1e-3 rtol", e, t) for r, e, t, _ in dop]),
        "",
        (f"DOP853 reaches kirchtaylor's default-tolerance error ({kt_default_err:.1e}) at rtol"
         f" {d_sel[0]:.0e}." if matched else
         f"DOP853 never reaches kirchtaylor's default-tolerance error ({kt_default_err:.1e});"
         f" its most accurate run is rtol {best[0]:.0e} with error {best[1]:.1e}, so the"
         " comparison at the default tolerance is a lower bound on the speed-up."), "",
        md_table(["comparison", "kirchtaylor (orbit-periods/s)", "DOP853 (orbit-periods/s)",
                  "speed-up"],
                 [(f"kirchtaylor tol eps (error {kt_default_err:.1e}) vs DOP853 rtol"
                   f" {d_sel[0]:.0e} (error {d_sel[1]:.1e})", w_d / t_kt_def, w_d / t_dop,
                   f"{t_dop / t_kt_def:.0f}x"),
                  (f"kirchtaylor tol {'eps' if tol_m is None else f'{tol_m:.0e}'} (error"
                   f" {kt_err_tols[tol_m]:.1e}, the loosest at least as accurate) vs the same"
                   " DOP853 run", w_d / t_kt_m, w_d / t_dop, f"{t_dop / t_kt_m:.0f}x")]), "",
    ]
    if cold:
        lines += ["## Compile times (fresh processes)", "",
                  "First strobe call minus a second identical call, in a new process, with"
                  " heyoka's on-disk JIT cache off (a true compilation) and on (what a user"
                  " sees from the second session on); the bare heyoka integrator's"
                  " construction time alongside.", "",
                  md_table(["method, batch", "disk cache", "import (s)",
                            "kirchtaylor first call extra (s)", "bare construction (s)"],
                           [(f"{m}, batch={b}", "on" if d else "off", *v)
                            for (m, b, d), v in cold.items()]), ""]
    target_rows = []
    for label in ratios:
        target_rows.append((f"kirchtaylor >= 0.9x bare heyoka: {label}",
                            f"{ratios[label]:.2f}x", "met" if ratios[label] >= 0.9 else
                            "NOT met"))
    sp = t_dop / t_kt_def
    target_rows.append(("kirchtaylor >= 100x faster than DOP853 at matched accuracy",
                        f"{sp:.0f}x (default tol), {t_dop / t_kt_m:.0f}x (matched tol)",
                        "met" if min(sp, t_dop / t_kt_m) >= 100 else "NOT met"))
    target_rows.append((f"double strobe points within 1e-11 of real128 over {n_acc} periods"
                        " (main island)", f"{max(acc.values()):.1e}",
                        "met" if max(acc.values()) <= 1e-11 else "NOT met"))
    lines += ["## Targets (issue 7)", "", md_table(["target", "measured", "verdict"],
                                                   target_rows), ""]
    par_cpu = [float(r[7].split("/")[0]) for r in rows if "threads=2" in r[0]]
    one = {r[1]: r[2] for r in rows}
    gain = one["ensemble grid"] / one["scalar grid"]
    notes = list(NOTES)
    notes.append(
        f"- Two threads against one (kirchtaylor, scalar grid): {gain:.2f}x; during the"
        f" 2-thread runs the process used {min(par_cpu):.2f} to {max(par_cpu):.2f} CPU seconds"
        " per wall second." + (" The second core was largely taken by other work on this"
                              " shared machine, so the 2-thread rows do not show the"
                              " parallel speed-up; they still compare kirchtaylor with bare"
                              " heyoka under the same conditions." if max(par_cpu) < 1.6
                              else ""))
    lines += ["## Notes", "", *notes, ""]
    # the other benchmarks keep their own sections of the same file
    write_section(lines[0].removeprefix("# "), "\n".join(lines[2:]), out_path)
    print(f"wrote {out_path}")
    return 0


NOTES = [
    "- The bare loop and kirchtaylor integrate the same ODE written independently (the"
    " expression trees differ slightly), so a ratio within a few per cent of 1 is a tie;"
    " the per-call overhead of kirchtaylor (argument checks, one integrator copy per worker"
    " thread, NaN and pole checks of the strobe points) is what a ratio below 1 measures.",
    "- heyoka's `ensemble_propagate_*` deep-copies the integrator for every item; kirchtaylor"
    " keeps one copy per worker thread.",
]


if __name__ == "__main__":
    sys.exit(main())
