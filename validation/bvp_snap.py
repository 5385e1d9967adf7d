"""Finite rods (issue 24): a snap-through fold. A clamped-clamped rod with slack (the first
buckled mode of the planar elastica, closed form in elliptic functions) twisted at one end
about the line joining its ends, by `kt.bvp_continuation` in ``end_twist``.

Checks:

* the start is the elliptic-function elastica (force and start moment to 1e-12);
* every located fold is a turning point of the twist: the points either side of it lie on
  the same side of its value, its test function (the tangent's twist component) is below
  1e-6, and the Jacobi-field matrix at ``s = L`` is singular there (its smallest singular
  value, the symmetry's neutral direction left out, below 1e-5 of the largest while the
  neighbouring points' stay well above);
* the stability changes exactly at the folds: the number of conjugate points differs by one
  between the two points that bracket a fold, and nowhere else along the branch;
* every change of the number of conjugate points lies at a located fold or bifurcation, and
  every reported bifurcation either changes that number or is shown genuine (a branch
  switched onto there converges to a rod distinct from the branch's);
* no branch point where the old detector saw one: at 0.421, 0.761 and 1.239 turns (the
  bifurcations it reported, none converged) the Jacobian at fixed twist has one null
  direction only (the rotation about the line of the ends) and its next singular value is
  well above zero, while the start's unfolding vector there lies in its range (its overlap
  with the left null vector is ~0): the determinant it bordered changed sign for that;
* the end torque is the derivative of the elastic energy with respect to the end rotation
  (virtual work, ``dE / d(2 pi turns) = m(L) . e3``), by central differences of the energy
  of rods re-solved at +-1e-4 turns from points of the branch: an independent check of the
  torque and the energy quadrature.

The figure (torque and energy against the twist, and shapes on either side of the first
fold) is copied to docs/images/snap.png.
"""

from __future__ import annotations

import math
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure, fmt
from .bvp import elastica

NAME = "bvp_snap"
DOCS_IMAGE = Path(__file__).resolve().parents[1] / "docs" / "images" / "snap.png"


def _rz(angle: float) -> np.ndarray:
    """The frame (rows d1, d2, d3) of the identity turned by ``angle`` about e3."""
    c, sn = math.cos(angle), math.sin(angle)
    return np.array([[c, sn, 0.0], [-sn, c, 0.0], [0.0, 0.0, 1.0]])


