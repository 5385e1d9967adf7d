"""Compile and step times of Fourier profiles with many harmonics (issue 23, item 4).

Run ``python benchmarks/many_harmonics.py`` (about 5 minutes of CPU; ``--quick``: 12
harmonics and no real128 reference, writes nothing); it rewrites the section "Many
harmonics" of benchmarks/RESULTS.md.

Representations of E(s) (`kirchtaylor.model.equations.system`):

* "chebyshev": cos x and sin x once, harmonic k by the Chebyshev recurrence (two products
  of Taylor series per harmonic, O(order) per Taylor order each); what the package compiled
  before this change (full mode up to `COMPACT_HARMONICS`, compact mode above);
* "oscillators": harmonic k carried in the state as the linear pair u_k' = -k omega v_k,
  v_k' = k omega u_k (one parameter-times-variable product each, O(1) per order), set from
  the exact cosines at the start; what the package now compiles for every Fourier profile
  (full mode up to `COMPACT_HARMONICS`, compact mode above).

Part 1: the paper's rod (omega = 0.6 omega0, theta(0) = 2, P_theta = 0, tol = eps), 5
periods of ``E = 1 + 0.1 cos(omega s)`` written as n harmonics whose higher coefficients
are 0: the `CosineModulus`'s orbit, hence the same Taylor steps, so the ratio of times is
the cost of carrying the harmonics and the difference of the end states from the cosine
integrator's (an independent right-hand side) is their rounding. Each system is compiled
once in this process with heyoka's on-disk cache off (CPU seconds of its construction and a
first step); times are medians of interleaved rounds of process CPU time.

Part 2: a profile whose 100 harmonics are all non-zero (the Olson 1998 profile of a random
200-bp repeat, seed 1, at omega = 0.6 omega0): 2 periods in each representation, against a
real128 reference at tol 1e-20 (the Chebyshev system).

# NOTE: reaches into the engine (`kirchtaylor.engine.compiled`, `kirchtaylor.model.
# equations`): the public calls cost more Python than a 5-period orbit of the cosine rod
# (0.1 ms), and the representations are not a public choice.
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
from kirchtaylor.engine import compiled  # noqa: E402
from kirchtaylor.engine.fp import resolve_fp  # noqa: E402
from kirchtaylor.model.equations import (  # noqa: E402
    first_oscillator_par,
    oscillator_pars,
    oscillator_state,
    system,
)
from validation._common import md_table  # noqa: E402

VAR0 = [1.0, 0.0, 0.0, 1.0]
ROUNDS = 21  # interleaved timing rounds of part 1 (a round costs ~50 ms: compiling dominates)


def setup(rod: kt.Rod, kind: str, oscillators: bool, x0: list[float]
          ) -> tuple[list[float], list[float]]:
    """Start state and runtime parameters of ``rod``'s ``kind`` system at s = 0."""
    pars = compiled.pack_pars(rod, rod.omega)
    state = x0 + (VAR0 if kind == "var" else [])
    if oscillators:
        assert isinstance(rod.modulus, kt.FourierModulus)
        n = rod.modulus.n_harmonics
        full = oscillator_pars(pars, n, first_oscillator_par(("fourier", n), kind))  # type: ignore[arg-type]
        return state + list(oscillator_state(full, n, 0.0)), list(full)
    return state, pars


def build(rod: kt.Rod, kind: str, oscillators: bool, compact: bool, x0: list[float],
          fp: Any = float, tol: Any = None) -> tuple[Any, float, list[float], list[float]]:
    """A fresh integrator, its compile time (CPU s of this process: on a shared machine wall
    time measures the others' load), its start state and parameters."""
    assert rod.modulus is not None
    state, pars = setup(rod, kind, oscillators, x0)
    sys_ = system(rod.modulus.structure, 0, kind, oscillators=oscillators)  # type: ignore[arg-type]
    kw: dict[str, Any] = {"compact_mode": compact}
    if fp is not float:
        kw.update(fp_type=fp, tol=fp(tol))
        state, pars = list(np.array(state, dtype=fp)), list(np.array(pars, dtype=fp))
    t0 = time.process_time()
    ta = hy.taylor_adaptive(sys_, np.array(state, dtype=fp), pars=np.array(pars, dtype=fp),
                            **kw)
    ta.step()  # a first step, in case any code is generated lazily
    return ta, time.process_time() - t0, state, pars


