"""Geometry along the rod: Orbit.curvature, torsion, twist and writhe.

* the E = 1 helix against its closed forms (`kirchtaylor.homogeneous.helix`) for rods of
  length 300 and 10^4;
* Fuller's writhe of non-helical orbits (the package's, taken from the integrated angles
  psi and phi) against an independent computation from the centreline points alone: the
  polygon's tangent path on the unit sphere and the signed area between it and the pole e3,
  summed as spherical triangles. The polygon sum converges at second order in the spacing
  h; the table shows the observed order;
* Tw, Wr and Lk per unit length of the paper's rods, beside the paper's "5% excess of the
  linking number" (which cannot be checked without a length unit, see the text).
"""

from __future__ import annotations

import math
import sys

import numpy as np

import kirchtaylor as kt
from kirchtaylor import homogeneous as hom

from ._common import Report, figure

NAME = "rod_geometry"


def fuller_polygon(xyz: np.ndarray, t0: np.ndarray, t1: np.ndarray) -> float:
    """Fuller's writhe about e3 of the polygon through ``xyz`` with end tangents ``t0``,
    ``t1`` (turns): signed spherical areas of the triangles (e3, t_i, t_i+1)."""
    e = np.diff(xyz, axis=0)
    tan = np.vstack([t0, e / np.linalg.norm(e, axis=1, keepdims=True), t1])
    a, b = tan[:-1], tan[1:]
    num = np.cross(a, b)[:, 2]
    den = 1 + a[:, 2] + b[:, 2] + np.einsum("ij,ij->i", a, b)
    return float(np.sum(2 * np.arctan2(num, den)) / (2 * math.pi))


def main(quick: bool = False) -> int:
    rep = Report(
        NAME, "Geometry along the rod: curvature, torsion, twist, writhe",
        "Orbit.curvature / torsion / twist / accumulated_twist / writhe of the E = 1 helix"
        " against the closed forms of kirchtaylor.homogeneous.helix; the writhe of"
        " non-helical orbits against an independent polygon form of Fuller's formula"
        " computed from the centreline points only, with its convergence order.", quick=quick)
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
                 "writhe": w * (1 - c0) * length / (2 * math.pi)}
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
              " psi' (1 - cos theta0) L / 2 pi (Fuller about the force axis).")
    rep.check("helix: curvature, torsion, twist, writhe within 1e-10 relative", worst < 1e-10,
              f"worst {worst:.1e}")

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

    fig = figure(figsize=(10, 4), layout="constrained")
    ax = fig.add_subplot(1, 2, 1)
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
    ax = fig.add_subplot(1, 2, 2)
    ax.plot(hel.s, hel.writhe_along, label="homogeneous helix")
    ax.plot(ref.s, ref.writhe_along, label=cases[-1][0])
    ax.set_xlabel("arc length s (scaled units)")
    ax.set_ylabel("accumulated writhe (turns)")
    ax.set_title("Fuller's writhe about the force axis")
    ax.legend(fontsize=7)
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
