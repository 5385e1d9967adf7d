"""The resonance chart against one-parameter continuation, independent fixed points, a
brute-force grid, and the small-alpha response at omega = omega0.

1. Loci seeded on the line alpha = 0.05 (not the paper's line) cross alpha = 0.1 where the
   one-parameter continuation in omega at alpha = 0.1 finds its folds and period doublings.
2. At random points of every locus of the full chart, the package's own strobe flow
   (integrated in s rather than in omega s, order-1 variational equations, not the locus'
   order-2 system) finds the locus point a periodic orbit with the locus' trace, and an
   independent `kt.fixed_point` (Newton's method from the point) gives that trace too, to
   the accuracy a re-solve has there (at a fold the orbit is a double root of
   P^k(x) = x, which Newton's method locates to about the square root of the rounding).
3. A brute-force grid of `kt.find_fixed_points` over the (omega/omega0, alpha) plane: the
   number of orbits and of elliptic / flip orbits changes between neighbouring cells exactly
   where a locus passes.
4. Continuation in alpha at omega = omega0 against `kt.fixed_point` from alpha = 1e-4 to
   0.1, and the response exponent of max |theta - theta0| (1/3 for a cubic nonlinearity
   driven at resonance).
5. Timings (CPU seconds) of the full and the quick chart, its status and how each locus
   ended.
"""

from __future__ import annotations

import math
import os
import sys
import time
from typing import Any

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure

NAME = "chart"
#: The one-parameter bifurcations at alpha = 0.1 the issue names (omega/omega0).
LINE_BIFURCATIONS = (("fold", 0.922246), ("fold", 0.817411), ("period-doubling", 1.995184),
                     ("period-doubling", 2.013283))
WINDOW = (0.35, 2.7)  # theta window of the grid comparison (inside the chart's seed window)
INNER = (0.4, 2.65)  # an orbit crossing a window's edge changes one count, not both
#: The trace of the monodromy on each kind of locus: a multiplier +1 (fold, pitchfork), -1
#: (period doubling), exp(+-2 pi i/3) (1:3) or +-i (1:4); stated here, not read from the
#: package, so that section 2 checks the loci against the definition.
LOCUS_TRACE = {"fold": 2.0, "pitchfork": 2.0, "period-doubling": -2.0, "1:3": -1.0, "1:4": 0.0}
#: The full chart before issue 22 (validation/results/chart.md of b051b97, the chart's
#: code of that commit): CPU seconds of one `kt.chart()` on this machine at a load
#: average of 1.4.
CHART_CPU_BEFORE = 40.0


def max_deviation(rod: kt.Rod, theta_line: float, line: str = "0", order: int = 1) -> float:
    """``max |theta(s) - theta0|`` over the symmetric orbit through ``(theta_line, 0)`` at
    ``s = 0`` (line "0") or ``s = T/2``, by `kt.orbit` over half of the orbit's period (the
    other half is its mirror image); NaN when the integration fails."""
    t = float(rod.period)  # type: ignore[arg-type]
    s0 = 0.0 if line == "0" else t / 2
    o = kt.orbit(rod, (theta_line, 0.0), s0 + order * t / 2, 200, s_start=s0)
    return float(np.abs(o.theta - rod.theta0).max()) if o.ok else math.nan


def edge_by_fixed_points(factor: str, alpha: float, w_guess: float, theta_guess: float, *,
                         half_width: float = 2e-5) -> tuple[float, float]:
    """omega/omega0 of a period-doubling edge at ``alpha``, independently of the loci: the
    zero in omega of the half-orbit factor ``a`` or ``d`` of the symmetric orbit, each
    orbit found by `kt.fixed_point` (2-D Newton on the strobe map, integrated in s) and its
    half-period Jacobian by `kt.map_jacobian`, the zero by scipy's brentq over ``w_guess
    +- half_width``. Returns ``(omega_ratio, theta)`` of the orbit there."""
    from scipy.optimize import brentq

    state = {"x": (theta_guess, 0.0)}

    def f(w: float) -> float:
        rod = kt.Rod.paper(omega_ratio=w, alpha=alpha)
        po = kt.fixed_point(rod, state["x"])
        if not po.converged or abs(float(po.p_theta)) > 1e-9:
            raise RuntimeError(f"no symmetric orbit at omega/omega0 = {w!r}: {po.message}")
        state["x"] = (float(po.theta), 0.0)
        jac = np.asarray(kt.map_jacobian(rod, po.x, 0.5).jacobian, dtype=float)
        return float(jac[0, 0] if factor == "a" else jac[1, 1])

    w = float(brentq(f, w_guess - half_width, w_guess + half_width, xtol=1e-15, rtol=1e-15))
    f(w)
    return w, state["x"][0]


