"""Loci on their own factors and codim-2 points on their own systems (issue 22).

1. The period-doubling tongue rooted at omega = 2/3 omega0 (~alpha^3 wide): both edges,
   each followed on its own factor of the half-orbit Jacobian with default settings,
   against an independent solve of that factor at fixed alpha (`kt.fixed_point` on the
   strobe map integrated in s, `kt.map_jacobian` for the half-period Jacobian, scipy's
   brentq in omega). Beside them the locus on the product ``a d = 0`` (the old defining
   function), with the continuation core's step control and with its hop guards off.
2. The crossing of the two edges, where the monodromy is -I, solved on ``(G, a, d) = 0``,
   against `kt.fixed_point`'s monodromy there.
3. The full chart: status, how every locus ended, its time, and every codim-2 point with
   its residual on its own system; the roots on alpha = 0 against the exact roots of the
   helix's trace (`kt.axis_roots`).
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure
from .chart import edge_by_fixed_points

NAME = "loci"
ALPHAS = (0.05, 0.1, 0.2, 0.3, 0.5, 0.66)
#: kt.chart() on main before issue 22 (commit 426e685), status "partial", CPU time on this
#: machine: 41.1 s at a load average of 10-13, 64.2 and 64.0 s at 15-25 (the CPU time of one
#: process grows with the load of the shared cores). The last, 64.0 s, was measured side by
#: side with this branch's chart at 1733074 (67.6 s, +6 %; wall 607 s against 616 s).
BASELINE_CPU = 64.0


def _tongue(rep: Report, quick: bool) -> tuple[list[kt.Locus], list[kt.Codim2]]:
    rep.heading("1. The 2/3 tongue: each edge on its own factor")
    rod = kt.Rod.paper(0.6665, 0.1)
    br = kt.continuation(rod, 2.094, [0.6665, 0.6670], max_step=2e-4)
    seeds = br.period_doublings
    rep.check("two period doublings on alpha = 0.1 near 2/3 omega0", len(seeds) == 2,
              ", ".join(f"{b.omega_ratio:.12f}" for b in seeds))
    alphas = (0.3,) if quick else ALPHAS
    loci = [kt.locus(b, "alpha", (0.0, 0.66), omega_range=(0.2, 5.0)) for b in seeds]
    loose = kt.ContinuationSettings(max_step=0.02, min_step=1e-7, max_points=2000,
                                    max_contraction=1e9, chord_ratio=1e9)
    product = {}
    if not quick:
        for b, loc in zip(seeds, loci, strict=True):
            product[loc.condition] = (
                kt.locus(b, "alpha", (0.0, 0.66), omega_range=(0.2, 5.0), condition="trace"),
                kt.locus(b, "alpha", (0.0, 0.66), omega_range=(0.2, 5.0), condition="trace",
                         settings=loose))
    rows, worst = [], 0.0
    truth: dict[tuple[str, float], float] = {}
    for loc in loci:
        for a in alphas:
            hits = loc.at(a)
            if len(hits) != 1:
                rows.append((loc.condition, a, f"{len(hits)} crossings", "", math.inf, ""))
                worst = math.inf
                continue
            w, theta, trace = hits[0]
            w_ind, _ = edge_by_fixed_points(loc.condition, a, w, theta)
            truth[(loc.condition, a)] = w_ind
            worst = max(worst, abs(w - w_ind))
            rows.append((loc.condition, a, f"{w:.13f}", f"{w_ind:.13f}", abs(w - w_ind),
                         f"{trace + 2:.1e}"))
    rep.table(["edge (factor)", "alpha", "locus (kt.locus, defaults)",
               "independent: fixed_point + map_jacobian + brentq", "|difference|",
               "trace + 2 on the locus"], rows,
              caption="Each edge seeded at alpha = 0.1 and followed over alpha in [0, 0.66]"
                      " with default settings; its crossing of each alpha refined on its own"
                      " bordered system (`Locus.at`).")
    rep.check("both edges agree with the independent solve of their factor to 1e-9",
              worst < 1e-9, f"largest difference {worst:.2e}")
    for loc in loci:
        rep.check(f"edge {loc.condition}: status ok, ends {loc.ends}", loc.status == "ok",
                  loc.message)
    if product:
        rows = []
        for cond, (guarded, unguarded) in sorted(product.items()):
            for name, loc in (("core step control", guarded), ("hop guards off", unguarded)):
                cells = []
                for a in alphas:
                    hits = loc.at(a)
                    if not hits:
                        cells.append("not reached")
                        continue
                    w = hits[0][0]
                    da = abs(w - truth.get(("a", a), math.nan))
                    dd = abs(w - truth.get(("d", a), math.nan))
                    on = "a" if da < dd else "d"
                    cells.append(f"{on} ({min(da, dd):.0e})")
                rows.append((cond, name, loc.status, *cells,
                             ", ".join(f"{k} {v}" for k, v in sorted(loc.rejected.items())
                                       if v)))
        rep.table(["seed on edge", "product a d = 0 with", "status",
                   *[f"alpha = {a:g}" for a in alphas], "rejected steps"], rows,
                  caption="For comparison, the same seeds followed on the product a d = 0"
                          " (condition='trace', the defining function before issue 22):"
                          " which edge each crossing lies on, and how far from it. With its"
                          " hop guards off the follower leaves the d edge for the a edge in"
                          " its first step; the chord bound rejects that step. The product"
                          " is singular where the edges cross and at the root, so neither"
                          " run reaches both ends: only the factors do.")
    crossings = [c for loc in loci for c in loc.codim2 if c.kind == "M=-I"]
    return loci, crossings


def _minus_identity(rep: Report, crossings: list[kt.Codim2]) -> None:
    rep.heading("2. Where the edges cross: M = -I")
    rows, worst = [], 0.0
    for c in crossings:
        rod = kt.Rod.paper(omega_ratio=c.omega_ratio, alpha=c.value)
        po = kt.fixed_point(rod, (c.theta, 0.0))
        dev = float(np.abs(po.monodromy + np.eye(2)).max()) if po.converged else math.inf
        worst = max(worst, dev)
        rows.append((f"{c.omega_ratio:.13f}", f"{c.value:.12f}", f"{c.theta:.12f}",
                     f"{c.residual:.1e}", c.status, f"{dev:.1e}"))
    rep.table(["omega/omega0", "alpha", "theta", "residual of (G, a, d)", "status",
               "max |M + I|, kt.fixed_point"], rows,
              caption="Found on each edge as the zero of the other factor, then solved by"
                      " Newton's method on (G, a, d) = 0 with the exact Jacobian.")
    rep.check("the M = -I crossing found from both edges, refined to 1e-12 and the same",
              len(crossings) == 2 and all(c.status == "refined" and c.residual < 1e-12
                                          for c in crossings)
              and abs(crossings[0].omega_ratio - crossings[1].omega_ratio) < 1e-11,
              f"{len(crossings)} found")
    rep.check("independently, the monodromy there is -I to 1e-8", worst < 1e-8,
              f"max |M + I| = {worst:.1e}")


def _chart(rep: Report, quick: bool) -> kt.Chart:
    rep.heading("3. The full chart: status, ends, time and every codim-2 point")
    t0, c0 = time.perf_counter(), time.process_time()
    ch = kt.chart(quick=quick)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ends: dict[str, int] = {}
    for loc in ch.loci:
        for e in loc.ends:
            ends[e] = ends.get(e, 0) + 1
    rep.table(["run", "status", "loci", "ends (first, last point)", "wall (s)", "CPU (s)",
               "CPU before issue 22 (s)"],
              [(f"kt.chart(quick={quick})", ch.status, len(ch.loci),
                ", ".join(f"{k} {v}" for k, v in sorted(ends.items())), f"{wall:.1f}",
                f"{cpu:.1f}", "" if quick else f"{BASELINE_CPU:.1f}")],
              caption=f"Load average {os.getloadavg()[0]:.1f} at the end (the machine is"
                      " shared; the CPU time of this single-threaded process is the cost).")
    rep.check("the chart ends ok: every locus left the window or reached a root",
              ch.status == "ok", ch.message)
    if not quick:
        rep.check("the chart's CPU time grew by at most 30 % (baseline measured on main)",
                  cpu <= 1.3 * BASELINE_CPU, f"{cpu:.1f} s against {BASELINE_CPU:.1f} s")
    roots = kt.axis_roots(ch.omega_range)
    rows, worst, worst_root = [], 0.0, 0.0
    seen: list[tuple[str, float, float]] = []
    for i, loc in enumerate(ch.loci):
        for c in loc.codim2:
            key = (c.kind, round(c.omega_ratio, 8), round(c.value, 8))
            if key in seen:
                continue
            seen.append(key)
            dev = ""
            if c.kind == "root" and loc.order == 1 and abs(c.value) < 1e-12:
                exact = min(roots.get(loc.kind if loc.kind != "pitchfork" else "fold", []),
                            key=lambda r: abs(r - c.omega_ratio), default=math.nan)
                if abs(exact - c.omega_ratio) < 1e-6:
                    worst_root = max(worst_root, abs(exact - c.omega_ratio))
                    dev = f"{abs(exact - c.omega_ratio):.1e}"
            if c.status != "failed":
                worst = max(worst, c.residual)
            rows.append((i, f"{loc.kind} ({loc.condition}, period {loc.order})", c.kind,
                         f"{c.omega_ratio:.12f}", f"{c.value:.10f}", f"{c.theta:.10f}",
                         f"{c.residual:.1e}", c.status, dev))
    rep.table(["locus", "locus kind (condition, period)", "codim-2 kind", "omega/omega0",
               "alpha", "theta", "residual on its own system", "status",
               "|root - exact helix root|"], rows,
              caption="Each point once (a crossing met from both loci is listed once)."
                      " Residual: the max norm of its system, (G, condition) plus the"
                      " vanishing quantity (the tangent component of a turn, d^2G/dtheta^2"
                      " of a cusp, the second factor of a crossing); a root on the helix is"
                      " the exact root of 2 cos(2 pi k/w) = tr* with the residual of the"
                      " locus's system there.")
    failed = [r for r in rows if r[7] == "failed"]
    rep.check("every codim-2 point refined (or exact on the helix) with residual < 1e-9",
              not failed and worst < 1e-9,
              f"largest residual {worst:.1e}; {len(failed)} not refined")
    rep.check("the roots on alpha = 0 at the exact helix roots to 1e-9", worst_root < 1e-9,
              f"largest {worst_root:.1e}")
    return ch


def main(quick: bool = False) -> int:
    rep = Report(NAME, "Loci on their own factors, codim-2 points on their own systems",
                 "The period-doubling tongue at 2/3 omega0 edge by edge against an"
                 " independent fixed_point + map_jacobian solve, the M = -I crossing, and the"
                 " full chart's codim-2 points with their residuals.", quick=quick)
    loci, crossings = _tongue(rep, quick)
    _minus_identity(rep, crossings)
    ch = _chart(rep, quick)
    fig = figure(figsize=(11, 7))
    ax = fig.add_subplot(111)
    ch.plot(ax)
    inset = ax.inset_axes((0.58, 0.52, 0.25, 0.3))
    for loc in loci:
        inset.plot(loc.omega_ratio, loc.values, lw=1.0, label=f"edge {loc.condition}")
    for c in crossings[:1]:
        inset.plot(c.omega_ratio, c.value, "D", color="tab:red", mec="k", ms=5)
    inset.set_xlim(0.6664, 0.6745)
    inset.set_ylim(0.0, 0.66)
    inset.set_title("2/3 tongue, both edges; M = -I", fontsize=7)
    inset.tick_params(labelsize=6)
    inset.legend(fontsize=6)
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
