"""Compile and step times of Fourier profiles with many harmonics (issue 23, item 4).

Run ``python benchmarks/many_harmonics.py`` (about 4 minutes; ``--quick``: 12 harmonics
only, writes nothing); it rewrites the section "Many harmonics" of benchmarks/RESULTS.md.

For 12, 40 and 100 harmonics, each representation of E(s) is compiled once in this
process with heyoka's on-disk cache switched off (CPU seconds of this process for
``taylor_adaptive``'s construction and a first step, one run: heyoka caches a compiled
system in memory, so a repeat would time the cache) for the strobe-map system ("map", what
orbits and strobe maps integrate) and its variational system ("var", what
periodic orbits and Newton's method integrate). Then one orbit of 5 periods of the paper's
rod (omega = 0.6 omega0, theta(0) = 2, P_theta = 0, tol = eps) is integrated with the
profile ``E = 1 + 0.1 cos(omega s)`` written as a Fourier series of n harmonics whose
higher coefficients are 0: the same orbit as the `CosineModulus`, the same Taylor steps, so
the ratio of times is the cost of carrying the harmonics. Medians of 5 interleaved rounds of
process CPU time.

Representations: "direct" (one cos/sin pair per harmonic, the code before issue 23) and
"chebyshev" (cos x and sin x once, the harmonics by the Chebyshev recurrence), each in
heyoka's full and compact modes. "today" is direct in full mode; the package now uses
chebyshev, in compact mode above `COMPACT_HARMONICS` harmonics.
"""

from __future__ import annotations

import argparse
import sys
import time
from functools import partialmethod
from pathlib import Path
from typing import Any

import heyoka as hy

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import interleaved, load, med, write_section  # noqa: E402
from kirchtaylor.engine import compiled  # noqa: E402
from kirchtaylor.engine.fp import resolve_fp  # noqa: E402
from kirchtaylor.model.equations import system  # noqa: E402
from validation._common import md_table  # noqa: E402

ORIGINAL = kt.FourierModulus.expressions


