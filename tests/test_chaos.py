"""Chaos indicators: the tangent system against heyoka's variational equations and closed
forms, the regular/chaotic behaviour of the exponent, FLI and MEGNO, and bad inputs."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import heyoka as hy
import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import (
    IndicatorMap,
    chaotic_fraction,
    default_threshold,
    fli,
    indicator_map,
    indicators,
    lyapunov,
)

EPS = float(np.finfo(float).eps)

# At omega = omega0 and alpha = 0.5 most of the map is one chaotic sea (see
# validation/fli_maps.py); these starts lie in it.
SEA = [[0.6, 0.1], [0.5, 0.2], [1.0, 0.2], [2.0, -0.3], [0.8, 0.15], [0.7, -0.2],
       [1.2, -0.2], [1.9, 0.25]]


def _fixed_point(rod: kt.Rod, guess: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Newton on the one-period map with heyoka's variational equations (an integrator
    independent of the tangent system under test). Returns the point and its monodromy."""
    x = np.array(guess, dtype=float)
    for _ in range(20):
        x1, jac, info = kt.map_jacobian(rod, x, 1)
        assert info["status"] == "ok"
        step = np.linalg.solve(jac.astype(float) - np.eye(2), x - x1.astype(float))
        x = x + step
        if np.max(np.abs(step)) < 1e-14:
            break
    _, jac, _ = kt.map_jacobian(rod, x, 1)
    return x, jac.astype(float)


@pytest.fixture(scope="module")
def centre(rod06: kt.Rod) -> tuple[np.ndarray, np.ndarray]:
    x, m = _fixed_point(rod06, (2.08, 0.0))
    assert abs(np.trace(m)) < 2  # elliptic: the island's centre
    return x, m


# --------------------------------------------------------------------------------------
# the tangent system


@pytest.mark.parametrize(("fp_type", "n"), [(float, 6), (np.longdouble, 6), (hy.real128, 3)])
def test_log_norm_matches_variational_jacobian(rod_sea: kt.Rod, fp_type: type, n: int) -> None:
    # log |v(k T)| from the tangent system equals log |J_k v0| with J_k the k-period
    # Jacobian of heyoka's own variational equations (kind "var" of _system)
    x0, v0 = np.array([0.6, 0.1]), np.array([0.6, 0.8])
    ci = indicators(rod_sea, [x0], n, v0=v0, renorm=4, every=1, fp_type=fp_type)
    eps = kt_eps(fp_type)
    for k in range(1, n + 1):
        _, jac, _ = kt.map_jacobian(rod_sea, x0, k, fp_type=fp_type)
        want = math.log(float(np.linalg.norm(jac.astype(float) @ v0)))
        # both integrations run at tol = eps of the type; rounding grows with the steps
        # and with the largest |v| so far (factor 10: tangent-map norm vs |v|); the
        # reference itself is evaluated in double
        bound = 10 * ci.steps[0] * eps * math.exp(ci.fli_history[0, k - 1]) + 16 * EPS * max(
            1.0, abs(want))
        assert abs(ci.log_norm[0, k - 1] - want) < bound, k


def kt_eps(fp_type: type) -> float:
    return float(kt.Options(fp_type=fp_type).fp.eps)


def test_homogeneous_helix_quarter_period_closed_form() -> None:
    # E = 1, at the helix theta0 the tangent flow is the harmonic oscillator
    # dtheta'' = -omega0^2 dtheta: with v0 = (1, 0), v(s) = (cos w s, -w sin w s), so
    # after each quarter period |v| alternates between omega0 and 1
    rod = kt.Rod()
    w0 = rod.omega0
    ci = indicators(rod, [[rod.theta0, 0.0]], 8, v0=(1.0, 0.0), period=0.5 * math.pi / w0,
                    every=1, renorm=3)
    want = np.array([math.log(w0) if k % 2 else 0.0 for k in range(1, 9)])
    assert ci.ok
    # theta0 is known to ~1e-16, the linearisation error is O(|dx|^2) and the
    # integration error ~ steps * eps
    np.testing.assert_allclose(ci.log_norm[0], want, rtol=0, atol=1e-10)
    assert ci.fli[0] == pytest.approx(0.0, abs=1e-10)


