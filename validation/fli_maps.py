"""Chaos indicators of the strobe map: FLI maps at omega = omega0 and 2 omega0 (alpha = 0.1,
plus alpha = 0.5 at omega0 for contrast) with the symmetric fixed points overlaid; the
finite-arc-length Lyapunov exponent against N for an island centre, a torus and chaotic
orbits, across tolerances and floating-point types; the chaotic fraction against
omega/omega0; throughput; and kill-and-resume of streamed runs at random moments.

Independent references: the island centres come from Newton's method on the one-period map
with heyoka's own variational equations (`kt.map_jacobian`), and the tangent vector at such
a centre must equal powers of that monodromy matrix applied to v0; a regular orbit's
exponent must stay below ``(log N + C)/(N T)``.
"""

from __future__ import annotations

import math
import os
import random
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path
from typing import Any

import numpy as np

import kirchtaylor as kt
from kirchtaylor import (
    chaotic_fraction,
    default_threshold,
    fli,
    indicator_map,
    indicators,
    lyapunov,
    sweep,
)

from ._common import Report, figure

NAME = "fli_maps"
SEA = [[0.6, 0.1], [0.5, 0.2], [1.0, 0.2], [2.0, -0.3], [0.8, 0.15], [0.7, -0.2],
       [1.2, -0.2], [1.9, 0.25]]


def _newton(rod: kt.Rod, guess: tuple[float, float], k: int = 1
            ) -> tuple[np.ndarray, np.ndarray, bool]:
    """A period-k point by Newton on the k-period map (variational equations); point,
    monodromy, converged."""
    x = np.array(guess, dtype=float)
    ok = False
    for _ in range(30):
        mj = kt.map_jacobian(rod, x, k)
        if mj.status != "ok":
            break
        step = np.linalg.solve(mj.jacobian.astype(float) - np.eye(2), x - mj.x.astype(float))
        x = x + step
        if np.max(np.abs(step)) < 1e-13:
            ok = True
            break
    return x, kt.map_jacobian(rod, x, k).jacobian.astype(float), ok


def _fixed_points(rep: Report, rod: kt.Rod, periods: tuple[int, ...],
                  window: tuple[float, float, float, float]) -> list[Any]:
    """Symmetric periodic points from kt.find_fixed_points (another module), if present."""
    finder = getattr(kt, "find_fixed_points", None)
    if finder is None:
        rep.notice("kt.find_fixed_points is not available yet: the maps are drawn without"
                   " the fixed-point overlay")
        return []
    out = []
    t0, t1, p0, p1 = window
    for k in periods:
        try:
            pts = finder(rod, period=k)
        except Exception as exc:  # another module's failure must not stop this script
            rep.notice(f"kt.find_fixed_points(period={k}) failed ({exc}); no overlay")
            continue
        out += [p for p in pts if t0 <= float(p.theta) <= t1 and p0 <= float(p.p_theta) <= p1]
    return out


def _child_code() -> str:
    return textwrap.dedent(
        f"""
        import sys, numpy as np, kirchtaylor as kt
        from kirchtaylor import run_indicators, run_strobe
        kind, path, n, chunk = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
        init = np.array({SEA!r})
        rod = kt.Rod.paper(1.0, 0.5)
        def say(done, total):
            print(done, flush=True)
        if kind == "strobe":
            run_strobe(path, rod, init, n, chunk=chunk, callback=say)
        else:
            run_indicators(path, rod, init, n, chunk=chunk, renorm=10, callback=say)
        """)


