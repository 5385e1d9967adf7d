"""Stiff and extreme cases: does every case end with a result and an honest status?

For each case: the status and message, Taylor-step statistics, the error against an
extended-precision reference over a short span (real128, or long double where real128 would
take minutes), the drift of the invariant K from `kt.orbit`, and the wall and CPU time. The target:
no case crashes, hangs or returns NaN without saying so; bad input raises ValueError with a
message that names the argument.

The hang bound is on this process's CPU time (`time.process_time`, all its threads), not on
wall time. On a machine shared with other sessions the wall time of a case is mostly the
others' time slices (at a load of 20 on 2 cores a 30 s case takes 300 s of wall time), so a
wall bound measures the neighbours and fails honest runs. The CPU time counts only the work
this case did, so a case that runs away (an integrator that never stops stepping, a loop
that never converges) still exceeds ``HANG_CPU_S`` whatever the load. A case that blocks
without computing (a deadlock) burns no CPU and would never return to be checked; for that
a watchdog (`faulthandler`) ends the script with every thread's traceback and exit 1 once a
single case has run ``WATCHDOG_WALL_S`` of wall time, a bound 10x looser than the CPU one so
that load alone does not trip it.
"""

from __future__ import annotations

import faulthandler
import math
import sys
import textwrap
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import heyoka as hy
import numpy as np

import kirchtaylor as kt

from ._common import Report, diff, exact_fp, figure

NAME = "extreme_cases"
HANG_CPU_S = 300.0  # a case using more CPU time than this counts as a runaway
WATCHDOG_WALL_S = 3000.0  # a case still running after this wall time ends the script
EPS = float(np.finfo(float).eps)


@dataclass
class Row:
    group: str
    case: str
    status: str = ""
    message: str = ""
    steps: Any = None
    min_step: Any = None
    max_step: Any = None
    err: Any = None
    ref: str = ""
    k_drift: Any = None
    wall: float = math.nan
    cpu: float = math.nan
    note: str = ""
    silent_nan: bool = False
    crashed: bool = False
    cond: Any = None
    err_bound: Any = None

    def cells(self) -> tuple[Any, ...]:
        return (self.group, self.case, self.status, self.message[:110], self.steps,
                self.min_step, self.max_step, self.err, self.ref, self.cond, self.k_drift,
                self.wall, self.cpu, self.note)


def _silent_nan(status: Any, messages: Any, pts: np.ndarray) -> bool:
    """NaN in an orbit whose status is "ok", or a failed orbit without a message."""
    st = np.atleast_1d(np.asarray(status, dtype=object))
    msg = [messages] if isinstance(messages, str) else list(messages)
    nan = ~np.isfinite(pts.astype(float)).reshape(len(st), -1).all(-1)
    return bool(any((n and s == "ok") or (s != "ok" and not m)
                    for n, s, m in zip(nan, st, msg, strict=True)))