def test_renormalisation_does_not_change_values(rod_sea: kt.Rod) -> None:
    # renormalising rescales v only; over a short run the values agree to rounding
    # amplified by the growth (|v| ~ e^L)
    a = indicators(rod_sea, SEA[:2], 12, renorm=1, every=1)
    b = indicators(rod_sea, SEA[:2], 12, renorm=12, every=1)
    bound = 1e4 * EPS * np.exp(a.log_norm.max())
    np.testing.assert_allclose(a.log_norm, b.log_norm, rtol=0, atol=bound)


# --------------------------------------------------------------------------------------
# regular orbits


def test_island_centre_tangent_is_monodromy_power(rod06: kt.Rod,
                                                  centre: tuple[np.ndarray, np.ndarray]) -> None:
    x, m = centre
    n = 400
    v0 = np.array([1.0, 1.0]) / math.sqrt(2.0)
    ci = lyapunov(rod06, [x], n, v0=v0, every=1)
    v, want = v0.copy(), np.empty(n)
    for k in range(n):
        v = m @ v
        want[k] = math.log(np.linalg.norm(v))
    # M carries an error ~1e-13, accumulated linearly along the power (no exponential
    # growth at an elliptic point)
    np.testing.assert_allclose(ci.log_norm[0], want, rtol=0, atol=n * 1e-12)
    # |M^k v| <= cond(V) |v| for the eigenvector matrix V of an elliptic M
    cond = np.linalg.cond(np.linalg.eig(m)[1])
    assert ci.fli[0] <= math.log(cond) + 1e-9
    assert ci.megno[0] < 0.5  # MEGNO -> 0 at a stable fixed point


def test_regular_exponent_decays_like_log_n_over_n(rod06: kt.Rod,
                                                   centre: tuple[np.ndarray, np.ndarray]
                                                   ) -> None:
    x, m = centre
    n = 2000
    starts = [x, x + [0.02, 0.0], [1.0, 0.0]]  # the centre, a torus near it, one far out
    ci = lyapunov(rod06, starts, n, every=20)
    assert ci.ok
    t = ci.period
    cond = float(np.linalg.cond(np.linalg.eig(m)[1]))
    k = ci.periods_history
    # a torus: |v_k| <= c (1 + a k), so lambda_k k T = L_k <= log(1 + a k) + log c; between
    # k and 10 k it may grow by at most log 10 plus the oscillation log c.
    j1, j2 = np.searchsorted(k, [200, 2000])
    growth = ci.log_norm[:, j2] - ci.log_norm[:, j1]
    assert np.all(growth <= math.log(10.0) + 2 * math.log(cond) + 1.0), growth
    # |lambda_k| <= (log k + C)/(k T) all along the history: C = 2 log cond(V) + 3 allows
    # an oscillation factor c up to cond(V)^2 and a twist rate a up to e^3 per period
    bound = (np.log(k) + 2 * math.log(cond) + 3.0) / (k * t)
    assert np.all(np.abs(ci.history) <= bound)
    # MEGNO -> 2 on a torus far from the centre (linear growth of |v|)
    assert abs(ci.megno[2] - 2.0) < 0.5


# --------------------------------------------------------------------------------------
# chaotic orbits


