"""Finite rods (issue 24, item 5): the paper's rod held at its ends, against the island-centre
orbit of its strobe map.

The rod: the paper's constants with the cosine profile at ``omega = 0.6 omega0`` and
``alpha = 0.1``. Its strobe map has an elliptic fixed point (the island centre, located by
`kt.find_fixed_points`); the orbit through it, cut after N modulation periods (N = 5, 10, 20),
is an equilibrium of the finite rod whose ends are clamped where that piece ends (its end
position and frame, in its start frame). Here:

* the piece itself as the BVP's solution: the residual of its own start data (no Newton
  step) and its stability (conjugate points of the Jacobi equation);
* solves of the same BVP from guesses other than the piece: the homogeneous helix through
  ``theta0``, no guess at all (constant curvature, no force), an orbit on a torus inside the
  island (regular), orbits of the chaotic layer (MEGNO near 2 over 500 periods): which
  equilibrium each ends at, its distance from the piece (``max |theta - theta_c|``, the tilt of
  the tangent from the solution's own force axis against the piece's, the shape, the force),
  its residual and stability;
* the ends moved away from the piece's by continuation (`kt.bvp_continuation`): the end
  frame turned about e2 (``end_angle``) and the end moved along its direction
  (``distance``), each way: how far the solution drifts from the island-centre piece, the
  folds located on the way, the stability of sampled points.

No closed form exists for these rods: the checks are self-consistency (the piece solves its
BVP to round-off; Newton from other guesses converges to a solution of the same ends with a
small residual; the sampled stability and the located folds agree) and the statements of
the table are measurements.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure, fmt

NAME = "bvp_paper"


def tilt(eq: kt.Equilibrium) -> np.ndarray:
    """``theta(s)``: the angle of the tangent from the solution's own force axis (the strobe
    map's theta, read off a finite rod in any frame)."""
    f = np.asarray(eq.force, dtype=float)
    axis = f / np.linalg.norm(f)
    return np.arccos(np.clip(eq.frame[:, 2] @ axis, -1.0, 1.0))


def distance(eq: kt.Equilibrium, ref: kt.Equilibrium) -> dict[str, float]:
    """How far ``eq`` is from ``ref`` (same length, same samples)."""
    if not eq.ok or eq.s.shape != ref.s.shape:
        return {"theta": math.nan, "shape": math.nan, "force": math.nan}
    return {"theta": float(np.abs(tilt(eq) - tilt(ref)).max()),
            "shape": float(np.abs(eq.xyz - ref.xyz).max() / eq.length),
            "force": float(np.linalg.norm(eq.force - ref.force) / np.linalg.norm(ref.force))}


def piece(rod: kt.Rod, theta_c: float, n_periods: int, n_samples: int
          ) -> tuple[kt.Orbit, kt.Clamped, kt.Equilibrium]:
    """The island-centre orbit over ``n_periods``, the ends it reaches (in its start frame)
    and the piece as an equilibrium (its own start data, no Newton step)."""
    assert rod.period is not None
    length = n_periods * float(rod.period)
    o = kt.orbit(rod, (theta_c, 0.0), length, 11)
    f0 = o.frame[0]
    ends = kt.Clamped(position=f0 @ (o.xyz[-1] - o.xyz[0]), frame=o.frame[-1] @ f0.T)
    eq = kt.bvp(rod, length, ends, guess=o, max_iterations=0, n_samples=n_samples)
    return o, ends, eq