def _crossings(rep: Report, quick: bool) -> list[kt.Locus]:
    rep.heading("1. Loci seeded at alpha = 0.05 crossing alpha = 0.1")
    rod10 = kt.Rod.paper(0.85, 0.1)
    one = []
    for start, ws in ((rod10.theta0, [0.85, 0.95]), (0.72, [0.82, 0.80]),
                      (rod10.theta0, [1.2, 2.1])):
        r = rod10.with_omega_ratio(ws[0])
        po = min(kt.find_fixed_points(r, theta_range=(0.3, 2.75), n_grid=300),
                 key=lambda q: abs(float(q.theta_line or 0) - start))
        br = kt.continuation(r, po, ws, max_step=0.005)
        one += [b for b in br.bifurcations if b.kind in ("fold", "period-doubling")]
    # the chart itself seeded on alpha = 0.05: its seeds found on that line by continuation
    # in omega, each followed in alpha with the chart's default step control
    t0 = time.process_time()
    ch05 = kt.chart(omega_range=(0.7, 2.2), alpha_range=(0.0, 0.3), alpha_line=0.05,
                    quick=quick, kinds=("fold", "period-doubling"), shade_grid=(2, 2),
                    period2=False)
    cpu05 = time.process_time() - t0
    seeds, loci = ch05.seeds, list(ch05.loci)
    rows = []
    worst = 0.0
    for kind, w_issue in LINE_BIFURCATIONS:
        b1 = min((b for b in one if b.kind == kind), key=lambda b: abs(b.omega_ratio - w_issue))
        cands = [(w, t) for loc in loci if loc.kind == kind for w, t, _ in loc.at(0.1)]
        w_loc, t_loc = min(cands, key=lambda p: abs(p[0] - b1.omega_ratio)) if cands \
            else (math.nan, math.nan)
        d = abs(w_loc - b1.omega_ratio)
        worst = max(worst, d) if math.isfinite(d) else math.inf
        rows.append((kind, f"{w_issue:.6f}", f"{b1.omega_ratio:.10f}", f"{w_loc:.10f}", d,
                     abs(t_loc - b1.theta_line)))
    rep.table(["kind", "issue", "continuation in omega at alpha = 0.1",
               "locus from alpha = 0.05, refined at alpha = 0.1", "|d omega/omega0|",
               "|d theta_line|"], rows,
              caption=f"kt.chart(alpha_line=0.05, omega_range=(0.7, 2.2), alpha_range=(0,"
                      f" 0.3)): {len(seeds)} folds / period doublings on alpha = 0.05 became"
                      f" {len(loci)} loci (status {ch05.status}, {cpu05:.0f} s of CPU); each"
                      " locus' crossing of alpha = 0.1 is refined on the bordered system at"
                      " that alpha (`Locus.at`).")
    rep.check("loci cross alpha = 0.1 at the one-parameter bifurcations to 1e-7", worst < 1e-7,
              f"largest difference {worst:.2e}")
    rep.check("the issue's values to 6 decimals",
              all(abs(float(r[2]) - float(r[1])) < 5e-7 for r in rows),
              ", ".join(r[2] for r in rows))
    return loci