def test_chaotic_exponent_positive_and_stable_across_tolerances(rod_sea: kt.Rod) -> None:
    n = 800
    runs = [indicators(rod_sea, SEA, n, tol=tol, every=n // 4) for tol in (None, 1e-11)]
    means, ses = [], []
    for ci in runs:
        assert ci.ok
        lam = ci.exponent
        # far above any regular orbit's bound (log N + 10) / (N T)
        assert np.all(lam > 3 * (math.log(n) + 10) / (n * ci.period))
        means.append(lam.mean())
        ses.append(lam.std(ddof=1) / math.sqrt(lam.size))
        # converged: the exponent at N/2 and N agree within the orbit-to-orbit spread
        half = ci.history[:, 1]
        assert abs(half.mean() - lam.mean()) < 3 * math.hypot(
            half.std(ddof=1), lam.std(ddof=1)) / math.sqrt(lam.size)
    # the two tolerances follow different trajectories after ~100 periods (chaos), yet
    # the exponents agree within their statistical errors
    assert abs(means[0] - means[1]) < 3 * math.hypot(*ses)


def test_chaotic_orbit_double_vs_longdouble_short_run(rod_sea: kt.Rod) -> None:
    # before the trajectories decorrelate the two precisions agree to the error the
    # double run can have: ~ steps * eps * max |v| so far (rounding amplified by the
    # largest growth of the tangent map; the factor 10 covers the gap between |v| and the
    # norm of the tangent map, and the trajectory's own error feeding into J)
    a = indicators(rod_sea, [SEA[0]], 30, every=1, batch=False)
    b = indicators(rod_sea, [SEA[0]], 30, every=1, fp_type=np.longdouble)
    bound = 10 * a.steps[0] * EPS * np.exp(a.fli_history[0])
    assert np.all(np.abs(a.log_norm[0] - b.log_norm[0]) < bound)
    assert a.log_norm[0, -1] > 5  # it is chaotic: |v| grew by e^5 in 30 periods


def test_fli_and_megno_separate_centre_from_chaotic_layer() -> None:
    # at omega0, alpha = 0.1 the island centre is regular and a thin chaotic layer
    # surrounds the island chain near theta ~ 0.35
    rod = kt.Rod.paper(1.0, 0.1)
    x, m = _fixed_point(rod, (1.6, 0.0))
    n = 500
    res = fli(rod, [x, [0.35, 0.0]], n)
    cond = float(np.linalg.cond(np.linalg.eig(m)[1]))
    assert res.fli[0] <= math.log(cond) + 1e-6
    assert res.fli[1] > default_threshold("fli", n) > res.fli[0]
    assert res.megno[1] > default_threshold("megno", n) > res.megno[0]


# --------------------------------------------------------------------------------------
# structure


def test_result_structure(rod_sea: kt.Rod) -> None:
    ci = indicators(rod_sea, SEA[:5], 40, every=1)
    assert ci.lyapunov.shape == ci.fli.shape == ci.megno.shape == (5,)
    assert ci.log_norm.shape == ci.fli_history.shape == (5, 40)
    np.testing.assert_array_equal(ci.periods_history, np.arange(1, 41))
    # the FLI is the running maximum of log |v|, the exponent its last value over s
    np.testing.assert_array_equal(ci.fli, ci.log_norm.max(axis=1))
    np.testing.assert_array_equal(ci.fli_history, np.maximum.accumulate(ci.log_norm, axis=1))
    np.testing.assert_array_equal(ci.exponent, ci.log_norm[:, -1] / (40 * ci.period))
    np.testing.assert_array_equal(ci.megno, ci.megno_history[:, -1])
    # MEGNO of a map from its definition
    lk = np.c_[np.zeros(5), ci.log_norm]
    k = np.arange(1, 41)
    y = 2 * np.cumsum(k * np.diff(lk, axis=1), axis=1) / k
    np.testing.assert_allclose(ci.megno, y.mean(axis=1), rtol=1e-12)
    assert ci.provenance["renorm"] == 10 and ci.provenance["fp_type"] == "double"
    assert ci.final.shape == (5, 2)


def test_every_and_final_record(rod_sea: kt.Rod) -> None:
    ci = indicators(rod_sea, SEA[:1], 25, every=10)
    np.testing.assert_array_equal(ci.periods_history, [10, 20, 25])


def test_same_numbers_whatever_threads_chunks_order_executor(rod_sea: kt.Rod) -> None:
    init = np.array(SEA[:6])
    ref = indicators(rod_sea, init, 30, every=5, threads=1)
    perm = np.array([3, 0, 5, 1, 4, 2])
    others = [indicators(rod_sea, init, 30, every=5, threads=2, chunk=7)]
    with ThreadPoolExecutor(2) as ex:
        others.append(indicators(rod_sea, init, 30, every=5, executor=ex, block=2))
    for o in others:
        for name in ("log_norm", "fli", "megno_history", "final", "steps"):
            np.testing.assert_array_equal(getattr(o, name), getattr(ref, name))
    # each SIMD lane is independent of its neighbours
    p = indicators(rod_sea, init[perm], 30, every=5)
    np.testing.assert_array_equal(p.log_norm, ref.log_norm[perm])


def test_max_steps_is_a_status_not_an_error(rod_sea: kt.Rod) -> None:
    ci = indicators(rod_sea, SEA[:2], 10, max_steps=50)
    assert list(ci.status) == ["max-steps", "max-steps"]
    assert np.isnan(ci.lyapunov).all() and np.isnan(ci.fli).all()
    assert "step budget" in ci.messages[0] and ci.messages[1].startswith("orbit 1:")
    assert not ci.ok and "step budget" in ci.message


def test_indicator_map_and_chaotic_fraction(rod_sea: kt.Rod) -> None:
    m = indicator_map(rod_sea, [0.6, 1.0, 2.0], [0.1, 0.2], 60)
    assert isinstance(m, IndicatorMap)
    assert m.fli.shape == m.megno.shape == m.status.shape == (2, 3)
    direct = indicators(rod_sea, [[0.6, 0.1], [1.0, 0.1], [2.0, 0.1], [0.6, 0.2],
                                  [1.0, 0.2], [2.0, 0.2]], 60, every=60)
    np.testing.assert_array_equal(m.fli.ravel(), direct.fli)
    frac = chaotic_fraction(m)
    assert frac == np.count_nonzero(m.megno > 4.0) / 6
    assert chaotic_fraction(m, indicator="fli", threshold=-1.0) == 1.0
    assert math.isnan(chaotic_fraction(m, mask=np.zeros((2, 3), bool)))
    # the outer cell edges (half a spacing beyond the end points), as imshow wants them
    assert m.extent == pytest.approx((0.4, 2.5, 0.05, 0.25))


# --------------------------------------------------------------------------------------
# bad inputs


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_periods": 0}, "n_periods must be >= 1"),
        ({"renorm": 0}, "renorm must be >= 1"),
        ({"every": 0}, "every must be >= 1"),
        ({"chunk": 0}, "chunk must be >= 1"),
        ({"v0": (0.0, 0.0)}, "v0 must be finite and non-zero"),
        ({"v0": (1.0, 2.0, 3.0)}, r"v0 must have shape \(2,\) or \(1, 2\)"),
        ({"tol": -1.0}, "tol must be positive"),
        ({"fp_type": int}, "fp_type must be"),
        ({"batch": True, "fp_type": np.longdouble}, "batch=True needs fp_type=float"),
        ({"initial": [[math.nan, 0.0]]}, "initial must be finite"),
        ({"initial": [[1.0, 0.0, 0.0]]}, r"initial must have shape \(n, 2\)"),
        ({"max_steps": 0}, "max_steps must be >= 1"),
        ({"threads": 0}, "threads must be >= 1"),
    ],
)
def test_bad_arguments(rod_sea: kt.Rod, kwargs: dict, match: str) -> None:
    args = {"initial": [[0.6, 0.1]], "n_periods": 3, **kwargs}
    with pytest.raises(ValueError, match=match):
        indicators(rod_sea, args.pop("initial"), args.pop("n_periods"), **args)


