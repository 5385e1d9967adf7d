"""Closed forms of the homogeneous rod against independent computations.

Independent references used here: mpmath numerical differentiation (mpmath.taylor), scipy's
DOP853 integration of Hamilton's equations, scipy quadrature, mpmath quadrature of the
tangent, and the analytic facts derived in the docstrings of kirchtaylor.homogeneous.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

from kirchtaylor import (
    PAPER_COEFFICIENTS,
    PAPER_THETA0,
    RodParameters,
    appendix_report,
    appendix_rows,
    helix_force,
)
from kirchtaylor import homogeneous as hom

PAPER = RodParameters()
SLOW = settings(max_examples=15, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@st.composite
def generic_params(draw: st.DrawFn) -> RodParameters:
    """Non-degenerate momenta and a force of either sign, with the helix away from the poles.

    The helix angle is drawn and the force derived from it, so every example is valid.
    """
    a = draw(st.floats(0.01, 1.0)) * draw(st.sampled_from([-1, 1]))
    b = draw(st.floats(-1.0, 1.0))
    assume(abs(abs(a) - abs(b)) > 1e-3)
    t0 = draw(st.floats(0.2, math.pi - 0.2))
    return RodParameters(p_psi=a, p_phi=b, force=helix_force(a, b, t0))


def _rhs(a: float, b: float, f: float):
    """Hamilton's equations for E = 1, with psi and z as extra states (PHYSICS.md)."""

    def rhs(_s: float, y: np.ndarray) -> list[float]:
        th, p = y[0], y[1]
        c, sn = math.cos(th), math.sin(th)
        return [p, f * sn - (a - b * c) * (b - a * c) / sn**3, (a - b * c) / sn**2, c]

    return rhs


def _integrate(params: RodParameters, y0: list[float], s_eval: np.ndarray):
    sol = solve_ivp(_rhs(params.p_psi, params.p_phi, params.force), (0, s_eval[-1]),
                    [*y0, 0.0, 0.0], method="DOP853", rtol=1e-13, atol=1e-13, t_eval=s_eval)
    assert sol.success
    return sol.y


# ------------------------------------------------------------------ eq. (5), omega0


def _eq5_check(params: RodParameters) -> None:
    with mpmath.workdps(50):  # arithmetic on the returned mpf values at their precision
        t0 = hom.theta0(params, dps=50)
        vpp = hom.potential_derivative(params, t0, 2, dps=50)
        eq5 = hom.omega0_eq5(params, dps=50)
        # eq. (5) sums terms of size b^2, 2|V| and 6|F|; at 50 digits (plus guard digits)
        # the identity must hold to 40 digits relative to that scale.
        v0 = hom.potential(params, t0, dps=50)
        scale = params.p_phi**2 + 2 * abs(v0) + 6 * abs(params.force)
        assert abs(eq5 - vpp) <= mpmath.mpf(10) ** -40 * scale
        assert abs(hom.omega0(params, dps=50) ** 2 - vpp) <= mpmath.mpf(10) ** -40 * scale


def test_eq5_is_curvature_for_the_paper():
    _eq5_check(PAPER)


@SLOW
@given(generic_params())
def test_eq5_is_curvature_hypothesis(params):
    _eq5_check(params)


@SLOW
@given(generic_params())
def test_curvature_at_critical_point_closed_form(params):
    # sin^4 V'' = (a^2 + b^2)(1 + 3c^2) - 2abc(3 + c^2) > 0: the uniqueness argument.
    with mpmath.workdps(40):
        a, b = mpmath.mpf(params.p_psi), mpmath.mpf(params.p_phi)
        t0 = hom.theta0(params, dps=40)
        c, s = mpmath.cos(t0), mpmath.sin(t0)
        closed = ((a * a + b * b) * (1 + 3 * c * c) - 2 * a * b * c * (3 + c * c)) / s**4
        vpp = hom.potential_derivative(params, t0, 2, dps=40)
        assert abs(closed - vpp) <= mpmath.mpf(10) ** -30 * abs(closed)
        assert closed > 0


