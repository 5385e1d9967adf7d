"""The two readings of omega0 (paper eq. 5) against the paper's statements about Fig. 1.

The paper writes omega0 = P_phi^2 + 2 V(theta0) - 6 F cos(theta0), which is V''(theta0): the
*square* of the small-oscillation frequency. Reading "frequency" takes omega0 =
sqrt(V''(theta0)) ~ 0.2024; reading "eq5" takes the expression literally, omega0 ~ 0.0410.
Fig. 1 is drawn at omega/omega0 = 0.60, 0.82, 0.85, 0.90, 0.92, 1.00, 1.20, 1.60, 2.00. For each
reading this script finds the symmetric period-1 orbits (`kt.find_fixed_points`), their
stability and the arc-length deviation of the orbit from theta0, and draws the strobe maps;
then it sets each of the paper's statements beside what each reading produces.
"""

from __future__ import annotations

import math
import sys
from typing import Any

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure

NAME = "omega0_reading"
RATIOS = (0.60, 0.82, 0.85, 0.90, 0.92, 1.00, 1.20, 1.60, 2.00)
BIRTH = (0.80, 0.805, 0.81, 0.815, 0.82)
READINGS = ("frequency", "eq5")
THETA_RANGE = (0.2, 2.9)


def _points(rod: kt.Rod, period: int, n_grid: int) -> list[dict[str, Any]]:
    """Converged, non-parabolic symmetric orbits of least period ``period`` inside
    THETA_RANGE, as plain dicts."""
    out = []
    for po in kt.find_fixed_points(rod, period, theta_range=THETA_RANGE, n_grid=n_grid):
        if not po.converged or po.stability == "parabolic":
            continue
        pts = np.asarray(po.points, dtype=float)
        out.append({"theta": float(po.theta), "p": float(po.p_theta), "trace": float(po.trace),
                    "stability": po.stability, "points": pts})
    return out


def _deviation(rod: kt.Rod, theta: float, p: float, period: int = 1) -> float:
    o = kt.orbit(rod, (theta, p), period * rod.period, 801)
    return o.max_deviation(rod.theta0) if o.ok else math.nan


def _track(seq: list[list[dict[str, Any]]], start: float, max_jump: float,
           window: tuple[float, float] = (0.0, math.pi)) -> list[float | None]:
    """Follow an elliptic period-1 point through a sequence of parameter values: at each
    step the elliptic point nearest the previous one, if within ``max_jump``."""
    out: list[float | None] = []
    prev: float | None = start
    for fps in seq:
        cand = [f["theta"] for f in fps if f["stability"] == "elliptic"
                and window[0] <= f["theta"] <= window[1]]
        if prev is None or not cand:
            out.append(None)
            prev = None
            continue
        best = min(cand, key=lambda t: abs(t - prev))
        if abs(best - prev) <= max_jump:
            out.append(best)
            prev = best
        else:
            out.append(None)
            prev = None
    return out


def _flip_ratio(reading: str, guess: float, ratios: np.ndarray) -> tuple[float, float]:
    """The ratio in ``ratios`` at which the period-1 branch through ``guess`` has its trace
    closest to -2, and that trace (continuation by Newton from the previous point)."""
    best = (math.nan, math.inf)
    th = guess
    for r in ratios:
        po = kt.fixed_point(kt.Rod.paper(r, 0.1, reading=reading), (th, 0.0))
        if not po.converged:
            continue
        th = float(po.theta)
        if abs(po.trace + 2) < abs(best[1] + 2):
            best = (float(r), float(po.trace))
    return best


