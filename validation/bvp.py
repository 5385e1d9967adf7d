"""Finite rods (`kt.bvp`) against closed forms: Euler buckling, Michell's twisted ring, the
homogeneous helix, the planar elastica, and the clamped-sliding column's conjugate point.

* **Euler buckling**: a straight clamped-clamped column under a compression F is a solution
  for every F; the bending mode in the x-z plane first exists where the 2 x 2 block
  ``d(x(L), theta_y(L)) / d(m_y(0), n_x)`` of the Jacobi-field matrix (heyoka's variational
  equations composed over the segments) is singular. Its root in F (Brent's method) against
  ``4 pi^2 B / L^2``.
* **Michell's ring**: the circular ring of length L with linking number Lk has the twist
  density ``2 pi Lk / L``; it loses stability where ``(2 pi Lk / L) C / B = sqrt(3) 2 pi / L``
  (Michell 1889), i.e. at ``Gamma0 = sqrt(3) / Lk``. The ring's Jacobi-field matrix J(L)
  always has the rotation about the start's tangent in its kernel; the critical Gamma0 is
  where its next singular value vanishes (golden-section search on a V-shaped minimum), and
  the conjugate-point test flips from stable to unstable across it.
* **Helix**: the homogeneous helix of `kirchtaylor.homogeneous.helix` (closed form of
  another module) clamped at the ends it reaches: the residual of its exact force and
  moment (Euler-angle kinematics), and the solve from a perturbed guess returning to them.
* **Elastica**: the first buckled mode of a clamped-clamped column, ``sin(theta/2) = k sn(lambda
  s | k^2)``, ``lambda = 4 K(k^2)/L``, ``F = B lambda^2``, ``m(0) = 2 k lambda B``,
  ``x = (2k/lambda)(1 - cn)``, ``z = (2/lambda) E(am(lambda s)) - s`` (Love, *A Treatise on the
  Mathematical Theory of Elasticity*, section 263), evaluated in mpmath at 30 digits.
* **Clamped-sliding column** (the tweezers' ends under a compression): the straight rod's
  first conjugate point at ``s* = pi sqrt(B / F)`` (a double one: the two bending planes),
  so that it is stable below ``pi^2 B / L^2``.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import mpmath
import numpy as np

import kirchtaylor as kt
from kirchtaylor import Clamped, Ring, Tweezers, bvp

from ._common import Report, figure, fmt

NAME = "bvp"


def euler_load(length: float, segments: int) -> tuple[float, Any]:
    """The root in F of the planar block's determinant, and the function."""
    from scipy.optimize import brentq

    ends = Clamped(position=(0.0, 0.0, length))

    def det(force: float) -> float:
        # the straight column under the compression F: an exact solution (no iteration)
        eq = bvp(kt.Rod(), length, ends, guess=((0.0, 0.0, -force), (0.0, 0.0, 0.0)),
                 max_iterations=0, stability=False, n_samples=2, segments=segments)
        j = eq.jacobi_matrix(length)
        return float(np.linalg.det(j[np.ix_([0, 4], [1, 3])]))

    fe = 4 * math.pi**2 / length**2
    root = brentq(det, 0.8 * fe, 1.2 * fe, xtol=1e-15, rtol=1e-15)
    return float(root), det


def ring_q(gamma0: float, link: int, length: float) -> float:
    """The ratio of J(L)'s second-smallest to largest singular value for the circular ring
    (the smallest is the symmetry's, ~1e-17)."""
    rod = kt.Rod(kt.RodParameters(gamma0=gamma0))
    eq = bvp(rod, length, Ring(link), stability=False)
    sv = np.linalg.svd(eq.jacobi_matrix(length), compute_uv=False)
    return float(sv[-2] / sv[0])


