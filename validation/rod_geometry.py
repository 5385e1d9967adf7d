"""Geometry along the rod: Orbit.curvature, torsion, twist and writhe.

* the E = 1 helix against its closed forms (`kirchtaylor.homogeneous.helix`) for rods of
  length 300 and 10^4;
* the writhe of a left-handed helix (the paper's) and of its mirror image (right-handed)
  against the Gauss double integral of the same open centreline, computed apart from the
  package from the centreline points alone: the exact writhe of the polygon through them
  (Klenin and Langowski 2000, method 1a: the signed solid angle of each pair of edges),
  at three resolutions with the observed order and a Richardson extrapolation, for arc
  lengths 200, 600 and 2000. The Gauss integral of an open piece grows per turn as
  Fuller's writhe does, 1 - |cos theta0|, with the sign of the handedness; the two differ
  by an end term that does not grow with the length;
* Fuller's writhe of non-helical orbits (the package's, taken from the integrated angles
  psi and phi) against an independent computation from the centreline points alone: the
  polygon's tangent path on the unit sphere and the signed area between it and the pole
  (the direction the rod advances, -e3 for these rods), summed as spherical triangles.
  The polygon sum converges at second order in the spacing h; the table shows the
  observed order;
* Tw, Wr and Lk per unit length of the paper's rods, beside the paper's "5% excess of the
  linking number" (which cannot be checked without a length unit, see the text).
"""

from __future__ import annotations

import math
import sys
from typing import Any

import numpy as np

import kirchtaylor as kt
from kirchtaylor import homogeneous as hom

from ._common import Report, figure

NAME = "rod_geometry"


def fuller_polygon(xyz: np.ndarray, t0: np.ndarray, t1: np.ndarray) -> float:
    """Fuller's writhe of the polygon through ``xyz`` with end tangents ``t0``, ``t1``
    (turns), relative to the pole ``z = +-e3`` the polygon advances along (the sign of its
    net rise): signed spherical areas of the triangles (z, t_i, t_i+1)."""
    pole = 1.0 if xyz[-1, 2] >= xyz[0, 2] else -1.0
    e = np.diff(xyz, axis=0)
    tan = np.vstack([t0, e / np.linalg.norm(e, axis=1, keepdims=True), t1])
    a, b = tan[:-1], tan[1:]
    num = pole * np.cross(a, b)[:, 2]
    den = 1 + pole * (a[:, 2] + b[:, 2]) + np.einsum("ij,ij->i", a, b)
    return float(np.sum(2 * np.arctan2(num, den)) / (2 * math.pi))


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def gauss_polygon(xyz: np.ndarray, block: int = 256) -> float:
    """The Gauss writhe of the open polygon through ``xyz`` (turns), exactly: the sum over
    pairs of non-adjacent edges of the signed solid angle they subtend at each other,
    over 4 pi (Klenin and Langowski, Biopolymers 54 (2000) 307, method 1a). Adjacent edges
    are coplanar and contribute nothing. Vectorised in blocks of rows, O(n^2) work; for
    points on a smooth curve it converges to the curve's Gauss integral at second order in
    the spacing."""
    p = np.asarray(xyz, dtype=float)
    n = len(p) - 1
    total = 0.0

    def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.clip(np.einsum("...k,...k->...", a, b), -1.0, 1.0)

    for i0 in range(0, n, block):
        i = np.arange(i0, min(i0 + block, n))[:, None]
        j = np.arange(n)[None, :]
        p1, p2, p3, p4 = p[i], p[i + 1], p[j], p[j + 1]
        r13, r14, r23, r24 = p3 - p1, p4 - p1, p3 - p2, p4 - p2
        n1, n2 = _unit(np.cross(r13, r14)), _unit(np.cross(r14, r24))
        n3, n4 = _unit(np.cross(r24, r23)), _unit(np.cross(r23, r13))
        omega = (np.arcsin(dot(n1, n2)) + np.arcsin(dot(n2, n3)) + np.arcsin(dot(n3, n4))
                 + np.arcsin(dot(n4, n1)))
        sign = np.sign(np.einsum("...k,...k->...", np.cross(p4 - p3, p2 - p1), r13))
        total += float(np.sum(np.where(j > i + 1, omega * sign, 0.0)))
    return 2 * total / (4 * math.pi)  # each unordered pair once above, twice in the sum