def _random_points(rep: Report, chart: kt.Chart, rng: np.random.Generator) -> None:
    rep.heading("2. Random points of every locus against an independent flow and fixed point")
    rows = []
    worst_own, worst_fp, worst_fp_fold = 0.0, 0.0, 0.0
    for i, loc in enumerate(chart.loci):
        if len(loc.values) < 2:
            continue
        target = LOCUS_TRACE[loc.kind]
        res, own, solved = [], [], []
        for j in rng.choice(len(loc.values), size=min(10, len(loc.values)), replace=False):
            rod = loc.rod_at(int(j))
            x0 = np.array([float(loc.theta[j]), 0.0])
            if loc.line != "0":
                # back from s = T/2 to the strobe point at s = 0 with the package's orbit
                # integrator in s (not the scaled flow the locus used)
                back = kt.orbit(rod, x0, 0.0, 2, s_start=float(rod.period) / 2)  # type: ignore[arg-type]
                x0 = np.array([float(back.theta[-1]), float(back.p_theta[-1])])
            mj = kt.map_jacobian(rod, x0, loc.order)
            res.append(float(np.hypot(*(np.asarray(mj.x, dtype=float) - x0))))
            own.append(abs(float(np.trace(np.asarray(mj.jacobian, dtype=float))) - target))
            po = kt.fixed_point(rod, (float(x0[0]), float(x0[1])), order=loc.order)
            solved.append(abs(po.trace - target) if po.converged else math.inf)
        worst_own = max(worst_own, *res, *own)
        if loc.kind == "fold":
            worst_fp_fold = max(worst_fp_fold, *solved)
        else:
            worst_fp = max(worst_fp, *solved)
        rows.append((i, loc.kind, loc.order, f"{target:g}", len(res), max(res), max(own),
                     max(solved)))
    rep.table(["locus", "kind", "period", "trace on the locus", "points",
               "max |P^k(x) - x|", "max |trace - target| at the point",
               "max |trace - target|, kt.fixed_point"], rows,
              caption="The strobe point at s = 0 of each sampled locus point, integrated over"
                      " k periods in s with its variational equations (kt.map_jacobian; a"
                      " point on the line s = T/2 is first carried back to s = 0 by"
                      " kt.orbit); then kt.fixed_point from it and the trace of its"
                      " monodromy.")
    n = sum(r[4] for r in rows)
    rep.check("every sampled locus point is a periodic orbit with the locus' trace to 1e-10"
              " (independent flow)", worst_own < 1e-10,
              f"largest |P^k(x) - x| or |trace - target| {worst_own:.2e} over {n} points")
    rep.check("kt.fixed_point from the point: |trace - target| < 1e-8 (period doubling,"
              " 1:3, 1:4) and < 1e-6 (folds, a double root)",
              worst_fp < 1e-8 and worst_fp_fold < 1e-6,
              f"largest {worst_fp:.2e}, at folds {worst_fp_fold:.2e}")


def _lone_edge(loc: kt.Locus, loci: tuple[kt.Locus, ...]) -> bool:
    """Whether ``loc`` is a period-doubling locus whose tongue's other edge is not on the
    chart: no other period-doubling locus of its order is rooted where it is on alpha = 0
    (the 2 omega0/5 tongue, ~alpha^5 wide, is seeded on one edge only)."""
    if loc.kind != "period-doubling":
        return False
    roots = [c.omega_ratio for c in loc.codim2 if c.kind == "root"]
    return not any(o is not loc and o.kind == loc.kind and o.order == loc.order
                   and any(abs(c.omega_ratio - r) < 1e-6 for c in o.codim2 if c.kind == "root"
                           for r in roots)
                   for o in loci)