def golden(f: Any, a: float, b: float, tol: float = 1e-14) -> float:
    """The minimum of ``f`` in ``[a, b]`` by scipy's golden-section search (a minimiser
    independent of the package's own; bracketed from a point 0.4 of the way, where ``f``
    must be below its values at the ends). ``tol`` is relative to the abscissa."""
    from scipy.optimize import minimize_scalar

    return float(minimize_scalar(f, bracket=(a, a + 0.4 * (b - a), b), method="golden",
                                 options={"xtol": tol}).x)


def elastica(k: float, length: float, s: np.ndarray) -> dict[str, Any]:
    """The clamped-clamped first mode at 30 digits (floats out)."""
    with mpmath.workdps(30):
        kk = mpmath.mpf(k)
        m = kk * kk
        big_k, big_e = mpmath.ellipk(m), mpmath.ellipe(m)
        lam = 4 * big_k / length
        xyz = np.zeros((s.size, 3))
        for i, si in enumerate(s):
            u = lam * mpmath.mpf(float(si))
            # am(u + 2K) = am(u) + pi; on [0, 2K) am = asin(sn) up to K, pi - asin(sn) after
            n2 = mpmath.floor(u / (2 * big_k))
            ur = u - 2 * big_k * n2
            a_sn = mpmath.asin(mpmath.ellipfun("sn", ur, m))
            phi = (a_sn if ur <= big_k else mpmath.pi - a_sn) + n2 * mpmath.pi
            e_am = mpmath.ellipe(phi, m)
            xyz[i] = (float(2 * kk / lam * (1 - mpmath.ellipfun("cn", u, m))), 0.0,
                      float(2 / lam * e_am - mpmath.mpf(float(si))))
        return {"force": float(lam**2), "m0": float(2 * kk * lam),
                "distance": float(length * (2 * big_e / big_k - 1)), "xyz": xyz}


def helix_ends(params: kt.RodParameters, length: float) -> dict[str, Any]:
    """The homogeneous helix's ends, force and start moment in its start frame, from the
    closed form of `kirchtaylor.homogeneous.helix` and the Euler-angle kinematics of
    ``R = Rz(psi) Ry(theta0) Rz(phi)``."""
    h = kt.homogeneous.helix(params)
    th, w = float(h.theta0), float(h.psi_rate)
    phi_rate = params.p_phi / params.gamma0 - math.cos(th) * w

    def rz(a: float) -> np.ndarray:
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0],
                         [0, 0, 1.0]])

    ry = np.array([[math.cos(th), 0, math.sin(th)], [0, 1.0, 0], [-math.sin(th), 0,
                                                                  math.cos(th)]])
    rot0 = ry
    rot1 = rz(w * length) @ ry @ rz(phi_rate * length)
    r = float(h.radius)
    x1 = np.array([r * math.sin(w * length), r * (1 - math.cos(w * length)),
                   math.cos(th) * length])
    d0 = rot0.T  # rows d_i
    d1 = rot1.T
    e3 = np.array([0.0, 0.0, 1.0])
    dd3 = d0[2]
    u = w * e3 + phi_rate * dd3
    u3 = float(u @ dd3)
    m = (u - u3 * dd3) + params.gamma0 * u3 * dd3
    n = params.force * e3
    return {"position": d0 @ x1, "frame": d1 @ d0.T, "force": d0 @ n, "m0": d0 @ m,
            "radius": r, "pitch": float(h.pitch)}


