"""Periodic orbits of the strobe map: Newton's method, the monodromy matrix, the symmetric
search.

Independent references: the strobe map itself (`kirchtaylor.strobe`, a different code path:
events/grid on the plain equations, no variational equations), integrated in real128 for the
precision check; central finite differences of it for the monodromy; numpy's determinant.
"""

from __future__ import annotations

import math

import heyoka as hy
import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import PeriodicOrbit, classify, find_fixed_points, fixed_point

EPS = float(np.finfo(float).eps)


@pytest.fixture(scope="module")
def main06(rod06: kt.Rod) -> PeriodicOrbit:
    """The centre of the large island at omega/omega0 = 0.6."""
    po = fixed_point(rod06, (2.0, 0.0))
    assert po.converged, po.message
    return po


def _map(rod: kt.Rod, x: np.ndarray, k: int = 1, **kw: object) -> np.ndarray:
    """P^j(x), j = 0..k, from the plain strobe map (no variational equations)."""
    sm = kt.strobe(rod, np.atleast_2d(x), k, method="grid", **kw)
    assert sm.ok, sm.message
    return sm.points[0]


def test_fixed_point_matches_real128_map(rod06: kt.Rod, main06: PeriodicOrbit) -> None:
    # One Newton step on the real128 map from the double fixed point, with the double
    # monodromy: the Jacobian's error (~1e-13) times a residual of ~1e-15 leaves x_q the
    # real128 fixed point to ~1e-28, so |x_q - x_d| is the error of the double result.
    q = hy.real128
    x_d = np.array([q(repr(float(v))) for v in main06.x], dtype=object)
    f_q = _map(rod06, x_d, fp_type=q)[1] - x_d
    a = main06.monodromy.astype(float) - np.eye(2)
    dx = np.linalg.solve(a, np.array([float(v) for v in f_q]))
    x_q = x_d - np.array([q(repr(float(v))) for v in dx], dtype=object)
    # the real128 residual at x_q is far below double rounding: x_q is the fixed point
    r_q = _map(rod06, x_q, fp_type=q)[1] - x_q
    assert max(abs(float(v)) for v in r_q) <= 1e-25
    # the double Newton result agrees with it to <= 1e-12 (expected: a few ulps times
    # |(M - I)^-1| ~ 1, about 1e-15)
    assert max(abs(float(v)) for v in x_q - x_d) <= 1e-12
    assert abs(main06.theta - 2.08) < 0.01  # the paper's island centre at 0.6 omega0
    assert main06.stability == "elliptic"


@pytest.mark.parametrize("omega_ratio, guess", [(0.6, (2.0, 0.0)), (0.82, (0.6, 0.0))])
def test_monodromy_matches_finite_differences(omega_ratio: float,
                                              guess: tuple[float, float]) -> None:
    rod = kt.Rod.paper(omega_ratio, 0.1)
    po = fixed_point(rod, guess)
    assert po.converged, po.message
    # central differences with h = 1e-5: truncation ~h^2 |P'''| ~ 1e-10, rounding
    # ~eps/h ~ 1e-11, both far below the 1e-7 asserted
    h = 1e-5
    x = po.x
    seeds = np.array([x + [h, 0], x - [h, 0], x + [0, h], x - [0, h]])
    sm = kt.strobe(rod, seeds, 1, method="grid")
    p1 = sm.points[:, 1].astype(float)
    fd = np.c_[(p1[0] - p1[1]) / (2 * h), (p1[2] - p1[3]) / (2 * h)]
    m = po.monodromy.astype(float)
    assert np.abs(fd - m).max() <= 1e-7 * max(1.0, np.abs(m).max())
    assert po.trace == pytest.approx(np.trace(m), abs=1e-14)
    assert po.stability == classify(np.trace(fd))
    assert po.residue == pytest.approx((2 - po.trace) / 4)
    assert np.prod(po.multipliers) == pytest.approx(1.0, abs=1e-12)


def test_det_monodromy_is_one(rod082: kt.Rod) -> None:
    orbits = find_fixed_points(rod082, theta_range=(0.3, 2.75))
    assert len(orbits) >= 3
    for po in orbits:
        assert po.converged, po.message
        det = float(np.linalg.det(po.monodromy.astype(float)))
        assert abs(det - 1) <= 1e-12
        assert po.det_error <= 1e-12
        assert po.det_error == pytest.approx(abs(det - 1), abs=4 * EPS * np.abs(
            po.monodromy.astype(float)).max() ** 2)