def test_bad_rod_period_and_indicator() -> None:
    with pytest.raises(ValueError, match="rod must be a Rod"):
        indicators("rod", [[1.0, 0.0]], 2)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="homogeneous rod has no period"):
        indicators(kt.Rod(), [[1.0, 0.0]], 2)
    with pytest.raises(ValueError, match="period must be positive"):
        indicators(kt.Rod(), [[1.0, 0.0]], 2, period=-1.0)
    with pytest.raises(ValueError, match="indicator must be one of"):
        default_threshold("sali", 10)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="theta must be a non-empty"):
        indicator_map(kt.Rod.paper(1.0), [], [0.0], 2)


def test_a_failing_orbit_does_not_spoil_its_batch_siblings() -> None:
    """Regression (as for strobe): heyoka stops a whole SIMD batch when one lane fails."""
    rod = kt.Rod.paper(omega_ratio=1.0)
    x0 = np.c_[np.linspace(1.9, 2.2, 8), np.zeros(8)]
    x0[2, 0] = 1e-120  # non-finite at once
    batched = kt.lyapunov(rod, x0, 30, batch=True)
    alone = kt.lyapunov(rod, x0, 30, batch=False)
    assert list(batched.status) == list(alone.status)
    assert batched.status[2] == "non-finite" and (batched.status != "ok").sum() == 1
    good = batched.status == "ok"
    np.testing.assert_allclose(batched.lyapunov[good], alone.lyapunov[good], rtol=1e-9)
