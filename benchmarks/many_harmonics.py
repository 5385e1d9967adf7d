"""Compile and step times of Fourier profiles with many harmonics (issue 23, item 4), through
the public verbs.

Run ``python benchmarks/many_harmonics.py`` (a few minutes of CPU; ``--quick``: 12
harmonics, fewer rounds, no real128 reference, writes nothing); it rewrites the section
"Many harmonics" of benchmarks/RESULTS.md.

Part 1: the paper's rod (omega = 0.6 omega0, theta(0) = 2, P_theta = 0, tol = eps) with
``E = 1 + 0.1 cos(omega s)`` written as n harmonics whose higher coefficients are 0: the
`CosineModulus`'s orbit, hence the same Taylor steps, so the ratio of times is the cost of
carrying the harmonics. ``kt.strobe`` runs the strobe-map system, ``kt.map_jacobian`` the
variational one (the fixed-point and continuation work).

* compile: process CPU s of the first call with heyoka's on-disk cache off (for this process
  only) less that of the same call repeated;
* per period: the slope of the time between runs of ``N_LONG`` and ``N_SHORT`` periods
  (medians of interleaved rounds of process CPU time), so that the verbs' fixed Python cost
  per call, which is larger than a few periods of the cosine rod, cancels;
* the largest difference of the strobe points (of the map and its Jacobian) from the cosine
  rod's, relative to the largest value.

Part 2: a profile whose 100 harmonics are all non-zero (the Olson 1998 profile of a random
200-bp repeat, seed 1, at omega = 0.6 omega0): 2 periods in double against a real128 run
at tol 1e-20.

The representation the package compiles (harmonics as linear oscillators in the state,
heyoka's compact mode above `COMPACT_HARMONICS` = 16) was chosen by comparing it with the
Chebyshev recurrence and with full mode: the section "Many harmonics: E(s) representations
compared" of RESULTS.md, made by this script at commit 54b3831 (it read the engine's
internals, which benchmarks no longer do).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import heyoka as hy
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import interleaved, load, med, write_section  # noqa: E402
from validation._common import md_table  # noqa: E402

X0 = [2.0, 0.0]
N_SHORT, N_LONG = 20, 220  # periods of the two timed runs (their difference is timed)
ROUNDS = 15


def verbs(rod: kt.Rod, n: int) -> dict[str, Any]:
    """The two timed calls of ``rod`` over ``n`` periods, one orbit in this thread."""
    return {
        "map": lambda: kt.strobe(rod, [X0], n, threads=1, batch=False),
        "var": lambda: kt.map_jacobian(rod, X0, n),
    }


def cold_compile(call: Any) -> float:
    """CPU s of ``call()``'s compilation: its first run less a second one."""
    t0 = time.process_time()
    call()
    t1 = time.process_time()
    call()
    return (t1 - t0) - (time.process_time() - t1)


def end_of(result: Any) -> np.ndarray:
    """What is compared: the strobe points, or the map and its Jacobian."""
    if isinstance(result, kt.StrobeMap):
        return np.asarray(result.points, dtype=float).ravel()
    return np.concatenate([np.ravel(result.x), np.ravel(result.jacobian)]).astype(float)


