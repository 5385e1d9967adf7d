"""Finite rods (issue 24): `kt.bvp` against scipy's `solve_bvp` on the same clamped rod, and
the times of a single solve and of a 200-point continuation.

The rod: the first buckled mode of a clamped-clamped elastica (length 1, B = 1, k = 0.5),
whose force, start moment and shape are known in closed form (elliptic functions, mpmath at
30 digits). scipy solves the planar problem (``theta' = m``, ``m' = -F sin theta + F_x cos
theta``, ``x' = sin theta``, ``z' = cos theta``, unknown parameters ``F, F_x``; the same
end conditions), a collocation method on a mesh it refines until its relative residual is
below ``tol``; `kt.bvp` the three-dimensional director-frame equations by Taylor-integrated
shooting. Errors: the largest of the relative errors of F and m(0) and of the shape on 101
points (over L). Times: process CPU seconds (the machine is shared; one thread each),
median of 5 interleaved runs after a warm-up; the compilation of the Taylor integrator
(once per process) is not in them.

Run: ``python benchmarks/bvp_peer.py`` (rewrites the "Finite rods" section of RESULTS.md).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import kirchtaylor as kt  # noqa: E402
from benchmarks._bench import interleaved, load, med, write_section  # noqa: E402
from validation.bvp import elastica  # noqa: E402

K_MOD = 0.5


def closed_form(s: np.ndarray) -> dict[str, object]:
    """The clamped elastica of modulus K_MOD and length 1 (validation/bvp.py's closed form,
    mpmath at 30 digits)."""
    return elastica(K_MOD, 1.0, s)


def scipy_solve(tol: float, ref: dict[str, object]) -> tuple[float, float, float, int]:
    from scipy.integrate import solve_bvp

    f, m0, d = float(ref["force"]), float(ref["m0"]), float(ref["distance"])  # type: ignore

    def rhs(s: np.ndarray, y: np.ndarray, p: np.ndarray) -> np.ndarray:
        th, m = y[0], y[1]
        return np.vstack([m, -p[0] * np.sin(th) + p[1] * np.cos(th), np.sin(th), np.cos(th)])

    def bc(ya: np.ndarray, yb: np.ndarray, p: np.ndarray) -> np.ndarray:
        return np.array([ya[0], ya[2], ya[3], yb[0], yb[2], yb[3] - d])

    s = np.linspace(0.0, 1.0, 11)
    # the same start as kt.bvp's: 0.97 of the force and moment, the shape of a sine arch
    y0 = np.vstack([0.5 * np.sin(2 * np.pi * s), 0.97 * m0 * np.cos(2 * np.pi * s),
                    0.1 * (1 - np.cos(2 * np.pi * s)), d * s])
    sol = solve_bvp(rhs, bc, s, y0, p=np.array([0.97 * f, 0.0]), tol=tol, max_nodes=100000)
    return sol, sol.status, sol.x.size, sol.p  # type: ignore[return-value]


def scipy_error(sol: object, ref: dict[str, object], grid: np.ndarray) -> float:
    y = sol.sol(grid)  # type: ignore[attr-defined]
    xyz = ref["xyz"]
    e_shape = max(float(np.abs(y[2] - xyz[:, 0]).max()),  # type: ignore[index]
                  float(np.abs(y[3] - xyz[:, 2]).max()))  # type: ignore[index]
    e_f = abs(sol.p[0] - float(ref["force"])) / float(ref["force"])  # type: ignore
    e_m = abs(y[1][0] - float(ref["m0"])) / float(ref["m0"])  # type: ignore
    return max(e_shape, e_f, e_m)


def kt_solve(tol: float | None, ref: dict[str, object], stability: bool = False
             ) -> kt.Equilibrium:
    f, m0, d = float(ref["force"]), float(ref["m0"]), float(ref["distance"])  # type: ignore
    return kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.0, d)),
                  guess=((0.0, 0.0, -0.97 * f), (0.0, 0.97 * m0, 0.0)), tol=tol,
                  n_samples=101, stability=stability)


def kt_error(eq: kt.Equilibrium, ref: dict[str, object]) -> float:
    xyz = ref["xyz"]
    e_shape = float(np.abs(eq.xyz - xyz).max())  # type: ignore[operator]
    e_f = abs(-eq.force[2] - float(ref["force"])) / float(ref["force"])  # type: ignore
    e_m = abs(eq.moment[0, 1] - float(ref["m0"])) / float(ref["m0"])  # type: ignore
    return max(e_shape, e_f, e_m)


def main() -> int:
    t_start = time.perf_counter()
    grid = np.linspace(0.0, 1.0, 101)
    ref = closed_form(grid)
    t0 = time.perf_counter()
    kt_solve(None, ref)  # compiles the integrator
    t_compile = time.perf_counter() - t0

    rows = []
    fns = {}
    for tol in (1e-3, 1e-5, 1e-7, 1e-9):
        fns[("scipy solve_bvp", tol)] = (lambda tol=tol: scipy_solve(tol, ref))
    for tol in (1e-8, 1e-12, None):
        fns[("kt.bvp", tol)] = (lambda tol=tol: kt_solve(tol, ref))
    fns[("kt.bvp + stability", None)] = lambda: kt_solve(None, ref, True)
    times = interleaved(fns, 5, cpu=True)
    for (name, tol), fn in fns.items():
        out = fn()
        if name.startswith("scipy"):
            sol, status, nodes, _ = out
            err = scipy_error(sol, ref, grid)
            note = f"status {status}, {nodes} mesh nodes"
        else:
            err = kt_error(out, ref)
            note = f"{out.status}, {out.iterations} Newton iterations"
            if "stability" in name:
                note += f"; {out.stability_message}"
        ts = times[(name, tol)]
        rows.append((name, "default (eps)" if tol is None else f"{tol:g}", err, med(ts),
                     min(ts), max(ts), note))

    # a 200-point continuation: the tweezers' straight rod in the turns, with stability
    rod = kt.Rod()
    eq0 = kt.bvp(rod, 4.0, kt.Tweezers(force=1.0))
    t0c = time.process_time()
    w0 = time.perf_counter()
    # NOTE: max_step = 0.06: the straight branch's arclength is 6.36 per turn (the tangent's
    # turns component 0.157 at the start), so 200 points cover about 2 turns
    br = kt.bvp_continuation(eq0, "turns", [0.0, 2.0], max_points=200, n_samples=41,
                             max_step=0.06)
    cpu_c, wall_c = time.process_time() - t0c, time.perf_counter() - w0
    t0c = time.process_time()
    br_ns = kt.bvp_continuation(eq0, "turns", [0.0, 2.0], max_points=200, n_samples=41,
                                stability=False, max_step=0.06)
    cpu_ns = time.process_time() - t0c

    lines = [
        "Produced by `python benchmarks/bvp_peer.py`"
        f" ({time.perf_counter() - t_start:.0f} s; load average at the end {load()}).",
        "",
        "## Against scipy solve_bvp on the same clamped rod",
        "",
        "The first buckled mode of a clamped-clamped elastica (L = 1, B = 1, k = 0.5) against"
        " its elliptic-function closed form: error = the largest of the relative errors of"
        " the force and of m(0) and of the shape on 101 points. scipy: the planar equations,"
        " collocation to a relative residual `tol`; kt.bvp: the 3-D director-frame equations,"
        " shooting with heyoka's Taylor method at tolerance `tol`. Process CPU seconds,"
        f" median (min-max) of 5 interleaved runs; compiling the integrator once: {t_compile:.1f}"
        " s of wall time (not in the times).",
        "",
        "| solver | tol | error | CPU s (median) | min | max | note |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, tol, err, m, lo, hi, note in rows:
        lines.append(f"| {name} | {tol} | {err:.2e} | {m:.4f} | {lo:.4f} | {hi:.4f} | {note} |")
    lines += [
        "",
        "## A 200-point continuation",
        "",
        "The tweezers' straight rod (L = 4, T = 1, B = C = 1) followed in the turns with"
        " `kt.bvp_continuation(..., max_points=200)`: the points, the stability of each (the"
        " conjugate points), the bifurcation located on the way.",
        "",
        "| run | points | CPU s | wall s | CPU ms per point |",
        "| --- | --- | --- | --- | --- |",
        f"| with stability | {len(br.values)} | {cpu_c:.1f} | {wall_c:.1f} |"
        f" {1000 * cpu_c / len(br.values):.0f} |",
        f"| without stability | {len(br_ns.values)} | {cpu_ns:.1f} | - |"
        f" {1000 * cpu_ns / len(br_ns.values):.0f} |",
        "",
        f"Status {br.status}; turns reached {br.values[-1]:.4g}; bifurcations at"
        f" {[round(b.value, 10) for b in br.bifurcations]}.",
    ]
    write_section("Finite rods (issue 24)", "\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