def _grid(rep: Report, chart: kt.Chart, quick: bool) -> dict[str, Any]:
    rep.heading("3. Brute-force grid")
    # 61 geometric points: the last, nudged past 5, is dropped, leaving 60 x 40
    nw, na = (8, 4) if quick else (61, 40)
    ws = np.geomspace(0.2, 5.0, nw) * (1 + 1.3e-3)
    ws = ws[ws < 5.0]
    alphas = np.linspace(0.66 / na, 0.66, na)
    count = np.zeros((2, na, len(ws)), int)  # in WINDOW and in INNER
    n_ell = np.zeros_like(count)
    n_flip = np.zeros_like(count)
    n_tr3 = np.zeros_like(count)  # orbits with trace < -1
    n_tr4 = np.zeros_like(count)  # orbits with trace < 0
    dev = np.full((na, len(ws)), np.nan)
    t0 = time.perf_counter()
    for a_i, a in enumerate(alphas):
        for w_i, w in enumerate(ws):
            rod = kt.Rod.paper(float(w), float(a))
            found = [p for p in kt.find_fixed_points(rod, theta_range=(0.3, 2.75),
                                                     n_grid=300)
                     if p.converged and p.theta_line is not None]
            for c, (lo, hi) in enumerate((WINDOW, INNER)):
                pos = [p for p in found if lo < float(p.theta_line) < hi]  # type: ignore[arg-type]
                count[c, a_i, w_i] = len(pos)
                n_ell[c, a_i, w_i] = sum(abs(p.trace) < 2 for p in pos)
                n_flip[c, a_i, w_i] = sum(p.trace < -2 for p in pos)
                n_tr3[c, a_i, w_i] = sum(p.trace < -1 for p in pos)
                n_tr4[c, a_i, w_i] = sum(p.trace < 0 for p in pos)
            pos = [p for p in found if WINDOW[0] < float(p.theta_line) < WINDOW[1]]  # type: ignore[arg-type]
            if pos:
                near = min(pos, key=lambda p: abs(float(p.theta_line) - rod.theta0))
                dev[a_i, w_i] = max_deviation(rod, float(near.theta_line), near.symmetry or "0")
    t_grid = time.perf_counter() - t0
    rep.para(f"A {len(ws)} x {na} grid (omega/omega0 geometric in [0.2, 5], alpha in"
             f" [{alphas[0]:.4f}, 0.66]); at each point every symmetric period-1 orbit"
             f" (kt.find_fixed_points, 300 theta grid points in (0.3, 2.75)) with theta on the"
             f" line in {WINDOW}; {t_grid:.0f} s.")
    # what changes between neighbouring cells of a row, and where the loci cross the rows
    tests = (("fold", "number of orbits", count), ("period-doubling", "number of flip orbits",
                                                   n_flip),
             ("1:3", "orbits with trace < -1", n_tr3), ("1:4", "orbits with trace < 0", n_tr4))
    rows = []
    events_all: dict[str, Any] = {}
    for kind, what, arr in tests:
        crossing = np.zeros((na, len(ws) - 1), bool)
        # crossings of loci that stopped early or are a tongue's lone edge on the chart
        partial = np.zeros_like(crossing)
        at_rows: list[list[float]] = [[] for _ in alphas]
        for loc in chart.loci:
            if loc.order != 1 or (loc.kind != kind and not (kind == "fold"
                                                              and loc.kind == "pitchfork")):
                continue
            doubtful = not loc.ok or _lone_edge(loc, chart.loci)
            for a_i, a in enumerate(alphas):
                v = loc.values - a
                for i in np.nonzero((v[:-1] < 0) != (v[1:] < 0))[0]:
                    s = v[i] / (v[i] - v[i + 1])
                    w = loc.omega_ratio[i] + s * (loc.omega_ratio[i + 1] - loc.omega_ratio[i])
                    t = loc.theta[i] + s * (loc.theta[i + 1] - loc.theta[i])
                    if not INNER[0] < t < INNER[1]:
                        continue
                    j = int(np.searchsorted(ws, w)) - 1
                    if 0 <= j < len(ws) - 1:
                        crossing[a_i, j] ^= True  # two crossings in one cell cancel out
                        at_rows[a_i].append(float(w))
                        partial[a_i, j] |= doubtful
        # a crossing the grid can resolve: a grid point lies between it and each of its
        # neighbouring crossings on the row (a tongue narrower than a cell, e.g. the period
        # doublings near 2 omega0/3 ~ alpha^3 wide, holds no grid point). A locus that
        # stopped early, or a tongue edge whose partner is not on the chart (the 2 omega0/5
        # tongue, ~alpha^5 wide, seeded on one edge), lacks the crossing that would cancel
        # its own in a cell, so those are not counted as resolvable.
        resolvable = np.zeros_like(crossing)
        for a_i, row in enumerate(at_rows):
            row = sorted(row)
            cells = np.searchsorted(ws, row)
            for m, c in enumerate(cells):
                left = m == 0 or cells[m - 1] != c
                right = m == len(row) - 1 or cells[m + 1] != c
                if left and right and 1 <= c < len(ws) and not partial[a_i, c - 1]:
                    resolvable[a_i, c - 1] = True
        change = (np.diff(arr[0], axis=1) != 0) & (np.diff(arr[1], axis=1) != 0)
        # a change one cell away from a crossing counts (the locus passes near a cell edge)
        near = crossing | np.roll(crossing, 1, axis=1) | np.roll(crossing, -1, axis=1)
        near_c = change | np.roll(change, 1, axis=1) | np.roll(change, -1, axis=1)
        n_cross, n_change = int(crossing.sum()), int(change.sum())
        n_res = int((crossing & resolvable).sum())
        n_partial = int((crossing & partial).sum())
        seen = int((crossing & resolvable & near_c).sum())
        explained = int((change & near).sum())
        rows.append((kind, what, n_cross, n_partial, n_res, seen, n_change, explained))
        events_all[kind] = (crossing, change)
    rep.table(["locus kind", "grid quantity", "locus crossings of grid rows",
               "of them on loci that stopped early or a tongue's lone edge",
               "resolvable by the grid",
               "of those, the grid shows a change (+-1 cell)",
               "changes in the grid", "of which a locus explains (+-1 cell)"], rows,
              caption="Between two neighbouring cells of a row the grid quantity changes where"
                      " an orbit is born or dies (fold), turns flip (period doubling) or its"
                      " trace passes -1 / 0; a change counts when it shows in both theta"
                      f" windows {WINDOW} and {INNER} (an orbit that only crosses a window's"
                      " edge changes one of them); the loci are the chart's period-1 loci"
                      " (seeded on alpha = 0.1), their crossings with theta in the inner"
                      " window. A crossing is resolvable when a grid point lies between it"
                      " and the next crossing on each side; a period-doubling locus rooted"
                      " where no other one is (a tongue with one edge on the chart) has no"
                      " such neighbour to go by, and is not counted.")
    if not quick:  # the quick grid is too coarse to resolve the tongues
        for r in rows[:2]:
            rep.check(f"resolvable {r[0]} crossings show in the grid (at least 90 %)",
                      r[5] >= 0.9 * r[4], f"{r[5]} of {r[4]} ({r[2]} crossings in all,"
                                          f" {r[3]} on loci that stopped early or on a"
                                          " tongue's lone edge)")
    rep.para("Changes the loci do not explain are orbits of families the chart's seeds on"
             " alpha = 0.1 never meet (tongues above or below the line, families near the"
             " theta window's edges) or pairs of crossings inside one cell; they are listed in"
             " chart_grid.csv.")
    out = rep.directory / "chart_grid.csv"
    with out.open("w") as fh:
        fh.write("kind,omega_ratio_left,omega_ratio_right,alpha,explained\n")
        for kind, (crossing, change) in events_all.items():
            near = crossing | np.roll(crossing, 1, axis=1) | np.roll(crossing, -1, axis=1)
            for a_i, j in np.argwhere(change):
                fh.write(f"{kind},{ws[j]:.6f},{ws[j + 1]:.6f},{alphas[a_i]:.6f},"
                         f"{int(near[a_i, j])}\n")
    np.savez_compressed(rep.directory / "chart_grid.npz", omega_ratio=ws, alpha=alphas,
                        count=count[0], count_inner=count[1], n_elliptic=n_ell[0],
                        n_flip=n_flip[0], n_flip_inner=n_flip[1],
                        n_trace_below_m1=n_tr3[0], n_trace_below_0=n_tr4[0], max_deviation=dev)
    return {"ws": ws, "alphas": alphas, "dev": dev,
            "events": events_all}


