"""kt.orbit: shape reconstruction, closed forms of the homogeneous rod, the invariant K,
reversibility, the regularised pole, failure statuses and argument checks."""

from __future__ import annotations

import math

import heyoka as hy
import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import homogeneous as hom

EPS = np.finfo(float).eps


def test_homogeneous_orbit_matches_elliptic_closed_form() -> None:
    """E = 1: theta(s) against the heavy-top solution over 100 periods of theta."""
    params = kt.RodParameters()
    ell = hom.elliptic_orbit(params, 2.2, 0.0)
    s_end = 100 * ell.period
    o = kt.orbit(kt.Rod(params), (2.2, 0.0), s_end, 2001)
    assert o.ok, o.message
    err = np.max(np.abs(o.theta - ell.theta_at(o.s)))
    # ~2500 steps at tol = eps; the closed form itself is evaluated in double with a phase
    # lambda * s ~ 1e3, so ~1e-13 from each side
    assert err <= 1e-12, err
    p_err = np.max(np.abs(o.p_theta - ell.p_theta_at(o.s)))
    assert p_err <= 1e-12, p_err


def test_helix_centreline_matches_closed_form_at_s_1e4() -> None:
    params = kt.RodParameters()
    h = hom.helix(params)
    o = kt.orbit(kt.Rod(params), (h.theta0, 0.0), 1e4, 101)
    assert o.ok
    exact = h.centreline(o.s)
    rel = np.max(np.linalg.norm(o.xyz - exact, axis=1)) / np.linalg.norm(exact[-1])
    assert rel <= 1e-10, rel
    # the tangent stays at the helix angle, so theta does not move
    assert np.max(np.abs(o.theta - h.theta0)) <= 1e-12
    # geometry read off the numerical rod: radius from the distance to the axis; the axis
    # is e3 through the centre (0, radius * sign, 0) for psi(0) = 0
    centre = np.array([0.0, math.copysign(h.radius, h.psi_rate)])
    radius = np.linalg.norm(o.xyz[:, :2] - centre, axis=1)
    assert np.allclose(radius, h.radius, rtol=1e-10, atol=0)
    turns = o.psi[-1] / (2 * math.pi)
    assert o.xyz[-1, 2] / turns == pytest.approx(math.copysign(h.pitch, h.axial_rate), rel=1e-10)


def test_invariant_k_drift_over_1e4_periods(rod06: kt.Rod) -> None:
    o = kt.orbit(rod06, (2.08, 0.0), 1e4 * rod06.period, 201)
    assert o.ok, o.message
    # round-off accumulates over ~2.6e5 steps: a random walk of a few eps per step stays
    # far below the 1e-10 bound of the issue, linear growth would not
    assert o.k_drift <= 1e-10, o.k_drift


def test_k_is_conserved_in_real128() -> None:
    rod = kt.Rod.paper(omega_ratio=1.0, alpha=0.3)
    o = kt.orbit(rod, (2.0, 0.01), 5 * rod.period, 11, fp_type=hy.real128)
    assert o.ok
    assert o.K.dtype == np.dtype(hy.real128)
    assert o.k_drift <= 1e-30, o.k_drift


def test_forward_then_backward_returns_to_start(rod06: kt.Rod) -> None:
    s1 = 50 * rod06.period
    fwd = kt.orbit(rod06, (2.0, 0.01), s1, 2)
    back = kt.orbit(rod06, (fwd.theta[-1], fwd.p_theta[-1]), 0.0, 2, s_start=s1,
                    psi0=float(fwd.psi[-1]))
    assert back.ok
    assert abs(back.theta[-1] - 2.0) <= 1e-12
    assert abs(back.p_theta[-1] - 0.01) <= 1e-12
    assert abs(back.psi[-1]) <= 1e-10
    # the backward rod retraces the forward one: its end is minus the forward displacement
    assert np.allclose(back.xyz[-1], -fwd.xyz[-1], atol=1e-9)


