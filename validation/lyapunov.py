"""Lyapunov exponents with error bars: three chaotic orbits of the paper's rod to 1e5 periods,
their batch-means error bars against the spread of independent runs started nearby, the
same exponent from a method without variational equations (two nearby orbits of the strobe
map), and both exponents of the map summing to zero.

The orbits are picked by `kt.pick_orbits` from MEGNO maps at alpha = 0.5 and omega/omega0 =
1.0, 2.0, 0.6 (the chaotic seas of validation/fli_maps.py).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure

NAME = "lyapunov"
SETTINGS = [(1.0, 0.5), (2.0, 0.5), (0.6, 0.5)]


def _shadow(rod: kt.Rod, x: np.ndarray, n_periods: int, every: int, d0: float = 1e-8
            ) -> tuple[np.ndarray, np.ndarray]:
    """Benettin's two-orbit method: a companion started ``d0`` away along (1, 1)/sqrt(2),
    both carried by `kt.strobe` (the map system, no variational equations) for ``every``
    periods, the separation measured and the companion put back at distance d0 along it.
    Returns the arc lengths and the accumulated log growth (for `estimate_exponent`)."""
    base = np.array(x, dtype=float)
    u = np.array([1.0, 1.0]) / math.sqrt(2.0)
    total, logs, s = 0.0, [], []
    for k in range(every, n_periods + 1, every):
        # NOTE: the map is periodic in s with period T, so every call starts at s = 0
        sm = kt.strobe(rod, np.array([base, base + d0 * u]), every)
        if not sm.ok:
            raise RuntimeError(sm.message)
        a, b = sm.points[0, -1].astype(float), sm.points[1, -1].astype(float)
        d = b - a
        dist = math.hypot(*d)
        total += math.log(dist / d0)
        logs.append(total)
        s.append(k * rod.period)
        base, u = a, d / dist
    return np.array(s), np.array([logs])


def main(quick: bool = False, _config: tuple[Any, ...] | None = None) -> int:
    from scipy.stats import chi2

    # NOTE: 4 runs per orbit fill one SIMD batch of 4 lanes (6 cost as much as 8)
    if _config is not None:  # a smoke test of the full path at small sizes
        grid, n_map, n_long, runs, n_spec, n_shadow, settings = _config
    elif quick:
        grid, n_map, n_long, runs, n_spec, n_shadow = (10, 8), 60, 400, 3, 400, 200
        settings = SETTINGS[:1]
    else:
        grid, n_map, n_long, runs, n_spec, n_shadow = (20, 12), 200, 100_000, 4, 10_000, 10_000
        settings = SETTINGS
    every = max(1, n_long // 10_000)
    delta = 1e-6
    rep = Report(
        NAME, "Lyapunov exponents with error bars, and the spectrum of the map",
        "the error bar of `ChaosIndicators.lyapunov_estimate` (batch means over blocks of"
        " 2^i history records, the largest kept) for one orbit against the spread of"
        f" {runs} runs started {delta:g} apart in theta; the largest exponent of"
        " `kt.lyapunov` (tangent system) against Benettin's two-orbit method on"
        " `kt.strobe` (no variational equations); the two exponents of"
        " `kt.lyapunov_spectrum` (QR on heyoka's variational equations) against their"
        " exact sum 0 (the map preserves area).", quick=quick)
    fig = figure(figsize=(15, 10))
    axes = fig.subplots(2, 2)
    ax_map, ax_conv, ax_block, ax_sum = axes.ravel()
    theta = np.linspace(0.1, 3.0, grid[0])
    p_theta = np.linspace(-0.5, 0.5, grid[1])
    rows, blocks, spec_rows, shadow_rows, cover_rows = [], [], [], [], []
    raw: dict[str, np.ndarray] = {}
    cover_lengths = sorted({n_long // 100, n_long // 10, n_long})
    colours = ["tab:blue", "tab:orange", "tab:green"]
    all_ok = True
    limit = math.sqrt(chi2.ppf(0.95, runs - 1) / (runs - 1))
    for j, (ratio, alpha) in enumerate(settings):
        rod = kt.Rod.paper(ratio, alpha)
        t0 = time.perf_counter()
        m = kt.indicator_map(rod, theta, p_theta, n_map)
        # (a quick run's coarse grid has few cells with eight chaotic neighbours)
        picks = kt.pick_orbits(m, "chaotic", 1, interior=not quick)
        t_map = time.perf_counter() - t0
        if picks.shape[0] == 0:
            rep.check(f"a chaotic cell at omega/omega0 = {ratio}", False, m.message)
            all_ok = False
            continue
        x = picks[0]
        if j == 0:
            m.plot(ax_map, indicator="megno")
            ax_map.plot(*x, "c*", ms=14, mec="k", label="picked orbit")
            ax_map.legend(loc="upper right", fontsize=8)
        inits = x + np.c_[np.arange(runs) * delta, np.zeros(runs)]
        t0 = time.perf_counter()
        ci = kt.lyapunov(rod, inits, n_long, every=every)
        t_run = time.perf_counter() - t0
        est = ci.lyapunov_estimate()
        lam = est.exponent
        spread = float(np.std(lam, ddof=1))
        rms_err = float(np.sqrt(np.mean(est.error ** 2)))
        rms_naive = float(np.sqrt(np.mean(est.naive_error ** 2)))
        label = f"omega/omega0 = {ratio:g}, alpha = {alpha:g}"
        rows.append((label, f"({x[0]:.4f}, {x[1]:.4f})", lam[0], est.error[0],
                     est.naive_error[0], float(lam.mean()), spread, rms_err, rms_naive,
                     spread / rms_err, f"{int(est.converged.sum())}/{runs}",
                     float(lam[0] * ci.period), float(ci.steps.mean() / n_long), t_run + t_map))
        blocks.append((label, est))
        all_ok &= rep.check(
            f"error bars cover the spread of the {runs} nearby runs ({label})",
            ci.ok and spread <= limit * rms_err,
            f"sample std {spread:.3g} <= {limit:.2f} x rms error {rms_err:.3g}"
            f" (95% chi-square bound for {runs - 1} degrees of freedom)")
        for i in range(runs):
            ax_conv.plot(est.periods, est.running[i], color=colours[j], lw=0.7,
                         alpha=0.9 if i == 0 else 0.35,
                         label=label if i == 0 else None)
        ax_conv.errorbar([n_long * 1.15], [lam.mean()], yerr=[rms_err], fmt="o",
                         color=colours[j], capsize=4, ms=4)
        ax_block.plot(est.block_periods, est.block_error[0], "o-", color=colours[j],
                      label=label)
        ax_block.axhline(spread, color=colours[j], ls=":", lw=1)

        # both exponents of the map
        t0 = time.perf_counter()
        sp = kt.lyapunov_spectrum(rod, [x], n_spec)
        t_sp = time.perf_counter() - t0
        worst = float(np.max(np.abs(sp.sum)))
        spec_rows.append((label, n_spec, sp.exponents[0, 0], sp.exponents[0, 1],
                          float(sp.sum[0]), float(sp.sum[0] * n_spec * sp.period),
                          t_sp))
        all_ok &= rep.check(f"|lambda_1 + lambda_2| < 1e-10 at {n_spec} periods ({label})",
                            sp.ok and worst < 1e-10, f"{worst:.2e} per unit arc length")
        run_sum = np.abs(sp.log_r.sum(axis=2)[0])
        ax_sum.semilogy(sp.periods_history, np.maximum(run_sum, 1e-18), color=colours[j],
                        label=label)

        # an independent method for the largest exponent
        t0 = time.perf_counter()
        every_sh = 10
        s_sh, log_sh = _shadow(rod, x, n_shadow, every_sh)
        t_sh = time.perf_counter() - t0
        est_sh = kt.estimate_exponent(s_sh, log_sh, rod.period)
        # before rounding separates the trajectories the two methods must agree closely
        # (the same orbit, the same initial direction, renormalised every period)
        _, lg_short = _shadow(rod, x, 60, 1)
        tg = kt.lyapunov(rod, [x], 60, v0=(1.0, 1.0), renorm=1, every=1, batch=False)
        # while the growth stays below e^18, rounding (1e-16 e^18 ~ 7e-9) has not yet
        # separated the two integrations' trajectories
        young = tg.log_norm[0] <= 18.0
        early = float(np.max(np.abs(lg_short[0] - tg.log_norm[0])[young]))
        all_ok &= rep.check(f"two-orbit and tangent log growth agree while |v| < e^18"
                            f" ({label})", early < 1e-3 and young.sum() >= 5,
                            f"max difference {early:.1e} over the first {int(young.sum())}"
                            " periods")
        # the same finite arc length from the tangent runs: their spread at N = n_shadow
        # is the distribution one more independent run of that length is drawn from
        j_sh = int(np.searchsorted(ci.periods_history, n_shadow))
        at = ci.history[:, j_sh]
        ref, ref_sd = float(at.mean()), float(at.std(ddof=1))
        gap = float(est_sh.exponent[0] - ref)
        comb = ref_sd * math.sqrt(1 + 1 / runs)
        shadow_rows.append((label, n_shadow, est_sh.exponent[0], est_sh.error[0], ref,
                            ref_sd, gap / comb, float(lam.mean()), t_sh))
        all_ok &= rep.check(f"two-orbit exponent agrees with the tangent system's ({label})",
                            abs(gap) <= 3 * comb,
                            f"difference {gap:.2e} = {gap / comb:.2f} sigma of the runs'"
                            f" spread at {n_shadow} periods")
        # coverage of the error bars at shorter lengths, from the same runs' histories
        for n_cut in cover_lengths:
            jc = int(np.searchsorted(ci.periods_history, n_cut)) + 1
            try:
                cut = kt.estimate_exponent(ci.s_history[:jc], ci.log_norm[:, :jc],
                                           ci.period)
            except ValueError as exc:  # too few records for blocks at this length
                rep.notice(f"no coverage row at N = {n_cut}: {exc}")
                continue
            sd = float(np.std(cut.exponent, ddof=1))
            rms = float(np.sqrt(np.mean(cut.error ** 2)))
            rms_nv = float(np.sqrt(np.mean(cut.naive_error ** 2)))
            cover_rows.append((label, n_cut, float(cut.exponent.mean()), sd, rms, rms_nv,
                               sd / rms, "yes" if sd <= limit * rms else "no"))
        raw[f"log_norm_{j}"] = ci.log_norm
        raw[f"s_history_{j}"] = ci.s_history
        raw[f"initial_{j}"] = inits
        if not quick:  # kept after every setting: a long run cut short keeps its data
            np.savez_compressed(rep.directory / f"{NAME}_runs.npz", **raw)

    rep.para(
        f"Each orbit is the cell with the largest MEGNO after {n_map} periods on a"
        f" {grid[0]}x{grid[1]} grid (theta in [0.1, 3.0], P_theta in [-0.5, 0.5]) whose eight"
        f" neighbours are chaotic too (`kt.pick_orbits`, MEGNO > 4). Beside it {runs - 1}"
        f" more runs start {delta:g}, ..., {(runs - 1) * delta:g} further in theta; at"
        " exponents of ~0.3 per period they separate to order one within ~50 periods, so"
        f" over {n_long} periods they are independent samples of the same chaotic sea.")
    rep.table(
        ["setting", "orbit (theta, P)", "lambda (run 0)", "error", "naive error",
         f"mean of {runs}", f"std of {runs}", "rms error", "rms naive", "std / rms error",
         "converged", "lambda T (per period)", "steps/period", "time (s)"], rows,
        f"Exponents per unit arc length after N = {n_long} periods (`kt.lyapunov`, double,"
        " tol = eps, renormalised every 10 periods). 'error': one standard error by batch"
        " means, the largest over block lengths of 2^i records (at least 10 blocks);"
        " 'naive error': the same from the shortest blocks, as if they were independent;"
        " 'converged': the runs whose second-half and first-half exponents agree within"
        " two combined sigma.")
    for label, est in blocks:
        rep.table(["block (periods)"] + [str(int(b)) for b in est.block_periods],
                  [["s.e. of run 0"] + [float(v) for v in est.block_error[0]]],
                  f"Standard error against block length, {label}: it rises with the block"
                  " length while blocks are shorter than the orbit's correlations (the rise"
                  " is what naive block errors miss); where it has not levelled off at the"
                  " longest blocks, the error bar is a lower bound.")
    rep.table(["setting", "N", "mean of runs", "std of runs", "rms error", "rms naive",
               "std / rms error", f"covered (<= {limit:.2f})"], cover_rows,
              "The same runs cut at shorter lengths (error bars from the history up to N):"
              " how well the error bars cover the spread as N grows.")
    rep.table(["setting", "periods", "two-orbit lambda", "its batch error",
               f"tangent runs at {n_shadow}: mean", "their std",
               "difference / (std sqrt(1 + 1/runs))", f"tangent mean at {n_long}",
               "time (s)"], shadow_rows,
              f"The largest exponent by two nearby orbits of `kt.strobe` (distance 1e-8,"
              f" put back every 10 periods; no variational equations) over {n_shadow}"
              f" periods, against the {runs} tangent-system runs at the same length (over"
              " the first 60 periods, before rounding separates the trajectories, the two"
              " methods' log growths must agree: see the checks).")
    rep.table(["setting", "periods", "lambda_1", "lambda_2", "lambda_1 + lambda_2",
               "sum x N T (log det drift)", "time (s)"], spec_rows,
              "Both exponents of the strobe map (`kt.lyapunov_spectrum`, Gram-Schmidt every"
              " period on heyoka's variational equations). The sum is the integrated tangent"
              " map's drift of log det over the run, divided by N T; it is never imposed.")
    rep.para(
        "Limits: the batch-means error is that of a stationary average. It cannot see"
        " correlations longer than a tenth of the run (an orbit caught for a long time"
        " at an island's edge); runs that do not pass the halves test, and the spread of"
        " independent runs, are then the check. A regular orbit has no stationary"
        " exponent: its estimate decays like log(k)/(kT) (grey line in the figure).")
    ax_conv.set_xscale("log")
    ax_conv.set_xlabel("periods k")
    ax_conv.set_ylabel(r"running $\lambda$ (per unit arc length)")
    ax_conv.set_title(f"Running estimates of the {runs} nearby runs; the point: mean +-"
                      " rms error bar", fontsize=10)
    kk = np.logspace(0, math.log10(n_long), 50)
    ax_conv.plot(kk, np.log(np.maximum(kk, 2)) / (kk * kt.Rod.paper(1.0, 0.5).period),
                 color="0.5", ls="--", lw=1, label=r"$\log(k)/(kT)$ (regular)")
    ax_conv.set_ylim(0, None)
    ax_conv.legend(fontsize=8)
    ax_block.set_xscale("log")
    ax_block.set_yscale("log")
    ax_block.set_xlabel("block length (periods)")
    ax_block.set_ylabel("standard error of lambda")
    ax_block.set_title("Batch-means error against block length (run 0); dotted: the"
                       " std of the nearby runs", fontsize=10)
    ax_block.legend(fontsize=8)
    ax_sum.set_xscale("log")
    ax_sum.set_xlabel("periods k")
    ax_sum.set_ylabel(r"$|\sum_j \log R_{j,11} + \log R_{j,22}|$ (log det drift)")
    ax_sum.set_title("Area preservation: the accumulated sum of both exponents' logs",
                     fontsize=10)
    ax_sum.legend(fontsize=8)
    fig.tight_layout()
    rc = rep.write(fig)
    return rc if all_ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