def test_omega0_readings_for_the_paper():
    w = hom.omega0(PAPER)
    assert w == pytest.approx(math.sqrt(hom.omega0_eq5(PAPER)), rel=1e-14)
    # The two readings differ by a factor ~5: omega0 ~ 0.2024, eq. (5) ~ 0.0410.
    assert w == pytest.approx(0.20241068930351425, rel=1e-13)


# --------------------------------------------------------------- Taylor expansion


def test_theta0_is_the_appendix_angle():
    # The default force is inferred from theta0 = 2.043, so theta0 returns it (float force).
    assert hom.theta0(PAPER) == pytest.approx(PAPER_THETA0, abs=1e-14)
    assert hom.minima(PAPER) == [pytest.approx(PAPER_THETA0, abs=1e-14)]


@pytest.mark.parametrize("dps", [None, 50])
def test_c1_and_slope_vanish(dps):
    c = hom.potential_taylor(PAPER, 6, dps=dps)
    slope = hom.potential_derivative(PAPER, hom.theta0(PAPER, dps=dps), 1, dps=dps)
    # theta0 is located at the working precision (30 or 50 digits + guard); with
    # V'' ~ 0.04 the residual slope is ~ 10^-(digits) * V''. With dps=None the slope is
    # taken at theta0 rounded to a float: V'' * 2.043 * 2^-53 ~ 2e-17.
    assert abs(c[1]) <= (1e-28 if dps is None else mpmath.mpf(10) ** -48)
    assert abs(slope) <= (1e-16 if dps is None else mpmath.mpf(10) ** -48)


def test_coefficients_match_the_paper():
    c = hom.potential_taylor(PAPER, 6)
    for k, printed in PAPER_COEFFICIENTS.items():
        # The Appendix prints four decimals: half a unit in the last place.
        assert abs(c[k] - printed) <= 0.5e-4, (k, c[k], printed)
    assert c[0] == pytest.approx(hom.potential(PAPER, hom.theta0(PAPER)), rel=1e-15)


@pytest.mark.parametrize("about", [None, 1.3, 2.9])
def test_taylor_against_mpmath_numerical_differentiation(about):
    with mpmath.workdps(40):
        x0 = hom.theta0(PAPER, dps=40) if about is None else mpmath.mpf(about)
        # mpmath.diff raises the precision internally; V is evaluated at that precision.
        ref = mpmath.taylor(lambda t: hom.potential(PAPER, t, dps=mpmath.mp.dps), x0, 12)
        ours = hom.potential_taylor(PAPER, 12, dps=40, about=x0)
        assert len(ours) == 13
        for r, o in zip(ref, ours, strict=True):
            assert abs(r - o) <= mpmath.mpf(10) ** -35 * max(1, abs(r))


def test_taylor_order_zero_and_derivatives():
    assert hom.potential_taylor(PAPER, 0) == [pytest.approx(hom.potential(PAPER, 2.043))]
    with mpmath.workdps(30):
        for n in range(4):
            ref = mpmath.diff(lambda t: hom.potential(PAPER, t, dps=mpmath.mp.dps),
                              mpmath.mpf("1.7"), n)
            got = hom.potential_derivative(PAPER, mpmath.mpf("1.7"), n, dps=30)
            assert abs(ref - got) <= mpmath.mpf(10) ** -25 * max(1, abs(ref))


def test_potential_matches_the_direct_formula():
    a, b, f = PAPER.p_psi, PAPER.p_phi, PAPER.force
    for th in np.linspace(0.1, 3.0, 7):
        direct = (a - b * math.cos(th)) ** 2 / (2 * math.sin(th) ** 2) + f * math.cos(th)
        assert hom.potential(PAPER, th) == pytest.approx(direct, rel=1e-13)


def test_potential_at_poles():
    assert hom.potential(PAPER, 0.0) == math.inf
    with pytest.raises(ValueError, match="singular at theta"):
        hom.potential_derivative(PAPER, 0.0, 2)
    deg = RodParameters(p_psi=0.1, p_phi=0.1, force=0.004)
    assert hom.potential(deg, 0.0) == pytest.approx(0.004, rel=1e-15)  # V(0) = F


@settings(max_examples=40, deadline=None)
@given(st.one_of(st.integers(max_value=-1), st.floats(allow_nan=True), st.booleans(),
                 st.text(max_size=3), st.none()))
