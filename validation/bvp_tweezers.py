"""A magnetic-tweezers extension-rotation curve of a finite rod at a given force: the
straight branch, its buckling, the buckled branch with its turning points and stability.

The rod: ``L = 4``, ``B = C = 1`` (Gamma0 = 1), tension ``T = 1`` (``L sqrt(T/B) = 4``),
its start clamped, its end pulled along e3 and turned ``turns`` times about it, the end's
transverse position free. Self-contact is not modelled: beyond the point where the loop
touches itself the branch is that of a rod that passes through itself.

Checks:

* the straight branch's torque is the twisted straight rod's ``2 pi C turns / L`` and
  Lk = Tw + Wr (quadrature of the computed shape) equals the imposed turns;
* the straight branch loses stability (the conjugate points: a double one enters (0, L))
  exactly where its bifurcation is located (the zero of the shooting Jacobian's smallest
  singular value), and the bifurcation torque lies above the infinite rod's Greenhill value
  ``2 sqrt(B T)`` (a finite clamped rod is stiffer);
* on the buckled branch every change of stability happens between the two branch points
  that bracket a located fold or bifurcation;
* the buckled loop's two branch points, where it meets the straight rod (a pitchfork of
  the pinned branch, located on the straight rod by a doubly bordered test matrix), are
  converged, agree with the straight branch's own bifurcation (found by another method,
  the minimum of the smallest singular value) and with the linearised rod's closed form
  ``M^2 = 4 B T + (2 pi B / L)^2`` (tangent fixed at both ends, no transverse force; with
  ``M = 2 pi C turns / L``) to 1e-9 turns.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

import kirchtaylor as kt

from ._common import Report, figure, fmt

NAME = "bvp_tweezers"
DOCS_IMAGE = Path(__file__).resolve().parents[1] / "docs" / "images" / "tweezers.png"


def main(quick: bool = False) -> int:
    rep = Report(NAME, "Finite rods: a magnetic-tweezers extension-rotation curve",
                 "`kt.bvp_continuation` in the end rotation of a clamped rod under a fixed"
                 " tension, its located bifurcation and turning points, and the stability"
                 " of every point (conjugate points), against the twisted straight rod's"
                 " closed form and each other.", quick)
    length, tension, gamma0 = 4.0, 1.0, 1.0
    rod = kt.Rod(kt.RodParameters(gamma0=gamma0))
    t0 = time.perf_counter()
    eq0 = kt.bvp(rod, length, kt.Tweezers(force=tension, turns=0.0))
    t_solve = time.perf_counter() - t0
    t0 = time.perf_counter()
    straight = kt.bvp_continuation(eq0, "turns", [0.0, 2.0], stability=True)
    t_straight = time.perf_counter() - t0
    torque = 2 * math.pi * gamma0 * straight.values / length
    err_t = float(np.abs(straight.end_torque - torque).max())
    err_lk = float(np.abs(straight.linking_number - straight.values).max())
    rep.check("straight branch: torque 2 pi C turns / L", err_t < 1e-10, fmt(err_t))
    rep.check("straight branch: Lk = Tw + Wr equals the turns", err_lk < 1e-8, fmt(err_lk))
    ok_bif = len(straight.bifurcations) == 1
    rep.check("straight branch: one bifurcation located", ok_bif,
              f"{len(straight.bifurcations)} found, stability changes at"
              f" {straight.values[straight.stability_changes()].tolist()}")
    if not ok_bif:
        return rep.write()
    bif = straight.bifurcations[0]
    i = straight.stability_changes()[0]
    rep.check("the straight rod loses stability at its bifurcation",
              straight.values[i] <= bif.value <= straight.values[i + 1]
              and straight.stable[i] is True and straight.stable[i + 1] is False,
              f"bifurcation at turns = {bif.value:.12g}, between points at"
              f" {straight.values[i]:.6g} (stable) and {straight.values[i + 1]:.6g}")
    greenhill = 2 * math.sqrt(tension)
    rep.check("bifurcation torque above Greenhill's 2 sqrt(BT) of the infinite rod",
              bif.end_torque > greenhill, f"{bif.end_torque:.10g} > {greenhill:g}")

    buckled_start = kt.switch_branch(bif, parameter_offset=-1e-3)
    rep.check("branch switching converged", buckled_start.ok, buckled_start.message)
    t0 = time.perf_counter()
    buckled = kt.bvp_continuation(buckled_start, "turns", [2.0, 0.0], stability=True,
                                  max_points=60 if quick else 300)
    t_buckled = time.perf_counter() - t0
    # the quick variant stops after 60 points, before the branch closes
    rep.check("buckled branch followed", buckled.ok or (quick and buckled.status ==
                                                        "max-points" and
                                                        len(buckled.values) == 60),
              f"{buckled.status}: {buckled.message}")
    specials = sorted([*buckled.folds, *buckled.bifurcations], key=lambda sp: sp.index)
    bad = []
    for j in buckled.stability_changes():
        if not any(abs(sp.index - j) <= 1 for sp in specials):
            bad.append(j)
    rep.check("stability changes on the buckled branch coincide with located points",
              not bad, f"{len(buckled.stability_changes())} changes, unmatched at indices"
              f" {bad}")

    # the linearised rod: B u'' - i M u' - T u = 0 for u = x' + i y', u(0) = u(L) = 0
    turns_c = length / (2 * math.pi * gamma0) * math.sqrt(
        4 * tension + (2 * math.pi / length) ** 2)
    rep.check("straight branch's bifurcation: the closed form (L / 2 pi C) sqrt(4 B T +"
              " (2 pi B / L)^2)", abs(bif.value - turns_c) < 1e-9,
              f"{bif.value:.15g} against {turns_c:.15g}: {abs(bif.value - turns_c):.1e}")
    meets = [sp for sp in buckled.bifurcations if "meets the straight rod" in sp.message]
    err_meet = [min(abs(sp.value - bif.value), abs(sp.value - (2 - bif.value)))
                for sp in meets]
    # the quick variant's 60 points reach the loop's first meeting (0.381 turns) only
    n_meets = 1 if quick and buckled.status == "max-points" else 2
    rep.check(f"buckled branch: its {n_meets} point(s) at the straight rod located and"
              " converged", len(meets) == n_meets and all(sp.converged for sp in meets)
              and all(sp.equilibrium is not None and sp.equilibrium.residual < 1e-12
                      and sp.test_value < 1e-12 for sp in meets),
              "; ".join(f"{sp.value:.12g}: converged={sp.converged}, |G| ="
                        f" {sp.test_value:.1e}" for sp in meets) or "none found")
    rep.check("... and agree with the straight branch's (turns or 2 - turns) to 1e-9",
              len(err_meet) == n_meets and max(err_meet) < 1e-9,
              ", ".join(f"{x:.1e}" for x in err_meet))
    unconverged = [sp for sp in [*buckled.folds, *buckled.bifurcations, bif]
                   if not sp.converged]
    rep.check("no special point left unconverged", not unconverged,
              "; ".join(f"{sp.kind} {sp.value:.6g}: {sp.message}" for sp in unconverged)
              or "all converged")
    rep.table(["point", "located on", "turns", "distance to closed form", "converged",
               "shooting residual", "test value"],
              [["straight branch's bifurcation", "straight rod (min sigma_min)",
                f"{bif.value:.15g}",
                min(abs(bif.value - turns_c), abs(bif.value - (2 - turns_c))),
                bif.converged, bif.equilibrium.residual if bif.equilibrium else math.nan,
                bif.test_value]]
              + [["buckled loop meets straight rod", "straight rod (bordered G = 0)",
                  f"{sp.value:.15g}", min(abs(sp.value - turns_c), abs(sp.value - (2 - turns_c))),
                  sp.converged, sp.equilibrium.residual if sp.equilibrium else math.nan,
                  sp.test_value] for sp in meets],
              "The branch points at the straight rod against the closed form"
              f" turns_c = {turns_c:.15g} (and 2 - turns_c, where the loop meets the rod"
              " twisted the other way): test value sigma_min / sigma_max for the straight"
              " branch's point, |G| of the bordered system for the buckled loop's.")

    rows = [["bifurcation (straight branch)", bif.value, bif.extension, bif.end_torque]]
    for sp in specials:
        rows.append([f"{sp.kind} (buckled branch)", sp.value, sp.extension, sp.end_torque])
    rep.table(["point", "turns", "extension z(L)", "end torque"], rows,
              f"L = {length:g}, T = {tension:g}, B = C = 1; the straight rod's torque at"
              " the bifurcation against Greenhill's infinite-rod value"
              f" 2 sqrt(BT) = {greenhill:g}.")
    rep.table(["computation", "points", "time (s)"],
              [["one solve (straight rod, with stability)", 1, t_solve],
               ["straight branch", len(straight.values), t_straight],
               ["buckled branch", len(buckled.values), t_buckled]],
              "Wall times on this (shared) machine, one run each, stability of every"
              " point included.")
    out = Path(rep.directory)
    straight.save(out / "bvp_tweezers_straight.csv")
    buckled.save(out / "bvp_tweezers_buckled.csv")

    fig = figure(figsize=(13, 4.4))
    axes = [fig.add_subplot(1, 3, k + 1) for k in range(3)]
    for br in (straight, buckled):
        br.plot(axes=axes[:2])
    axes[0].set_title(f"tweezers: L = {length:g}, T = {tension:g}, B = C = 1")
    axes[1].axhline(greenhill, color="k", lw=0.6, ls=":")
    ax = axes[2]
    # the branch is closed and its second half mirrors the first: shapes from the first
    picks = np.linspace(0, (len(buckled.values) - 1) // 2, 5).astype(int)[1:]
    for j, k in enumerate(picks):
        e = buckled.equilibria[k]
        e.plot(ax, plane="xz", lw=1.2)
        ax.text(float(e.xyz[-1, 0]) + 0.05 + 0 * j, float(e.xyz[-1, 2]),
                f"{buckled.values[k]:.2f}", fontsize=7)
    ax.set_title("buckled shapes (x-z; label: turns)")
    fig.tight_layout()
    if not quick:
        DOCS_IMAGE.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(DOCS_IMAGE, dpi=110, bbox_inches="tight")
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