def test_localised_orbit_reaches_the_regular_pole_without_nan() -> None:
    """a = b: the homoclinic orbit of the straight rod creeps towards theta = 0."""
    m, f = 0.1, 0.0138
    params = kt.RodParameters(p_psi=m, p_phi=m, force=f)
    loc = hom.localised_orbit(params)
    th0 = math.acos(m**2 / (2 * f) - 1)
    # the saddle at theta = 0 amplifies errors like exp(W s / 2) while theta decays like
    # exp(-W s / 2): stop where eps * exp(W s / 2) ~ 1e-11
    s_end = 2 * math.log(1e-11 / EPS) / loc.W
    o = kt.orbit(kt.Rod(params), (th0, 0.0), s_end, 401)
    assert o.ok, o.message
    assert np.all(np.isfinite(o.theta)) and np.all(np.isfinite(o.psi))
    assert o.theta[-1] < 1e-4  # close to the straight rod
    assert np.max(np.abs(o.theta - loc.theta_at(o.s))) <= 1e-10
    assert np.max(np.abs(o.p_theta - loc.p_theta_at(o.s))) <= 1e-10


def test_regularised_pole_carries_theta_through_zero() -> None:
    """a = b above the straight rod's level: theta passes through 0 and changes sign."""
    params = kt.RodParameters(p_psi=0.1, p_phi=0.1, force=0.0138)
    o = kt.orbit(kt.Rod(params), (0.5, -0.3), 30.0, 301)
    assert o.ok, o.message
    assert o.theta.min() < 0 < o.theta.max()
    assert np.all(np.isfinite(o.xyz))
    assert o.k_drift <= 1e-13


def test_orbit_failures_are_statuses(rod06: kt.Rod) -> None:
    o = kt.orbit(rod06, (2.0, 0.0), 10 * rod06.period, 5, max_steps=10)
    assert o.status == "max-steps"
    assert "max_steps" in o.message
    o = kt.orbit(rod06, (1e-160, 0.0), 100.0, 5)  # deep in the potential wall
    assert o.status == "non-finite"
    assert "non-finite" in o.message and "nan" not in o.message


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"initial": (math.nan, 0.0)}, "initial must be finite"),
        ({"initial": (2.0, math.inf)}, "initial must be finite"),
        ({"initial": (2.0, 0.0, 1.0)}, r"shape \(n, 2\)"),
        ({"initial": [[2.0, 0.0], [2.1, 0.0]]}, "one .theta, p_theta. pair"),
        ({"s_end": math.nan}, "s_end must be finite"),
        ({"n_samples": 1}, "n_samples must be >= 2"),
        ({"tol": -1.0}, "tol must be positive"),
        ({"fp_type": int}, "fp_type must be"),
        ({"fp_type": hy.real}, "needs prec"),
        ({"max_steps": 0}, "max_steps must be >= 1"),
    ],
)
def test_orbit_rejects_bad_arguments(rod06: kt.Rod, kwargs: dict, match: str) -> None:
    args = {"initial": (2.0, 0.0), "s_end": 10.0, "n_samples": 3}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        kt.orbit(rod06, args.pop("initial"), args.pop("s_end"), args.pop("n_samples"),
                 **args)


def test_orbit_in_arbitrary_precision_matches_real128(rod06: kt.Rod) -> None:
    s_end = 3 * rod06.period
    q = kt.orbit(rod06, (2.0, 0.0), s_end, 4, fp_type=hy.real128)
    r = kt.orbit(rod06, (2.0, 0.0), s_end, 4, fp_type=hy.real, prec=160)
    diff = max(abs(float(x) - float(y)) for x, y in zip(q.theta, r.theta, strict=True))
    assert diff <= 1e-31


def test_orbit_shape_does_not_loosen_the_tolerance_on_theta() -> None:
    """Regression: x, y, z and psi grow like s; unscaled in the state they loosened heyoka's
    error control on theta by the rod's length (1.2e-13 -> 2e-14 over 100 periods)."""
    params = kt.RodParameters()
    ell = kt.homogeneous.elliptic_orbit(params, 2.2, 0.0)
    o = kt.orbit(kt.Rod(params), (2.2, 0.0), 100 * ell.period, 501)
    assert np.max(np.abs(o.theta - ell.theta_at(o.s))) <= 6e-14