def test_potential_taylor_rejects_bad_order(order):
    with pytest.raises(ValueError, match=r"order must be an integer >= 0, but it is"):
        hom.potential_taylor(PAPER, order)


@settings(max_examples=20, deadline=None)
@given(st.one_of(st.integers(max_value=0), st.floats(), st.booleans()))
def test_bad_dps_rejected(dps):
    with pytest.raises(ValueError, match=r"dps must be None or a positive integer"):
        hom.theta0(PAPER, dps=dps)


@settings(max_examples=20, deadline=None)
@given(st.sampled_from([math.nan, math.inf, -math.inf]))
def test_potential_rejects_non_finite_theta(theta):
    with pytest.raises(ValueError, match="theta must be finite"):
        hom.potential(PAPER, theta)


# -------------------------------------------------------------------------- minima


@SLOW
@given(generic_params())
def test_minimum_is_global_and_critical(params):
    t0 = hom.theta0(params)
    assert hom.minima(params) == [pytest.approx(t0, abs=1e-13)]
    grid = np.linspace(1e-3, math.pi - 1e-3, 101)
    values = [hom.potential(params, t) for t in grid]
    # A coarse scan can only find values above the true minimum (up to rounding).
    assert min(values) >= hom.potential(params, t0) - 1e-14 * max(1.0, abs(min(values)))


def test_minima_degenerate_straight_rod_at_zero():
    m, f = 0.1, 0.004
    params = RodParameters(p_psi=m, p_phi=m, force=f)
    helix_angle = math.acos(-1 + m / math.sqrt(f))  # root of F (1 + u)^2 = M^2
    # The brief expected "straight rod at 0 plus helix"; that cannot happen: the straight
    # rod has V''(0) = M^2/4 - F, negative whenever the helix exists (M^2 < 4F), so it is
    # a maximum (the saddle of the localised orbit) and only the helix is a minimum.
    assert hom.minima(params) == [pytest.approx(helix_angle, abs=1e-14)]
    assert hom.potential_derivative(params, 0.0, 1) == pytest.approx(0.0, abs=1e-30)
    assert hom.potential_derivative(params, 0.0, 2) == pytest.approx(m * m / 4 - f, rel=1e-14)


def test_minima_degenerate_straight_rod_at_pi_with_tension():
    m, f = 0.1, -0.004
    params = RodParameters(p_psi=m, p_phi=-m, force=f)
    helix_angle = math.pi - math.acos(-1 + m / math.sqrt(-f))  # mirror image of the above
    assert hom.minima(params) == [pytest.approx(helix_angle, abs=1e-14)]
    assert hom.potential_derivative(params, math.pi, 2) == pytest.approx(
        m * m / 4 + f, rel=1e-10)
    assert hom.theta0(params) == pytest.approx(helix_angle, abs=1e-14)


@pytest.mark.parametrize("m2_over_f", [9.0, 4.0])
def test_straight_rod_is_a_minimum_without_helix(m2_over_f):
    # RodParameters refuses these (no helix), so the raw routine is exercised directly.
    # M^2 = 4F is the marginal case: V'' = 0 and V ~ (F/8) theta^4 (a quartic minimum).
    with mpmath.workdps(40):
        f = mpmath.mpf("0.01")
        m = mpmath.sqrt(m2_over_f * f)
        assert hom._minima(m, m, f) == [0]
        assert hom._minima(m, -m, -f) == [mpmath.pi]


# ------------------------------------------------------------- force_for_theta0


@SLOW
@given(generic_params(), st.floats(0.2, math.pi - 0.2))
def test_force_for_theta0_round_trip(params, angle):
    f = hom.force_for_theta0(params, angle)
    assert f == pytest.approx(helix_force(params.p_psi, params.p_phi, angle), rel=1e-12)
    assert hom.theta0(params.replace(force=f)) == pytest.approx(angle, abs=1e-12)


def test_default_force_is_the_inferred_one():
    assert hom.force_for_theta0(PAPER, PAPER_THETA0) == pytest.approx(PAPER.force, rel=1e-15)


@settings(max_examples=30, deadline=None)
@given(st.one_of(st.floats(max_value=0.0), st.floats(min_value=3.1416),  # > pi
                 st.sampled_from([math.nan, math.inf, -math.inf])))
