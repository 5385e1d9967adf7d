"""Work-precision: error of the strobe map against run time, kirchtaylor beside scipy.

The problem: the paper's rod at omega = 0.6 omega0, alpha = 0.1, 100 periods of the strobe
map, two orbits:

* **island**: (theta, P_theta) = (2.08, 0), inside the main island around the elliptic
  fixed point near theta = 2.088;
* **chaotic**: (0.24326186, 0), 1e-8 away from the hyperbolic period-1 point near
  theta = 0.2432619 (found here by bisection on P_theta(T/2) along P_theta = 0, its trace
  computed from the variational equations). An orbit that close to the saddle is in the
  thin stochastic layer of its separatrix: the script shows the norm of the 400-period
  Jacobian is orders of magnitude above the 100-period one (exponential, not the linear
  shear growth of a regular orbit) and plots 2000 periods of it.

Solvers: kirchtaylor (`kt.strobe`, one orbit, threads=1, batch=False) at tol 1e-6 ... 1e-16
in double (event and grid methods), a few tolerances in long double and real128; scipy
`solve_ivp` DOP853, Radau and LSODA at rtol 1e-6 ... 1e-13 (atol = 1e-3 rtol; analytic
Jacobian for the implicit methods), restarted at every strobe time so every method lands
exactly on s = k T. Every error is max over the 101 strobe points of max(|d theta|,
|d P_theta|) against ONE reference: real128 at tol 1e-32, itself checked against
heyoka.real (MPFR, 128 bits) at tol 1e-36. The references start from the exact binary value
of the double initial condition.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import heyoka as hy
import numpy as np
from scipy.optimize import brentq

import kirchtaylor as kt

from ._common import Report, diff, exact_fp, figure, fmt, median_time, scipy_strobe

NAME = "work_precision"
ISLAND = (2.08, 0.0)
CHAOTIC = (0.24326186, 0.0)


def _rod() -> kt.Rod:
    return kt.Rod.paper(omega_ratio=0.6, alpha=0.1)


def _saddle(rod: kt.Rod) -> tuple[float, float]:
    """The hyperbolic symmetric period-1 point near theta = 0.243 and its trace: symmetric
    fixed points start on P_theta = 0 and cross P_theta = 0 again at s = T/2."""
    half = rod.period / 2

    def g(th: float) -> float:
        return float(kt.strobe(rod, [[th, 0.0]], 1, period=half, threads=1).points[0, 1, 1])

    th = brentq(g, 0.2, 0.3, xtol=1e-15)
    return th, float(np.trace(kt.map_jacobian(rod, (th, 0.0), 1).jacobian))


def _err(pts: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Per-period error max(|d theta|, |d P_theta|), shape (n_periods + 1,)."""
    return diff(pts, ref).max(-1)


