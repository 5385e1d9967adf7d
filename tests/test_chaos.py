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
        mj = kt.map_jacobian(rod, x, 1)
        assert mj.status == "ok"
        step = np.linalg.solve(mj.jacobian.astype(float) - np.eye(2), x - mj.x.astype(float))
        x = x + step
        if np.max(np.abs(step)) < 1e-14:
            break
    return x, kt.map_jacobian(rod, x, 1).jacobian.astype(float)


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
        jac = kt.map_jacobian(rod_sea, x0, k, fp_type=fp_type).jacobian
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


def test_same_numbers_whatever_threads_order_executor(rod_sea: kt.Rod) -> None:
    init = np.array(SEA[:6])
    ref = indicators(rod_sea, init, 30, every=5, threads=1)
    perm = np.array([3, 0, 5, 1, 4, 2])
    others = [indicators(rod_sea, init, 30, every=5, threads=2)]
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


# --------------------------------------------------------------------------------------
# the Lyapunov spectrum of the map


def test_spectrum_quarter_period_helix_closed_form() -> None:
    # E = 1 at the helix: the tangent flow is dtheta'' = -w^2 dtheta, so a quarter period's
    # tangent map is [[0, 1/w], [-w, 0]]. Gram-Schmidt from the identity gives R = diag(w,
    # 1/w), then diag(1/w, w), alternately: log R_11 sums to log w after odd blocks and to
    # 0 after even ones, log R_22 to the opposite
    rod = kt.Rod()
    w = rod.omega0
    sp = kt.lyapunov_spectrum(rod, [[rod.theta0, 0.0]], 6, period=0.5 * math.pi / w, every=1)
    assert sp.ok
    odd = np.arange(1, 7) % 2 == 1
    want = np.where(odd, math.log(w), 0.0)
    np.testing.assert_allclose(sp.log_r[0, :, 0], want, rtol=0, atol=1e-10)
    np.testing.assert_allclose(sp.log_r[0, :, 1], -want, rtol=0, atol=1e-10)


def test_spectrum_first_exponent_is_the_tangent_vectors_growth(rod_sea: kt.Rod) -> None:
    # the first column of the spectrum's tangent map is the tangent vector started at
    # (1, 0); renormalised each period in both, the two integrators agree before chaos
    # amplifies their different rounding (bound as in the precision test above)
    n = 15
    sp = kt.lyapunov_spectrum(rod_sea, [SEA[0]], n, every=1, batch=False)
    ci = indicators(rod_sea, [SEA[0]], n, v0=(1.0, 0.0), renorm=1, every=1, batch=False)
    bound = 10 * ci.steps[0] * EPS * np.exp(ci.fli_history[0])
    assert np.all(np.abs(sp.log_r[0, :, 0] - ci.log_norm[0]) < bound)
    assert sp.log_r[0, -1, 0] > 2  # it did grow: the test is not of two flat lines


def test_spectrum_sums_to_zero_and_orders(rod_sea: kt.Rod) -> None:
    n = 300
    sp = kt.lyapunov_spectrum(rod_sea, SEA[:4], n, every=10)
    assert sp.ok and sp.exponents.shape == (4, 2) and sp.log_r.shape == (4, 30, 2)
    assert np.all(sp.exponents[:, 0] > 3 * (math.log(n) + 10) / (n * sp.period))
    assert np.all(sp.exponents[:, 1] < 0)
    # log det of the integrated tangent map: each period's det = 1 up to rounding of the
    # ~100 Taylor steps (relative eps each) amplified by the condition of the period's map
    # (< 1e3 here); the sum is that drift over N T
    drift = np.abs(sp.log_r.sum(axis=2)[:, -1])
    assert np.all(drift < 1e3 * sp.steps * EPS), drift
    np.testing.assert_allclose(sp.sum, sp.log_r.sum(axis=2)[:, -1] / (n * sp.period))
    assert sp.provenance["qr_every"] == 1 and sp.provenance["method"] == "qr-var"
    est = sp.estimate(1, min_blocks=5)
    np.testing.assert_allclose(est.exponent, sp.exponents[:, 1])
    assert "LyapunovSpectrum(4 orbits, 300 periods" in repr(sp) and "all orbits" in repr(sp)