def test_force_for_theta0_rejects_bad_angles(angle):
    with pytest.raises(ValueError, match=r"theta0 must (be finite|lie strictly inside)"):
        hom.force_for_theta0(PAPER, angle)


def test_force_for_theta0_rejects_an_unrepresentable_force():
    # Near the pole F ~ -(a - b)^2 / theta^4 overflows a float: RodParameters refuses it.
    with pytest.raises(ValueError, match=r"is not valid: force must be finite"):
        hom.force_for_theta0(PAPER, 1e-90)


# --------------------------------------------------------------------------- helix


def _frenet_from_curve(params: RodParameters, s0: float):
    """Curvature, torsion and the curve, with x(s) from mpmath quadrature of the tangent
    (psi' from Hamilton's equation) and derivatives by central differences at 40 digits."""
    a, b = params.p_psi, params.p_phi
    with mpmath.workdps(40):
        th = hom.theta0(params, dps=40)
        w = (a - b * mpmath.cos(th)) / mpmath.sin(th) ** 2

        def x(s):
            return [mpmath.quad(lambda t: mpmath.sin(th) * mpmath.cos(w * t), [0, s]),
                    mpmath.quad(lambda t: mpmath.sin(th) * mpmath.sin(w * t), [0, s]),
                    mpmath.cos(th) * s]

        h = mpmath.mpf("1e-8")
        pts = [x(s0 + k * h) for k in (-2, -1, 0, 1, 2)]
        d1 = [(p[3] - p[1]) / (2 * h) for p in zip(*pts, strict=True)]
        d2 = [(p[3] - 2 * p[2] + p[1]) / h**2 for p in zip(*pts, strict=True)]
        d3 = [(p[4] - 2 * p[3] + 2 * p[1] - p[0]) / (2 * h**3) for p in zip(*pts, strict=True)]
        cross = [d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2],
                 d1[0] * d2[1] - d1[1] * d2[0]]
        n2 = sum(c * c for c in cross)
        speed = mpmath.sqrt(sum(d * d for d in d1))
        kappa = mpmath.sqrt(n2) / speed**3
        tau = sum(c * d for c, d in zip(cross, d3, strict=True)) / n2
        return float(kappa), float(tau), [float(v) for v in pts[2]]


@pytest.mark.parametrize("angle", [PAPER_THETA0, 1.0])
def test_helix_geometry_from_the_curve(angle):
    params = PAPER.replace(force=hom.force_for_theta0(PAPER, angle))
    hx = hom.helix(params)
    kappa, tau, x0 = _frenet_from_curve(params, 3.7)
    # Central differences with h = 1e-8 at 40 digits: truncation ~h^2 ~ 1e-16, rounding
    # ~1e-40/h^3 = 1e-16, so 1e-10 is a wide margin.
    assert hx.curvature == pytest.approx(kappa, rel=1e-10)
    assert hx.torsion == pytest.approx(tau, rel=1e-10)
    assert hx.handedness == ("right" if tau > 0 else "left")
    np.testing.assert_allclose(hx.centreline(3.7), x0, rtol=0, atol=1e-13)

    # Radius and pitch from a fit of sampled points of the curve: an algebraic circle fit of
    # the projection on the force axis, and the axial rise per turn of the polar angle.
    s = np.linspace(0.0, 40.0, 81)
    pts = hx.centreline(s)
    xs, ys = pts[:, 0], pts[:, 1]
    design = np.column_stack([xs, ys, np.ones_like(xs)])
    cx2, cy2, k = np.linalg.lstsq(design, xs**2 + ys**2, rcond=None)[0]
    cx, cy = cx2 / 2, cy2 / 2
    assert hx.radius == pytest.approx(math.sqrt(k + cx**2 + cy**2), rel=1e-10)
    phase = np.unwrap(np.arctan2(ys - cy, xs - cx))
    turn_rate = np.polyfit(s, phase, 1)[0]
    rise_rate = np.polyfit(s, pts[:, 2], 1)[0]
    assert hx.pitch == pytest.approx(abs(2 * math.pi * rise_rate / turn_rate), rel=1e-10)
    # Right-handed: the curve turns counter-clockwise about the direction it advances in.
    assert hx.handedness == ("right" if turn_rate * rise_rate > 0 else "left")
    assert hx.axial_rate == pytest.approx(rise_rate, rel=1e-12)