def runner(ta: Any, state: list[float], pars: list[float], s_end: Any) -> Any:
    def go() -> int:
        ta.time = 0.0
        ta.state[:] = state
        ta.pars[:] = pars
        return int(ta.propagate_until(s_end)[3])
    return go


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="12 harmonics, no real128 reference, write nothing")
    args = ap.parse_args(argv)
    # cold compilations: heyoka's on-disk cache (shared by every process of this user) would
    # otherwise serve a system compiled by an earlier run in ~0.1 s; it is switched off for
    # this process only, not cleared
    hy.llvm_state.set_diskcache_enabled(False)
    cos_rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    w = cos_rod.omega
    s_end = 5 * cos_rod.period
    x0 = [2.0, 0.0]
    ns = (12,) if args.quick else (12, 40, 100)
    load0 = load()

    # --- part 1: the cosine written with n harmonics ---------------------------------------
    runs: dict[Any, Any] = {}
    ends: dict[Any, np.ndarray] = {}
    compile_s: dict[Any, float] = {}
    ref_end: dict[str, np.ndarray] = {}
    for kind in ("map", "var"):
        spec = compiled.spec_for(cos_rod, kind, resolve_fp(float), None)  # type: ignore[arg-type]
        ta = compiled._build(spec)
        st = x0 + (VAR0 if kind == "var" else [])
        runs[("cosine", kind)] = runner(ta, st, compiled.pack_pars(cos_rod, w), s_end)
        runs[("cosine", kind)]()
        ref_end[kind] = np.array(ta.state)
    # (representation, mode) per size: full mode only where it compiles in seconds
    # (the Chebyshev recurrence in full mode: 5.3 CPU s at 40 in the previous run of this
    # script, minutes at 100)
    configs = {n: [("chebyshev", True), ("oscillators", True), ("oscillators", False)]
               for n in ns}
    configs[12] = [("chebyshev", False), ("chebyshev", True), ("oscillators", True),
                   ("oscillators", False)]
    for n in ns:
        rod = kt.Rod(cos_rod.params,
                     kt.FourierModulus(omega=w, cos_coeffs=(0.1,) + (0.0,) * (n - 1)))
        for method, compact in configs[n]:
            for kind in ("map", "var"):
                if not compact and n > 12 and (n > 40 or kind == "var"):
                    continue  # oscillators in full mode: 45-55 CPU s at 100 (prototype)
                key = (n, method, compact, kind)
                ta, t, st, pars = build(rod, kind, method == "oscillators", compact, x0)
                compile_s[key] = t
                runs[key] = runner(ta, st, pars, s_end)
                runs[key]()
                ends[key] = np.array(ta.state)[: len(ref_end[kind])]
                print(f"n={n} {method} {'compact' if compact else 'full'} {kind}:"
                      f" compile {t:.2f} s", flush=True)
    times = interleaved(runs, ROUNDS, cpu=True)
    steps = {k: f() for k, f in runs.items()}
    base = {kind: med(times[("cosine", kind)]) for kind in ("map", "var")}
    rows: list[list[Any]] = []
    for key, t in compile_s.items():
        n, method, compact, kind = key
        before = method == "chebyshev" and compact == (n > compiled.COMPACT_HARMONICS)
        now = method == "oscillators" and compact == (n > compiled.COMPACT_HARMONICS)
        label = "/".join(x for x, y in (("before", before), ("package", now)) if y)
        err = np.abs(ends[key] - ref_end[kind]).max()
        rows.append([n, kind, method, "compact" if compact else "full", label, f"{t:.2f}",
                     f"{med(times[key]) * 1e3:.3f}", steps[key],
                     f"{med(times[key]) / steps[key] * 1e6:.2f}",
                     f"{med(times[key]) / base[kind]:.1f}", f"{err:.1e}"])
    table1 = md_table(["harmonics", "system", "E(s) by", "mode", "", "compile (CPU s)",
                       "5 periods (ms)", "steps", "per step (us)", "x cosine",
                       "|end - cosine's|"], rows)

    # --- part 2: all 100 harmonics non-zero ------------------------------------------------
    table2 = ""
    if not args.quick:
        rng = np.random.default_rng(1)
        prof = kt.sequence_profile("".join(rng.choice(list("ACGT"), 200)))
        mod = kt.FourierModulus(omega=w, cos_coeffs=prof.cos_coeffs,
                                sin_coeffs=prof.sin_coeffs)
        rod = kt.Rod(cos_rod.params, mod)
        s2 = 2 * mod.period
        runs2: dict[Any, Any] = {}
        ends2: dict[Any, np.ndarray] = {}
        for method in ("chebyshev", "oscillators"):
            for kind in ("map", "var"):
                # the systems of part 1 at 100 harmonics: heyoka's in-memory cache serves
                # them, so no compile time here
                ta, _, st, pars = build(rod, kind, method == "oscillators", True, x0)
                runs2[(method, kind)] = runner(ta, st, pars, s2)
                runs2[(method, kind)]()
                ends2[(method, kind)] = np.array(ta.state)[: 2 + (4 if kind == "var" else 0)]
        t2 = interleaved(runs2, 5, cpu=True)
        steps2 = {k: f() for k, f in runs2.items()}
        t0 = time.process_time()
        ref = {}
        for kind in ("map", "var"):
            ta, _, st, pars = build(rod, kind, False, True, x0, hy.real128, 1e-20)
            ta.propagate_until(hy.real128(s2))
            ref[kind] = np.array(ta.state, dtype=float)
        t_ref = time.process_time() - t0
        rows2 = [[method, kind, f"{med(t2[(method, kind)]) * 1e3:.1f}", steps2[(method, kind)],
                  f"{med(t2[(method, kind)]) / steps2[(method, kind)] * 1e6:.2f}",
                  f"{med(t2[('chebyshev', kind)]) / med(t2[(method, kind)]):.2f}",
                  f"{np.abs(ends2[(method, kind)] - ref[kind]).max():.1e}"]
                 for method in ("chebyshev", "oscillators") for kind in ("map", "var")]
        table2 = md_table(["E(s) by", "system", "2 periods (ms)", "steps",
                           "per step (us)", "speed-up", "|end - real128|"], rows2)
        table2 += (f"\n\nmin E = {mod.min_modulus:.3f}; the real128 reference (Chebyshev,"
                   f" compact, tol 1e-20) took {t_ref:.0f} CPU s.")

    top = max(ns)
    pk = [k for k in compile_s if k[0] == top and k[1] == "oscillators" and k[2]]
    worst = max(compile_s[k] for k in pk)
    ratio = med(times[(top, "oscillators", True, "map")]) / base["map"]
    old = [k for k in compile_s if k[0] == top and k[1] == "chebyshev"
           and k[2] == (top > compiled.COMPACT_HARMONICS) and k[3] == "map"][0]
    targets = (f"Targets of issue 23 at {top} harmonics: compile under 5 s:"
               f" {worst:.2f} CPU s for the slower of the two systems,"
               f" {'met' if worst < 5 else 'NOT met'}; a step within 3x of the cosine"
               f" profile on the same orbit: {ratio:.1f}x ({med(times[old]) / base['map']:.1f}x"
               f" before), {'met' if ratio <= 3 else 'NOT met'}.")
    body = f"""Script: `benchmarks/many_harmonics.py` (one run; load averages {load0} at the
start, {load()} at the end: a shared 2-core machine).
The cosine profile `CosineModulus(alpha=0.1, omega=0.6 omega0)`: 5 periods of the "map"
system in {base['map'] * 1e3:.3f} ms ({steps[('cosine', 'map')]} steps,
{base['map'] / steps[('cosine', 'map')] * 1e6:.2f} us per step), of the "var" system in
{base['var'] * 1e3:.3f} ms ({steps[('cosine', 'var')]} steps).

Part 1. Each Fourier row integrates the same E(s) as the cosine (harmonics beyond the first
are 0), hence the same steps; "x cosine" is its time over the cosine's (same system);
"|end - cosine's|" the largest difference of the end state (and Jacobian) from the cosine
integrator's. "before": what the package compiled before the oscillators; "package": now.
Compile times: one cold compilation each (heyoka's disk cache off), CPU s of this process;
step times: medians of {ROUNDS} interleaved rounds of CPU time.

{table1}

Not compiled: the Chebyshev recurrence in full mode above 40 harmonics (a first run took
339 wall s at 100; 5.3 CPU s at 40) and the oscillators in full mode at 100 (a prototype:
45-55 CPU s, 5 periods in 0.67 ms against the cosine's 0.22 ms in that run: about 3x, but
the compilation is 10 times the target). In the same prototype the oscillators in compact
mode took 1.6 ms at 100 with `k * omega` built from one parameter (heyoka makes it a series
of its own, so each equation costs a full product again) and 1.2 ms with one parameter per
frequency, as the package does. SIMD batches (8 lanes) did not change the ratio
(prototype: 13.5x the cosine's batch at 100).

Part 2. 100 non-zero harmonics (a random 200-bp repeat's Olson 1998 profile at omega =
0.6 omega0, 2 periods from theta = 2, compact mode both, the systems of part 1 at 100
harmonics); medians of 5 interleaved rounds; "speed-up": the Chebyshev system's time over
this one's.

{table2}

{targets} What is left at 100 harmonics is compact mode's cost per Taylor variable:
four per harmonic (two oscillators and their two parameter products), each evaluated at
every Taylor order through compact mode's generic loops; full mode steps them faster (40
harmonics: see the table) but its compilation grows far beyond 5 s with the harmonics. The
ratio to the cosine also moves with the machine's load: the cosine's 5 periods take only
~0.1-0.3 ms.
"""
    print(body)
    if not args.quick:
        write_section("Many harmonics", body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