def gauss_table(rep: Report, quick: bool) -> tuple[list[Any], bool]:
    """The helix writhe against the Gauss sum, both hands; returns curves for the figure."""
    lengths = (200.0, 600.0) if quick else (200.0, 600.0, 2000.0)
    per_turn = (16, 32, 64) if quick else (24, 48, 96)
    rows, curves = [], []
    ok_sign = ok_slope = ok_end = ok_order = True
    orders_seen, ends_seen, slopes_seen = [], [], []
    for hand, (a, b) in (("left (paper)", (0.086, 0.043)), ("right (mirror)", (-0.086, -0.043))):
        params = kt.RodParameters(p_psi=a, p_phi=b)
        rod = kt.Rod(params)
        h = hom.helix(params)
        sign_hand = {"right": 1, "left": -1}[h.handedness]
        gamma_rate = 1 - abs(math.cos(rod.theta0))  # cos gamma = |cos theta0|
        turn = 2 * math.pi / abs(float(h.psi_rate))
        prev = None
        gauss_pts = []
        for length in lengths:
            turns = length / turn
            wr = kt.orbit(rod, (rod.theta0, 0.0), length, 11).writhe
            g = []
            for ppt in per_turn:
                o = kt.orbit(rod, (rod.theta0, 0.0), length, int(round(turns * ppt)) + 1)
                g.append(gauss_polygon(o.xyz))
            order = math.log2(abs(g[1] - g[0]) / abs(g[2] - g[1]))
            gx = g[2] + (g[2] - g[1]) / (2**order - 1)  # Richardson at the observed order
            slope = "-" if prev is None else f"{(gx - prev[1]) / (turns - prev[0]):+.5f}"
            if prev is not None:
                slopes_seen.append(abs((gx - prev[1]) / (turns - prev[0]) - wr / turns))
            end = wr - gx
            ends_seen.append(end)
            orders_seen.append(order)
            ok_order &= 1.8 < order < 2.2
            ok_sign &= np.sign(wr) == np.sign(gx) == sign_hand
            ok_end &= 0 < abs(end) < 0.5
            rows.append((hand, f"{length:g}", f"{turns:.3f}", f"{wr:+.6f}", f"{gx:+.6f}",
                         f"{abs(g[2] - gx):.1e}", f"{order:.2f}", f"{end:+.4f}",
                         f"{wr / turns:+.5f}", slope, f"{gamma_rate:.5f}"))
            gauss_pts.append((length, gx, wr))
            prev = (turns, gx)
        o = kt.orbit(rod, (rod.theta0, 0.0), lengths[-1], 2001)
        curves.append((hand, o.s, o.writhe_along, gauss_pts))
        ok_slope &= all(x < 0.01 * gamma_rate for x in slopes_seen[-(len(lengths) - 1):])
        ends_hand = [abs(e) for e in ends_seen[-len(lengths):]]
        ok_end &= max(ends_hand[1:]) - min(ends_hand[1:]) < 0.02
    rep.table(["helix", "arc length", "turns", "Wr (package)", "Wr Gauss (extrapolated)",
               "Gauss discretisation error", "observed order", "Wr - Wr Gauss (end term)",
               "Wr per turn", "Gauss slope per turn", "1 - |cos theta0|"], rows,
              "The helix theta = theta0 of the paper's constants (left-handed, advancing along"
              " -e3) and of its mirror image (P_psi, P_phi -> -P_psi, -P_phi: right-handed)."
              " Wr: the package's (Fuller's, relative to the direction of advance). Wr"
              " Gauss: the exact writhe of the polygon through the orbit's centreline points"
              f" at {', '.join(map(str, per_turn))} points per turn, Richardson-extrapolated"
              " at the observed order; its error estimate is the distance of the finest"
              " polygon from the extrapolation. Gauss slope per turn: the growth of the"
              " Gauss sum between this length and the previous one, divided by the turns"
              " added (the end terms cancel in it).")
    rep.check("helix writhe: sign of Wr and of the Gauss sum = handedness (both hands, all"
              " lengths)", ok_sign)
    rep.check("helix writhe: the Gauss sum's slope per turn matches Wr per turn"
              " (1 - |cos theta0|) within 1%", ok_slope,
              "worst |difference| " + f"{max(slopes_seen):.1e} per turn")
    rep.check("helix writhe: the end term Wr - Wr_Gauss is below 0.5 turns and constant"
              " within 0.02 from length 600 on", ok_end,
              "end terms " + ", ".join(f"{e:+.4f}" for e in ends_seen))
    rep.check("Gauss sum converges at order 2 in the spacing", ok_order,
              "orders " + ", ".join(f"{q:.2f}" for q in orders_seen))
    return curves, ok_sign and ok_slope and ok_end and ok_order


