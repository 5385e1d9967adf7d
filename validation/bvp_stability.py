"""Finite rods (issue 24): the conjugate-point count of every point of four branches of
equilibria against an independent count.

The package counts conjugate points from the Jacobi-field matrix ``J(s)`` that heyoka's
variational equations give, composed over the shooting segments (`kirchtaylor.finite
.stability`: the minima of ``q = s_min / s_max`` on a grid, refined, and the sign changes of
``det J`` between grid points). The independent count here shares none of that code:

* ``J(s)`` by central differences of the *nonlinear* Kirchhoff flow (scipy's DOP853 at
  rtol 1e-13, on the director-frame equations written out again below) in the start moment
  and the force, the frame's part as ``0.5 sum_i d_i x d_i'``;
* sampled on 1500 points of ``[0.02 L, L)`` and geometrically towards ``s = L``; every sign
  change of ``det J`` between consecutive samples whose ``q`` is above the differences'
  noise (1e-5) is one conjugate point; a local minimum of ``q`` with no sign change (an
  isotropic straight rod's double point, where ``det J`` touches zero) is refined by
  golden-section search and counts as many points as ``J`` has singular values below 1e-5
  of the largest there.

Branches: the twisted clamped rod with slack of `bvp_snap` (``end_twist``, 0 to 3 turns), the
same rod with its end frame turned about e2 (``end_angle``, the case the grid scan missed:
conjugate points at s = 0.93-0.97 in a V narrower than its grid), and the straight and
buckled branches of the tweezers of `bvp_tweezers`.

Checks: the two counts agree at every point; the conjugate points agree in position to the
independent grid's spacing; every change of the count along a branch lies at a located fold
or bifurcation of it, or at the symmetric start of the end-angle branch (the clamped
elastica with its end on the axis, where the circle of rotated solutions is broken).
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

import kirchtaylor as kt

from ._common import Report, figure, fmt
from .bvp import elastica

NAME = "bvp_stability"
S_START = 0.02  # the independent grid starts at 0.02 L (q -> 0 as s -> 0)
NOISE = 1e-5  # q below this: the differences' noise may flip the sign of det J


def _rhs(s: float, y: np.ndarray, n: np.ndarray, inv_c: float) -> np.ndarray:
    """The Kirchhoff equations (B = 1, C = 1 / inv_c) for k copies: y is (k * 15,), per
    copy r, d1, d2, d3, m; n is (k, 3)."""
    y = y.reshape(-1, 15)
    d1, d2, d3, m = y[:, 3:6], y[:, 6:9], y[:, 9:12], y[:, 12:15]
    md3 = np.einsum("ij,ij->i", m, d3)[:, None]
    u = m + (inv_c - 1.0) * md3 * d3
    return np.hstack([d3, np.cross(u, d1), np.cross(u, d2), np.cross(u, d3),
                      np.cross(n, d3)]).ravel()


def fd_jacobi(eq: kt.Equilibrium, grid: np.ndarray) -> np.ndarray:
    """``J(s)`` on ``grid``, shape (len(grid), rows, cols): the constrained end components
    (position and frame for a clamped rod, the frame for the tweezers) against the free
    start data (moment, and the force unless it is given), by central differences."""
    tweezers = isinstance(eq.ends, kt.Tweezers)
    m0, n = eq.moment[0].astype(float), eq.force.astype(float)
    em, en = 1e-6 * max(1.0, float(np.abs(m0).max())), 1e-6 * max(1.0, float(np.abs(n).max()))
    starts: list[tuple[np.ndarray, np.ndarray]] = [(m0, n)]
    for j in range(3 if tweezers else 6):
        for sg in (1.0, -1.0):
            mm, nn = m0.copy(), n.copy()
            if j < 3:
                mm[j] += sg * em
            else:
                nn[j - 3] += sg * en
            starts.append((mm, nn))
    frame0 = np.concatenate([np.zeros(3), np.eye(3).ravel()])
    y0 = np.concatenate([np.concatenate([frame0, m]) for m, _ in starts])
    ns = np.array([nn for _, nn in starts])
    sol = solve_ivp(_rhs, (0.0, float(grid[-1])), y0, method="DOP853", t_eval=grid, rtol=1e-13,
                    atol=1e-14, args=(ns, 1.0 / eq.rod.params.gamma0))
    if not sol.success:
        raise RuntimeError(sol.message)
    y = sol.y.T.reshape(grid.size, len(starts), 15)
    base = y[:, 0]

    def part(c: np.ndarray) -> np.ndarray:
        dth = 0.5 * sum(np.cross(base[:, 3 + 3 * i:6 + 3 * i], c[:, 3 + 3 * i:6 + 3 * i])
                        for i in range(3))
        return dth if tweezers else np.hstack([c[:, 0:3], dth])

    cols = []
    for j in range(len(starts) // 2):
        eps = em if j < 3 else en
        cols.append((part(y[:, 1 + 2 * j]) - part(y[:, 2 + 2 * j])) / (2 * eps))
    return np.stack(cols, axis=2)


def _q(jm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    sv = np.linalg.svd(jm, compute_uv=False)
    return sv[..., -1] / sv[..., 0], sv


def independent_count(eq: kt.Equilibrium, n_grid: int = 1500) -> tuple[list[float], float]:
    """The conjugate points in ``(0.02 L, L)`` from the differenced flow: ``(points, the
    grid's spacing)``."""
    length = eq.length
    grid = np.unique(np.concatenate([np.linspace(S_START * length, length, n_grid + 1),
                                     length * (1 - 2.0 ** -np.arange(8, 24))]))
    grid = grid[grid < length * (1 - 1e-12)]
    jm = fd_jacobi(eq, grid)
    dets = np.linalg.det(jm)
    q, _ = _q(jm)
    points: list[float] = []
    sign_at = np.zeros(grid.size, dtype=bool)
    # sign changes between consecutive samples whose q is above the noise (a sample next to
    # a zero, where q is below it, is stepped over)
    good = np.nonzero(q > NOISE)[0]
    for i0, i1 in zip(good[:-1], good[1:], strict=True):
        if np.sign(dets[i1]) != np.sign(dets[i0]):
            a, b = grid[i0], grid[i1]
            points.append(float(a - dets[i0] * (b - a) / (dets[i1] - dets[i0])))
            sign_at[i0:i1 + 1] = True
    for i in range(3, grid.size - 3):
        # a V-shaped minimum (a zero of q between samples), not a wide shallow trough
        if not (q[i] <= q[i - 1] and q[i] <= q[i + 1] and q[i] < 0.05
                and q[i] < 0.3 * min(q[i - 3], q[i + 3])):
            continue
        if sign_at[max(i - 2, 0):i + 3].any():
            continue
        s_min, q_min, sv = _golden(eq, float(grid[i - 1]), float(grid[i + 1]))
        if q_min < NOISE:
            points += [s_min] * max(1, int((sv / sv[0] < NOISE).sum()))
    return sorted(points), float(length * (1 - S_START) / n_grid)


def _golden(eq: kt.Equilibrium, a: float, b: float) -> tuple[float, float, np.ndarray]:
    g = (math.sqrt(5) - 1) / 2

    def f(s: float) -> tuple[float, np.ndarray]:
        q, sv = _q(fd_jacobi(eq, np.array([s]))[0])
        return float(q), sv

    c, d = b - g * (b - a), a + g * (b - a)
    (fc, sc), (fd, sd) = f(c), f(d)
    for _ in range(30):
        if fc < fd:
            b, d, fd, sd = d, c, fc, sc
            c = b - g * (b - a)
            fc, sc = f(c)
        else:
            a, c, fc, sc = c, d, fd, sd
            d = a + g * (b - a)
            fd, sd = f(d)
    return (c, fc, sc) if fc < fd else (d, fd, sd)


def _branches(quick: bool) -> list[tuple[str, str, Any, str]]:
    """(name, parameter, branch, what) of the branches compared."""
    k_mod, length = 0.7, 1.0
    ref = elastica(k_mod, length, np.array([0.0]))
    start = kt.bvp(kt.Rod(), length, kt.Clamped(position=(0.0, 0.0, ref["distance"])),
                   guess=((0.0, 0.0, -0.97 * ref["force"]), (0.0, 0.97 * ref["m0"], 0.0)),
                   n_samples=41, stability=False)
    out = []
    snap = kt.bvp_continuation(start, "end_twist", [0.0, 1.0 if quick else 3.0],
                               max_points=6 if quick else 400, n_samples=41,
                               stability=False)
    out.append(("snap", "end_twist (turns)", snap, "clamped elastica k = 0.7, L = 1, end"
                " frame turned about the line of the ends"))
    angle = kt.bvp_continuation(start, "end_angle", [0.0, 0.8 if quick else 6.5],
                                max_points=6 if quick else 200, n_samples=41,
                                stability=False)
    out.append(("end angle", "end_angle (rad)", angle, "the same rod, end frame turned about"
                " e2 (stays planar)"))
    if quick:
        return out
    rod = kt.Rod(kt.RodParameters(gamma0=1.0))
    eq0 = kt.bvp(rod, 4.0, kt.Tweezers(force=1.0, turns=0.0), n_samples=41)
    straight = kt.bvp_continuation(eq0, "turns", [0.0, 2.0], stability=True, n_samples=41)
    out.append(("tweezers straight", "turns", straight, "tweezers L = 4, T = 1, B = C = 1,"
                " straight rod"))
    if straight.bifurcations:
        bs = kt.switch_branch(straight.bifurcations[0], parameter_offset=-1e-3)
        buckled = kt.bvp_continuation(bs, "turns", [2.0, 0.0], stability=False,
                                      max_points=300, n_samples=41)
        out.append(("tweezers buckled", "turns", buckled, "its buckled loop"))
    return out


def main(quick: bool = False) -> int:
    rep = Report(NAME, "Finite rods: conjugate points of every branch point against an"
                 " independent count",
                 "The conjugate points `kt.bvp` reports (variational equations, grid scan)"
                 " against those of the Jacobi-field matrix from central differences of the"
                 " nonlinear flow (scipy DOP853, the equations written out again), sampled"
                 " densely, on four branches of equilibria.", quick)
    t0 = time.perf_counter()
    branches = _branches(quick)
    t_branches = time.perf_counter() - t0
    rows, detail_rows = [], []
    plots: dict[str, tuple[list[float], list[float], list[float], list[float]]] = {}
    all_agree = True
    t_lib = t_ind = 0.0
    for name, param, br, what in branches:
        disagree, worst, n_conj = [], 0.0, 0
        px_l, py_l, px_i, py_i = [], [], [], []
        counts = []
        for i, e in enumerate(br.equilibria):
            ta = time.perf_counter()
            st = e.with_stability()
            tb = time.perf_counter()
            ind, spacing = independent_count(e, 300 if quick else 1500)
            t_lib += tb - ta
            t_ind += time.perf_counter() - tb
            lib = [p for p in st.conjugate_points if p > S_START * e.length]
            counts.append(len(st.conjugate_points))
            n_conj += len(lib)
            px_l += [float(br.values[i])] * len(lib)
            py_l += [p / e.length for p in lib]
            px_i += [float(br.values[i])] * len(ind)
            py_i += [p / e.length for p in ind]
            if len(lib) != len(ind) or len(lib) != len(st.conjugate_points):
                disagree.append(i)
                detail_rows.append([name, i, float(br.values[i]), len(st.conjugate_points),
                                    ", ".join(f"{p:.5f}" for p in st.conjugate_points),
                                    len(ind), ", ".join(f"{p:.5f}" for p in ind)])
            else:
                worst = max([worst, *(abs(a - b) / spacing for a, b in zip(
                    lib, ind, strict=True))])
        plots[name] = (px_l, py_l, px_i, py_i)
        changes = [j for j in range(len(counts) - 1) if counts[j] != counts[j + 1]]
        located = sorted({sp.index for sp in (*br.folds, *br.bifurcations)})
        stray = [j for j in changes if j not in located and not (name == "end angle"
                                                                 and j == 0)]
        all_agree &= not disagree
        rows.append([name, what, param, len(br.values), br.status, n_conj, len(disagree),
                     worst, str(changes), str(located)])
        rep.check(f"{name}: the counts agree at every point", not disagree,
                  f"{len(br.values)} points, {n_conj} conjugate points; disagreeing at"
                  f" {disagree}")
        rep.check(f"{name}: the positions agree to the independent grid's spacing",
                  worst <= 1.0, f"largest difference {worst:.3g} spacings"
                  f" ({fmt(spacing)} of s)")
        rep.check(f"{name}: the count changes only at located folds and bifurcations",
                  not stray, f"changes between points {changes}; located points after"
                  f" {located}" + ("; 0: the symmetric start" if name == "end angle" else ""))
    rep.table(["branch", "rod", "parameter", "points", "status", "conjugate points (all"
               " points)", "points disagreeing", "largest |s_pkg - s_indep| (grid"
               " spacings)", "count changes after point", "folds / bifurcations after"
               " point"], rows,
              "Per branch: the package's count (`Equilibrium.with_stability`) against the"
              " independent one at every point. Positions are compared where the counts"
              " agree, in spacings of the independent grid (1500 samples of [0.02 L, L)).")
    if detail_rows:
        rep.table(["branch", "point", "parameter", "package", "at s", "independent", "at s"],
                  detail_rows, "The points where the counts disagree.")
    rep.table(["computation", "time (s)"],
              [["the branches (no stability)", t_branches],
               ["package stability, all points", t_lib],
               ["independent count, all points", t_ind]],
              "Wall times on the shared machine, one run.")
    rep.para("Measured before the fixes (commit be633a0 and the one before it; numbers"
             " quoted, not recomputed here): on the first 57 points of the end-angle branch"
             " the scan found the conjugate point at 43 and missed it at 13, the points"
             " between 0.28 and 0.78 rad but for three (the zero of q fell between its grid"
             " points, on a slope of q down to s = L); on the snap branch (134 points) it"
             " missed none. Michell's ring above its critical twist (validation/bvp.py) had"
             " a simple point counted twice.")
    fig = figure(figsize=(12, 4.2))
    for k, name in enumerate(("snap", "end angle")):
        if name not in plots:
            continue
        ax = fig.add_subplot(1, 2, k + 1)
        px_l, py_l, px_i, py_i = plots[name]
        ax.plot(px_i, py_i, "x", color="tab:orange", ms=6, label="independent (differenced"
                " flow)")
        ax.plot(px_l, py_l, ".", color="tab:blue", ms=4, label="kirchtaylor")
        br = next(b for n, _, b, _ in branches if n == name)
        for sp in (*br.folds, *br.bifurcations):
            ax.axvline(sp.value, color="k", lw=0.6, ls="--")
        ax.set_ylim(0, 1.02)
        ax.set_xlabel(next(p for n, p, _, _ in branches if n == name))
        ax.set_ylabel("conjugate point s* / L")
        ax.set_title(f"{name} branch (dashed: folds)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