def main(quick: bool = False) -> int:
    rep = Report(NAME, "Finite rods: a snap-through fold of a twisted clamped rod with slack",
                 "`kt.bvp_continuation` in the end rotation of a clamped-clamped buckled"
                 " rod: its located folds, the stability change at each (conjugate points),"
                 " and the end torque against the derivative of the energy.", quick)
    k_mod, length = 0.7, 1.0
    ref = elastica(k_mod, length, np.array([0.0]))
    t0 = time.perf_counter()
    start = kt.bvp(kt.Rod(), length, kt.Clamped(position=(0.0, 0.0, ref["distance"])),
                   guess=((0.0, 0.0, -0.97 * ref["force"]), (0.0, 0.97 * ref["m0"], 0.0)),
                   n_samples=101)
    t_solve = time.perf_counter() - t0
    err = max(abs(-start.force[2] - ref["force"]) / ref["force"],
              abs(start.moment[0, 1] - ref["m0"]) / ref["m0"])
    rep.check("the start is the elliptic-function elastica", start.ok and err < 1e-12,
              f"{fmt(err)}; {start.stability_message}")
    t0 = time.perf_counter()
    # the quick variant (CI): 60 points without their stability (computed at the points
    # that bracket a fold only), 3 virtual-work points
    br = kt.bvp_continuation(start, "end_twist", [0.0, 3.0], max_points=60 if quick else 200,
                             n_samples=41 if quick else 101, stability=not quick)
    t_branch = time.perf_counter() - t0
    rep.check("branch followed", br.ok or br.status == "max-points",
              f"{br.status}: {br.message}; {len(br.values)} points")
    def nc(j: int) -> int:
        return len(br.equilibria[j].with_stability().conjugate_points)

    changes = br.stability_changes()
    rep.check("at least one fold located", len(br.folds) >= 1,
              f"{len(br.folds)} folds at {[round(f.value, 10) for f in br.folds]}")
    rows: list[list[Any]] = []
    fold_idx = set()
    for f in br.folds:
        i = f.index
        fold_idx.add(i)
        before, after = br.values[i], br.values[i + 1]
        turning = (before - f.value) * (after - f.value) > 0 or min(
            abs(before - f.value), abs(after - f.value)) < 1e-9
        e_fold = f.equilibrium.with_stability() if f.equilibrium is not None else None
        q_fold = e_fold.q_end if e_fold is not None else math.nan
        q_near = min(br.equilibria[i].with_stability().q_end,
                     br.equilibria[i + 1].with_stability().q_end)
        rows.append([f.value, f.end_torque, f.test_value, q_fold, q_near, nc(i), nc(i + 1),
                     f.converged])
        rep.check(f"fold at {f.value:.10f} turns: a turning point of the twist", turning
                  and f.converged and abs(f.test_value) < 1e-6,
                  f"neighbours at {before:.8f}, {after:.8f}; tangent's twist component"
                  f" {fmt(f.test_value)}")
        rep.check(f"fold at {f.value:.10f} turns: J(L) singular there", q_fold < 1e-5
                  and q_near > 100 * q_fold, f"q(L) = {fmt(q_fold)} at the fold,"
                  f" {fmt(q_near)} at the nearer neighbour")
        rep.check(f"fold at {f.value:.10f} turns: one conjugate point crosses s = L",
                  abs(nc(i) - nc(i + 1)) == 1, f"{nc(i)} before, {nc(i + 1)} after")
    if not quick:
        stray = [j for j in changes if j not in fold_idx]
        rep.check("the stability changes only at folds", not stray,
                  f"changes at indices {changes}, folds at {sorted(fold_idx)}")
        counts = [nc(j) for j in range(len(br.values))]
        index_changes = [j for j in range(len(counts) - 1) if counts[j] != counts[j + 1]]
        located = {sp.index for sp in (*br.folds, *br.bifurcations)}
        rep.check("every change of the number of conjugate points is at a located fold or"
                  " bifurcation", all(j in located for j in index_changes),
                  f"changes after points {index_changes}; folds and bifurcations after"
                  f" {sorted(located)}")
        shown = []
        for b in br.bifurcations:
            if nc(b.index) != nc(b.index + 1):
                shown.append(True)
                continue
            try:
                other = kt.switch_branch(b, parameter_offset=0.0)
            except ValueError:
                shown.append(False)
                continue
            e_b = b.equilibrium
            distinct = (other.ok and e_b is not None and float(np.abs(
                other.moment[0] - e_b.moment[0]).max()) > 1e-6 * float(np.abs(
                    e_b.moment[0]).max()))
            shown.append(bool(distinct))
        rep.check("every reported bifurcation changes the count or is shown genuine",
                  all(shown), f"{len(br.bifurcations)} bifurcation(s) reported"
                  + (f" at {[round(b.value, 6) for b in br.bifurcations]}: {shown}"
                     if br.bifurcations else ""))
    # the twists where the detector with the unfolding vector fixed at the start reported
    # bifurcations (results of commit 4ac6a79): re-solved there, the Jacobian at fixed
    # twist and the start's unfolding vector
    # (0.421 on the first, stable, part of the branch; 0.761 and 1.239 on the unstable part
    # between the folds, the one of higher energy at those twists)
    old_bif = ((0.42092855933897716, "stable"), (0.7611952426133068, "unstable"),
               (1.2388033019585147, "unstable"))
    # NOTE: the Jacobi-field matrix at s = L is, for this rod of one segment of unit length,
    # the shooting Jacobian at fixed twist (the frame mismatch's derivative is the identity
    # at a solution): its left null vector at the start is the start's unfolding vector
    w0 = np.linalg.svd(start.jacobi_matrix())[0][:, -1]
    diag_rows = []
    for lam, part in old_bif:
        near_pts = [j for j in range(len(br.values)) if abs(br.values[j] - lam) < 0.03]
        pick = max if part == "unstable" else min
        j = (pick(near_pts, key=lambda j: br.energy[j]) if near_pts
             else int(np.argmin(np.abs(br.values - lam))))
        e = kt.bvp(kt.Rod(), length, kt.Clamped(position=start.ends.position,
                                                frame=_rz(2 * math.pi * lam)),
                   guess=br.equilibria[j], stability=False, n_samples=11)
        if not e.ok:
            diag_rows.append([lam, part, e.status, math.nan, math.nan, math.nan, False])
            continue
        u, sv, _ = np.linalg.svd(e.jacobi_matrix())
        overlap = abs(float(u[:, -1] @ w0))
        diag_rows.append([lam, part, e.status, sv[-1] / sv[0], sv[-2] / sv[0], overlap,
                          bool(e.ok and sv[-1] < 1e-12 * sv[0] and sv[-2] > 1e-3 * sv[0])])
    near = [b.value for b in br.bifurcations
            if min(abs(b.value - lam) for lam, _ in old_bif) < 0.01]
    rep.check("no bifurcation where the Jacobian is regular (0.421, 0.761, 1.239 turns)",
              not near and all(r[-1] for r in diag_rows),
              f"bifurcations reported near them: {near}; second singular value"
              f" {', '.join(fmt(r[4]) for r in diag_rows)} of the largest; overlap with the"
              f" start's unfolding vector {', '.join(fmt(r[5]) for r in diag_rows)}")
    # virtual work: dE/d(alpha) = m(L) . e3, alpha = 2 pi turns, at sampled points of the
    # branch (stable and unstable), by re-solving the rod at the twist +- delta from the
    # point (Newton, fixed ends) and differencing the energy: an error of the order of
    # (2 pi delta)^2 times the third derivative of E, far below the tolerance
    delta = 1e-4
    # not next to a fold: E(alpha) has a square-root branch point there, whose third
    # derivative spoils the difference (6e-5 at 8e-4 turns from one, measured)
    picks = [int(j) for j in np.linspace(1, len(br.values) - 2, 3 if quick else 12)
             if min((abs(br.values[int(j)] - f.value) for f in br.folds),
                    default=1.0) > 0.02]
    vw_rows = []
    for j in picks:
        e = br.equilibria[j]
        es = []
        for sg in (1.0, -1.0):
            ends = kt.Clamped(position=e.ends.position,
                              frame=_rz(2 * math.pi * (br.values[j] + sg * delta)))
            es.append(kt.bvp(kt.Rod(), length, ends, guess=e, stability=False,
                             n_samples=401))
        ok = all(x.ok for x in es)
        de = (es[0].energy - es[1].energy) / (4 * math.pi * delta) if ok else math.nan
        vw_rows.append([br.values[j], bool(e.stable), e.end_torque, de,
                        abs(de - e.end_torque)])
    scale = float(np.abs(br.end_torque).max())
    worst = max(r[4] for r in vw_rows) / scale
    rep.check(f"end torque = dE / d(end rotation) at {len(vw_rows)} points of the branch",
              worst < 1e-6, f"largest difference {fmt(worst)} of the largest torque"
              f" (energy differences at +-{delta:g} turns, Simpson's rule on 401 samples)")
    rep.table(["turns", "stable", "end torque m(L) . e3", "dE / d(2 pi turns)",
               "difference"], vw_rows, "Virtual work along the branch.")
    rep.table(["fold (turns)", "end torque", "test function (tangent's twist component)",
               "q(L) at the fold", "q(L) at the nearer neighbour", "conjugate points before",
               "after", "converged"], rows,
              f"Clamped-clamped rod, L = {length:g}, B = C = 1, end-to-end distance"
              f" {ref['distance']:.10f} (the elastica of modulus k = {k_mod:g}); the end"
              " frame turned about the line of the ends. q(L): smallest over largest"
              " singular value of the Jacobi-field matrix at s = L, the rotation's neutral"
              " direction left out.")
    rep.table(["turns", "part of the branch", "solve", "s_6 / s_1", "s_5 / s_1",
               "|l . w_start|",
               "regular but for the symmetry"], diag_rows,
              "The twists where the detector reported bifurcations while its unfolding"
              " vector w stayed the one of the start: the rod re-solved there. s_i: the"
              " singular values of the Jacobi-field matrix at s = L (here the shooting Jacobian"
              " at fixed twist, the pinning row left out);"
              " s_6 is the rotation about the line of the ends; l: its left null vector. The"
              " bordered determinant carries the factor l . w, which vanishes there.")
    rep.table(["computation", "points", "time (s)"],
              [["one solve (with stability)", 1, t_solve],
               ["branch, stability of every point", len(br.values), t_branch]],
              "Wall times on the shared machine, one run each.")
    if br.folds:
        f = br.folds[0]
        rep.para(f"In plain words: twisting the buckled rod winds it up smoothly and it"
                 f" stays stable until {f.value:.6f} turns (end torque {f.end_torque:.6f}),"
                 " where its branch folds back: beyond that twist no nearby equilibrium"
                 " exists, so a rod twisted further snaps dynamically to another branch."
                 " Between the folds the middle part of the branch is unstable (one"
                 " conjugate point), and it turns again to become stable.")
    out = Path(rep.directory)
    br.save(out / "bvp_snap_branch.csv")

    fig = figure(figsize=(13, 4.4))
    axes = [fig.add_subplot(1, 3, j + 1) for j in range(3)]
    br.plot(axes=axes[:1], quantities=("end_torque",))
    stab = np.array([bool(x) for x in br.stable])
    axes[1].plot(br.values, br.energy, color="0.6", lw=0.8)
    axes[1].plot(br.values[stab], br.energy[stab], ".", color="tab:green", ms=3,
                 label="stable")
    axes[1].plot(br.values[~stab], br.energy[~stab], ".", color="tab:red", ms=3,
                 label="unstable")
    for f in br.folds:
        axes[1].axvline(f.value, color="k", lw=0.6, ls="--")
    axes[1].set_ylabel("elastic energy")
    axes[1].legend(fontsize=8)
    axes[1].grid(alpha=0.3)
    axes[0].set_title(f"twisted clamped rod with slack (k = {k_mod:g}, L = {length:g})")
    axes[0].set_xlabel("end twist (turns)")
    axes[1].set_xlabel("end twist (turns)")
    ax = axes[2]
    if br.folds:
        i = br.folds[0].index
        # past the first fold: half-way to the second one (the unstable part), or a third
        # of the way to the branch's end when there is no second one
        j_after = ((i + br.folds[1].index + 1) // 2 if len(br.folds) > 1
                   else min(i + (len(br.values) - i) // 3, len(br.values) - 1))
        picks = [("start", 0), ("before the fold", i), ("after the fold", j_after)]
        for (label, j), c in zip(picks, ("tab:blue", "tab:green", "tab:red"), strict=True):
            e = br.equilibria[j]
            ax.plot(e.xyz[:, 0], e.xyz[:, 1], color=c,
                    label=f"{label}: {br.values[j]:.3f} turns,"
                          f" {'stable' if e.stable else 'unstable'}")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=7)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title("shapes seen along the line of the ends (x-y)")
    fig.tight_layout()
    rc = rep.write(fig)
    if not quick:
        DOCS_IMAGE.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(rep.png_path, DOCS_IMAGE)
    return rc


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