def gauss_orbits(rep: Report, quick: bool) -> bool:
    """Non-helical periodic orbits (looped ones advancing along +e3 among them): the
    package's writhe against the Gauss sum, beside Fuller's with the opposite reference."""
    cases = ((0.82, 0.7205, "left island"), (0.85, 0.9165, "left island"),
             (1.00, 1.5783, "centre island"), (0.92, 2.2601, "main island"))
    length, n = 300.0, (1001 if quick else 2001)
    rows, ok = [], True
    for ratio, guess, label in cases:
        rod = kt.Rod.paper(omega_ratio=ratio, alpha=0.1)
        po = kt.fixed_point(rod, (guess, 0.0))
        o = kt.orbit(rod, (float(po.theta), 0.0), length, n)
        other = o.writhe - o.advance * float(o.psi[-1] - o.psi[0]) / math.pi
        g = gauss_polygon(o.xyz)
        ok &= abs(o.writhe - g) < 1 and abs(other - g) > 5
        rows.append((f"{ratio:.2f}, {label}", f"{float(po.theta):.4f}",
                     f"{o.xyz[-1, 2]:+.1f}", f"{o.advance:+d}", f"{o.writhe:+.4f}",
                     f"{g:+.4f}", f"{o.writhe - g:+.3f}", f"{other:+.4f}"))
    rep.table(["omega/omega0, orbit", "theta(0)", "z(300)", "sigma", "Wr (package)",
               "Wr Gauss (polygon)", "Wr - Wr Gauss", "Fuller about -sigma e3"], rows,
              f"Symmetric period-1 orbits of the paper's rod (alpha = 0.1) over s in [0, 300],"
              f" {n} points: the Gauss sum of the open piece against the package's writhe"
              " (Fuller about the direction of advance sigma e3) and against Fuller's"
              " formula with the opposite reference, which differs by 2 Delta psi / 2 pi.")
    rep.check("non-helical orbits: Wr within 1 turn of the Gauss sum, the opposite"
              " reference more than 5 turns off", ok)
    return ok


