"""kt.strobe: precision against real128, event against grid, batch and threads, continuing
a run, failure statuses, argument checks; map_jacobian's area preservation."""

from __future__ import annotations

import math

import heyoka as hy
import numpy as np
import pytest

import kirchtaylor as kt

# inside the main island at omega = 0.6 omega0 (its centre is near theta = 2.08)
ISLAND = np.array([[2.06, 0.0], [2.10, 0.0], [2.08, 0.005]])


def test_double_matches_real128_over_100_periods(rod06: kt.Rod) -> None:
    dbl = kt.strobe(rod06, ISLAND, 100)
    ref = kt.strobe(rod06, ISLAND, 100, fp_type=hy.real128)
    assert dbl.ok and ref.ok
    assert ref.points.dtype == np.dtype(hy.real128)
    err = np.max(np.abs(dbl.points - ref.points.astype(float)))
    assert err <= 1e-11, err


def test_event_and_grid_agree_over_1000_periods(rod06: kt.Rod) -> None:
    ev = kt.strobe(rod06, ISLAND, 1000, method="event")
    gr = kt.strobe(rod06, ISLAND, 1000, method="grid")
    assert ev.ok and gr.ok
    assert np.max(np.abs(ev.points - gr.points)) <= 1e-12
    np.testing.assert_array_equal(ev.steps, gr.steps)  # the same Taylor steps


def test_threads_do_not_change_results_and_batch_agrees(rod06: kt.Rod) -> None:
    x0 = np.c_[np.linspace(1.9, 2.2, 9), np.zeros(9)]
    serial = kt.strobe(rod06, x0, 50, batch=False, threads=1)
    threaded = kt.strobe(rod06, x0, 50, batch=False, threads=2)
    np.testing.assert_array_equal(serial.points, threaded.points)
    for method in ("event", "grid"):
        batched = kt.strobe(rod06, x0, 50, batch=True, threads=2, method=method)
        assert batched.ok
        # SIMD lanes evaluate the same expressions with vector maths: agreement to round-off
        assert np.max(np.abs(batched.points - serial.points)) <= 1e-12


def test_continuing_a_run_matches_one_run(rod06: kt.Rod) -> None:
    whole = kt.strobe(rod06, ISLAND, 40, restart_every=10)
    first = kt.strobe(rod06, ISLAND, 20, restart_every=10)
    rest = kt.strobe(rod06, first.points[:, -1], 20, first_period=20, restart_every=10)
    # restart boundaries coincide, so the integrations are the same step for step
    np.testing.assert_array_equal(whole.points[:, 20:], rest.points)
    np.testing.assert_allclose(rest.s, whole.s[20:], rtol=1e-15)


def test_strobe_points_are_at_the_period(rod06: kt.Rod) -> None:
    """The strobe point k equals kt.orbit at s = k T (an independent code path)."""
    sm = kt.strobe(rod06, ISLAND[:1], 5)
    o = kt.orbit(rod06, tuple(ISLAND[0]), 5 * rod06.period, 6)
    assert np.max(np.abs(sm.points[0, :, 0] - o.theta)) <= 1e-13


def test_reversibility_of_an_even_profile(rod06: kt.Rod) -> None:
    """E(-s) = E(s): integrating (theta, -p) forward retraces the orbit backwards."""
    fwd = kt.strobe(rod06, [[2.0, 0.01]], 3)
    th3, p3 = fwd.points[0, -1]
    back = kt.strobe(rod06, [[th3, -p3]], 3)
    assert abs(back.points[0, -1, 0] - 2.0) <= 1e-12
    assert abs(back.points[0, -1, 1] + 0.01) <= 1e-12


def test_fourier_profile_runs_and_cosine_special_case_matches() -> None:
    w = 0.6 * kt.Rod().omega0
    cos = kt.Rod(kt.RodParameters(), kt.CosineModulus(alpha=0.1, omega=w))
    four = kt.Rod(kt.RodParameters(), kt.FourierModulus(omega=w, cos_coeffs=(0.1,)))
    a = kt.strobe(cos, ISLAND, 20)
    b = kt.strobe(four, ISLAND, 20)
    assert np.max(np.abs(a.points - b.points)) <= 1e-13


def test_failures_are_reported_per_orbit(rod06: kt.Rod) -> None:
    x0 = [[2.08, 0.0], [1e-120, 0.0], [1e-3, 0.0]]
    sm = kt.strobe(rod06, x0, 5, batch=False)
    assert list(sm.status) == ["ok", "non-finite", "max-steps"]
    assert not sm.ok
    assert np.all(np.isfinite(sm.points[0]))
    assert np.all(np.isnan(sm.points[1, 1:]))  # nothing after the failure is kept
    assert sm.messages[0] == ""
    assert sm.messages[1].startswith("orbit 1: the state became non-finite")
    assert "orbit 2" in sm.message and "max_steps" in sm.message