def _small_alpha(rep: Report, quick: bool) -> None:
    rep.heading("4. Continuation in alpha at omega = omega0")
    a_lo = 1e-6 if not quick else 1e-4
    rod = kt.Rod.paper(1.0, a_lo)
    po = min(kt.find_fixed_points(rod, theta_range=(1.5, 2.6), n_grid=400),
             key=lambda q: abs(float(q.theta) - rod.theta0))
    # small steps in units of the range: the orbit moves like alpha^(1/3) near alpha = 0
    br = kt.continuation(rod, po, [a_lo, 0.1], parameter="alpha", max_step=0.002)
    alphas = np.geomspace(a_lo, 0.1, 7 if quick else 21)
    rows = []
    worst = 0.0
    devs = []
    for a in alphas:
        on = br.at(float(a))
        r = kt.Rod.paper(1.0, float(a))
        # an independent Newton run from a guess 1e-3 off
        ref = kt.fixed_point(r, (float(on[0].theta) + 1e-3, 0.0)) if on else None
        d = abs(float(on[0].theta) - float(ref.theta)) if on and ref and ref.converged \
            else math.inf
        worst = max(worst, d)
        dv = max_deviation(r, float(on[0].theta)) if on else math.nan
        devs.append(dv)
        rows.append((f"{a:.3e}", f"{float(on[0].theta):.13f}" if on else "-", d, dv))
    # branch points themselves (integrated in omega s) against fixed_point at their alpha
    sel = np.linspace(0, len(br.values) - 1, 8).astype(int)
    bp = 0.0
    for i in sel:
        ref = kt.fixed_point(br.rod_at(float(br.values[i])), (float(br.theta[i]) + 1e-3, 0.0))
        bp = max(bp, abs(float(ref.theta) - float(br.theta[i])))
    expo = [math.log(devs[i + 1] / devs[i]) / math.log(alphas[i + 1] / alphas[i])
            for i in range(len(devs) - 1)]
    rows = [(*r, f"{e:.4f}" if e is not None else "-")
            for r, e in zip(rows, [None, *expo], strict=True)]
    rep.table(["alpha", "theta (branch.at)", "|theta - fixed_point|", "max |theta - theta0|",
               "local exponent d log(dev)/d log(alpha)"], rows,
              caption=f"Branch: {len(br.values)} points, status {br.status}. At 8 branch"
                      f" points themselves |theta - fixed_point| <= {bp:.1e}.")
    rep.check(f"continuation in alpha reproduces fixed_point to 1e-10 ({a_lo:g} <= alpha <="
              " 0.1)",
              worst < 1e-10 and bp < 1e-10, f"{worst:.1e} (branch.at), {bp:.1e} (points)")
    rep.check("the response exponent tends to 1/3 as alpha -> 0",
              abs(expo[0] - 1 / 3) < 0.01 and abs(expo[0] - 1 / 3) < abs(expo[-1] - 1 / 3),
              f"{expo[0]:.4f} between alpha = {alphas[0]:.1e} and {alphas[1]:.1e},"
              f" {expo[-1]:.4f} at the top")