def test_paper_helix_is_left_handed_and_a_circle_has_no_handedness():
    assert hom.helix(PAPER).handedness == "left"
    # M/sqrt(F) = 1 exactly in binary puts the helix at u = 0, theta0 = pi/2: a circle.
    circle = hom.helix(RodParameters(p_psi=0.5, p_phi=0.5, force=0.25))
    assert circle.handedness == "none"
    assert circle.radius == pytest.approx(1 / circle.psi_rate, rel=1e-15)
    assert circle.pitch == pytest.approx(0.0, abs=1e-30)
    # Zero force with |p_psi| < |p_phi|: V = (a - b c)^2/(2 s^2) vanishes at cos = a/b,
    # where psi' = 0: a straight rod tilted from the axis.
    straight = hom.helix(RodParameters(p_psi=0.1, p_phi=0.3, force=0.0))
    assert straight.theta0 == pytest.approx(math.acos(1 / 3), abs=1e-15)
    assert straight.psi_rate == 0.0 and straight.radius == math.inf
    assert straight.handedness == "none"


# ----------------------------------------------------------------- elliptic orbit


def test_jacobi_functions_match_mpmath():
    for m in (0.0, 0.3, 0.9, 0.999):
        k = float(mpmath.ellipk(m))
        u = np.linspace(-k, k, 41)
        sn, cn, dn = hom._jacobi(u, m)
        for ui, a, b, c in zip(u, sn, cn, dn, strict=True):
            assert a == pytest.approx(float(mpmath.ellipfun("sn", ui, m)), abs=2e-14)
            assert b == pytest.approx(float(mpmath.ellipfun("cn", ui, m)), abs=2e-14)
            assert c == pytest.approx(float(mpmath.ellipfun("dn", ui, m)), abs=2e-14)


CASES = [
    (PAPER, 2.1, 0.0),
    (PAPER, 2.0, 0.03),
    (PAPER, 2.3, -0.05),
    (PAPER, 1.2, 0.0),
    (RodParameters(p_psi=0.3, p_phi=0.1, force=0.5), 2.5, -0.4),
    (RodParameters(p_psi=0.086, p_phi=-0.043, force=-PAPER.force), 1.0, 0.02),  # tension
    (RodParameters(p_psi=0.1, p_phi=0.1, force=0.004), 1.5, 0.0),  # through theta = 0
    (RodParameters(p_psi=0.1, p_phi=0.1, force=0.004), 1.2, 0.01),  # u3 = 1: below it
]