def plain_words(rows: list[list[Any]], index_by_n: list[tuple[int, int, float]],
                sampled: list[int]) -> str:
    """What the tables say, from their numbers."""
    solves = [r for r in rows if r[2] != "-"]
    to_piece = [r for r in solves if r[2] == "converged" and r[4] < 1e-8]
    other = [r for r in solves if r[2] == "converged" and not r[4] < 1e-8]
    failed = [r for r in solves if r[2] != "converged"]
    idx = ", ".join(f"{k} at N = {n}" for n, k, _ in index_by_n)
    stable_other = [r for r in other if r[7] == 0]
    least = min((r[7] for r in other if isinstance(r[7], int)), default=None)
    text = (f"In plain words. Of {len(solves)} solves from starts other than the piece,"
            f" {len(to_piece)} converged to the island-centre piece itself, {len(other)} to"
            f" another equilibrium of the same ends and {len(failed)} found none near their"
            " start. The piece is an equilibrium but not a minimum of the energy: its"
            f" Jacobi equation has conjugate points ({idx}), so it is a saddle with that many"
            " unstable directions, more for a longer rod. ")
    if other:
        text += (f"The other equilibria found have {least} conjugate point(s) at the least"
                 + (" (a stable one among them)." if stable_other else ", none is stable.")
                 + " ")
    text += ("An experimenter who clamps a molecule with these ends would not see the"
             " island-centre shape: any perturbation carries the rod off it, and what it"
             " settles into is a lower-energy equilibrium of the same ends"
             + (" such as the one found from no guess." if stable_other else
                ", which these local solves did not reach.")
             + " Moving the ends (the continuation table) deforms the solution smoothly away"
             " from the piece")
    if sampled:
        text += (f"; the sampled points have {min(sampled)} to {max(sampled)} conjugate"
                 " points" + (": none of them is stable, the island-centre family does not"
                              " become stable nearby" if min(sampled) > 0 else
                              ", some of them stable"))
    return text + "."