def main(quick: bool = False) -> int:
    rep = Report(NAME, "Finite rods: closed-form checks of the boundary-value solver",
                 "`kt.bvp` (multiple shooting on the director-frame Kirchhoff equations with"
                 " heyoka's variational Jacobians) and its conjugate-point stability test"
                 " against Euler's load, Michell's critical twist, the homogeneous helix,"
                 " the elliptic-integral elastica and the clamped-sliding column.", quick)
    rows: list[list[Any]] = []

    # ---------------------------------------------------------------- Euler
    fig = figure(figsize=(12, 8))
    ax_e = fig.add_subplot(2, 2, 1)
    for length, segs in ([(3.0, 1), (3.0, 3)] if quick else
                         [(3.0, 1), (3.0, 3), (10.0, 1), (10.0, 4), (20.0, 8)]):
        root, det = euler_load(length, segs)
        fe = 4 * math.pi**2 / length**2
        rel = abs(root - fe) / fe
        rows.append([f"Euler load, L = {length:g}, {segs} segment(s)", root, fe, rel, 1e-10])
        rep.check(f"Euler buckling L = {length:g}, K = {segs}", rel < 1e-10, fmt(rel))
        if segs == 1 and length == 3.0:
            fs = np.linspace(0.2, 2.2, 81) * fe
            ax_e.plot(fs / fe, [det(f) for f in fs])
            ax_e.axhline(0, color="k", lw=0.5)
            ax_e.axvline(1, color="r", ls=":", lw=1)
            ax_e.set_xlabel("F / (4 pi^2 B / L^2)")
            ax_e.set_ylabel("det of the planar Jacobi block")
            ax_e.set_title("Euler buckling, L = 3")

    # ---------------------------------------------------------------- Michell
    ax_m = fig.add_subplot(2, 2, 2)
    length = 10.0
    for link in ((2,) if quick else (2, 3)):
        gc = math.sqrt(3) / link
        g_found = golden(lambda g, lk=link: ring_q(g, lk, length), gc * 0.97, gc * 1.03,
                         tol=1e-12)
        omega_c = 2 * math.pi * link / length
        # Michell: Omega_c = sqrt(3) (2 pi / L) (B / C): the computed C gives Omega C / B
        found = omega_c * g_found / (2 * math.pi / length)
        rel = abs(found - math.sqrt(3)) / math.sqrt(3)
        rows.append([f"Michell: Omega C / B at (2 pi / L), Lk = {link}", found,
                     math.sqrt(3), rel, 1e-8])
        rep.check(f"Michell critical twist Lk = {link}", rel < 1e-8, fmt(rel))
        below = bvp(kt.Rod(kt.RodParameters(gamma0=gc * (1 - 2e-3))), length, Ring(link))
        above = bvp(kt.Rod(kt.RodParameters(gamma0=gc * (1 + 2e-3))), length, Ring(link))
        rep.check(f"Michell Lk = {link}: stable below, unstable above (conjugate points)",
                  below.stable is True and above.stable is False,
                  f"below: {below.stability_message}; above: {above.stability_message}")
        gs = gc * np.linspace(0.9, 1.1, 41 if not quick else 11)
        ax_m.semilogy(gs / gc, [ring_q(g, link, length) for g in gs], label=f"Lk = {link}")
    ax_m.axvline(1, color="r", ls=":", lw=1)
    ax_m.set_xlabel("Gamma0 / (sqrt(3) / Lk)")
    ax_m.set_ylabel("second-smallest / largest singular value of J(L)")
    ax_m.set_title("Michell's ring, L = 10")
    ax_m.legend()

    # ---------------------------------------------------------------- helix
    params = kt.RodParameters()
    for pitches in ((1.0,) if quick else (1.0, 3.0)):
        hx = helix_ends(params, 1.0)
        length = pitches * hx["pitch"] / abs(math.cos(float(kt.homogeneous.theta0(params))))
        hx = helix_ends(params, length)
        ends = Clamped(position=hx["position"], frame=hx["frame"])
        eq_exact = bvp(kt.Rod(params), length, ends, guess=(hx["force"], hx["m0"]),
                       max_iterations=0, stability=False)
        # no Newton step: the residual of the closed form's own start data
        res0 = eq_exact.residual
        rows.append([f"helix, {pitches:g} turn(s): residual of the closed form", res0, 0.0,
                     res0, 1e-13])
        rep.check(f"helix {pitches:g} turn(s) is an exact solution", res0 < 1e-13, fmt(res0))
        rng = np.random.default_rng(7)
        guess = (hx["force"] * (1 + 0.05 * rng.standard_normal(3)),
                 hx["m0"] * (1 + 0.05 * rng.standard_normal(3)))
        eq = bvp(kt.Rod(params), length, ends, guess=guess)
        err_n = float(np.abs(eq.force - hx["force"]).max() / abs(params.force))
        err_m = float(np.abs(eq.moment[0] - hx["m0"]).max() / np.abs(hx["m0"]).max())
        rows.append([f"helix, {pitches:g} turn(s): force and moment from a 5% guess",
                     max(err_n, err_m), 0.0, max(err_n, err_m), 1e-11])
        rep.check(f"helix {pitches:g} turn(s) recovered from a perturbed guess",
                  eq.ok and max(err_n, err_m) < 1e-11,
                  f"{eq.status}, {eq.iterations} iterations, error {fmt(max(err_n, err_m))},"
                  f" {eq.stability_message}")
        # the same rod from the Euler-angle orbit of kt.orbit as the guess
        o = kt.orbit(kt.Rod(params), (kt.homogeneous.theta0(params), 0.0), length, 11)
        eq_o = bvp(kt.Rod(params), length, ends, guess=o, stability=False)
        err_o = float(np.abs(eq_o.xyz[-1] - hx["position"]).max())
        rep.check(f"helix {pitches:g} turn(s) from kt.orbit as the guess", eq_o.ok
                  and eq_o.iterations <= 3, f"{eq_o.status} in {eq_o.iterations} iterations,"
                  f" end error {fmt(err_o)}")

    # ---------------------------------------------------------------- elastica
    ax_s = fig.add_subplot(2, 2, 3)
    for k in ((0.5,) if quick else (0.3, 0.5, 0.7, 0.9)):
        length = 1.0
        ref = elastica(k, length, np.array([0.0]))
        t0 = time.perf_counter()
        eq = bvp(kt.Rod(), length, Clamped(position=(0.0, 0.0, ref["distance"])),
                 guess=((0.0, 0.0, -0.97 * ref["force"]), (0.0, 0.97 * ref["m0"], 0.0)),
                 n_samples=101)
        dt = time.perf_counter() - t0
        exact = elastica(k, length, eq.s)
        err_shape = float(np.abs(eq.xyz - exact["xyz"]).max())
        err_f = abs(-eq.force[2] - ref["force"]) / ref["force"]
        err_m = abs(eq.moment[0, 1] - ref["m0"]) / ref["m0"]
        err = max(err_shape / length, err_f, err_m)
        rows.append([f"elastica k = {k:g}: shape (/L), force, m(0)", err, 0.0, err, 1e-12])
        rep.check(f"elastica k = {k:g} against the elliptic closed form", eq.ok and err < 1e-12,
                  f"shape {fmt(err_shape)}, force {fmt(err_f)}, moment {fmt(err_m)};"
                  f" {eq.iterations} iterations, {dt:.2f} s, {eq.stability_message}")
        if k <= 0.7:
            rep.check(f"elastica k = {k:g}: first mode stable", eq.stable is True,
                      eq.stability_message)
        else:
            # NOTE: the closed form says nothing about out-of-plane perturbations; at k = 0.9
            # (tangent turning by up to 128 degrees) the 3-D test finds one conjugate point,
            # the lateral (out-of-plane) instability of a strongly compressed clamped loop.
            rep.para(f"Elastica k = {k:g}: {eq.stability_message} (3-D perturbations; not"
                     " compared with a closed form).")
        ax_s.plot(eq.xyz[:, 0], eq.xyz[:, 2], label=f"k = {k:g}")
        ax_s.plot(exact["xyz"][::10, 0], exact["xyz"][::10, 2], "k.", ms=3)
    ax_s.set_aspect("equal")
    ax_s.set_xlabel("x")
    ax_s.set_ylabel("z")
    ax_s.set_title("clamped elastica (lines: kt.bvp; dots: elliptic functions)")
    ax_s.legend(fontsize=8)

    # ---------------------------------------------------------------- clamped-sliding
    ax_c = fig.add_subplot(2, 2, 4)
    length = 2.0
    fc = math.pi**2 / length**2
    ratios = (0.9, 1.5) if quick else (0.5, 0.9, 0.99, 1.01, 1.5, 3.0, 4.5)
    first = []
    for r in ratios:
        eq = bvp(kt.Rod(), length, Tweezers(force=-r * fc), guess=((0, 0, 0), (0, 0, 0)))
        expect = math.pi / math.sqrt(r * fc)
        if r < 1:
            rep.check(f"clamped-sliding F = {r:g} F_c stable", eq.stable is True,
                      eq.stability_message)
            first.append(math.nan)
            continue
        got = min(eq.conjugate_points) if eq.conjugate_points else math.nan
        rel = abs(got - expect) / expect
        first.append(got)
        rows.append([f"clamped-sliding F = {r:g} F_c: first conjugate point", got, expect,
                     rel, 1e-8])
        rep.check(f"clamped-sliding F = {r:g} F_c: conjugate point at pi sqrt(B/F), double",
                  rel < 1e-8 and eq.conjugate_points.count(got) == 2 and eq.stable is False,
                  f"{fmt(rel)}; {eq.stability_message}")
    rr = np.linspace(1.0, 5.0, 100)
    ax_c.plot(rr, np.minimum(math.pi / np.sqrt(rr * fc), length), "k-",
              label="pi sqrt(B/F)")
    ax_c.plot(ratios, first, "o", label="first conjugate point (kt.bvp)")
    ax_c.set_xlabel("F / (pi^2 B / L^2)")
    ax_c.set_ylabel("s*")
    ax_c.set_title("clamped-sliding column, L = 2")
    ax_c.legend(fontsize=8)

    # ---------------------------------------------------------------- the paper's rods
    for n_per in ((5,) if quick else (5, 10)):
        rod = kt.Rod.paper(omega_ratio=0.6, alpha=0.1)
        centre = min((c for c in kt.find_fixed_points(rod, theta_range=(1.2, 2.4))
                      if c.stability == "elliptic"), key=lambda c: abs(c.theta - rod.theta0))
        length = n_per * float(rod.period)
        o = kt.orbit(rod, (float(centre.theta), 0.0), length, 11)
        f0 = o.frame[0]
        ends = Clamped(position=f0 @ (o.xyz[-1] - o.xyz[0]), frame=o.frame[-1] @ f0.T)
        t0 = time.perf_counter()
        exact = bvp(rod, length, ends, guess=o, max_iterations=0, stability=False)
        # a different start: the homogeneous helix through theta0 (a rod of the same
        # constants, not the island centre), whose start force and moment differ
        helix_o = kt.orbit(kt.Rod(rod.params), (rod.theta0, 0.0), 1.0, 2)
        eq = bvp(rod, length, ends, guess=helix_o)
        dt = time.perf_counter() - t0
        n_ref, m_ref = exact.force, exact.moment[0]
        err = max(float(np.abs(eq.force - n_ref).max() / np.linalg.norm(n_ref)),
                  float(np.abs(eq.moment[0] - m_ref).max() / np.linalg.norm(m_ref)))
        rows.append([f"paper's rod (0.6 omega0, alpha 0.1), {n_per} periods: island centre"
                     " as a BVP", exact.residual, 0.0, err, 1e-9])
        rep.check(f"paper's rod, {n_per} periods: the island-centre orbit solves its BVP",
                  exact.residual < 1e-12, f"residual {fmt(exact.residual)}, L = {length:.6g},"
                  f" {exact.problem.n_segments} segments")
        rep.check(f"paper's rod, {n_per} periods: its ends select it from the helix's guess",
                  eq.ok and err < 1e-9, f"{eq.status} in {eq.iterations} iterations,"
                  f" {dt:.1f} s; error {fmt(err)}; {eq.stability_message}")

    rep.table(["quantity", "computed", "closed form", "relative error", "bound"], rows,
              "One table: each closed form beside the solver's number.")
    fig.tight_layout()
    return rep.write(fig)


if __name__ == "__main__":
    sys.exit(main(quick="--quick" in sys.argv))