def test_spectrum_failures_and_bad_arguments(rod_sea: kt.Rod) -> None:
    sp = kt.lyapunov_spectrum(rod_sea, SEA[:2], 10, max_steps=50)
    assert list(sp.status) == ["max-steps", "max-steps"] and np.isnan(sp.exponents).all()
    assert "step budget" in sp.message and not sp.ok
    with pytest.raises(ValueError, match="qr_every must be >= 1"):
        kt.lyapunov_spectrum(rod_sea, SEA[:1], 3, qr_every=0)
    with pytest.raises(ValueError, match="n_periods must be >= 1"):
        kt.lyapunov_spectrum(rod_sea, SEA[:1], 0)
    with pytest.raises(ValueError, match="initial must be finite"):
        kt.lyapunov_spectrum(rod_sea, [[math.nan, 0.0]], 3)
    with pytest.raises(ValueError, match="which must be <= 1"):
        sp.estimate(2)


# --------------------------------------------------------------------------------------
# error bars of the exponent


def _synthetic(increments: np.ndarray, period: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A history whose per-period log growths are ``increments`` (shape (n, m))."""
    m = increments.shape[1]
    return np.arange(1, m + 1) * period, np.cumsum(increments, axis=1)


def test_error_of_independent_increments_is_the_standard_error() -> None:
    # i.i.d. growths of mean mu and std sigma per period: the exponent's standard error is
    # sigma / sqrt(N) exactly; over 200 orbits the estimated error scatters around it by
    # ~1/sqrt(2 (B - 1)) with B >= 10 blocks, and the mean error within a few percent
    rng = np.random.default_rng(1)
    mu, sigma, n = 0.3, 1.0, 4096
    s, lg = _synthetic(rng.normal(mu, sigma, (200, n)))
    est = kt.estimate_exponent(s, lg, 1.0)
    true = sigma / math.sqrt(n)
    assert abs(np.mean(est.naive_error) / true - 1) < 0.02
    # the max over block lengths is biased upwards by picking the largest of noisy values,
    # never down
    assert 1.0 < np.mean(est.error) / true < 1.5
    # it covers: about 95% of the orbits' exponents lie within 2 errors of the truth
    cover = np.mean(np.abs(est.exponent - mu) <= 2 * est.error)
    assert cover > 0.93
    assert est.converged.mean() > 0.9
    np.testing.assert_allclose(est.exponent, lg[:, -1] / n)


def test_error_of_correlated_increments_sees_the_correlation() -> None:
    # AR(1) growths x_k = phi x_{k-1} + e_k: the variance of their mean is (1 + phi) /
    # (1 - phi) times the independent one (the long-run variance); naive blocks miss the
    # factor, the blocking estimate recovers it
    rng = np.random.default_rng(2)
    phi, n, orbits = 0.9, 2**14, 100
    x = rng.normal(0.0, 1.0, (orbits, n))
    x[:, 0] /= math.sqrt(1 - phi**2)  # start in the stationary distribution
    for k in range(1, n):
        x[:, k] += phi * x[:, k - 1]
    s, lg = _synthetic(x + 0.5)
    est = kt.estimate_exponent(s, lg, 1.0, min_blocks=16)
    sd = 1 / math.sqrt(1 - phi**2)
    naive_true = sd / math.sqrt(n)
    true = naive_true * math.sqrt((1 + phi) / (1 - phi))
    assert abs(np.mean(est.naive_error) / naive_true - 1) < 0.05
    assert 0.85 < np.mean(est.error) / true < 1.4
    assert np.mean(np.abs(est.exponent - 0.5) <= 2 * est.error) > 0.85
    # the error rises with the block length and levels off near the true value
    mean_curve = est.block_error.mean(axis=0)
    assert mean_curve[0] < 0.4 * mean_curve[-1]


def test_lyapunov_estimate_of_a_run(rod_sea: kt.Rod, rod06: kt.Rod,
                                    centre: tuple[np.ndarray, np.ndarray]) -> None:
    ci = lyapunov(rod_sea, SEA[:4], 200, every=2)
    est = ci.lyapunov_estimate()
    np.testing.assert_allclose(est.exponent, ci.lyapunov)
    assert est.block_periods[0] == 2 and est.block_periods[-1] == 16
    assert np.all(est.error >= est.naive_error) and np.all(est.error > 0)
    np.testing.assert_array_equal(est.running, ci.history)
    assert "+-" in repr(est)
    # a regular orbit: the estimate decays like log(k)/(kT) and stays orders of magnitude
    # below the chaotic ones (its error bar is no error bar of a positive limit)
    reg = lyapunov(rod06, [centre[0] + [0.02, 0.0]], 400, every=4).lyapunov_estimate()
    assert reg.exponent[0] < 0.05 * est.exponent.min()
    with pytest.raises(ValueError, match="needs at least 20 equally spaced"):
        lyapunov(rod_sea, SEA[:1], 19, every=1).lyapunov_estimate()
    with pytest.raises(ValueError, match="min_blocks must be >= 2"):
        ci.lyapunov_estimate(min_blocks=1)


# --------------------------------------------------------------------------------------
# picking orbits from a map


@pytest.fixture(scope="module")
def sea_map(rod_sea: kt.Rod) -> IndicatorMap:
    return indicator_map(rod_sea, np.linspace(0.3, 2.9, 7), np.linspace(-0.4, 0.4, 5), 40)


def test_pick_orbits_reads_the_map(sea_map: IndicatorMap) -> None:
    m = sea_map
    chaotic = kt.pick_orbits(m, "chaotic", 3, interior=False)
    assert chaotic.shape == (3, 2)
    for th, p in chaotic:
        j, i = list(m.p_theta).index(p), list(m.theta).index(th)
        assert m.megno[j, i] > default_threshold("megno", m.n_periods)
    # the first is the largest MEGNO, the picks are distinct
    assert np.nanmax(m.megno) == m.megno[list(m.p_theta).index(chaotic[0, 1]),
                                         list(m.theta).index(chaotic[0, 0])]
    assert len({tuple(r) for r in chaotic}) == 3
    # a picked orbit is chaotic when integrated again for longer
    ci = lyapunov(kt.Rod.paper(1.0, 0.5), chaotic[:1], 200)
    assert ci.megno[0] > 4
    assert np.array_equal(m.pick("chaotic", 3, interior=False), chaotic)


def test_pick_orbits_thresholds_interior_and_limits(sea_map: IndicatorMap) -> None:
    import dataclasses

    # a synthetic MEGNO field: chaotic (10) left of column 3, regular (2) from column 4,
    # a 2.9 column between (neither side)
    megno = np.full(sea_map.megno.shape, 2.0)
    megno[:, :3] = 10.0
    megno[:, 3] = 2.9
    m = dataclasses.replace(sea_map, megno=megno)
    all_chaotic = kt.pick_orbits(m, "chaotic", 100, interior=False)
    assert len(all_chaotic) == 5 * 3
    inner = kt.pick_orbits(m, "chaotic", 100)
    # interior: all eight neighbours chaotic; grid edges count as neighbours of their kind
    assert set(inner[:, 0]) == set(m.theta[:2])
    regular = kt.pick_orbits(m, "regular", 100, interior=False)
    assert set(regular[:, 0]) == set(m.theta[4:])
    assert kt.pick_orbits(m, "regular", 100, threshold=3.0, interior=False).shape[0] == 5 * 4
    assert kt.pick_orbits(m, "chaotic", 2, threshold=1e9).shape == (0, 2)
    assert kt.regular_threshold("megno", 10) == 2.5
    with pytest.raises(ValueError, match="kind must be one of \\('chaotic', 'regular'\\)"):
        kt.pick_orbits(m, "sticky", 1)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="n must be >= 1"):
        kt.pick_orbits(m, "chaotic", 0)
    with pytest.raises(TypeError, match="imap must be an IndicatorMap"):
        kt.pick_orbits(np.zeros((2, 2)), "chaotic", 1)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="indicator must be one of"):
        kt.pick_orbits(m, "chaotic", 1, indicator="sali")  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------
# files, tables, figures, reprs


def test_indicator_map_save_round_trip(sea_map: IndicatorMap, tmp_path) -> None:  # noqa: ANN001
    import h5py

    m = sea_map
    for suffix in (".npz", ".h5", ".csv"):
        p = m.save(tmp_path / f"map{suffix}")
        assert p.is_file()
        if suffix == ".npz":
            z = np.load(p)
            np.testing.assert_array_equal(z["megno"], m.megno)
            np.testing.assert_array_equal(z["theta"], m.theta)
            attrs = __import__("json").loads(str(z["attributes"]))
            assert attrs["n_periods"] == 40 and attrs["alpha"] == 0.5
            assert __import__("json").loads(str(z["units"]))["lyapunov"] == "1/scaled length"
        elif suffix == ".h5":
            with h5py.File(p, "r") as f:
                np.testing.assert_array_equal(f["fli"][...], m.fli)
                assert f["lyapunov"].attrs["units"] == "1/scaled length"
                assert f.attrs["omega_ratio"] == pytest.approx(1.0)
                assert [s.decode() for s in f["status"][0]] == list(m.status[0])
        else:
            text = p.read_text().splitlines()
            assert any(line.startswith("# n_periods: 40") for line in text)
            rows = [r for r in text if not r.startswith("#")]
            assert rows[0] == "theta,p_theta,fli,megno,lyapunov,status"
            first = rows[1].split(",")
            assert float(first[0]) == m.theta[0] and float(first[3]) == m.megno[0, 0]
            assert first[-1] == "ok" and len(rows) == 1 + m.megno.size
    # nothing left under a temporary name
    assert sorted(q.name for q in tmp_path.iterdir()) == ["map.csv", "map.h5", "map.npz"]
    with pytest.raises(ValueError, match="path must end in one of"):
        m.save(tmp_path / "map.txt")


def test_indicators_save_and_xarray(rod_sea: kt.Rod, sea_map: IndicatorMap,
                                    tmp_path) -> None:  # noqa: ANN001
    pytest.importorskip("xarray")
    ci = indicators(rod_sea, SEA[:3], 30, every=3)
    z = np.load(ci.save(tmp_path / "ci.npz"))
    np.testing.assert_array_equal(z["log_norm"], ci.log_norm)
    np.testing.assert_array_equal(z["period_index"], ci.periods_history)
    assert list(z["status"]) == ["ok"] * 3
    csv = ci.save(tmp_path / "ci.csv").read_text().splitlines()
    assert [r for r in csv if not r.startswith("#")][0].startswith("orbit,lyapunov,fli")
    ds = ci.to_xarray()
    np.testing.assert_array_equal(ds["lyapunov"].values, ci.lyapunov)
    np.testing.assert_array_equal(ds["log_norm"].sel(period_index=30).values,
                                  ci.log_norm[:, -1])
    assert ds["s"].attrs["units"] == "scaled length" and ds.attrs["n_periods"] == 30
    dm = sea_map.to_xarray()
    assert dm["megno"].dims == ("p_theta", "theta")
    np.testing.assert_array_equal(dm["megno"].sel(theta=sea_map.theta[2]).values,
                                  sea_map.megno[:, 2])
    assert dm.theta.attrs["units"] == "rad"


def test_plots_and_reprs(rod_sea: kt.Rod, sea_map: IndicatorMap, rod06: kt.Rod) -> None:
    for ind in ("megno", "fli", "lyapunov"):
        ax = sea_map.plot(indicator=ind)
        assert len(ax.figure.axes) == 2  # the map and its colour bar
        assert ax.collections[0].get_clim()[0] == 0.0
    assert sea_map.plot().collections[0].get_clim() == (0.0, 8.0)  # a fixed scale
    ci = lyapunov(rod_sea, SEA[:2], 40, every=2)
    ax = ci.plot()
    assert len(ax.lines) >= 3  # two orbits and the regular reference
    import matplotlib.pyplot as plt

    plt.close("all")
    r = repr(sea_map)
    assert r.startswith("IndicatorMap(5x7 cells, theta 0.3..2.9") and "MEGNO > 4 in" in r
    assert "ChaosIndicators(2 orbits, 40 periods" in repr(ci)
    fps = kt.find_fixed_points(rod06, theta_range=(2.0, 2.2), n_grid=40)
    text = repr(fps)
    assert "period 1, theta in [2, 2.2], symmetric search; 1 found: theta = 2.08" in text
    assert "elliptic" in text and "the whole range was searched" in text
    none = kt.find_fixed_points(rod06, theta_range=(2.5, 2.6), n_grid=10)
    assert repr(none).startswith("FixedPoints(period 1, theta in [2.5, 2.6]") and (
        "0 found" in repr(none))