def _timed_chart(**options: Any) -> tuple[kt.Chart, float, float]:
    """`kt.chart` and its wall and CPU seconds (`time.process_time`: every thread of this
    process, which is where heyoka integrates here)."""
    t0, c0 = time.perf_counter(), time.process_time()
    ch = kt.chart(**options)
    return ch, time.perf_counter() - t0, time.process_time() - c0


def _timings(rep: Report, quick: bool) -> kt.Chart:
    rep.heading("5. Timings")
    rows = []
    ch_q, tq, cq = _timed_chart(quick=True)
    rows.append(("kt.chart(quick=True)", f"{tq:.1f}", f"{cq:.1f}", len(ch_q.loci),
                 ch_q.status, ", ".join(f"{k} {v:.1f} s" for k, v in ch_q.timings.items())))
    ch = ch_q
    if not quick:
        ch, tf, cf = _timed_chart()
        rows.append(("kt.chart()", f"{tf:.1f}", f"{cf:.1f}", len(ch.loci), ch.status,
                     ", ".join(f"{k} {v:.1f} s" for k, v in ch.timings.items())))
        # NOTE: the budgets are CPU seconds of this process (all its threads), not wall
        # seconds: the machine is shared by several sessions, and a wall-time check failed
        # when they were busy (the chart runs in one thread, so the wall time is the CPU
        # time plus the share of the cores the others took). The CPU time still grows a
        # little under load (caches and hyper-threads are shared): the wall / CPU ratio is
        # in the table. Checked in the full run only (a quick run is a CI test, with no
        # timed assertions).
        rep.check("full chart under 10 minutes of CPU", cf < 600,
                  f"CPU {cf:.0f} s, wall {tf:.0f} s (load average {os.getloadavg()[0]:.1f})")
        # NOTE: no check against CHART_CPU_BEFORE: it was measured at a load average of
        # 1.4, and the CPU time of the same code grows with the load (the chart of b051b97
        # took 63 s of CPU at a load of 12); a fair growth figure alternates the two
        # versions on the machine at the same time (quoted in the report of the change)
        rep.para(f"The full chart took {cf:.1f} s of CPU here ({cf / CHART_CPU_BEFORE:.2f}"
                 f" times the {CHART_CPU_BEFORE:.1f} s before issue 22, measured at a load"
                 f" average of 1.4; this run's load is {os.getloadavg()[0]:.1f}).")
        rep.check("quick chart under 30 s of CPU", cq < 30, f"CPU {cq:.1f} s, wall {tq:.1f} s")
    ends = [e for loc in ch.loci for e in loc.ends]
    rep.check("the chart ends ok: every locus ended by leaving the window (its edge or the"
              " axis alpha = 0 at a root) or closed on itself",
              ch.ok and all(loc.ok for loc in ch.loci)
              and all(e in ("left", "root") for loc in ch.loci if loc.status != "closed"
                      for e in loc.ends),
              f"status {ch.status} ({ch.message}); ends: "
              + ", ".join(f"{e} {ends.count(e)}" for e in sorted(set(ends))))
    rep.table(["run", "wall time (s)", "CPU time (s)", "loci", "status", "stages (wall)"],
              rows,
              caption="One process, sequential, on the shared 2-core machine (load average"
                      f" {os.getloadavg()[0]:.1f} at the end; the first run includes compiling"
                      " the order-2 variational integrator). Before issue 22 the full chart"
                      f" took {CHART_CPU_BEFORE:.1f} s of CPU (and of wall time) here.")
    rows = [(i, loc.kind, loc.order, loc.condition, loc.status, " / ".join(loc.ends),
             len(loc.values), ", ".join(
                 f"{c.kind} ({c.omega_ratio:.4f}, {c.value:.4f})" for c in loc.codim2))
            for i, loc in enumerate(ch.loci)]
    rep.table(["locus", "kind", "period", "condition", "status", "ends", "points",
               "codim-2 points (omega/omega0, alpha)"],
              rows, caption="The loci of the chart used in sections 2 and 3.")
    return ch