def test_newton_converges_quadratically(rod06: kt.Rod) -> None:
    po = fixed_point(rod06, (1.9, 0.02))
    assert po.converged, po.message
    r = po.residual_history
    assert len(r) == po.iterations + 1 and r[-1] == po.residual
    # pairs in the asymptotic regime, above the rounding floor of the map (~eps |M| |x|)
    floor = 100 * EPS * 2.1 * np.abs(po.monodromy.astype(float)).max()
    pairs = [(r[n], r[n + 1]) for n in range(len(r) - 1) if r[n] <= 0.05 and r[n + 1] > floor]
    assert len(pairs) >= 2
    assert min(a for a, _ in pairs) <= 1e-3
    # quadratic: r_{n+1} <= C r_n^2 with one C for all n (C ~ |D^2 P| |(M - I)^-1| / 2 is
    # O(1) for this well-conditioned elliptic point); a linearly converging iteration with
    # rate q has r_{n+1}/r_n^2 = q/r_n > 10 once r_n <= 1e-3, for any q > 1e-2
    for a, b in pairs:
        assert b <= 10 * a**2
    assert po.residual <= 8 * EPS * 2.1 * max(1.0, np.abs(po.monodromy.astype(float)).sum(1).max())


def test_guess_anywhere_in_the_island_converges(rod06: kt.Rod, main06: PeriodicOrbit) -> None:
    # guesses spread over the large island of Fig. 1 (its invariant circles reach theta ~
    # 1.2 and |P_theta| ~ 0.1 at omega = 0.6 omega0)
    for g in [(1.3, 0.0), (1.6, 0.08), (2.35, -0.06), (2.0, -0.1), (2.45, 0.0)]:
        po = fixed_point(rod06, g)
        assert po.converged, (g, po.message)
        assert np.abs(po.x - main06.x).max() <= 1e-12


def test_no_fixed_point_is_an_outcome(rod06: kt.Rod) -> None:
    po = fixed_point(rod06, (2.0, 0.0), max_iter=1)
    assert not po.converged
    assert "max_iter" in po.message


def test_symmetric_search_finds_every_sign_change(rod082: kt.Rod) -> None:
    lo, hi = 0.3, 2.75
    orbits = find_fixed_points(rod082, theta_range=(lo, hi))
    # an independent, three times finer scan of P_theta after half a period
    th = np.linspace(lo, hi, 3000)
    sm = kt.strobe(rod082, np.c_[th, 0 * th], 1, period=rod082.period / 2, method="event")
    g = sm.points[:, 1, 1].astype(float)
    n_changes = int(np.sum(np.sign(g[:-1]) != np.sign(g[1:])))
    assert len(orbits) == n_changes >= 3
    thetas = [po.theta for po in orbits]
    assert thetas == sorted(thetas)
    for po in orbits:
        assert po.symmetry == "0" and po.p_theta == pytest.approx(0.0, abs=1e-14)
        # reversibility: P_theta vanishes again half a period later
        half = kt.map_jacobian(rod082, po.x, 0.5)
        assert half.status == "ok" and abs(half.x[1]) <= 1e-12
        assert np.abs(_map(rod082, po.x)[1].astype(float) - po.x).max() <= 1e-12
    # a fixed point born just below 0.82 omega0 (the left island) and its hyperbolic twin
    left = [po for po in orbits if po.theta < 1.0]
    assert sorted(po.stability for po in left) == ["elliptic", "hyperbolic"]


def test_period_two_search(rod06: kt.Rod, main06: PeriodicOrbit) -> None:
    orbits = find_fixed_points(rod06, 2, theta_range=(0.3, 2.75), n_grid=500)
    assert orbits
    lines = {po.symmetry for po in orbits}
    assert lines <= {"0", "T/2"}
    for po in orbits:
        assert po.converged, po.message
        pts = _map(rod06, po.x, 2).astype(float)
        assert np.abs(pts[2] - pts[0]).max() <= 1e-11  # P^2(x) = x
        assert np.abs(pts[1] - pts[0]).max() > 1e-6  # not a fixed point
        assert np.abs(po.points.astype(float) - pts[:2]).max() <= 1e-11
        if po.symmetry == "T/2":
            # symmetric about s = T/2: P(x) is the mirror image R x of x
            assert pts[1] == pytest.approx(pts[0] * [1, -1], abs=1e-11)
    # the period-1 point solves the period-2 equation too, but is removed
    assert all(np.abs(po.points.astype(float) - main06.x).max(1).min() > 1e-6
               for po in orbits)
    # each orbit once: no orbit contains another's point
    for i, a in enumerate(orbits):
        for b in orbits[i + 1:]:
            d = np.abs(a.points.astype(float)[:, None] - b.points.astype(float)[None])
            assert d.max(-1).min() > 1e-6


def test_shape_of_a_fixed_point(main06: PeriodicOrbit) -> None:
    o = main06.shape(n_samples=201)
    assert o.ok
    assert o.xyz.shape == (201, 3)
    assert o.s[-1] == pytest.approx(main06.rod.period)
    # a fixed point of the strobe map is a periodic orbit of the rod
    assert abs(float(o.theta[-1]) - main06.theta) <= 1e-12
    assert abs(float(o.p_theta[-1]) - main06.p_theta) <= 1e-12