def test_step_budget(rod06: kt.Rod) -> None:
    sm = kt.strobe(rod06, ISLAND, 10, max_steps=50, batch=False)
    assert set(sm.status) == {"max-steps"}
    assert np.all(sm.steps <= 50)
    k_reached = np.isfinite(sm.points[:, :, 0]).sum(1) - 1
    assert np.all((k_reached >= 1) & (k_reached < 10))  # ~25 steps a period


def test_homogeneous_rod_needs_a_period() -> None:
    rod06 = kt.Rod()
    with pytest.raises(ValueError, match="pass period="):
        kt.strobe(rod06, ISLAND, 3)
    sm = kt.strobe(rod06, [[rod06.theta0, 0.0]], 3, period=10.0, method="grid")
    assert np.max(np.abs(sm.points[0] - [rod06.theta0, 0.0])) <= 1e-13  # the helix is fixed


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        (([[math.nan, 0.0]], 3), {}, "initial must be finite"),
        (([[2.0, 0.0, 0.0]], 3), {}, r"shape \(n, 2\)"),
        ((np.zeros((0, 2)), 3), {}, r"shape \(n, 2\)"),
        (([[2.0, "x"]], 3), {}, "real numbers"),
        ((ISLAND, 0), {}, "n_periods must be >= 1"),
        ((ISLAND, 2.5), {}, "n_periods must be an integer"),
        ((ISLAND, 3), {"method": "rk4"}, "method must be one of"),
        ((ISLAND, 3), {"period": -1.0}, "period must be positive"),
        ((ISLAND, 3), {"batch": True, "fp_type": hy.real128}, "batch=True needs"),
        ((ISLAND, 3), {"threads": 0}, "threads must be >= 1"),
        ((ISLAND, 3), {"first_period": -1}, "first_period must be >= 0"),
    ],
)
def test_strobe_rejects_bad_arguments(rod06: kt.Rod, args: tuple, kwargs: dict,
                                      match: str) -> None:
    with pytest.raises(ValueError, match=match):
        kt.strobe(rod06, *args, **kwargs)


def test_map_jacobian_is_symplectic_and_matches_finite_differences(rod06: kt.Rod) -> None:
    x0 = np.array([2.0, 0.01])
    mj = kt.map_jacobian(rod06, x0, 1)
    assert mj.status == "ok"
    x1, jac = mj.x, mj.jacobian
    assert abs(np.linalg.det(jac) - 1) <= 1e-12
    h = 1e-6
    fd = np.empty((2, 2))
    for j in range(2):
        dx = np.zeros(2)
        dx[j] = h
        plus = kt.strobe(rod06, [x0 + dx], 1).points[0, -1]
        minus = kt.strobe(rod06, [x0 - dx], 1).points[0, -1]
        fd[:, j] = (plus - minus) / (2 * h)
    # central differences: O(h^2) truncation plus eps/h round-off
    np.testing.assert_allclose(jac, fd, atol=1e-8)
    np.testing.assert_allclose(x1, kt.strobe(rod06, [x0], 1).points[0, -1], atol=1e-14)


def test_long_runs_restart_at_s_zero_and_keep_double_accuracy(rod06: kt.Rod) -> None:
    """Regression: integrating 2000 periods in one piece loses eps * omega * s in the phase
    of E (1.6e-12 here); chunks restarted at s = 0 keep the error at round-off."""
    x0 = [[2.06, 0.0], [2.10, 0.0]]
    ref = kt.strobe(rod06, x0, 2000, fp_type=np.longdouble)
    dbl = kt.strobe(rod06, x0, 2000)
    assert np.max(np.abs(dbl.points - ref.points.astype(float))) <= 3e-13



@pytest.mark.parametrize("method", ["event", "grid"])
def test_a_failing_orbit_does_not_stop_its_batch_siblings(rod06: kt.Rod, method: str) -> None:
    """Regression: heyoka stops a whole SIMD batch when one lane fails; the others came
    back as 'stopped'. They are now redone alone and match a scalar run."""
    x0 = np.c_[np.linspace(1.9, 2.2, 8), np.zeros(8)]
    x0[1, 0] = 1e-120  # deep in the potential wall: non-finite at once
    batched = kt.strobe(rod06, x0, 20, batch=True, method=method)
    alone = kt.strobe(rod06, x0, 20, batch=False, method=method)
    assert list(batched.status) == list(alone.status)
    assert batched.status[1] == "non-finite" and (batched.status != "ok").sum() == 1
    good = batched.status == "ok"
    assert np.max(np.abs(batched.points[good] - alone.points[good])) <= 1e-12