def _kill_resume_trials(trials: int) -> list[tuple[Any, ...]]:
    """Start a streamed run in a subprocess, SIGKILL it at a random moment after its first
    commit (while it computes or while it writes), resume it here, and compare every
    committed dataset with an uninterrupted run."""
    import h5py

    from kirchtaylor import read_info, resume_run, run_indicators, run_strobe

    rows = []
    rng = random.Random(12345)
    n, chunk = 600, 30
    with tempfile.TemporaryDirectory() as d:
        refs = {}
        for kind in ("strobe", "indicators"):
            ref = Path(d) / f"ref_{kind}.h5"
            t0 = time.perf_counter()
            if kind == "strobe":
                run_strobe(ref, kt.Rod.paper(1.0, 0.5), SEA, n, chunk=chunk)
            else:
                run_indicators(ref, kt.Rod.paper(1.0, 0.5), SEA, n, chunk=chunk, renorm=10)
            refs[kind] = (ref, time.perf_counter() - t0)
        for trial in range(trials):
            kind = ("strobe", "indicators")[trial % 2]
            ref, t_ref = refs[kind]
            path = Path(d) / f"run{trial}.h5"
            proc = subprocess.Popen([sys.executable, "-c", _child_code(), kind, str(path),
                                     str(n), str(chunk)], stdout=subprocess.PIPE, text=True)
            assert proc.stdout is not None
            proc.stdout.readline()  # the first chunk is committed
            delay = rng.random() * 0.8 * t_ref
            time.sleep(delay)
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
            done = read_info(path)["completed"]
            resume_run(path)
            same = True
            with h5py.File(path, "r") as a, h5py.File(ref, "r") as b:
                for name in ("points", "log_norm", "fli", "megno", "periods"):
                    if name in b:
                        same &= bool(np.array_equal(a[name][()], b[name][()]))
                slot = (-(-n // chunk)) % 2
                for name in b["state"]:
                    same &= bool(np.array_equal(a["state"][name][slot], b["state"][name][slot]))
            rows.append((trial, kind, f"{delay:.2f}", done, "yes" if same else "NO",
                         read_info(path)["completed"]))
    return rows


def main(quick: bool = False) -> int:
    if quick:
        grid, n_map, ns, n_tol, n_prec, trials = (14, 8), 120, [100, 500], 200, 10, 1
        ratios, alphas, fgrid, n_frac = [0.6, 2.0], [0.1], (6, 4), 100
    else:
        grid, n_map, ns, n_tol, n_prec, trials = (80, 50), 400, [100, 1000, 10_000,
                                                                 100_000], 2000, 40, 10
        ratios = [0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 1.0, 1.2, 1.6, 2.0]
        alphas, fgrid, n_frac = [0.1, 0.5], (24, 16), 300
    rep = Report(
        NAME, "Chaos indicators: FLI maps, Lyapunov exponents, long runs",
        "kirchtaylor's tangent-system indicators (`kt.fli`, `kt.lyapunov`, FLI/MEGNO maps) on"
        " the paper's rod against independent references: powers of the monodromy matrix from"
        " heyoka's variational equations at an island centre found by Newton's method; the"
        " log(N)/N bound of regular orbits; the same chaotic exponents at other tolerances"
        " and in extended precision; and a SIGKILLed, resumed HDF5 run against an"
        " uninterrupted one.", quick=quick)
    # two columns (readable in the docs' content column; the site links the full size):
    # three FLI maps and the MEGNO map, then the chaotic fraction and the exponents
    fig = figure(figsize=(12, 15), layout="constrained")
    grid_axes = fig.subplots(3, 2)
    map_axes = [grid_axes[0, 0], grid_axes[0, 1], grid_axes[1, 0]]

    # ------------------------------------------------------------------ maps
    theta = np.linspace(0.1, 3.0, grid[0])
    p_theta = np.linspace(-0.5, 0.5, grid[1])
    window = (0.1, 3.0, -0.5, 0.5)
    map_rows, timing_rows = [], []
    maps = {}
    for ax, (ratio, alpha) in zip(map_axes, [(1.0, 0.1), (2.0, 0.1), (1.0, 0.5)], strict=True):
        rod = kt.Rod.paper(ratio, alpha)
        t0 = time.perf_counter()
        m = indicator_map(rod, theta, p_theta, n_map)
        dt = time.perf_counter() - t0
        maps[(ratio, alpha)] = m
        fps = _fixed_points(rep, rod, (1, 2) if ratio == 2.0 else (1,), window)
        m.plot(ax, indicator="fli", fixed_points=fps)  # its colour bar on the fixed scale
        ax.set_title(f"FLI, N = {n_map}, omega/omega0 = {ratio:g}, alpha = {alpha:g}",
                     fontsize=10)
        n_orb = theta.size * p_theta.size
        map_rows.append((f"{ratio:g}", f"{alpha:g}", f"{grid[0]}x{grid[1]}", n_map,
                         chaotic_fraction(m), chaotic_fraction(m, indicator="fli"),
                         float(np.nanmin(m.fli)), float(np.nanmax(m.fli)),
                         int(np.count_nonzero(m.status != "ok")), f"{dt:.1f}",
                         f"{dt / (n_orb * n_map) * 1e6:.0f}"))
        timing_rows.append((f"map omega/omega0 = {ratio:g}, alpha = {alpha:g}",
                            "double, SIMD batch, all cores", dt / (n_orb * n_map) * 1e6))
    rep.heading("FLI maps")
    rep.para(f"Grid theta in [0.1, 3.0] x P_theta in [-0.5, 0.5]; chaotic = MEGNO > 4 or FLI >"
             f" 2 log N + log 10 = {default_threshold('fli', n_map):.1f}. Fixed points (from"
             " `kt.find_fixed_points`, period 1; period 2 as well at 2 omega0): circles"
             " elliptic, crosses hyperbolic, squares flip, diamonds parabolic.")
    rep.table(["omega/omega0", "alpha", "grid", "N", "chaotic (MEGNO)", "chaotic (FLI)",
               "FLI min", "FLI max", "failed", "time (s)", "us/orbit-period"], map_rows)

    # separation at omega0, alpha = 0.1: the island centre against the chaotic layer
    rod1 = kt.Rod.paper(1.0, 0.1)
    xc, mc, ok = _newton(rod1, (1.6, 0.0))
    cond = float(np.linalg.cond(np.linalg.eig(mc)[1]))
    m1 = maps[(1.0, 0.1)]
    j_sea = np.unravel_index(np.nanargmax(m1.fli), m1.fli.shape)
    x_sea = (float(m1.theta[j_sea[1]]), float(m1.p_theta[j_sea[0]]))
    res = fli(rod1, [xc, x_sea, [0.35, 0.0]], n_map)
    thr = default_threshold("fli", n_map)
    rep.check("Newton finds the island centre at omega0, alpha = 0.1 (elliptic)",
              ok and abs(np.trace(mc)) < 2,
              f"theta = {xc[0]:.6f}, P = {xc[1]:.1e}, trace = {np.trace(mc):.4f}")
    rep.check("FLI separates the island centre (small) from the chaotic layer (large) at"
              " omega0, alpha = 0.1",
              res.fli[0] <= math.log(cond) + 1e-6 and min(res.fli[1:]) > thr > res.fli[0],
              f"centre {res.fli[0]:.3f} (bound log cond(V) = {math.log(cond):.3f}), sea cell"
              f" {x_sea} {res.fli[1]:.1f}, (0.35, 0) {res.fli[2]:.1f}, threshold {thr:.1f}")
    # at 2 omega0: the central fixed point has just undergone the period doubling (trace
    # near -2); the period-2 orbit born there is elliptic and its island regular
    rod2 = kt.Rod.paper(2.0, 0.1)
    m2 = maps[(2.0, 0.1)]
    xf, mf, okf = _newton(rod2, (2.03, 0.0))
    x2, mm2, ok2 = _newton(rod2, (2.006, -0.03), 2)
    cond2 = float(np.linalg.cond(np.linalg.eig(mm2)[1]))
    res2 = fli(rod2, [x2, xf], n_map)
    rep.check("at 2 omega0 the central fixed point is flip-unstable (trace < -2) and the"
              " period-2 orbit beside it elliptic",
              okf and ok2 and np.trace(mf) < -2 and abs(np.trace(mm2)) < 2,
              f"fixed point theta = {xf[0]:.6f}, trace {np.trace(mf):.5f}; period 2 at"
              f" ({x2[0]:.6f}, {x2[1]:.6f}), trace {np.trace(mm2):.4f}")
    rep.check("FLI of the period-2 island centre stays bounded (regular) at 2 omega0",
              res2.fli[0] <= math.log(cond2) + 1e-6 < default_threshold("fli", n_map),
              f"FLI {res2.fli[0]:.3f} <= log cond(V) = {math.log(cond2):.3f}; flip point"
              f" FLI {res2.fli[1]:.2f}; chaotic fraction of the map (MEGNO)"
              f" {chaotic_fraction(m2):.4f}")
    rep.check("omega0, alpha = 0.5 has a much larger chaotic sea than alpha = 0.1",
              chaotic_fraction(maps[(1.0, 0.5)]) > 5 * chaotic_fraction(m1),
              f"{chaotic_fraction(maps[(1.0, 0.5)]):.3f} vs {chaotic_fraction(m1):.3f}")

    # -------------------------------------------------- exponents against N
    rod6 = kt.Rod.paper(0.6, 0.1)
    x6, m6, ok6 = _newton(rod6, (2.08, 0.0))
    cond6 = float(np.linalg.cond(np.linalg.eig(m6)[1]))
    n_max = ns[-1]
    every = max(1, ns[0] // 10)
    runs: dict[str, Any] = {}
    t0 = time.perf_counter()
    runs["regular"] = lyapunov(rod6, [x6, x6 + [0.02, 0.0]], n_max, every=every,
                                  batch=True)
    t_reg = time.perf_counter() - t0
    t0 = time.perf_counter()
    runs["layer"] = lyapunov(rod1, [[0.35, 0.0]], n_max, every=every)
    t_layer = time.perf_counter() - t0
    t0 = time.perf_counter()
    runs["sea"] = lyapunov(kt.Rod.paper(1.0, 0.5), SEA, n_max, every=every)
    t_sea = time.perf_counter() - t0
    rep.check("Newton finds the island centre at 0.6 omega0 (elliptic)",
              ok6 and abs(np.trace(m6)) < 2,
              f"theta = {x6[0]:.6f}, trace = {np.trace(m6):.4f}")
    # the tangent vector at the centre is M^k v0
    v = np.array([1.0, 1.0]) / math.sqrt(2.0)
    kk = runs["regular"].periods_history
    want = []
    for k in range(1, int(kk[-1]) + 1):
        v = m6 @ v
        if k in set(kk[:200].tolist()):
            want.append(math.log(np.linalg.norm(v)))
        if len(want) == min(200, kk.size):
            break
    got = runs["regular"].log_norm[0, : len(want)]
    err = float(np.max(np.abs(got - np.array(want))))
    rep.check("at the island centre log|v(kT)| = log|M^k v0| (M from the variational"
              " equations)", err < 1e-12 * int(kk[len(want) - 1]),
              f"max error {err:.1e} over k <= {int(kk[len(want) - 1])}")
    rows = []
    t6, t1 = runs["regular"].period, runs["layer"].period
    t5 = runs["sea"].period
    for n in ns:
        j = int(np.searchsorted(kk, n))
        reg = runs["regular"].history[:, j]
        lay = runs["layer"].history[0, j]
        sea = runs["sea"].history[:, j]
        rows.append((n, reg[0], reg[1], (math.log(n) + 2 * math.log(cond6) + 3) / (n * t6),
                     lay, sea.mean(), sea.std(ddof=1) / math.sqrt(sea.size)))
    rep.heading("Finite-arc-length Lyapunov exponent against N")
    rep.para(f"Per unit arc length. Island centre: the fixed point at 0.6 omega0 (theta ="
             f" {x6[0]:.6f}), torus: 0.02 beside it; regular bound (log N + 2 log cond(V) +"
             f" 3)/(N T), T = {t6:.4f}. Chaotic layer: (0.35, 0) at omega0, alpha = 0.1 (T ="
             f" {t1:.4f}). Chaotic sea: mean and standard error over {len(SEA)} orbits at"
             f" omega0, alpha = 0.5 (T = {t5:.4f}). Run times: regular {t_reg:.1f} s,"
             f" layer {t_layer:.1f} s, sea {t_sea:.1f} s for N = {n_max}.")
    rep.table(["N", "centre", "torus", "regular bound", "chaotic layer", "sea mean",
               "sea s.e."], rows)
    reg_ok = all(abs(r[1]) <= r[3] and abs(r[2]) <= r[3] for r in rows)
    rep.check("the regular exponents stay below (log N + C)/(N T) and so tend to 0",
              reg_ok, f"at N = {ns[-1]}: centre {rows[-1][1]:.2e}, torus {rows[-1][2]:.2e},"
              f" bound {rows[-1][3]:.2e}")
    r1, r2 = rows[-2], rows[-1]
    rep.check("the chaotic-sea exponent is positive and converged (last two N agree within"
              " 3 standard errors)",
              r2[5] > 0 and abs(r1[5] - r2[5]) < 3 * math.hypot(r1[6], r2[6]),
              f"N = {r1[0]}: {r1[5]:.4e} +- {r1[6]:.1e}; N = {r2[0]}: {r2[5]:.4e} +-"
              f" {r2[6]:.1e}")
    rep.check("the chaotic-layer exponent stays far above the regular bound",
              r2[4] > 5 * r2[3], f"{r2[4]:.2e} vs {r2[3]:.2e} at N = {r2[0]}")

    # --------------------------------------------- across tolerances and types
    rod5 = kt.Rod.paper(1.0, 0.5)
    tol_rows = []
    variants: list[tuple[str, dict[str, Any]]] = [
        ("double, tol = eps (batch)", {}), ("double, tol = 1e-12", {"tol": 1e-12}),
        ("double, tol = 1e-9", {"tol": 1e-9}), ("double, scalar", {"batch": False}),
        ("longdouble", {"fp_type": np.longdouble})]
    means = []
    for label, kw in variants:
        t0 = time.perf_counter()
        ci = indicators(rod5, SEA, n_tol, every=n_tol, **kw)
        dt = time.perf_counter() - t0
        lam = ci.exponent
        se = lam.std(ddof=1) / math.sqrt(lam.size)
        means.append((lam.mean(), se))
        tol_rows.append((label, n_tol, lam.mean(), se, lam.min(), lam.max(),
                         float(np.mean(ci.steps)) / n_tol, f"{dt:.1f}",
                         f"{dt / (len(SEA) * n_tol) * 1e6:.0f}"))
        kind = "SIMD batch" if "batch" in label else "scalar"
        if "scalar" in label or "longdouble" in label:
            timing_rows.append((f"{len(SEA)} sea orbits x {n_tol} periods",
                                f"{label.split(',')[0]}, {kind}, all cores",
                                dt / (len(SEA) * n_tol) * 1e6))
    rep.heading("The chaotic-sea exponent across tolerances and floating-point types")
    rep.table(["variant", "N", "mean lambda", "s.e.", "min", "max", "steps/period",
               "time (s)", "us/orbit-period"], tol_rows)
    m0, s0 = means[0]
    worst = max(abs(m - m0) / math.hypot(s, s0) for m, s in means[1:])
    rep.check("every tolerance and type gives the same chaotic exponent within 3 standard"
              " errors", worst < 3, f"largest deviation {worst:.2f} standard errors")

    # short run: the same trajectory in double, longdouble and real128
    import heyoka as hy

    short: dict[str, Any] = {}
    for label, fpt in (("double", float), ("longdouble", np.longdouble),
                       ("real128", hy.real128)):
        t0 = time.perf_counter()
        short[label] = indicators(rod5, [SEA[0]], n_prec, every=1, fp_type=fpt, batch=False)
        timing_rows.append((f"1 sea orbit x {n_prec} periods", f"{label}, scalar",
                            (time.perf_counter() - t0) / n_prec * 1e6))
    prec_rows = []
    for k in sorted({max(1, n_prec // 4), n_prec // 2, 3 * n_prec // 4, n_prec}):
        ld, d, q = (short[x].log_norm[0, k - 1] for x in ("longdouble", "double", "real128"))
        prec_rows.append((k, q, d - q, ld - q,
                          short["double"].steps[0] * k / n_prec * float(np.finfo(float).eps)
                          * math.exp(short["double"].fli_history[0, k - 1])))
    rep.para("Before the trajectories decorrelate, log|v| of one sea orbit in the three"
             " types; the double error should be of order steps x eps x max|v| (last"
             " column).")
    rep.table(["k", "log|v| real128", "double - real128", "longdouble - real128",
               "steps eps max|v|"], prec_rows)
    rep.check("double and longdouble agree with real128 to the rounding the growth"
              " predicts (within 10x)",
              all(abs(r[2]) <= 10 * r[4] for r in prec_rows), "see the table")

    # ------------------------------------------------- chaotic fraction vs omega
    th = np.linspace(0.1, 3.0, fgrid[0])
    pp = np.linspace(-0.45, 0.45, fgrid[1])
    tt, qq = np.meshgrid(th, pp)
    t0 = time.perf_counter()
    sw = sweep(ratios, alphas, np.c_[tt.ravel(), qq.ravel()], n_frac)
    t_sw = time.perf_counter() - t0
    frac = sw.chaotic_fraction()
    rep.heading("Chaotic fraction against omega/omega0")
    rep.para(f"Fraction of a {fgrid[0]}x{fgrid[1]} grid (theta in [0.1, 3.0], P_theta in"
             f" [-0.45, 0.45]) with MEGNO > 4 after {n_frac} periods; `kt.sweep`,"
             f" {t_sw:.0f} s.")
    rep.table(["omega/omega0", *[f"alpha = {a:g}" for a in alphas]],
              [(f"{r:g}", *frac[i]) for i, r in enumerate(ratios)])
    ax = grid_axes[2, 0]
    for j, a in enumerate(alphas):
        ax.plot(ratios, frac[:, j], "o-", label=f"alpha = {a:g}")
    ax.set_xlabel(r"$\omega/\omega_0$")
    ax.set_ylabel("chaotic fraction (MEGNO > 4)")
    ax.legend()
    ax.set_title(f"chaotic fraction, {fgrid[0]}x{fgrid[1]} grid, N = {n_frac}")

    ax = grid_axes[2, 1]
    s_reg, s_lay = runs["regular"].periods_history, runs["layer"].periods_history
    ax.loglog(s_reg, np.abs(runs["regular"].history[0]), label="island centre (0.6 omega0)")
    ax.loglog(s_reg, np.abs(runs["regular"].history[1]), label="torus beside it")
    ax.loglog(s_lay, runs["layer"].history[0], label="chaotic layer (omega0, alpha 0.1)")
    ax.loglog(runs["sea"].periods_history, runs["sea"].history.mean(0),
              label="chaotic sea, mean of 8 (omega0, alpha 0.5)")
    kf = s_reg.astype(float)
    ax.loglog(kf, (np.log(kf) + 2 * math.log(cond6) + 3) / (kf * t6), "k--", lw=0.8,
              label="(log N + C)/(N T)")
    ax.set_xlabel("N (periods)")
    ax.set_ylabel(r"$|\lambda_N|$ (per unit arc length)")
    ax.legend(fontsize=8.5)
    ax.set_title("finite-arc-length exponent")

    ax = grid_axes[1, 1]
    m1.plot(ax, indicator="megno", vmax=10)
    ax.set_title(f"MEGNO, omega0, alpha = 0.1, N = {n_map} (cut at 10)", fontsize=10)

    # ------------------------------------------------------------- throughput
    # the two systems through their verbs, one orbit of the layer over 200 periods: the
    # indicators integrate the map with one tangent vector (4 states), map_jacobian with
    # the full 2x2 Jacobian (6 states); per Taylor step, as their step counts may differ
    x_layer = [0.35, 0.0]

    def bench(run: Any) -> tuple[float, float]:
        took, steps = [], 0.0
        for _ in range(3):
            t0 = time.perf_counter()
            steps = float(np.sum(run().steps))
            took.append(time.perf_counter() - t0)
        t = float(np.median(took))
        return t / 200 * 1e6, t / steps * 1e6

    t_var, s_var = bench(lambda: kt.map_jacobian(rod1, x_layer, 200))
    t_tan, s_tan = bench(lambda: indicators(rod1, [x_layer], 200, threads=1))
    timing_rows.append(("1 orbit x 200 periods, kt.indicators: tangent system (4 states)",
                        "double, scalar", t_tan))
    timing_rows.append(("1 orbit x 200 periods, kt.map_jacobian: variational system (6"
                        " states)", "double, scalar", t_var))
    rep.heading("Throughput")
    rep.para("Microseconds per orbit and period (wall time; the machine is shared, so these"
             " are indicative). Per Taylor step through the verbs, each with its own"
             " overhead: kt.indicators (the 4-state tangent system, the map plus one tangent"
             f" vector, with its FLI / MEGNO bookkeeping) {s_tan:.2f} us, kt.map_jacobian (the"
             f" 6-state variational system, the full 2x2 Jacobian) {s_var:.2f} us: a ratio of"
             f" {s_var / s_tan:.2f}.")
    rep.table(["work", "mode", "us/orbit-period"], timing_rows)

    # ------------------------------------------------------- kill and resume
    rows_k = _kill_resume_trials(trials)
    rep.heading("Streamed runs killed with SIGKILL at random moments, then resumed")
    rep.para("Each trial starts `run_strobe` or `run_indicators` (8 sea orbits, 600 periods,"
             " chunks of 30) in a subprocess, kills it with SIGKILL at a random moment after"
             " its first commit (delay measured from that commit),"
             " resumes it with `resume_run` and compares every dataset with an uninterrupted"
             " run (np.array_equal).")
    rep.table(["trial", "kind", "killed after first commit (s)", "completed at kill",
               "bit-identical after resume", "completed after resume"], rows_k)
    mid = [r for r in rows_k if r[3] < 600]
    rep.check("every run killed mid-way and resumed is bit-identical to the uninterrupted"
              " one", bool(mid) and all(r[4] == "yes" for r in rows_k),
              f"{sum(r[4] == 'yes' for r in rows_k)} of {len(rows_k)} identical,"
              f" {len(mid)} killed before the end")
    fig.suptitle("Chaos indicators of the strobe map")
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv))