def steps_of(result: Any) -> int:
    return int(np.sum(result.steps))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="12 harmonics, 3 rounds, no real128 reference, write nothing")
    args = ap.parse_args(argv)
    # cold compilations: heyoka's on-disk cache (shared by every process of this user) would
    # otherwise serve a system compiled by an earlier run in ~0.1 s; off for this process only
    hy.llvm_state.set_diskcache_enabled(False)
    cos_rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    w = cos_rod.omega
    ns = (12,) if args.quick else (12, 40, 100)
    rounds = 3 if args.quick else ROUNDS
    load0 = load()

    rods = {"cosine": cos_rod}
    for n in ns:
        rods[n] = kt.Rod(cos_rod.params,
                         kt.FourierModulus(omega=w, cos_coeffs=(0.1,) + (0.0,) * (n - 1)))
    compile_s: dict[Any, float] = {}
    calls: dict[Any, Any] = {}
    results: dict[Any, Any] = {}
    for name, rod in rods.items():
        for kind in ("map", "var"):
            compile_s[(name, kind)] = cold_compile(verbs(rod, 1)[kind])
            print(f"{name} {kind}: compile {compile_s[(name, kind)]:.2f} CPU s", flush=True)
            for n_per in (N_SHORT, N_LONG):
                calls[(name, kind, n_per)] = verbs(rod, n_per)[kind]
            results[(name, kind)] = calls[(name, kind, N_LONG)]()
    times = interleaved(calls, rounds, cpu=True)
    per: dict[Any, float] = {}
    for name in rods:
        for kind in ("map", "var"):
            dt = med(times[(name, kind, N_LONG)]) - med(times[(name, kind, N_SHORT)])
            per[(name, kind)] = dt / (N_LONG - N_SHORT)
    rows: list[list[Any]] = []
    for name in rods:
        for kind in ("map", "var"):
            res = results[(name, kind)]
            steps = steps_of(res) / N_LONG
            ref = end_of(results[("cosine", kind)])
            diff = np.abs(end_of(res) - ref).max() / np.abs(ref).max()
            rows.append(["cosine" if name == "cosine" else name, kind,
                         f"{compile_s[(name, kind)]:.2f}", f"{per[(name, kind)] * 1e6:.1f}",
                         f"{steps:.1f}", f"{per[(name, kind)] / steps * 1e6:.2f}",
                         f"{per[(name, kind)] / per[('cosine', kind)]:.1f}",
                         "-" if name == "cosine" else f"{diff:.1e}"])
    table1 = md_table(["harmonics", "verb", "compile (CPU s)", "per period (us)",
                       "steps per period", "per step (us)", "x cosine",
                       "rel. diff. from cosine's"], rows)

    # the cost of one harmonic in a step: the slope of the step time in the harmonics
    top = max(ns)
    slope = ""
    if len(ns) > 1:
        lo = min(ns)
        parts = []
        for kind in ("map", "var"):
            st = steps_of(results[("cosine", kind)]) / N_LONG
            d = (per[(top, kind)] - per[(lo, kind)]) / st / (top - lo)
            base = per[("cosine", kind)] / st
            parts.append(f"{kind}: {d * 1e9:.0f} ns per harmonic per step, against"
                         f" {base * 1e6:.2f} us for the cosine rod's whole step (3x at"
                         f" {top} harmonics would need {2 * base / top * 1e9:.0f} ns)")
        slope = ("Cost of one more harmonic, from the rows at " f"{lo} and {top}: "
                 + "; ".join(parts) + ".")

    table2 = ""
    if not args.quick:
        rng = np.random.default_rng(1)
        prof = kt.sequence_profile("".join(rng.choice(list("ACGT"), 200)))
        mod = kt.FourierModulus(omega=w, cos_coeffs=prof.cos_coeffs,
                                sin_coeffs=prof.sin_coeffs)
        rod = kt.Rod(cos_rod.params, mod)
        rows2 = []
        for kind in ("map", "var"):
            fast = verbs(rod, 2)[kind]
            t = interleaved({0: fast}, 5, cpu=True)[0]
            res = fast()
            t0 = time.process_time()
            ref = (kt.strobe(rod, [X0], 2, fp_type=hy.real128, tol=1e-20, threads=1)
                   if kind == "map" else
                   kt.map_jacobian(rod, X0, 2, fp_type=hy.real128, tol=1e-20))
            t_ref = time.process_time() - t0
            rows2.append([kind, f"{med(t) * 1e3:.1f}", steps_of(res),
                          f"{med(t) / steps_of(res) * 1e6:.2f}",
                          f"{np.abs(end_of(res) - end_of(ref)).max():.1e}", f"{t_ref:.0f}"])
        table2 = md_table(["verb", "2 periods (ms)", "steps", "per step (us)",
                           "|result - real128|", "real128 run (CPU s)"], rows2)
        table2 += f"\n\nmin E = {mod.min_modulus:.3f}."

    worst = max(compile_s[(top, k)] for k in ("map", "var"))
    ratio = per[(top, "map")] / per[("cosine", "map")]
    targets = (f"Targets of issue 23 at {top} harmonics: compile under 5 s:"
               f" {worst:.2f} CPU s for the slower verb, {'met' if worst < 5 else 'NOT met'};"
               f" a step within 3x of the cosine profile on the same orbit (map):"
               f" {ratio:.1f}x, {'met' if ratio <= 3 else 'NOT met'}.")
    body = f"""Script: `benchmarks/many_harmonics.py`, public verbs only (one run; load
averages {load0} at the start, {load()} at the end: a shared 2-core machine).

Part 1. `kt.strobe` ("map", the strobe-map system with its event) and `kt.map_jacobian`
("var", the variational system) of the paper's rod at omega = 0.6 omega0 from theta = 2,
P_theta = 0; each Fourier row is the cosine written with n harmonics (those beyond the first
are 0), hence the same orbit and the same steps. Compile: CPU s of a cold first call (disk
cache off) less a repeated call. Per period: the slope between {N_SHORT} and {N_LONG}
periods of medians of {rounds} interleaved rounds of process CPU time (the verbs' fixed cost
per call cancels). "rel. diff.": the largest difference over {N_LONG} periods (of the points,
and of the map and its Jacobian for "var") from the cosine rod's, over the largest value.

{table1}

{slope}

Part 2. 100 non-zero harmonics (a random 200-bp repeat's Olson 1998 profile at omega =
0.6 omega0, 2 periods from theta = 2, the package's representation), medians of 5 rounds,
against real128 at tol 1e-20.

{table2}

{targets}
"""
    print(body)
    if not args.quick:
        write_section("Many harmonics", body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