def main(quick: bool = False) -> int:
    ratios = (0.60, 1.00) if quick else RATIOS
    rep = Report(
        NAME, "The omega0 reading: which one reproduces the paper's Fig. 1",
        "Symmetric periodic orbits (kt.find_fixed_points, period 1 and 2) and strobe maps of"
        " the paper's rod (alpha = 0.1) at the nine omega/omega0 values of Fig. 1, with omega0"
        " read as the small-oscillation frequency sqrt(V''(theta0)) (reading 'frequency') and"
        " as eq. (5) literally, V''(theta0) (reading 'eq5'), against the statements the paper"
        " makes about Fig. 1, Fig. 5 and the Appendix.", quick=quick)
    p = kt.RodParameters()
    w_f, w_e = kt.homogeneous.omega0(p), kt.homogeneous.omega0_eq5(p)
    vpp = kt.homogeneous.potential_taylor(p, order=2)[2] * 2
    rep.para(f"omega0 (frequency) = sqrt(V''(theta0)) = {w_f:.10f}; omega0 (eq5) = {w_e:.10f};"
             f" V''(theta0) from the Taylor coefficients = {vpp:.10f} (so eq5 = V'' to"
             f" {abs(w_e - vpp) / vpp:.1e} relative, and frequency^2 / eq5 -"
             f" 1 = {w_f**2 / w_e - 1:.1e}). The eq5 frequencies are {w_f / w_e:.3f} times"
             " lower at the same ratio.")
    rep.check("eq. (5) is V''(theta0) and the frequency reading its square root",
              abs(w_e - vpp) <= 1e-12 * vpp and abs(w_f**2 / w_e - 1) <= 1e-12,
              f"{abs(w_e - vpp) / vpp:.1e}, {abs(w_f**2 / w_e - 1):.1e}")

    n_grid = 200 if quick else 600
    fps: dict[str, dict[float, list[dict[str, Any]]]] = {r: {} for r in READINGS}
    for reading in READINGS:
        for r in sorted(set(ratios) | (set() if quick else set(BIRTH))):
            rod = kt.Rod.paper(r, 0.1, reading=reading)
            fps[reading][r] = _points(rod, 1, n_grid)
            for f in fps[reading][r]:
                if f["stability"] == "elliptic" and r in ratios:
                    f["dev"] = _deviation(rod, f["theta"], f["p"])
    rows = []
    for reading in READINGS:
        for r in ratios:
            for f in fps[reading][r]:
                rows.append((reading, f"{r:.2f}", f"{f['theta']:.5f}", f"{f['trace']:.4f}",
                             f["stability"], f.get("dev")))
    rep.heading("Symmetric period-1 orbits")
    rep.para(f"Converged, non-parabolic orbits with theta in {THETA_RANGE} (on P_theta = 0"
             " at s = 0); deviation = max over one period of |theta(s) - theta0| on the"
             " orbit, elliptic ones only.")
    rep.table(["reading", "omega/omega0", "theta", "trace", "stability",
               "max |theta - theta0|"], rows)

    # ------------------------------------------------------------ statements
    statements = _statements(rep, fps, ratios, quick, n_grid)
    rep.heading("The paper's statements under each reading")
    rep.table(["statement", "frequency: computed", "reproduced", "eq5: computed",
               "reproduced"],
              [(s, v["frequency"][0], "yes" if v["frequency"][1] else "NO",
                v["eq5"][0], "yes" if v["eq5"][1] else "NO") for s, v in statements.items()])
    n_f = sum(v["frequency"][1] for v in statements.values())
    n_e = sum(v["eq5"][1] for v in statements.values())
    rep.para(f"The frequency reading reproduces {n_f} of {len(statements)} statements, the"
             f" literal eq. (5) reading {n_e}.")
    rep.check("the frequency reading (the package's default) reproduces every statement",
              n_f == len(statements), f"{n_f}/{len(statements)}")
    rep.check("the eq5 reading reproduces fewer statements than the frequency reading",
              n_e < n_f, f"eq5 {n_e}, frequency {n_f}")

    fig = _figure(fps, ratios, quick)
    return rep.write(fig)