class Cases:
    def __init__(self, rep: Report, quick: bool) -> None:
        self.rep, self.quick, self.rows = rep, quick, []

    def guarded(self, group: str, case: str, fn: Callable[[Row], None]) -> Row:
        row = Row(group, case)
        t0, c0 = time.perf_counter(), time.process_time()
        faulthandler.dump_traceback_later(WATCHDOG_WALL_S, exit=True)
        try:
            fn(row)
        except Exception as exc:  # a crash is a finding, not the end of the script
            row.crashed = True
            row.status = f"CRASH {type(exc).__name__}"
            row.message = str(exc)
            traceback.print_exc()
        finally:
            faulthandler.cancel_dump_traceback_later()
        row.wall, row.cpu = time.perf_counter() - t0, time.process_time() - c0
        self.rows.append(row)
        print(f"[{NAME}] {group} / {case}: {row.status} ({row.wall:.2f} s wall,"
              f" {row.cpu:.2f} s CPU) {row.note}")
        return row

    def strobe(self, group: str, case: str, rod: kt.Rod, x0: tuple[float, float], n_per: int,
               *, ref_steps: int = 4000, ref_fp: Any = hy.real128, k_periods: int | None = None,
               max_steps: int | None = None) -> Row:
        """One orbit through the strobe map, with a reference over as many periods as
        ``ref_steps`` reference steps allow (at most 10) and K drift over ``k_periods``."""
        if self.quick:
            ref_steps = min(ref_steps, 1500)
        def body(row: Row) -> None:
            sm = kt.strobe(rod, [x0], n_per, threads=1, max_steps=max_steps)
            row.status, row.message = str(sm.status[0]), sm.messages[0]
            row.steps, row.min_step, row.max_step = int(sm.steps[0]), float(sm.min_step[0]), \
                float(sm.max_step[0])
            row.silent_nan = _silent_nan(sm.status, sm.messages, sm.points)
            done = int(np.isfinite(sm.points[0, :, 0].astype(float)).sum()) - 1
            if ref_fp is not None and done >= 1:
                per_period = max(1.0, row.steps / done)
                n_ref = int(max(1, min(10, done, ref_steps // per_period)))
                tol = 1e-28 if ref_fp is hy.real128 else None
                ref = kt.strobe(rod, [exact_fp(x0, ref_fp)], n_ref, fp_type=ref_fp, tol=tol,
                                threads=1, max_steps=max_steps)
                if ref.ok:
                    row.err = float(diff(sm.points[0, : n_ref + 1], ref.points[0]).max())
                    row.ref = f"{'real128' if ref_fp is hy.real128 else 'longdouble'},"\
                              f" {n_ref} per."
                    # conditioning of the problem over the compared span: an integrator
                    # with a local error ~eps per step can do no better than ~eps |J|
                    mj = kt.map_jacobian(rod, x0, n_ref)
                    if mj.status == "ok":
                        row.cond = float(np.linalg.norm(np.asarray(mj.jacobian, dtype=float),
                                                        2))
                        row.err_bound = 10 * EPS * per_period * n_ref * max(1.0, row.cond)
                else:
                    row.ref = f"reference failed: {ref.message}"
            kp = n_per if k_periods is None else k_periods
            if kp and done >= 1:
                o = kt.orbit(rod, x0, min(kp, done) * sm.period, 2001, max_steps=max_steps)
                row.k_drift = o.k_drift if o.ok else None
                if not o.ok:
                    row.note += f" orbit: {o.status}"
                row.silent_nan |= _silent_nan(o.status, o.message,
                                              np.c_[o.theta, o.p_theta].reshape(1, -1))
        return self.guarded(group, case, body)

    def raises(self, case: str, fn: Callable[[], Any], arg: str) -> Row:
        """Bad input: must raise ValueError whose message names ``arg``."""
        def body(row: Row) -> None:
            try:
                res = fn()
            except ValueError as exc:
                row.status, row.message = "ValueError", str(exc)
                row.note = "names the argument" if arg.lower() in str(exc).lower() else \
                    f"message does not name {arg!r}"
                return
            except Exception as exc:
                row.status, row.message = f"{type(exc).__name__} (not ValueError)", str(exc)
                row.crashed = True
                return
            row.status = "accepted (no error)"
            row.message = repr(res)[:100]
            row.crashed = True
        return self.guarded("bad input", case, body)


def _paper(ratio: float = 0.6, alpha: float = 0.1) -> kt.Rod:
    return kt.Rod.paper(omega_ratio=ratio, alpha=alpha)


def main(quick: bool = False) -> int:
    rep = Report(
        NAME, "Stiff and extreme cases",
        "kirchtaylor's strobe maps and orbits (double precision, default tolerance) in stiff"
        " and extreme settings, each against an extended-precision run of kirchtaylor"
        " (real128 at tol 1e-28, or long double) over a short span, with the drift of the"
        " invariant K, step statistics, status and message; bad inputs against the promise"
        " to raise ValueError.", quick=quick)
    cs = Cases(rep, quick)
    n_per = 20 if quick else 100
    island = (2.08, 0.0)

    # ----------------------------------------------------------------- amplitude
    cs.strobe("reference", "paper rod, alpha 0.1, omega 0.6 omega0, main island", _paper(),
              island, n_per)
    for alpha in ((0.99,) if quick else (0.66, 0.9, 0.99)):
        cs.strobe("amplitude", f"alpha = {alpha} (E_min = {1 - alpha:.2g})",
                  _paper(0.6, alpha), island, n_per)
    cs.strobe("amplitude", "alpha = 1e-6", _paper(0.6, 1e-6), island, n_per)
    _alpha_zero(cs, n_per)

    # ----------------------------------------------------------------- the walls
    rod = _paper()
    for th in (1e-3, math.pi - 1e-3):
        label = "1e-3" if th < 1 else "pi - 1e-3"
        cs.strobe("wall", f"theta(0) = {label}, default step budget", rod, (th, 0.0),
                  2 if quick else 10, ref_fp=None, k_periods=0)
        if not quick:
            cs.strobe("wall", f"theta(0) = {label}, max_steps = 3e6", rod, (th, 0.0), 10,
                      ref_fp=np.longdouble, ref_steps=60_000, k_periods=1,
                      max_steps=3_000_000)

    # ----------------------------------------------------------------- |p_psi| = |p_phi|
    _localised(cs, quick)

    # ----------------------------------------------------------------- frequency
    ratios = (0.02, 50.0) if quick else (0.02, 0.1, 0.5, 1.0, 2.0, 10.0, 50.0)
    for r in ratios:
        cs.strobe("frequency", f"omega/omega0 = {r:g}", _paper(r), island, n_per)

    # ----------------------------------------------------------------- long runs
    _long_run(cs, quick)

    # ----------------------------------------------------------------- dangerous inputs
    _dangerous(cs)
    _bad_input(cs)

    # ----------------------------------------------------------------- report
    rep.heading("Results")
    rep.para("err: max over the compared strobe points of max(|d theta|, |d P_theta|) against"
             " the reference named in the next column (its number of periods). K drift:"
             " `kt.orbit(...).k_drift`, max |K - K(0)| relative to the largest term of H,"
             " over the strobe run's span unless noted. wall, cpu: seconds of wall time and of"
             " this process's CPU time (all threads) for the case, including its reference.")
    rep.table(["group", "case", "status", "message", "steps", "min step", "max step", "err",
               "reference", "|J| over the reference span", "K drift", "wall (s)", "cpu (s)",
               "note"],
              [r.cells() for r in cs.rows])
    worse = [r for r in cs.rows if r.err is not None and r.err_bound is not None
             and r.err > r.err_bound]
    rep.check("every strobe case is as accurate as its conditioning allows: err <= 10 eps x"
              " steps x max(1, |J|) over the reference span", not worse,
              "; ".join(f"{r.case}: {r.err:.1e} > {r.err_bound:.1e}" for r in worse))
    crashed = [r for r in cs.rows if r.crashed]
    rep.check("no case crashed (every failure is a status, bad input a ValueError)",
              not crashed, "; ".join(f"{r.group}/{r.case}: {r.status}" for r in crashed))
    silent = [r for r in cs.rows if r.silent_nan]
    rep.check("no unreported NaN (NaN only in orbits whose status says why)", not silent,
              "; ".join(f"{r.group}/{r.case}" for r in silent))
    slow = [r for r in cs.rows if not r.cpu <= HANG_CPU_S]
    rep.check(f"no case runs away (every case under {HANG_CPU_S:.0f} s of CPU time; a case"
              f" still running after {WATCHDOG_WALL_S:.0f} s of wall time ends the script)",
              not slow, "; ".join(f"{r.case}: {r.cpu:.0f} s CPU" for r in slow))
    bad = [r for r in cs.rows if r.group == "bad input"]
    unnamed = [r for r in bad if r.status == "ValueError" and "does not name" in r.note]
    rep.check("every bad-input ValueError names the argument", not unnamed,
              "; ".join(r.case for r in unnamed))

    fig = _figure(cs, quick)
    return rep.write(fig)


# --------------------------------------------------------------------------- groups


def _alpha_zero(cs: Cases, n_per: int) -> None:
    """alpha = 0 exactly: the strobe map must reproduce the closed-form orbit at s = k T."""
    from .homogeneous_limit import _theta_exact

    rod = _paper(0.6, 0.0)

    def body(row: Row) -> None:
        sm = kt.strobe(rod, [(2.08, 0.0)], n_per, threads=1)
        row.status, row.message, row.steps = str(sm.status[0]), sm.messages[0], int(sm.steps[0])
        row.min_step, row.max_step = float(sm.min_step[0]), float(sm.max_step[0])
        eo = kt.homogeneous.elliptic_orbit(rod.params, 2.08, 0.0, dps=30)
        row.err = float(np.abs(sm.points[0, :, 0].astype(float) - _theta_exact(eo, sm.s)).max())
        row.ref = f"closed form (30 digits), {n_per} per."
        row.silent_nan = _silent_nan(sm.status, sm.messages, sm.points)
    row = cs.guarded("amplitude", "alpha = 0 exactly (homogeneous, strobed)", body)
    if row.err is not None:
        cs.rep.check("alpha = 0: strobe theta within 1e-12 of the 30-digit closed form over"
                     f" {n_per} periods", row.err <= 1e-12, f"{row.err:.2e}")


def _localised(cs: Cases, quick: bool) -> None:
    """p_psi = +-p_phi: the homoclinic orbit of the straight rod against its tanh form."""
    rod0 = _paper()
    m, f = 0.086, rod0.params.force
    s_end = 150.0 if quick else 400.0
    u0 = m * m / (2 * f) - 1
    configs = [("p_psi = p_phi (pole theta = 0)", kt.RodParameters(p_psi=m, p_phi=m, force=f),
                math.acos(u0))]
    if not quick:
        configs.append(("p_psi = -p_phi, force < 0 (pole theta = pi)",
                        kt.RodParameters(p_psi=m, p_phi=-m, force=-f), math.pi - math.acos(u0)))
    for label, params, th_start in configs:
        lo = kt.homogeneous.localised_orbit(params)

        def body(row: Row, params: Any = params, th_start: float = th_start,
                 lo: Any = lo) -> None:
            rod = kt.Rod(params)
            worst = 0.0
            for end in (s_end, -s_end):  # both halves of the homoclinic orbit
                o = kt.orbit(rod, (th_start, 0.0), end, 8001)
                row.silent_nan |= _silent_nan(o.status, o.message,
                                              np.c_[o.theta, o.p_theta].reshape(1, -1))
                if o.status != "ok":
                    row.status, row.message = o.status, o.message
                    return
                ex = lo.theta_at(o.s)
                # distance of the computed theta from the pole, in the regularised chart
                dist = np.abs(o.theta - (0.0 if params.pole > 0 else math.pi))
                err = np.abs(o.theta - ex)
                # NOTE: the straight rod is a saddle with rate W/2, so an error of eps at the
                # start is amplified by about theta(0)/theta_exact(s) on the way in; compare
                # down to theta_exact = 1e-4, where that amplification is ~2e4.
                near = np.abs(ex - (0.0 if params.pole > 0 else math.pi)) >= 1e-4
                worst = max(worst, float(err[near].max()))
                row.steps = (row.steps or 0) + o.steps
                row.min_step = min(row.min_step or math.inf, o.min_step)
                row.max_step = max(row.max_step or 0.0, o.max_step)
                row.k_drift = max(row.k_drift or 0.0, o.k_drift)
                pv = 0.0 if params.pole > 0 else math.pi
                through = bool((np.sign(o.theta - pv) != np.sign(o.theta[0] - pv)).any())
                row.note = (f"closest approach to the pole {dist.min():.1e}; passes through"
                            f" the pole: {through}")
            row.status, row.err = "ok", worst
            row.ref = "tanh closed form, s in [-s_end, s_end] while |theta - pole| >= 1e-4"
        row = cs.guarded("|p_psi| = |p_phi|", f"localised orbit, {label}, |s| <= {s_end:g}",
                         body)
        if row.err is not None:
            cs.rep.check(f"localised orbit ({label}): within 1e-10 of the tanh form down to"
                         " 1e-4 from the pole, no NaN", row.err <= 1e-10 and not row.silent_nan,
                         f"{row.err:.2e}")
    # one ulp away from degenerate: the unregularised right-hand side near theta = 0
    params = kt.RodParameters(p_psi=m, p_phi=float(np.nextafter(m, 0.0)), force=f)
    lo = kt.homogeneous.localised_orbit(kt.RodParameters(p_psi=m, p_phi=m, force=f))

    def near_degenerate(row: Row) -> None:
        o = kt.orbit(kt.Rod(params), (math.acos(u0), 0.0), s_end, 8001)
        row.status, row.message, row.steps = o.status, o.message, o.steps
        row.min_step, row.max_step, row.k_drift = o.min_step, o.max_step, o.k_drift
        row.silent_nan = _silent_nan(o.status, o.message,
                                     np.c_[o.theta, o.p_theta].reshape(1, -1))
        ex = lo.theta_at(o.s)
        near = ex >= 1e-4
        row.err = float(np.abs(o.theta - ex)[near].max())
        row.ref = "tanh form of the exactly degenerate rod, while theta >= 1e-4"
        row.note = f"min theta {float(np.min(o.theta)):.2e}"
    cs.guarded("|p_psi| = |p_phi|", "p_phi one ulp below p_psi (unregularised, wall ~1e-17)",
               near_degenerate)
    # the nonhomogeneous degenerate rod: spatially chaotic orbits through the pole
    rod = kt.Rod(kt.RodParameters(p_psi=m, p_phi=m, force=f), None)
    rod = kt.Rod(rod.params, kt.CosineModulus(alpha=0.1, omega=0.6 * rod.omega0))
    cs.strobe("|p_psi| = |p_phi|", "p_psi = p_phi, alpha 0.1: strobe from the homoclinic"
              " start", rod, (math.acos(u0), 0.0), n_per=20 if quick else 100,
              ref_steps=1500 if quick else 4000)


def _long_run(cs: Cases, quick: bool) -> None:
    rod = _paper()
    n_long = 10_000 if quick else 1_000_000
    n_cmp = 1_000 if quick else 10_000
    x0 = (2.08, 0.0)
    store: dict[str, Any] = {}

    def body(row: Row) -> None:
        sm = kt.strobe(rod, [x0], n_long, threads=1)
        store["sm"] = sm
        row.status, row.message, row.steps = str(sm.status[0]), sm.messages[0], int(sm.steps[0])
        row.min_step, row.max_step = float(sm.min_step[0]), float(sm.max_step[0])
        row.silent_nan = _silent_nan(sm.status, sm.messages, sm.points)
        th = sm.points[0, :, 0].astype(float)
        row.note = f"theta stays in [{th.min():.5f}, {th.max():.5f}]"
    row = cs.guarded("long run", f"{n_long:.0e} periods, one island orbit (s ="
                     f" {n_long * rod.period:.2e})", body)
    if "sm" in store:
        sm = store["sm"]
        cs.rep.para(f"Long run: {n_long} periods of one island orbit took {row.cpu:.1f} s"
                    f" of CPU time ({n_long / row.cpu:.0f} periods/s, {row.steps / row.cpu:.3g}"
                    f" steps/s) and {row.wall:.1f} s of wall time.")
        th = sm.points[0, :, 0].astype(float)
        cs.rep.check(f"{n_long:.0e} periods: status ok and the orbit stays in the main island"
                     " (theta within [2.0, 2.2])",
                     sm.ok and th.min() > 2.0 and th.max() < 2.2,
                     f"{sm.status[0]}, theta in [{th.min():.4f}, {th.max():.4f}]")

        def compare(row2: Row) -> None:
            ld = kt.strobe(rod, [x0], n_cmp, fp_type=np.longdouble, threads=1)
            row2.status, row2.steps = str(ld.status[0]), int(ld.steps[0])
            row2.err = float(diff(sm.points[0, : n_cmp + 1], ld.points[0]).max())
            row2.ref = f"longdouble, {n_cmp} per."
            o = kt.orbit(rod, x0, n_cmp * rod.period, 10001)
            row2.k_drift = o.k_drift
            o2 = kt.strobe(rod, [x0], 10, first_period=n_long, threads=1)
            o1 = kt.strobe(rod, [x0], 10, threads=1)
            off = float(diff(o1.points[0], o2.points[0]).max())
            row2.note = (f"the 10-period map started at s = {n_long} T differs from the one"
                         f" started at 0 by {off:.1e} (the map is periodic in s: any difference"
                         " is rounding of the arc length)")
            store["k"] = o.k_drift
        cs.guarded("long run", f"the first {n_cmp} periods against long double; K drift",
                   compare)
        if "k" in store:
            cs.rep.check(f"K drift over {n_cmp} periods (kt.orbit) <= 1e-10 (issue 3)",
                         store["k"] <= 1e-10, f"{store['k']:.2e}")


def _dangerous(cs: Cases) -> None:
    rod = _paper()

    def run_strobe(initial: Any, n: int = 5, **kw: Any) -> Callable[[Row], None]:
        def body(row: Row) -> None:
            sm = kt.strobe(rod, initial, n, **kw)
            row.status = ", ".join(sorted(set(map(str, sm.status))))
            row.message = sm.message
            row.steps = int(sm.steps.sum())
            row.silent_nan = _silent_nan(sm.status, sm.messages, sm.points)
        return body

    # a start on a singular pole is refused up front (it used to integrate into NaN)
    for th, lab in ((0.0, "0"), (math.pi, "pi"), (3.5, "3.5 (outside (0, pi))")):
        cs.raises(f"strobe from theta = {lab} (|p_psi| != |p_phi|)",
                  lambda th=th: kt.strobe(rod, [[th, 0.0]], 5), "initial")
        cs.raises(f"orbit from theta = {lab}", lambda th=th: kt.orbit(rod, (th, 0.0), 100.0, 11),
                  "initial")
        cs.raises(f"map_jacobian from theta = {lab}",
                  lambda th=th: kt.map_jacobian(rod, (th, 0.0), 1), "x0")
    cs.guarded("dangerous", "strobe from P_theta = 1e3 (default step budget)",
               run_strobe([[2.0, 1e3]], 2))
    cs.guarded("dangerous", "strobe with max_steps = 10", run_strobe([[2.0, 0.0]], 10,
                                                                     max_steps=10))
    cs.guarded("dangerous", "grid method with max_steps = 10", run_strobe(
        [[2.0, 0.0]], 10, method="grid", max_steps=10))
    # one bad orbit among good ones: the good ones must not notice. The bad one starts next
    # to the wall (theta = 1e-3) and runs out of its step budget, which the good ones,
    # needing ~30 steps a period, never reach
    good = [[2.0, 0.0], [2.1, 0.0], [1.9, 0.0], [2.05, 0.0], [1.95, 0.0], [2.15, 0.0],
            [2.2, 0.0]]
    budget = 5000
    ref = kt.strobe(rod, good, 10, batch=False, threads=1, max_steps=budget)
    lanes = hy.recommended_simd_size()
    store: dict[Any, int] = {}
    for batch, threads in ((True, 1), (True, 2), (False, 2)):
        def mixed(row: Row, batch: bool = batch, threads: int = threads) -> None:
            init = [good[0], [1e-3, 0.0]] + good[1:]
            sm = kt.strobe(rod, init, 10, batch=batch, threads=threads, max_steps=budget)
            row.status = ", ".join(f"{i}:{s}" for i, s in enumerate(sm.status))
            row.message = sm.message
            row.silent_nan = _silent_nan(sm.status, sm.messages, sm.points)
            others = sm.points[[0] + list(range(2, len(init)))]
            d = diff(others, ref.points)
            dmax = float(np.nanmax(d)) if np.isfinite(d).any() else math.nan
            lost = int((~np.isfinite(others.astype(float))).any(-1).any(-1).sum())
            row.err, row.ref = dmax, "the good orbits run alone (scalar)"
            row.note = f"{lost} good orbits lost"
            store[(batch, threads)] = lost
        cs.guarded("dangerous", f"one orbit out of steps among 7 good ones, batch={batch}"
                   f" ({lanes} lanes), threads={threads}", mixed)
        lost = store.get((batch, threads))
        if lost is not None:
            cs.rep.check(f"a failing orbit does not take good orbits down with it (batch="
                         f"{batch}, threads={threads})", lost == 0,
                         f"{lost} of {len(good)} good orbits lost")


def _bad_input(cs: Cases) -> None:
    rod = _paper()
    nan, inf = math.nan, math.inf
    cases: list[tuple[str, Callable[[], Any], str]] = [
        ("strobe initial theta = NaN", lambda: kt.strobe(rod, [[nan, 0.0]], 5), "initial"),
        ("strobe initial theta = inf", lambda: kt.strobe(rod, [[inf, 0.0]], 5), "initial"),
        ("strobe initial P_theta = -inf", lambda: kt.strobe(rod, [[2.0, -inf]], 5), "initial"),
        ("strobe initial of shape (3,)", lambda: kt.strobe(rod, [2.0, 0.0, 1.0], 5), "initial"),
        ("strobe n_periods = 0", lambda: kt.strobe(rod, [[2.0, 0.0]], 0), "n_periods"),
        ("strobe tol = NaN", lambda: kt.strobe(rod, [[2.0, 0.0]], 5, tol=nan), "tol"),
        ("strobe tol = -1e-12", lambda: kt.strobe(rod, [[2.0, 0.0]], 5, tol=-1e-12), "tol"),
        ("strobe tol = inf", lambda: kt.strobe(rod, [[2.0, 0.0]], 5, tol=inf), "tol"),
        ("strobe period = NaN", lambda: kt.strobe(rod, [[2.0, 0.0]], 5, period=nan), "period"),
        ("strobe of a homogeneous rod without period",
         lambda: kt.strobe(kt.Rod(), [[2.0, 0.0]], 5), "period"),
        ("strobe method = 'rk4'", lambda: kt.strobe(rod, [[2.0, 0.0]], 5, method="rk4"),
         "method"),
        ("strobe batch=True with real128",
         lambda: kt.strobe(rod, [[2.0, 0.0]], 5, batch=True, fp_type=hy.real128), "batch"),
        ("orbit initial = (NaN, 0)", lambda: kt.orbit(rod, (nan, 0.0), 10.0), "initial"),
        ("orbit s_end = inf", lambda: kt.orbit(rod, (2.0, 0.0), inf), "s_end"),
        ("orbit s_end = NaN", lambda: kt.orbit(rod, (2.0, 0.0), nan), "s_end"),
        ("orbit n_samples = 1", lambda: kt.orbit(rod, (2.0, 0.0), 10.0, 1), "n_samples"),
        ("map_jacobian x0 = (2, NaN)", lambda: kt.map_jacobian(rod, (2.0, nan), 1), "x0"),
        ("RodParameters(force=NaN)", lambda: kt.RodParameters(force=nan), "force"),
        ("RodParameters(p_psi=inf)", lambda: kt.RodParameters(p_psi=inf), "p_psi"),
        ("RodParameters(gamma0=0)", lambda: kt.RodParameters(gamma0=0.0), "gamma0"),
        ("CosineModulus(alpha=NaN)", lambda: kt.CosineModulus(alpha=nan, omega=0.1), "alpha"),
        ("CosineModulus(alpha=1) (E vanishes)", lambda: kt.CosineModulus(alpha=1.0, omega=0.1),
         "alpha"),
        ("CosineModulus(omega=inf)", lambda: kt.CosineModulus(alpha=0.1, omega=inf), "omega"),
        ("CosineModulus(omega=0)", lambda: kt.CosineModulus(alpha=0.1, omega=0.0), "omega"),
        ("Rod.paper(omega_ratio=NaN)", lambda: kt.Rod.paper(omega_ratio=nan), "omega_ratio"),
        ("Rod.paper(alpha=inf)", lambda: kt.Rod.paper(alpha=inf), "alpha"),
        ("elliptic_orbit(theta=NaN)",
         lambda: kt.homogeneous.elliptic_orbit(kt.RodParameters(), nan), "theta"),
    ]
    try:
        from kirchtaylor import fixed_point
    except ImportError:
        cs.rep.notice("kirchtaylor.fixed_point is not available yet: its bad-input case is"
                      " skipped")
    else:
        cases.append(("fixed_point guess = (NaN, 0)", lambda: fixed_point(rod, (nan, 0.0)),
                      "guess"))
    for case, fn, arg in cases:
        cs.raises(case, fn, arg)


def _figure(cs: Cases, quick: bool) -> Any:
    """Step statistics of the cases that integrated something."""
    rows = [r for r in cs.rows if isinstance(r.steps, int) and r.steps > 0 and r.min_step
            and r.max_step and math.isfinite(r.min_step)]
    # wrapped, not cut: every case label is read whole in the docs' column
    labels = ["\n".join(textwrap.wrap(f"{r.group}: {r.case}", 52)) for r in rows]
    fig = figure(figsize=(11, 0.42 * len(rows) + 1.2), layout="constrained")
    ax = fig.subplots(1, 2, sharey=True, width_ratios=(1, 1.2))
    y = np.arange(len(rows))
    ax[0].barh(y, [r.steps for r in rows], color="C0")
    ax[0].set_xscale("log")
    ax[0].set_xlabel("Taylor steps")
    ax[0].set_yticks(y, labels, fontsize=8)
    ax[0].invert_yaxis()
    for i, r in enumerate(rows):
        ax[1].plot([r.min_step, r.max_step], [i, i], "-", color="C1")
        ax[1].plot([r.min_step], [i], "|", color="k")
        ax[1].plot([r.max_step], [i], "|", color="k")
        err = r.err
        if isinstance(err, float) and math.isfinite(err):
            ax[1].text(r.max_step * 1.3, i, f"err {err:.0e}", fontsize=8, va="center")
    ax[1].set_xscale("log")
    ax[1].set_xlim(right=ax[1].get_xlim()[1] * 30)  # room for the err labels
    ax[1].set_xlabel("step size range (min to max); err against the reference")
    fig.suptitle("Extreme cases: step statistics" + (" (quick)" if quick else ""))
    return fig


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv))