def build(n: int, method: str, compact: bool, kind: str) -> tuple[Any, float]:
    """A fresh integrator of ``kind`` for n harmonics and its compile time (CPU s of this
    process: on a machine shared by many sessions wall time measures the others' load)."""
    kt.FourierModulus.expressions = partialmethod(ORIGINAL, method=method)  # type: ignore
    try:
        sys_ = system(("fourier", n), 0, kind)  # type: ignore[arg-type]
        plain = sys_.sys if isinstance(sys_, hy.var_ode_sys) else sys_
        dim = len(plain)
        state = [2.0, 0.0] + ([1.0, 0.0, 0.0, 1.0] if kind == "var" else [])
        t0 = time.process_time()
        ta = hy.taylor_adaptive(sys_, state + [0.0] * (dim - len(state)),
                                pars=[1.0] * (4 + 1 + 2 * n), compact_mode=compact)
        ta.step()  # a first step, in case any code is generated lazily
        return ta, time.process_time() - t0
    finally:
        kt.FourierModulus.expressions = ORIGINAL  # type: ignore[method-assign]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="12 harmonics only, write nothing")
    args = ap.parse_args(argv)
    # cold compilations: heyoka's on-disk cache (shared by every process of this user) would
    # otherwise serve a system compiled by an earlier run in ~0.1 s; it is switched off for
    # this process only, not cleared
    hy.llvm_state.set_diskcache_enabled(False)
    cos_rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    w = cos_rod.omega
    s_end = 5 * cos_rod.period
    ns = (12,) if args.quick else (12, 40, 100)
    configs = [(m, c) for m in ("direct", "chebyshev") for c in (False, True)]
    rows: list[list[Any]] = []
    runs: dict[Any, Any] = {}
    spec = compiled.spec_for(cos_rod, "map", resolve_fp(float), None)
    ta_cos = compiled._build(spec)
    cos_pars = compiled.pack_pars(cos_rod, w)

    def run(ta: Any, pars: list[float], state: list[float]) -> Any:
        def go() -> int:
            ta.time = 0.0
            ta.state[:] = state + [0.0] * (len(ta.state) - len(state))
            ta.pars[:] = pars
            return int(ta.propagate_until(s_end)[3])
        return go

    runs["cosine"] = run(ta_cos, cos_pars, [2.0, 0.0])
    steps_cos = runs["cosine"]()
    compile_s: dict[Any, float] = {}
    for n in ns:
        m = kt.FourierModulus(omega=w, cos_coeffs=(0.1,) + (0.0,) * (n - 1))
        pars = compiled.pack_pars(kt.Rod(cos_rod.params, m), w)
        for method, compact in configs:
            if not compact and n > 40:
                continue  # minutes of compilation (the issue: 183 s at 85 harmonics)
            for kind in ("map", "var"):
                if not compact and kind == "var" and n > 12:
                    continue
                ta, t = build(n, method, compact, kind)
                compile_s[(n, method, compact, kind)] = t
                state = [2.0, 0.0] + ([1.0, 0.0, 0.0, 1.0] if kind == "var" else [])
                runs[(n, method, compact, kind)] = run(ta, pars, state)
                print(f"n={n} {method} compact={compact} {kind}: compile {t:.2f} s", flush=True)
    times = interleaved(runs, 5, cpu=True)
    base = med(times["cosine"])
    steps = {k: f() for k, f in runs.items()}
    for key, t in compile_s.items():
        n, method, compact, kind = key
        chosen = method == "chebyshev" and compact == (n > compiled.COMPACT_HARMONICS)
        label = ("today" if method == "direct" and not compact else
                 "package" if chosen else "")
        rows.append([n, kind, method, "compact" if compact else "full", label, f"{t:.2f}",
                     f"{med(times[key]) * 1e3:.3f}", steps[key],
                     f"{med(times[key]) / steps[key] * 1e6:.2f}",
                     f"{med(times[key]) / base:.1f}" if kind == "map" else ""])
    top = max(ns)
    pk = [k for k in compile_s if k[0] == top and k[1] == "chebyshev"
          and k[2] == (top > compiled.COMPACT_HARMONICS)]
    worst_compile = max(compile_s[k] for k in pk)
    ratio = med(times[next(k for k in pk if k[3] == "map")]) / base
    targets = (f"Targets of issue 23 at {top} harmonics: compile under 5 s:"
               f" {worst_compile:.2f} CPU s for the slower of the two systems,"
               f" {'met' if worst_compile < 5 else 'NOT met'}; a step within 3x of the cosine"
               f" profile on the same orbit: {ratio:.1f}x, {'met' if ratio <= 3 else 'NOT met'}"
               " (every harmonic adds its own Taylor recurrences to each step, so the cost"
               " of a step grows with the harmonics in either representation).")
    table = md_table(["harmonics", "system", "E(s) built by", "mode", "", "compile (s)",
                      "5 periods (ms)", "steps", "per step (us)", "x cosine"], rows)
    body = f"""Script: `benchmarks/many_harmonics.py` (one run; load averages {load()}).
The cosine profile `CosineModulus(alpha=0.1, omega=0.6 omega0)`, "map" system: 5 periods in
{base * 1e3:.3f} ms, {steps_cos} steps, {base / steps_cos * 1e6:.2f} us per step. Each Fourier
row integrates the same E(s) (harmonics beyond the first are 0), hence the same steps.
"x cosine" is the 5-period time over the cosine's (map system). Compile times are one
measurement each of this process's CPU time (the machine is a shared 2-core one, load
above: wall times there measure the other sessions); step times are medians of 5
interleaved rounds of CPU time.

{table}

Cold compilations (heyoka's on-disk cache off); with the cache on, a system compiled once
by any earlier process loads in about 0.1 s.
"today": one cos/sin pair per harmonic in full mode (the code before issue 23). Full mode
is not compiled at 100 harmonics (a first run took 339 wall s, on a loaded machine, for the
Chebyshev "map" system
there; the issue measured 183 s at 85 for today's), nor for the "var" system above 12.
"package": what kirchtaylor now compiles (Chebyshev recurrence; compact mode above
{compiled.COMPACT_HARMONICS} harmonics).

{targets}
"""
    print(body)
    if not args.quick:
        write_section("Many harmonics", body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