@pytest.mark.parametrize(("params", "theta", "p"), CASES)
def test_elliptic_orbit_against_dop853(params, theta, p):
    o = hom.elliptic_orbit(params, theta, p)
    assert o.theta_at(0.0) == pytest.approx(theta, abs=1e-14)
    assert o.p_theta_at(0.0) == pytest.approx(p, abs=1e-14)
    s = np.linspace(0.0, 3 * o.period, 241)
    ref = _integrate(params, [theta, p], s)
    # DOP853 at rtol = atol = 1e-13 over three periods (a few hundred units of arc length)
    # accumulates ~1e-11; the closed form is accurate to ~1e-14.
    np.testing.assert_allclose(o.theta_at(s), ref[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(o.p_theta_at(s), ref[1], rtol=0, atol=1e-9)
    # cos(theta) is periodic with the stated period (theta itself changes sign on orbits
    # through the regular pole of the degenerate case).
    np.testing.assert_allclose(np.cos(o.theta_at(s + o.period)), np.cos(o.theta_at(s)),
                               rtol=0, atol=1e-12)
    # psi and z by incomplete elliptic integrals (slow: a subsample).
    sub = slice(0, None, 24)
    np.testing.assert_allclose(o.psi_at(s[sub]), ref[2][sub], rtol=0, atol=1e-9)
    np.testing.assert_allclose(o.z_at(s[sub]), ref[3][sub], rtol=0, atol=1e-9)


@pytest.mark.parametrize(("params", "theta", "p"), CASES[:6])
def test_advances_against_quadrature(params, theta, p):
    o = hom.elliptic_orbit(params, theta, p)
    a, b = params.p_psi, params.p_phi

    def psi_rate(s: float) -> float:
        th = float(o.theta_at(s))
        return (a - b * math.cos(th)) / math.sin(th) ** 2

    psi, err = quad(psi_rate, 0.0, o.period, epsabs=1e-13, epsrel=1e-13, limit=200)
    # Adaptive Gauss-Kronrod on a smooth periodic integrand: error estimate ~1e-13.
    assert o.psi_advance == pytest.approx(psi, abs=1e-10)
    z, _ = quad(lambda s: math.cos(float(o.theta_at(s))), 0.0, o.period,
                epsabs=1e-13, epsrel=1e-13, limit=200)
    assert o.z_advance == pytest.approx(z, abs=1e-10)


def test_period_tends_to_small_oscillation_limit():
    t0, w0 = hom.theta0(PAPER), hom.omega0(PAPER)
    limit = 2 * math.pi / w0
    amps = np.array([3e-2, 1e-2, 3e-3, 1e-3])
    errs = np.array([abs(hom.elliptic_orbit(PAPER, t0 + d).period - limit) for d in amps])
    assert np.all(np.diff(errs) < 0)  # monotone approach
    # Anharmonic correction: T - T0 is analytic in the energy, ~ amplitude^2.
    slope = np.polyfit(np.log(amps), np.log(errs), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.05)
    ratios = errs / amps**2
    assert ratios.max() / ratios.min() < 1.2


def test_elliptic_orbit_at_the_helix_is_the_helix():
    t0 = hom.theta0(PAPER)
    o = hom.elliptic_orbit(PAPER, t0, 0.0)
    hx = hom.helix(PAPER)
    assert o.u2 - o.u1 == pytest.approx(0.0, abs=1e-15)
    assert o.period == pytest.approx(2 * math.pi / hom.omega0(PAPER), rel=1e-13)
    assert o.psi_advance == pytest.approx(hx.psi_rate * o.period, rel=1e-13)
    assert o.z_advance == pytest.approx(hx.axial_rate * o.period, rel=1e-13)
    s = np.linspace(0, 100, 11)
    np.testing.assert_allclose(o.theta_at(s), t0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(o.p_theta_at(s), 0.0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(o.psi_at(s[:3]), hx.psi_rate * s[:3], rtol=1e-12, atol=1e-14)


def test_elliptic_orbit_roots_and_energy():
    o = hom.elliptic_orbit(PAPER, 2.2, 0.01, dps=40)
    assert -1 <= o.u1 <= math.cos(2.2) <= o.u2 <= 1 < o.u3
    with mpmath.workdps(40):
        h = mpmath.mpf(0.01) ** 2 / 2 + hom.potential(PAPER, 2.2, dps=40)
        assert abs(o.energy - h) < mpmath.mpf(10) ** -38
        a, b, f = (mpmath.mpf(x) for x in (PAPER.p_psi, PAPER.p_phi, PAPER.force))
        for u in (o.u1, o.u2, o.u3):  # roots of 2(h - F u)(1 - u^2) - (a - b u)^2
            assert abs(2 * (h - f * u) * (1 - u * u) - (a - b * u) ** 2) < mpmath.mpf(10) ** -38


def test_elliptic_orbit_rejects_bad_input():
    with pytest.raises(ValueError, match=r"theta must lie strictly inside \(0, pi\)"):
        hom.elliptic_orbit(PAPER, 3.5)
    with pytest.raises(ValueError, match="p_theta must be finite"):
        hom.elliptic_orbit(PAPER, 2.0, math.nan)
    with pytest.raises(ValueError, match="non-zero force"):
        hom.elliptic_orbit(PAPER.replace(force=0.0), 2.0)
    deg = RodParameters(p_psi=0.1, p_phi=0.1, force=0.004)
    lo = hom.localised_orbit(deg, dps=100)  # u0 to 100 digits: h = F to 100 digits
    with mpmath.workdps(100):
        on_separatrix = mpmath.acos(lo.u0)
    with pytest.raises(ValueError, match="separatrix"):
        hom.elliptic_orbit(deg, on_separatrix, 0.0)


# ---------------------------------------------------------------- localised orbit


@pytest.mark.parametrize("pole", [1, -1])
def test_localised_orbit_solves_the_regularised_ode(pole):
    m, f = 0.1, 0.004 * pole
    params = RodParameters(p_psi=m, p_phi=pole * m, force=f)
    o = hom.localised_orbit(params)
    assert o.u0 == pytest.approx(m * m / (2 * abs(f)) - 1, rel=1e-15)
    assert o.W == pytest.approx(math.sqrt(4 * abs(f) - m * m), rel=1e-15)
    s = np.linspace(-150.0, 150.0, 61)
    th, p = o.theta_at(s), o.p_theta_at(s)
    assert th[30] == pytest.approx(math.acos(pole * o.u0), abs=1e-15)

    # Regularised right-hand sides: with v = pole*cos(theta) and q = sin(theta),
    # (a - b c)/s^2 = M/(1 + v) and (a - b c)(b - a c)/s^3 = pole*M^2 q/(1 + v)^2.
    v, q = pole * np.cos(th), np.sin(th)
    accel = f * q - pole * m * m * q / (1 + v) ** 2
    h = 1e-4
    # Central differences with h = 1e-4: truncation ~h^2 |theta'''| ~ 1e-10, rounding
    # ~1e-16/h = 1e-12.
    np.testing.assert_allclose((o.theta_at(s + h) - o.theta_at(s - h)) / (2 * h), p,
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose((o.p_theta_at(s + h) - o.p_theta_at(s - h)) / (2 * h), accel,
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(o.psi_rate_at(s), m / (1 + v), rtol=1e-13)
    np.testing.assert_allclose((o.psi_at(s + h) - o.psi_at(s - h)) / (2 * h),
                               o.psi_rate_at(s), rtol=0, atol=1e-9)
    np.testing.assert_allclose((o.z_at(s + h) - o.z_at(s - h)) / (2 * h), np.cos(th),
                               rtol=0, atol=1e-9)
    # On the level of the straight rod: p^2/2 + V = V(pole) = F*pole.
    energy = p**2 / 2 + np.array([hom.potential(params, t) for t in th])
    np.testing.assert_allclose(energy, f * pole, rtol=0, atol=1e-15)
    # Exponential approach to the pole keeps relative accuracy (no acos cancellation).
    far = o.theta_at(np.array([400.0]))
    gap = far[0] if pole > 0 else math.pi - far[0]
    expected = 2 * math.asin(math.sqrt((1 - o.u0) / 2) / math.cosh(o.W * 200.0))
    assert gap == pytest.approx(expected, rel=1e-13)


def test_localised_orbit_against_dop853():
    m, f = 0.1, 0.004
    params = RodParameters(p_psi=m, p_phi=m, force=f)
    o = hom.localised_orbit(params)
    s = np.linspace(0.0, 60.0, 61)
    ref = _integrate(params, [float(o.theta_at(0.0)), 0.0], s)
    np.testing.assert_allclose(o.theta_at(s), ref[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(o.psi_at(s), ref[2], rtol=0, atol=1e-9)


def test_localised_orbit_needs_degenerate_momenta():
    with pytest.raises(ValueError, match=r"needs \|p_psi\| = \|p_phi\|"):
        hom.localised_orbit(PAPER)


# --------------------------------------------------------------------- appendix


def test_appendix_rows_and_report():
    rows = {r["name"]: r for r in appendix_rows(order=8, dps=30)}
    assert set(PAPER_COEFFICIENTS) <= {int(k[1:]) for k in rows if k.startswith("c")}
    for k in PAPER_COEFFICIENTS:
        assert rows[f"c{k}"]["agrees"] is True
    assert rows["c7"]["paper"] is None and rows["c7"]["agrees"] is None
    assert rows["omega0_eq5"]["computed"] == pytest.approx(
        rows["omega0_sqrt"]["computed"] ** 2, rel=1e-14)
    assert "inferred" in rows["force"]["description"]
    text = appendix_report()
    assert "5 of 5 printed coefficients agree" in text
    assert "inferred from the Appendix" in text
    other = appendix_report(PAPER.replace(force=0.02), order=3)
    assert "given by the caller" in other and "NO" in other