def test_profile_that_is_not_even() -> None:
    params = kt.RodParameters()
    w0 = kt.Rod(params).omega0
    rod = kt.Rod(params, kt.FourierModulus(omega=0.6 * w0, cos_coeffs=(0.08,),
                                            sin_coeffs=(0.05,)))
    with pytest.raises(ValueError, match="not even"):
        find_fixed_points(rod)
    orbits = find_fixed_points(rod, method="grid", theta_range=(1.5, 2.5), n_grid=12,
                               p_range=(-0.1, 0.1), n_p=9)
    assert orbits
    for po in orbits:
        assert po.converged and po.symmetry is None
        assert np.abs(_map(rod, po.x)[1].astype(float) - po.x).max() <= 1e-12
    # without the symmetry the centre of the large island leaves P_theta = 0
    centre = min(orbits, key=lambda q: abs(q.theta - 2.08))
    assert centre.stability == "elliptic" and abs(centre.p_theta) > 1e-6


def test_classify() -> None:
    assert classify(1.999) == "elliptic"
    assert classify(-1.999) == "elliptic"
    assert classify(2.001) == "hyperbolic"
    assert classify(-2.001) == "flip"
    assert classify(2 + 1e-12) == "parabolic"
    assert classify(-2 - 1e-3, parabolic_tol=1e-2) == "parabolic"
    with pytest.raises(ValueError, match="trace must be finite"):
        classify(math.nan)


def test_bad_inputs(rod06: kt.Rod) -> None:
    with pytest.raises(ValueError, match="homogeneous rod"):
        fixed_point(kt.Rod(), (2.0, 0.0))
    with pytest.raises(ValueError, match="guess must have shape"):
        fixed_point(rod06, (2.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="guess must be finite"):
        fixed_point(rod06, (math.nan, 0.0))
    with pytest.raises(ValueError, match="order must be >= 1"):
        fixed_point(rod06, (2.0, 0.0), order=0)
    with pytest.raises(ValueError, match="trust_radius must be positive"):
        fixed_point(rod06, (2.0, 0.0), trust_radius=-1.0)
    with pytest.raises(ValueError, match="rod must be a Rod"):
        find_fixed_points("rod")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="theta_range must satisfy"):
        find_fixed_points(rod06, theta_range=(2.0, 1.0))
    with pytest.raises(ValueError, match="method must be"):
        find_fixed_points(rod06, method="newton")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="n_grid must be >= 2"):
        find_fixed_points(rod06, n_grid=1)


def test_pair_of_orbits_closer_than_the_grid_below_a_fold() -> None:
    """Issue 22: 1e-10 below the fold at omega/omega0 = 0.92224604795 (alpha = 0.1; the
    fold from the omega continuation is at 0.9222460479395) the elliptic orbit and its
    hyperbolic twin are ~1.5e-5 apart, 200 times closer than the default grid: both are
    found, and above the fold neither is."""
    w_fold = 0.92224604795
    below = kt.find_fixed_points(kt.Rod.paper(w_fold - 1e-10, 0.1), theta_range=(2.0, 2.6))
    near = [po for po in below if abs(float(po.theta_line) - 2.29385) < 1e-3]
    assert sorted(po.stability for po in near) == ["elliptic", "hyperbolic"]
    assert all(po.converged and po.residual < 1e-13 for po in near)
    gap = abs(float(near[0].theta_line) - float(near[1].theta_line))
    assert 5e-6 < gap < 5e-5
    # the traces straddle 2 by O(gap) (1.3e-5 measured): the fold is a double root of G
    assert sorted(np.sign([po.trace - 2 for po in near])) == [-1, 1]
    assert all(abs(po.trace - 2) < 1e-4 for po in near)
    above = kt.find_fixed_points(kt.Rod.paper(w_fold + 1e-9, 0.1), theta_range=(2.0, 2.6))
    assert not [po for po in above if abs(float(po.theta_line) - 2.29385) < 1e-2]


def test_fixed_point_reports_how_far_it_went(rod06: kt.Rod) -> None:
    near = fixed_point(rod06, (2.08, 0.0))
    assert near.converged and near.distance < 0.01
    assert f"{near.distance:.3g} from the guess" in near.message
    # from theta = 1.0 the damped Newton iteration walks 1.05 rad to the main island's
    # centre: converged, but not the orbit near the guess
    with pytest.warns(RuntimeWarning, match="more than the trust radius"):
        far = fixed_point(rod06, (1.0, 0.0))
    assert far.converged
    assert far.distance == pytest.approx(math.hypot(far.theta - 1.0, far.p_theta), abs=1e-15)
    assert far.distance > 1.0 and "from the guess" in far.message
