"""Chaos-indicator throughput: kt.indicator_map against a bare heyoka batch integration of
the same tangent system in the same run.

Run ``python benchmarks/indicator_throughput.py`` (about 2 minutes; ``--quick`` for a smoke
run that writes nothing); it rewrites the section "Chaos-indicator throughput" of
benchmarks/RESULTS.md.

Work: a 16 x 8 map (theta in [0.3, 2.8], P_theta in [-0.05, 0.05]) of the paper's rod at
omega = omega0, alpha = 0.3 (the new user's map), 100 periods, renormalised every 10
periods, double, SIMD batches, one thread. The bare loop integrates the tangent system
(theta, P_theta and one tangent vector, heyoka's var_ode_sys of the bare ODE of
strobe_throughput.py) with ``taylor_adaptive_batch.propagate_grid`` over each block of 10
periods, takes log |v| at every period and renormalises, and computes the FLI and MEGNO
from those logs: the least any implementation has to do. Median CPU time of interleaved
rounds (single-threaded work on a shared machine).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import heyoka as hy
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import interleaved, load, med, write_section  # noqa: E402
from benchmarks.strobe_throughput import LANES, _groups, bare_pars, bare_system  # noqa: E402
from validation._common import md_table  # noqa: E402


def bare_tangent() -> Any:
    """theta, P_theta and the first column of the flow's Jacobian (a tangent vector)."""
    var = hy.var_ode_sys(bare_system(), hy.var_args.vars, order=1)
    eqs = var.sys
    return [eqs[0], eqs[1], eqs[2], eqs[4]]


def bare_indicators(ta: Any, init: np.ndarray, n_per: int, period: float, renorm: int
                    ) -> tuple[np.ndarray, np.ndarray]:
    """FLI (max log |v|) and mean MEGNO of every orbit, block by block from s = 0."""
    n = len(init)
    fli, megno = np.empty(n), np.empty(n)
    for g in _groups(init):
        x = np.empty((4, LANES))
        x[:2] = init[g].T
        x[2:] = 1 / np.sqrt(2)
        log_norm = np.zeros(LANES)
        lv_all = np.empty((n_per, LANES))
        for k0 in range(0, n_per, renorm):
            m = min(renorm, n_per - k0)
            grid = np.repeat(np.arange(m + 1) * period, LANES).reshape(-1, LANES)
            ta.set_time(0.0)  # E has period T: every block from s = 0, as kirchtaylor does
            ta.state[:] = x
            out = ta.propagate_grid(grid)[-1]  # (m + 1, 4, lanes)
            lv = np.log(np.hypot(out[1:, 2], out[1:, 3]))
            lv_all[k0 : k0 + m] = log_norm + lv
            x = out[-1].copy()
            nrm = np.hypot(x[2], x[3])
            x[2:] /= nrm
            log_norm = log_norm + np.log(nrm)
        ks = np.arange(1, n_per + 1)[:, None]
        dl = np.diff(np.vstack([np.zeros(LANES), lv_all]), axis=0)
        ys = 2 * np.cumsum(ks * dl, axis=0) / ks
        fli[g] = lv_all.max(0)
        megno[g] = ys.mean(0)
    return fli, megno


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reps", type=int, default=None)
    args = ap.parse_args(argv)
    nt, npp, n_per = (4, 2, 20) if args.quick else (16, 8, 100)
    reps = args.reps or (2 if args.quick else 5)
    renorm = 10
    rod = kt.Rod.paper(omega_ratio=1.0, alpha=0.3)
    thetas, ps = np.linspace(0.3, 2.8, nt), np.linspace(-0.05, 0.05, npp)
    init = np.array([[t, p] for p in ps for t in thetas])  # the map's (np, nt) order
    ta = hy.taylor_adaptive_batch(bare_tangent(), np.ones((4, LANES)),
                                  pars=np.repeat(np.array(bare_pars(rod))[:, None], LANES, 1))
    load0 = load()
    fns = {
        "kt.indicator_map(threads=1)": lambda: kt.indicator_map(rod, thetas, ps, n_per,
                                                               renorm=renorm, threads=1),
        "bare heyoka batch tangent loop": lambda: bare_indicators(ta, init, n_per, rod.period,
                                                                  renorm),
    }
    times = interleaved(fns, reps, cpu=True)
    work = init.shape[0] * n_per
    imap = kt.indicator_map(rod, thetas, ps, n_per, renorm=renorm, threads=1)
    fli_b, megno_b = bare_indicators(ta, init, n_per, rod.period, renorm)
    fli_kt, megno_kt = np.asarray(imap.fli).ravel(), np.asarray(imap.megno).ravel()
    ok = np.isfinite(fli_kt)
    regular = ok & (megno_kt < 2.5)
    d_fli = float(np.max(np.abs(fli_kt[regular] - fli_b[regular])))
    d_meg = float(np.max(np.abs(megno_kt[regular] - megno_b[regular])))
    t_kt = med(times["kt.indicator_map(threads=1)"])
    t_b = med(times["bare heyoka batch tangent loop"])
    rows = [(k, f"{work / med(v):.4g}", f"{min(v):.2f}-{max(v):.2f}")
            for k, v in times.items()]
    print(rows, f"ratio {t_b / t_kt:.2f}", d_fli, d_meg)
    if args.quick:
        return 0
    body = (f"Produced by `python benchmarks/indicator_throughput.py`; load average at start"
            f" {load0}, at end {load()}. Work: {nt} x {npp} map, {n_per} periods, renorm"
            f" {renorm}, omega = omega0, alpha = 0.3, SIMD batches of {LANES}, one thread;"
            f" median CPU time of {reps} interleaved rounds.\n\n"
            + md_table(["what", "orbit-periods per CPU second", "CPU times (s)"], rows)
            + f"\n\nratio kirchtaylor / bare = {t_b / t_kt:.2f} (target >= 0.9). On the"
            f" {int(regular.sum())} regular orbits of {int(ok.sum())} (MEGNO < 2.5) the two"
            f" agree to {d_fli:.1e} in the FLI and {d_meg:.1e} in the MEGNO; they integrate"
            " the same equations written independently, so chaotic orbits, which amplify"
            " the rounding, are not compared.")
    write_section("Chaos-indicator throughput", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