def main(quick: bool = False) -> int:
    rep = Report(NAME, "The resonance chart: loci against continuation, fixed points and a"
                 " brute-force grid",
                 "Fold / period-doubling / 1:3 / 1:4 loci of the symmetric period-1 orbits"
                 " (kt.locus, kt.chart) against one-parameter continuation at alpha = 0.1,"
                 " independent kt.fixed_point runs, a brute-force kt.find_fixed_points grid,"
                 " and the small-alpha response at omega = omega0.", quick=quick)
    rng = np.random.default_rng(11)
    _crossings(rep, quick)
    ch = _timings(rep, quick)
    _random_points(rep, ch, rng)
    g = _grid(rep, ch, quick)
    _small_alpha(rep, quick)
    fig = figure(figsize=(11, 7))
    ax = fig.add_subplot(111)
    ch.plot(ax)
    ws, al = g["ws"], g["alphas"]
    wm = np.sqrt(ws[:-1] * ws[1:])
    for kind, mk in (("fold", "x"), ("period-doubling", "+")):
        crossing, change = g["events"][kind]
        ii, jj = np.nonzero(change)
        ax.plot(wm[jj], al[ii], mk, color="tab:red", ms=4,
                label=f"grid: {'orbit count' if kind == 'fold' else 'flip count'} changes")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=4, fontsize=8,
              frameon=False)
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