def main(quick: bool = False) -> int:
    rod = _rod()
    n_per = 20 if quick else 100
    orbits = {"island": ISLAND} if quick else {"island": ISLAND, "chaotic": CHAOTIC}
    if quick:
        kt_tols = [1e-8, 1e-12, 1e-16, None]
        ld_tols, q_tols = [1e-19], []
        sp_rtols = {"DOP853": [1e-8, 1e-11], "Radau": [], "LSODA": [1e-8]}
        ref_a = dict(fp_type=hy.real128, tol=1e-28)
        ref_b = dict(fp_type=hy.real128, tol=None)
        cap, reps = 2.0, 3
    else:
        kt_tols = [10.0**-k for k in range(6, 17)] + [None]
        ld_tols, q_tols = [1e-12, 1e-16, 1e-19], [1e-16, 1e-20, 1e-25]
        sp = [10.0**-k for k in range(6, 14)]
        sp_rtols = {"DOP853": sp, "Radau": sp, "LSODA": sp}
        ref_a = dict(fp_type=hy.real128, tol=1e-32)
        ref_b = dict(fp_type=hy.real, prec=128, tol=1e-36)
        cap, reps = 15.0, 3
    ref_name = {"a": _ref_label(ref_a), "b": _ref_label(ref_b)}
    rep = Report(
        NAME, "Work-precision: strobe-map error against run time",
        f"The strobe map of the paper's rod (omega = 0.6 omega0, alpha = 0.1) over {n_per}"
        " periods for one main-island orbit" + ("" if quick else " and one chaotic-layer orbit")
        + ", computed by kirchtaylor (double: event and grid methods; long double; real128)"
        " and by scipy solve_ivp (DOP853, Radau, LSODA); every error measured against one"
        f" reference ({ref_name['a']}), which is checked against a second one"
        f" ({ref_name['b']}).", quick=quick)

    # ----------------------------------------------------------- the chaotic orbit
    if "chaotic" in orbits:
        th_s, tr_s = _saddle(rod)
        growth = {}
        for key, x0 in orbits.items():
            norms = [float(np.linalg.norm(kt.map_jacobian(rod, x0, n).jacobian, 2))
                     for n in (100, 400)]
            growth[key] = norms
        rep.heading("Choice of the chaotic orbit")
        rep.para(
            f"Hyperbolic symmetric period-1 point: theta = {th_s:.12f}, P_theta = 0, trace of"
            f" the one-period monodromy {tr_s:.4f} (> 2: a saddle, multiplier"
            f" {(tr_s + math.sqrt(tr_s**2 - 4)) / 2:.3f} per period). The chaotic test orbit"
            f" starts at theta = {CHAOTIC[0]}, {CHAOTIC[0] - th_s:.1e} from it, inside the"
            " stochastic layer of the saddle's separatrix. Spectral norm of the Jacobian of"
            " the k-period map (variational equations):")
        rep.table(["orbit", "|J| after 100 periods", "|J| after 400 periods", "ratio"],
                  [(k, v[0], v[1], v[1] / v[0]) for k, v in growth.items()])
        rep.check("the chaotic orbit is chaotic: |J(400)|/|J(100)| > 1e3 while the island"
                  " orbit's ratio < 10 (linear shear growth is 4)",
                  growth["chaotic"][1] / growth["chaotic"][0] > 1e3
                  and growth["island"][1] / growth["island"][0] < 10,
                  f"chaotic {growth['chaotic'][1] / growth['chaotic'][0]:.1e}, island"
                  f" {growth['island'][1] / growth['island'][0]:.2f}")
        rep.check("the saddle found is hyperbolic (trace > 2)", tr_s > 2, f"trace {tr_s:.4f}")

    # ----------------------------------------------------------- references
    refs: dict[str, dict[str, np.ndarray]] = {"a": {}, "b": {}}
    ref_cost: dict[str, float] = {}
    for key, x0 in orbits.items():
        for r, cfg in (("a", ref_a), ("b", ref_b)):
            fpt, prec = cfg["fp_type"], cfg.get("prec")
            t0 = time.perf_counter()
            sm = kt.strobe(rod, [exact_fp(x0, fpt, prec)], n_per, threads=1, **cfg)
            ref_cost[f"{key}/{r}"] = time.perf_counter() - t0
            if not sm.ok:
                rep.check(f"reference {r} for {key} ok", False, sm.message)
            refs[r][key] = sm.points[0]
    ref_diff = {k: diff(refs["a"][k], refs["b"][k]).max(-1) for k in orbits}

    # input-rounding floor: what one ulp in a parameter does (long double, tol = its eps)
    floor: dict[str, float] = {}
    p = rod.params
    for key, x0 in orbits.items():
        base = kt.strobe(rod, [x0], n_per, fp_type=np.longdouble, threads=1).points[0]
        worst = 0.0
        for field in ("p_psi", "p_phi", "force", "omega"):
            if field == "omega":
                r2 = kt.Rod(p, kt.CosineModulus(alpha=rod.modulus.alpha,
                                                omega=np.nextafter(rod.modulus.omega, 1.0)))
            else:
                v = getattr(p, field)
                r2 = kt.Rod(p.replace(**{field: float(np.nextafter(v, 2 * v))}), rod.modulus)
            pts = kt.strobe(r2, [x0], n_per, fp_type=np.longdouble, threads=1).points[0]
            worst = max(worst, float(diff(pts, base).max()))
        floor[key] = worst

    # ----------------------------------------------------------- the runs
    rows: list[tuple[Any, ...]] = []
    series: dict[tuple[str, str], list[tuple[float, float, Any]]] = {}
    per_k_best: dict[str, np.ndarray] = {}

    def record(key: str, solver: str, setting: Any, t: float, pts: np.ndarray, n_rep: int,
               steps: Any, note: str = "") -> float:
        e = _err(pts, refs["a"][key])
        err = float(np.nanmax(e)) if np.isfinite(e).all() else math.inf
        rows.append((key, solver, setting, t, n_rep, steps, err, float(e[n_per // 4]),
                     float(e[n_per // 2]), note))
        series.setdefault((key, solver), []).append((t, err, setting))
        return err

    for key, x0 in orbits.items():
        for method in ("event", "grid"):
            for tol in kt_tols:
                def fn(tol: float = tol, method: str = method, x0: Any = x0) -> Any:
                    return kt.strobe(rod, [x0], n_per, tol=tol, method=method, threads=1,
                                     batch=False)
                t, sm = median_time(fn, 5, warmup=1)
                record(key, f"kt double {method}", _tl(tol), t, sm.points[0], 5,
                             int(sm.steps[0]), "" if sm.ok else sm.message)
                if method == "event" and tol == kt_tols[-1]:
                    per_k_best[key] = _err(sm.points[0], refs["a"][key])
        for fpt, tols, label in ((np.longdouble, ld_tols, "kt longdouble"),
                                 (hy.real128, q_tols, "kt real128")):
            if key == "chaotic" and fpt is hy.real128:
                tols = tols[1:2]  # ~10 s a run
            for tol in tols:
                x_ext = [exact_fp(x0, fpt)]

                def fn(tol: float = tol, fpt: Any = fpt, x_ext: Any = x_ext) -> Any:
                    return kt.strobe(rod, x_ext, n_per, tol=tol, fp_type=fpt, threads=1)
                t, sm = median_time(fn, 3, warmup=0 if fpt is hy.real128 else 1)
                record(key, label, fmt(tol, 0), t, sm.points[0], 3, int(sm.steps[0]))
        for method, rtols in sp_rtols.items():
            for j, rtol in enumerate(rtols):
                t0 = time.perf_counter()
                pts, nfev = scipy_strobe(rod, x0, n_per, method, rtol, 1e-3 * rtol)
                t_first = time.perf_counter() - t0
                n_rep = 1
                if t_first < 2.0:  # the first run was the warm-up; time `reps` more
                    t_first, _ = median_time(
                        lambda m=method, r=rtol, x=x0: scipy_strobe(rod, x, n_per, m, r, 1e-3 * r),
                        reps)
                    n_rep = reps
                record(key, f"scipy {method}", fmt(rtol, 0), t_first, pts, n_rep,
                       f"{nfev} f-evals", "" if n_rep > 1 else "single run (slow)")
                if t_first > cap and j + 1 < len(rtols):
                    rows.append((key, f"scipy {method}", f"{fmt(rtols[j + 1], 0)} ... "
                                 f"{fmt(rtols[-1], 0)}", None, 0, None, None, None, None,
                                 f"not run: rtol {fmt(rtol, 0)} already took {t_first:.0f} s"
                                 f" (cap {cap:.0f} s)"))
                    break

    # ----------------------------------------------------------- tables
    rep.heading("References")
    rep.table(["orbit", "max over k of |ref a - ref b|", "at period 25%", "at 50%",
               "input-rounding floor (1 ulp in a parameter)",
               f"cost {ref_name['a']} (s)", f"cost {ref_name['b']} (s)"],
              [(k, float(ref_diff[k].max()), float(ref_diff[k][n_per // 4]),
                float(ref_diff[k][n_per // 2]), floor[k], ref_cost[f"{k}/a"],
                ref_cost[f"{k}/b"]) for k in orbits])
    rep.para(
        "The input-rounding floor is the largest change of the strobe points when one of"
        " p_psi, p_phi, force, omega moves by one double ulp (long double runs). The double"
        " runs use the double-rounded parameters while the references parse their shortest"
        " decimal text, so no double computation can be expected to come much closer to the"
        " reference than this floor.")
    rep.heading(f"Work-precision table ({n_per} periods)")
    rep.para("time: median wall time of n runs (kirchtaylor after one warm-up run; the"
             " compilation is cached per process). error: max over the strobe points of"
             " max(|d theta|, |d P_theta|) against the reference. Columns 25% and 50%: the"
             " error at that fraction of the run.")
    rep.table(["orbit", "solver", "tol / rtol", "time (s)", "n", "steps", "max error",
               "err at 25%", "err at 50%", "note"], rows)

    # meaningful horizon of the chaotic comparison
    if "chaotic" in orbits:
        e_best = per_k_best["chaotic"]
        over = np.flatnonzero(e_best > 1e-3)
        horizon = int(over[0]) if over.size else n_per
        lyap = math.log(growth["chaotic"][1]) / 400
        d_ref = float(ref_diff["chaotic"].max())
        k_ref = n_per + math.log(1e-3 / max(d_ref, 1e-40)) / lyap
        k_dbl = n_per + math.log(1e-3 / float(e_best.max())) / lyap
        rep.para(
            f"Chaotic orbit: the best double run (tol {_tl(kt_tols[-1])}) stays within 1e-3"
            f" of the reference for {horizon} of {n_per} periods, with a largest error of"
            f" {e_best.max():.1e} ({e_best.max() / floor['chaotic']:.0f} times the"
            f" input-rounding floor {floor['chaotic']:.1e}). The references agree to"
            f" {d_ref:.1e} over all {n_per} periods, so every error in the table is measured"
            " against a reference that is right to far more digits than the error. With the"
            f" finite-time Lyapunov exponent of about {lyap:.3f} per period (from |J| after 400"
            f" periods), the double error reaches 1e-3 after about {k_dbl:.0f} periods and the"
            f" references' disagreement after about {k_ref:.0f}: a pointwise comparison of this"
            f" orbit is meaningful over the {n_per} periods used here and up to roughly"
            f" {min(k_dbl, k_ref):.0f} periods for double precision; beyond that the orbit is"
            " defined only statistically.")

    # ----------------------------------------------------------- checks
    for k in orbits:
        errs = [r[6] for r in rows if r[0] == k and r[1].startswith("kt double")
                and r[6] is not None]
        rep.check(f"{k}: the two references agree to < 1e-3 x the smallest double error",
                  ref_diff[k].max() < 1e-3 * min(errs),
                  f"|a - b| = {ref_diff[k].max():.1e}, smallest double error {min(errs):.1e}")
    isl = {r[2]: r[6] for r in rows if r[0] == "island" and r[1] == "kt double event"}
    rep.check(f"island: double strobe points (default tol = eps) within 1e-11 of real128 over"
              f" {n_per} periods", isl["eps"] <= 1e-11, f"{isl['eps']:.2e}")
    # NOTE: bound by the tolerance: an error per Taylor step of at most tol (relative to the
    # state, |state| < 3) accumulating linearly over the steps of the run, times 10
    for r in rows:
        if r[0] == "island" and r[1].startswith("kt double") and isinstance(r[5], int):
            tol = 2.2e-16 if r[2] == "eps" else float(r[2])
            bound = 10 * 3 * max(tol, 2.2e-16) * r[5]
            if r[6] > bound:
                rep.check(f"island {r[1]} tol {r[2]}: error <= 30 tol x steps", False,
                          f"{r[6]:.2e} > {bound:.2e}")
    rep.check("island: every kirchtaylor double run within 30 x tol x steps of the"
              " reference (a per-step error of tol accumulated linearly, margin 10)",
              not any(c.name.startswith("island kt double") for c in rep.failed))
    rep.check("island: the error falls with the tolerance (tol 1e-8 -> eps)",
              isl[_tl(1e-8)] > 1e3 * isl["eps"], f"{isl[_tl(1e-8)]:.1e} -> {isl['eps']:.1e}")
    ev_grid = max(abs(r1[6] - r2[6]) / max(r1[6], r2[6]) for r1 in rows for r2 in rows
                  if r1[0] == r2[0] == "island" and r1[1] == "kt double event"
                  and r2[1] == "kt double grid" and r1[2] == r2[2] and r1[2] == "1e-16")
    rep.para(f"At tol 1e-16 the event and grid methods' island errors differ by {ev_grid:.0%}"
             " of their size.")
    # speed at matched accuracy against DOP853, island: best time of a kt double run whose
    # error is at most that of DOP853's most accurate run, against that run's time
    dop = [r for r in rows if r[0] == "island" and r[1] == "scipy DOP853" and r[3]]
    if dop:
        d_best = min(dop, key=lambda r: r[6])
        kt_ok = [r for r in rows if r[0] == "island" and r[1] == "kt double event"
                 and r[6] <= d_best[6]]
        if kt_ok:
            k_fast = min(kt_ok, key=lambda r: r[3])
            ratio = d_best[3] / k_fast[3]
            rep.para(f"Island: DOP853's most accurate run (rtol {d_best[2]}, error"
                     f" {d_best[6]:.1e}, {d_best[3]:.3f} s) against the fastest kirchtaylor"
                     f" double run at least as accurate (tol {k_fast[2]}, error"
                     f" {k_fast[6]:.1e}, {k_fast[3] * 1e3:.2f} ms): kirchtaylor is"
                     f" {ratio:.0f}x faster.")
            rep.check("island: kirchtaylor faster than DOP853 at matched accuracy",
                      ratio > 1, f"{ratio:.0f}x")

    # ----------------------------------------------------------- figure
    # two columns (readable in the docs' content column; the site links the full size):
    # the work-precision panels, then the strobe points and a panel for the legend
    both = "chaotic" in orbits
    fig = figure(figsize=(11, 9.2) if both else (11, 4.8), layout="constrained")
    grid_axes = np.atleast_2d(fig.subplots(2 if both else 1, 2))
    axes = [grid_axes[0, 0], grid_axes[0, 1]] if both else [grid_axes[0, 0]]
    style = {"kt double event": ("o-", "C0"), "kt double grid": ("s--", "C9"),
             "kt longdouble": ("^-", "C1"), "kt real128": ("D-", "C3"),
             "scipy DOP853": ("v-", "C2"), "scipy Radau": ("<-", "C4"),
             "scipy LSODA": (">-", "C5")}
    for ax, key in zip(axes, orbits, strict=False):
        for (k, solver), pts in series.items():
            if k != key:
                continue
            t, e = np.array([q[0] for q in pts]), np.array([q[1] for q in pts])
            mk, col = style[solver]
            ax.loglog(t, np.maximum(e, 1e-30), mk, color=col, ms=5, lw=1.2, label=solver)
        ax.axhline(max(float(ref_diff[key].max()), 1e-30), color="k", ls=":", lw=0.9,
                   label="|ref a - ref b|")
        ax.axhline(floor[key], color="grey", ls="-.", lw=0.9, label="input-rounding floor")
        ax.set_xlabel("wall time (s), one orbit")
        ax.set_ylabel(f"max error over {n_per} periods")
        ax.set_title(f"{key} orbit, start {orbits[key]}")
        ax.grid(True, which="major", lw=0.3)
    leg_ax = grid_axes[-1, 1]
    leg_ax.set_axis_off()
    seen: dict[str, Any] = {}
    for ax in axes:  # every solver once, whichever panel it appears in
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(lab, h)
    handles, labels = list(seen.values()), list(seen)
    leg_ax.legend(handles, labels, loc="center", fontsize=11, title="solver",
                  title_fontsize=11, frameon=False)
    if both:
        ax = grid_axes[1, 0]
        sm = kt.strobe(rod, [ISLAND, CHAOTIC], 2000)
        for i, (lab, col) in enumerate((("island", "C0"), ("chaotic", "C3"))):
            pts = sm.points[i].astype(float)
            ax.plot(pts[:, 0], pts[:, 1], ".", ms=1.5, color=col, label=lab)
        ax.set_xlabel("theta (rad)")
        ax.set_ylabel("P_theta (scaled units)")
        ax.set_title("2000 strobe points of both orbits")
        ax.legend(markerscale=8)
    fig.suptitle("Strobe map, omega = 0.6 omega0, alpha = 0.1: error against run time")
    return rep.write(fig)


def _tl(tol: float | None) -> str:
    return "eps" if tol is None else fmt(tol, 0)


def _ref_label(cfg: dict[str, Any]) -> str:
    name = "real128" if cfg["fp_type"] is hy.real128 else f"heyoka.real prec={cfg.get('prec')}"
    tol = cfg.get("tol")
    return f"{name}, tol {fmt(tol, 0) if tol else 'eps'}"


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv))