def main(quick: bool = False) -> int:
    rep = Report(NAME, "Finite rods: the paper's rod clamped at the ends of an island-centre"
                 " piece", "`kt.bvp` on the paper's rod (omega = 0.6 omega0, alpha = 0.1)"
                 " with the ends of N periods of the strobe map's island-centre orbit, from"
                 " other guesses, and `kt.bvp_continuation` as the ends move away.", quick)
    t_all = time.perf_counter()
    rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
    centre = min((c for c in kt.find_fixed_points(rod, theta_range=(1.2, 2.4))
                  if c.stability == "elliptic"), key=lambda c: abs(c.theta - rod.theta0))
    theta_c = float(centre.theta)
    assert rod.period is not None
    period = float(rod.period)
    # the other starts and what the strobe map says of them (MEGNO over 500 periods: ~0
    # on the centre, ~1 on a torus, growing like lambda s / 2 in the chaotic layer)
    starts = {"island torus": (theta_c + 0.1, 0.0), "chaotic layer a": (2.4, 0.0),
              "chaotic layer b": (1.6, 0.0)}
    megno = kt.indicators(rod, [[theta_c, 0.0], *starts.values()],
                          20 if quick else 500).megno
    rep.para(f"Island centre: theta_c = {theta_c:.10f}, p_theta = 0 ({centre.stability},"
             f" residue {centre.residue:.6g}); modulation period {period:.6g}. MEGNO over"
             f" {20 if quick else 500} periods: centre {megno[0]:.3g}, "
             + ", ".join(f"{k} (theta = {v[0]:g}) {m:.3g}" for (k, v), m
                         in zip(starts.items(), megno[1:], strict=True)) + ".")

    # the quick variant (CI): two periods, two starts, a four-point branch
    n_list = (2,) if quick else (5, 10, 20)
    rows: list[list[Any]] = []
    theta_plot: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    index_by_n: list[tuple[int, int, float]] = []
    shapes: list[tuple[str, kt.Equilibrium]] = []
    pieces: dict[int, tuple[kt.Clamped, kt.Equilibrium]] = {}
    for n_per in n_list:
        length = n_per * period
        n_samples = 40 * n_per + 1
        t0 = time.perf_counter()
        o, ends, exact = piece(rod, theta_c, n_per, n_samples)
        dt = time.perf_counter() - t0
        pieces[n_per] = (ends, exact)
        index_by_n.append((n_per, len(exact.conjugate_points), length))
        rep.check(f"N = {n_per}: the island-centre piece solves its own BVP",
                  exact.residual < 1e-11, f"residual {fmt(exact.residual)} (no Newton step),"
                  f" L = {length:.6g}, {exact.problem.n_segments} segments")
        rows.append([n_per, "island-centre piece (its own start data)", "-",
                     exact.residual, 0.0, 0.0, 0.0, len(exact.conjugate_points),
                     exact.energy, dt])
        if n_per == n_list[0]:
            theta_plot["island-centre piece"] = (exact.s / period, tilt(exact))
            shapes.append(("island-centre piece", exact))
        guesses: dict[str, Any] = {
            "homogeneous helix through theta0": kt.orbit(kt.Rod(rod.params),
                                                         (rod.theta0, 0.0), 1.0, 2)}
        if n_per <= 10:
            guesses["no guess (constant curvature, no force)"] = None
            for name, x0 in starts.items():
                # NOTE: the chaotic-layer starts end in line searches that cost minutes at
                # N = 10 on the shared machine: tried at N = 5 only
                if quick or (n_per > 5 and name.startswith("chaotic")):
                    continue
                guesses[f"orbit from the {name} (theta = {x0[0]:g})"] = kt.orbit(
                    rod, x0, 1.0, 2)
        for name, guess in guesses.items():
            t0 = time.perf_counter()
            eq = kt.bvp(rod, length, ends, guess=guess, n_samples=n_samples)
            dt = time.perf_counter() - t0
            d = distance(eq, exact)
            same = eq.ok and d["theta"] < 1e-8
            rows.append([n_per, name, eq.status, eq.residual, d["theta"], d["shape"],
                         d["force"], len(eq.conjugate_points) if eq.stable is not None
                         else "-", eq.energy if eq.ok else math.nan, dt])
            if eq.ok and not same and eq.stable is True and n_per == n_list[0]:
                # an independent look at a stable verdict: det J(s) of the Jacobi fields
                # keeps its sign along the rod (a simple conjugate point changes it)
                grid = np.linspace(0.0, length, (4 if quick else 12) * eq.problem.n_segments
                                   + 1)[1:]
                dets = np.array([np.linalg.det(eq.jacobi_matrix(float(x))) for x in grid])
                flips = int((np.sign(dets[1:]) != np.sign(dets[:-1])).sum())
                rep.check(f"N = {n_per}, {name}: stable, and det J(s) keeps its sign",
                          flips == 0, f"{flips} sign changes of det J on {grid.size} points;"
                          f" energy {eq.energy:.6g} against the piece's {exact.energy:.6g}")
            if eq.ok and n_per == n_list[0] and not same:
                theta_plot[name] = (eq.s / period, tilt(eq))
                if len(shapes) < 3:
                    shapes.append((name, eq))
            if eq.ok:
                rep.check(f"N = {n_per}, {name}: a solution of the same ends",
                          eq.residual < 1e-9, f"{eq.iterations} iterations, residual"
                          f" {fmt(eq.residual)}; {'the piece' if same else 'another'}"
                          f" equilibrium, {eq.stability_message}")
            else:
                rep.para(f"N = {n_per}, {name}: {eq.status} ({eq.message}).")
    rep.table(["N", "start of Newton's method", "status", "residual",
               "max |theta - theta_c| (rad)", "max |r - r_c| / L", "|n - n_c| / |n_c|",
               "conjugate points", "energy", "time (s)"], rows,
              "Every row solves the same clamped ends (those of the island-centre piece of N"
              " periods). residual: scaled end and node-continuity residual; theta: tilt of"
              " the tangent from the solution's own force axis; conjugate points in (0, L)"
              " (0: stable, k: an energy saddle with k unstable directions). Wall times on"
              " the shared machine, stability included.")
    rep.table(["N", "L", "conjugate points of the piece", "per period"],
              [[n, length, k, k / n] for n, k, length in index_by_n],
              "The island-centre piece's index (unstable directions) grows with its length.")

    # ---------------------------------------------------------------- moving the ends
    n_per = n_list[0]
    ends, exact = pieces[n_per]
    length = n_per * period
    d0 = float(np.linalg.norm(ends.position))
    moves = [("end_angle", (0.0, 0.1))]
    if not quick:
        moves += [("end_angle", (0.0, -0.1)), ("distance", (d0, 0.98 * d0))]
    branches = []
    cont_rows: list[list[Any]] = []
    t_cont = 0.0
    n_cont = 0
    sampled: list[int] = []
    for parameter, rng in moves:
        t0 = time.perf_counter()
        br = kt.bvp_continuation(exact, parameter, rng, stability=False,
                                 max_points=4 if quick else 20, n_samples=exact.s.size)
        t_cont += time.perf_counter() - t0
        n_cont += len(br.values)
        dth = np.array([distance(e, exact)["theta"] for e in br.equilibria])
        # stability of a sample of the points (the conjugate points cost more than the
        # continuation) and of the two points around each located fold
        picks = set(np.linspace(0, len(br.values) - 1, 2 if quick else 6).astype(int))
        for f in br.folds:
            picks |= {f.index, min(f.index + 1, len(br.values) - 1)}
        st = {int(i): br.equilibria[int(i)].with_stability() for i in sorted(picks)}
        sampled += [len(e.conjugate_points) for e in st.values() if e.stable is not None]
        for f in br.folds:
            a, b = st[f.index], st[min(f.index + 1, len(br.values) - 1)]
            ka, kb = len(a.conjugate_points), len(b.conjugate_points)
            rep.check(f"{parameter} {rng[1]:+.3g}: the conjugate points change by one across"
                      f" the fold at {f.value:.8g}", abs(ka - kb) == 1,
                      f"{ka} before, {kb} after")
        branches.append((parameter, rng, br, dth, st))
        cont_rows.append([parameter, f"{rng[0]:.4g} -> {rng[1]:.4g}", br.status,
                          len(br.values), float(br.values[-1]),
                          ", ".join(f"{f.value:.6g}" for f in br.folds) or "none",
                          float(dth.max()),
                          "; ".join(f"{br.values[i]:.4g}: {len(e.conjugate_points)}"
                                    for i, e in st.items())])
    rep.table(["parameter", "range", "status", "points", "reached", "folds at",
               "largest max |theta - theta_c|", "conjugate points at sampled points"],
              cont_rows, f"N = {n_per} (L = {length:.6g}); continuation from the"
              " island-centre piece. end_angle: the end frame turned about e2 (rad);"
              f" distance: the end moved along its direction (d0 = {d0:.6g}).")
    rep.para(f"Continuation: {n_cont} points in {t_cont:.1f} s of wall time (without"
             f" stability: {1000 * t_cont / max(n_cont, 1):.0f} ms a point).")
    rep.para(plain_words(rows, index_by_n, sampled))

    # ---------------------------------------------------------------- figure
    fig = figure(figsize=(13, 9))
    ax = fig.add_subplot(2, 2, 1)
    for name, (x, y) in theta_plot.items():
        ax.plot(x, y, lw=1.4 if name.startswith("island") else 1.0, label=name[:38])
    ax.axhline(theta_c, color="k", lw=0.5, ls=":")
    ax.set_xlabel("s / modulation period")
    ax.set_ylabel("theta(s) (rad, from the force axis)")
    ax.set_title(f"N = {n_list[0]}: the equilibria found for the piece's ends")
    ax.legend(fontsize=7)
    ax = fig.add_subplot(2, 2, 2)
    for parameter, _rng, br, dth, st in branches:
        x = br.values if parameter == "end_angle" else br.values / d0 - 1
        ax.semilogy(x, np.maximum(dth, 1e-16), "-", lw=1.2,
                    label=f"{parameter} ({'relative' if parameter == 'distance' else 'rad'})")
        for i, e in st.items():
            ax.semilogy([x[i]], [max(dth[i], 1e-16)], "o",
                        color="tab:green" if e.stable else "tab:red", ms=4)
        for f in br.folds:
            xf = f.value if parameter == "end_angle" else f.value / d0 - 1
            ax.axvline(xf, color="k", lw=0.6, ls="--")
    ax.set_xlabel("change of the end condition")
    ax.set_ylabel("max |theta - theta_c| (rad)")
    ax.set_title(f"N = {n_per}: moving the ends (dots: sampled stability; red unstable)")
    ax.legend(fontsize=7)
    ax = fig.add_subplot(2, 2, 3)
    for name, e in shapes:
        ax.plot(e.xyz[:, 0], e.xyz[:, 2], lw=1.0, label=name[:38])
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (start frame)")
    ax.set_ylabel("z (start frame)")
    ax.set_title(f"N = {n_list[0]}: shapes (x-z)")
    ax.legend(fontsize=7)
    ax = fig.add_subplot(2, 2, 4)
    ns = [n for n, _, _ in index_by_n]
    ax.plot(ns, [k for _, k, _ in index_by_n], "o-")
    ax.set_xlabel("N (modulation periods)")
    ax.set_ylabel("conjugate points of the island-centre piece")
    ax.set_title("the piece's index against its length")
    fig.tight_layout()
    rep.para(f"Whole script: {time.perf_counter() - t_all:.0f} s.")
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