def _statements(rep: Report, fps: dict[str, dict[float, list[dict[str, Any]]]],
                ratios: tuple[float, ...], quick: bool, n_grid: int
                ) -> dict[str, dict[str, tuple[str, bool]]]:
    out: dict[str, dict[str, tuple[str, bool]]] = {}

    def put(key: str, reading: str, text: str, ok: bool) -> None:
        out.setdefault(key, {})[reading] = (text, bool(ok))

    for reading in READINGS:
        f06 = fps[reading][0.60]
        # S1: a large island around an elliptic fixed point near theta = 2.08 at 0.60
        main = [f for f in f06 if f["stability"] == "elliptic" and abs(f["theta"] - 2.08) <= 0.02]
        put("0.60: elliptic fixed point near theta = 2.08 (within 0.02), P = 0", reading,
            f"theta = {main[0]['theta']:.4f}, trace {main[0]['trace']:.3f}" if main else
            "none", bool(main))
        # S2: a small island near theta = 0.5 at 0.60 (period 1 or 2)
        rod = kt.Rod.paper(0.60, 0.1, reading=reading)
        cands = [(f, 1) for f in f06 if f["stability"] == "elliptic"]
        cands += [(f, 2) for f in _points(rod, 2, n_grid) if f["stability"] == "elliptic"]
        near = [(f, k) for f, k in cands
                if (np.abs(f["points"][:, 0] - 0.5) <= 0.1).any()]
        txt = ", ".join(f"period {k} through theta = "
                        f"{f['points'][np.argmin(np.abs(f['points'][:, 0] - 0.5)), 0]:.4f}"
                        for f, k in near) or "none within 0.1 of 0.5"
        put("0.60: a small elliptic island near theta = 0.5 (period 1 or 2, within 0.1)",
            reading, txt, bool(near))
        # S3: the main island is gone by omega ~ omega0
        seq = [fps[reading][r] for r in ratios]
        tr = _track(seq, main[0]["theta"] if main else 2.08, 0.1)
        alive = [r for r, t in zip(ratios, tr, strict=True) if t is not None]
        gone = main and 1.00 in ratios and tr[ratios.index(1.00)] is None
        put("the main island shrinks and is gone by omega = omega0", reading,
            "followed up to " + (", ".join(f"{r:.2f}" for r in alive) or "-")
            + (f" (theta {tr[len(alive) - 1]:.3f} at {alive[-1]:.2f})" if alive else ""),
            bool(gone))
        # S4: the appendix deviation at omega0 ~ 0.5 and S8 far from resonance ~ 0.03
        if 1.00 in ratios:
            devs = [f["dev"] for f in fps[reading][1.00] if f["stability"] == "elliptic"
                    and f.get("dev") is not None and 0.3 < f["theta"] < 2.6]
            put("Appendix: at omega = omega0 the island-centre orbit deviates ~0.5 from theta0"
                " (max |theta - theta0| in [0.35, 0.65])", reading,
                ", ".join(f"{d:.3f}" for d in devs) or "no elliptic orbit",
                any(0.35 <= d <= 0.65 for d in devs))
        if main:
            d = main[0].get("dev", math.nan)
            put("Appendix: far from resonance (0.60) the deviation is ~0.03 (in [0.015, 0.06])",
                reading, f"{d:.3f}", 0.015 <= d <= 0.06)
        if quick:
            continue
        # S5: a second island born just above 0.81 omega0, moving right
        def n_el(fl: list[dict[str, Any]]) -> int:
            return sum(f["stability"] == "elliptic" and 0.3 <= f["theta"] <= 1.9 for f in fl)
        counts = {r: n_el(fps[reading][r]) for r in (0.60,) + BIRTH}
        born = [r for r in BIRTH if counts[r] > counts[0.60]]
        ok = counts[0.60] == 0 and bool(born) and 0.81 <= born[0] <= 0.82 and all(
            counts[r] > 0 for r in BIRTH if r >= born[0])
        put("a second island is born just above 0.81 omega0 (elliptic points with theta in"
            " [0.3, 1.9]: none at 0.60, first at 0.81-0.82)", reading,
            "count at " + ", ".join(f"{r:g}: {c}" for r, c in counts.items()), ok)
        later = [r for r in ratios if r >= 0.82]
        new = [f["theta"] for f in fps[reading][0.82] if f["stability"] == "elliptic"
               and 0.3 <= f["theta"] <= 1.9]
        if new:
            tr2 = _track([fps[reading][r] for r in later], min(new), 0.5)
            got = [t for t in tr2 if t is not None]
            mono = len(got) >= 3 and all(b > a for a, b in zip(got, got[1:], strict=False))
            put("the second island moves to larger theta as omega grows (0.82 ... 1.20)",
                reading, " -> ".join(f"{t:.3f}" if t is not None else "gone" for t in tr2),
                mono)
        else:
            put("the second island moves to larger theta as omega grows (0.82 ... 1.20)",
                reading, "no second island at 0.82", False)
        # S6: period doubling at 2 omega0
        f2 = [f for f in fps[reading][2.00] if 1.8 <= f["theta"] <= 2.3]
        if f2:
            r_star, t_star = _flip_ratio(reading, f2[0]["theta"], np.linspace(1.9, 2.1, 41))
            put("a period doubling (trace through -2) at omega = 2 omega0 (closest approach to"
                " -2 within 0.01 of 2.00)", reading,
                f"trace closest to -2 at {r_star:.3f} (trace {t_star:.5f})",
                abs(r_star - 2.0) <= 0.01 + 1e-12)
        else:
            put("a period doubling (trace through -2) at omega = 2 omega0 (closest approach to"
                " -2 within 0.01 of 2.00)", reading, "no period-1 orbit near theta0", False)
    return out


def _figure(fps: dict[str, dict[float, list[dict[str, Any]]]], ratios: tuple[float, ...],
            quick: bool) -> Any:
    n_orb, n_per = (10, 30) if quick else (22, 250)
    fig = figure(figsize=(2.6 * len(ratios), 5.6))
    axes = np.atleast_2d(fig.subplots(2, len(ratios), sharex=True, sharey=True))
    for i, reading in enumerate(READINGS):
        for j, r in enumerate(ratios):
            rod = kt.Rod.paper(r, 0.1, reading=reading)
            th = np.linspace(0.15, 2.95, n_orb)
            seeds = [(t, 0.0) for t in th]
            marks = []
            for f in fps[reading].get(r, []):
                marks.append(type("FP", (), {"theta": f["theta"], "p_theta": f["p"],
                                             "stability": f["stability"]}))
                if f["stability"] == "elliptic":
                    seeds += [(f["theta"] + d, 0.0) for d in (0.02, 0.06)]
            # the eq5 periods are ~5x longer: fewer of them for the same cost
            n = n_per if reading == "frequency" else max(10, n_per // 3)
            sm = kt.strobe(rod, seeds, n)
            ax = axes[i, j]
            sm.plot(ax, marker_size=0.25, fixed_points=marks)
            ax.set_title(f"{reading}: {r:.2f}", fontsize=8)
            ax.set_xlabel("theta" if i == 1 else "", fontsize=7)
            ax.set_ylabel("P_theta" if j == 0 else "", fontsize=7)
            ax.tick_params(labelsize=6)
            ax.set_xlim(0, math.pi)
            ax.set_ylim(-0.35, 0.35)
    fig.suptitle("Strobe maps, alpha = 0.1: omega0 = sqrt(V'') (top) against omega0 = V''"
                 " (bottom, eq. 5 literally); circles elliptic, crosses hyperbolic, squares flip",
                 fontsize=9)
    return fig


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv))