def main(quick: bool = False) -> int:
    rep = Report(
        NAME, "Geometry along the rod: curvature, torsion, twist, writhe",
        "Orbit.curvature / torsion / twist / accumulated_twist / writhe of the E = 1 helix"
        " against the closed forms of kirchtaylor.homogeneous.helix; the writhe of a left-"
        " and a right-handed helix against the Gauss double integral of the same open"
        " centreline (an exact polygon sum, written apart from the package, with its"
        " convergence); the writhe of non-helical orbits against an independent polygon form"
        " of Fuller's formula computed from the centreline points only, with its convergence"
        " order.", quick=quick)
    params = kt.RodParameters()
    h = hom.helix(params)
    k, tau, w = float(h.curvature), float(h.torsion), float(h.psi_rate)
    c0 = math.cos(float(h.theta0))
    rows = []
    worst = 0.0
    for length in (300.0,) if quick else (300.0, 1e4):
        rod = kt.Rod(params)
        o = kt.orbit(rod, (rod.theta0, 0.0), length, 2001)
        exact = {"curvature": k, "torsion": tau, "twist": params.p_phi,
                 "accumulated twist": params.p_phi * length,
                 "writhe": -w * (1 + c0) * length / (2 * math.pi)}
        got = {"curvature": o.curvature, "torsion": o.torsion, "twist": o.twist,
               "accumulated twist": o.accumulated_twist[-1], "writhe": o.writhe}
        for name, v in exact.items():
            err = float(np.max(np.abs(np.asarray(got[name]) - v)) / abs(v))
            worst = max(worst, err)
            rows.append((f"{length:g}", name, f"{v:.12g}", err))
    rep.table(["length", "quantity", "closed form", "max relative error"], rows,
              "The helix theta = theta0 (E = 1, paper's constants). Closed forms: curvature"
              " |psi'| sin theta0, torsion psi' cos theta0 (negative: the helix is"
              f" {h.handedness}-handed), twist density P_phi/Gamma0, writhe"
              " -psi' (1 + cos theta0) L / 2 pi (Fuller relative to the direction of advance,"
              " -e3: a formula by the same hand as the code; the independent check of the"
              " writhe is the Gauss sum below).")
    rep.check("helix: curvature, torsion, twist, writhe within 1e-10 relative", worst < 1e-10,
              f"worst {worst:.1e}")

    gauss_curves, _ = gauss_table(rep, quick)
    gauss_orbits(rep, quick)

    cases = [("omega/omega0 = 0.92, alpha = 0.1", 0.92, 0.1),
             ("omega = omega0, alpha = 0.01", 1.0, 0.01)]
    ns = (376, 751, 1501, 3001) if quick else (376, 751, 1501, 3001, 6001, 12001)
    conv_rows, curves = [], []
    length = 300.0

    for label, ratio, alpha in cases:
        rod = kt.Rod.paper(omega_ratio=ratio, alpha=alpha)
        start = rod.theta0 + (0.25 if ratio != 1.0 else 0.0)
        po = kt.fixed_point(rod, (start, 0.0))
        theta_start = float(po.theta) if po.converged else start
        ref = kt.orbit(rod, (theta_start, 0.0), length, 40001)
        errs = []
        for n in ns:
            o = kt.orbit(rod, (theta_start, 0.0), length, n)
            t = o.frame[:, 2]
            errs.append(abs(fuller_polygon(o.xyz, t[0], t[-1]) - ref.writhe))
        orders = [math.log2(errs[i] / errs[i + 1]) for i in range(len(errs) - 1)]
        for i, n in enumerate(ns):
            conv_rows.append((label, n, length / (n - 1), errs[i],
                              f"{orders[i - 1]:.3f}" if i else "-"))
        curves.append((label, [length / (n - 1) for n in ns], errs))
        ok = all(1.9 < q < 2.1 for q in orders)

        rep.para(f"{label} (a symmetric periodic orbit): theta(0) = {theta_start:.10f},"
                 f" max |theta - theta0| = {ref.max_deviation(rod.theta0):.3f};"
                 f" Wr = {ref.writhe:.12f} turns over s in [0, {length:g}] (from psi and phi).")
        rep.check(f"writhe of {label}: polygon sum converges to it at order 2", ok,
                  "orders " + ", ".join(f"{q:.3f}" for q in orders))
    rep.table(["orbit", "samples", "spacing h", "|Wr_polygon - Wr|", "observed order"],
              conv_rows, "Independent writhe (polygon Fuller sum from the centreline) against"
              " the package's writhe of the same orbit; the order is log2 of successive"
              " error ratios (h halves each row).")

    lk_rows = []
    rod = kt.Rod(params)
    hel = kt.orbit(rod, (rod.theta0, 0.0), length, 3001)
    for label, o in [("homogeneous helix", hel)] + [
            (lab, kt.orbit(kt.Rod.paper(omega_ratio=r, alpha=a),
                           (float(kt.fixed_point(kt.Rod.paper(omega_ratio=r, alpha=a),
                                                 (rod.theta0, 0.0)).theta), 0.0), length, 3001))
            for lab, r, a in (("omega/omega0 = 0.60, alpha = 0.1", 0.6, 0.1),
                              ("omega = omega0, alpha = 0.001", 1.0, 0.001))]:
        lk_rows.append((label, *(f"{v:.6g}" for v in (
            o.twist_number / length, o.writhe / length, o.linking_number / length,
            o.twist_number / o.linking_number))))
    rep.table(["rod (length 300)", "Tw / L (turns)", "Wr / L (turns)", "Lk / L (turns)",
               "Tw / Lk"], lk_rows,
              "Lk = Tw + Wr per unit length (scaled units). The paper says P_phi = 0.043"
              " 'corresponds to an excess of 5% of the linking number' but gives no length"
              " unit: a 5% excess needs the relaxed linking number per unit length Lk0 (the"
              " helical repeat of DNA, about 1/3.5 turns per nm, in the paper's unit of"
              " length), which the paper does not state. With DeltaLk = Lk the relaxed"
              f" density would be {hel.linking_number / length / 0.05:.4f} turns per unit, with"
              f" DeltaLk = Tw it would be {hel.twist_number / length / 0.05:.4f}: the"
              " statement is recorded, not checked.")

    fig = figure(figsize=(15, 4.2), layout="constrained")
    ax = fig.add_subplot(1, 3, 1)
    from matplotlib.ticker import NullFormatter

    for (label, hs, errs), mk in zip(curves, ("o-", "s--"), strict=False):
        ax.loglog(hs, errs, mk, label=label, mfc="none")
    hs0 = np.array(curves[0][1])
    ax.loglog(hs0, curves[0][2][0] * (hs0 / hs0[0]) ** 2, "k:", label="slope 2")
    ax.set_xlabel("sample spacing h (scaled units)")
    ax.set_ylabel("|Wr polygon - Wr| (turns)")
    ax.set_title("writhe: independent polygon sum")
    ax.xaxis.set_minor_formatter(NullFormatter())  # the minor labels overlap
    ax.legend(fontsize=7)
    ax = fig.add_subplot(1, 3, 2)
    for (hand, s, wr, pts), col in zip(gauss_curves, ("C0", "C3"), strict=True):
        ax.plot(s, wr, color=col, label=f"helix, {hand}: package (Fuller)")
        ax.plot([q[0] for q in pts], [q[1] for q in pts], "o", color=col, mfc="none", ms=7,
                label=f"helix, {hand}: Gauss sum of the piece [0, L]")
    ax.plot(ref.s, ref.writhe_along, color="C2", label=cases[-1][0] + " (Fuller)")
    ax.axhline(0, color="0.7", lw=0.6)
    ax.set_xlabel("arc length s (scaled units)")
    ax.set_ylabel("writhe of [0, s] (turns)")
    ax.set_title("writhe relative to the direction of advance")
    ax.legend(fontsize=7, loc="upper left")
    ax = fig.add_subplot(1, 3, 3)
    for (hand, _, _, pts), mk in zip(gauss_curves, ("o-", "s--"), strict=True):
        ax.semilogx([q[0] for q in pts], [abs(q[2] - q[1]) for q in pts], mk, mfc="none",
                    label=f"helix, {hand}")
    ax.set_ylim(0, 0.5)
    ticks = [q[0] for q in gauss_curves[0][3]]
    ax.set_xticks(ticks, [f"{v:g}" for v in ticks])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("arc length L of the piece (scaled units)")
    ax.set_ylabel("|Wr - Wr Gauss| (turns)")
    ax.set_title("end term: bounded while Wr grows")
    ax.legend(fontsize=7, loc="lower right")
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
