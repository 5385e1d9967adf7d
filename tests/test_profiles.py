"""Stiffness profiles: validation, and numpy E, dE/ds against heyoka and finite differences."""

from __future__ import annotations

import math

import heyoka as hy
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from kirchtaylor import CosineModulus, FourierModulus

NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])


# ---------------------------------------------------------------------- validation


@settings(deadline=None)
@given(st.one_of(st.floats(max_value=0.0, exclude_max=True, allow_infinity=False),
                 st.floats(min_value=1.0, allow_infinity=False)))
def test_cosine_alpha_outside_unit_interval_rejected(alpha):
    with pytest.raises(ValueError, match=r"alpha must satisfy 0 <= alpha < 1, but it is"):
        CosineModulus(alpha=alpha, omega=0.12)


@settings(deadline=None)
@given(NON_FINITE)
def test_cosine_alpha_non_finite_rejected(alpha):
    with pytest.raises(ValueError, match=r"alpha must be finite"):
        CosineModulus(alpha=alpha, omega=0.12)


@settings(deadline=None)
@given(st.floats(max_value=0.0, allow_infinity=False, allow_nan=False))
def test_omega_must_be_positive(omega):
    with pytest.raises(ValueError, match=r"omega must be positive, but it is"):
        CosineModulus(alpha=0.1, omega=omega)
    with pytest.raises(ValueError, match=r"omega must be positive, but it is"):
        FourierModulus(omega=omega, cos_coeffs=(0.1,))


@settings(deadline=None)
@given(NON_FINITE)
def test_omega_must_be_finite(omega):
    with pytest.raises(ValueError, match=r"omega must be finite"):
        CosineModulus(alpha=0.1, omega=omega)
    with pytest.raises(ValueError, match=r"omega must be finite"):
        FourierModulus(omega=omega, cos_coeffs=(0.1,))


def test_fourier_needs_a_harmonic():
    with pytest.raises(ValueError, match=r"at least one harmonic"):
        FourierModulus(omega=0.2)


@settings(deadline=None)
@given(NON_FINITE, st.integers(0, 2), st.sampled_from(["cos_coeffs", "sin_coeffs"]))
def test_fourier_non_finite_coefficient_rejected(bad, index, which):
    coeffs = [0.1, 0.0, 0.0]
    coeffs[index] = bad
    with pytest.raises(ValueError, match=rf"{which}\[{index}\] must be finite"):
        FourierModulus(omega=0.2, **{which: tuple(coeffs)})


@settings(deadline=None)
@given(st.floats(1.0 + 1e-9, 10.0), st.floats(0.0, 2 * math.pi))
def test_fourier_single_harmonic_reaching_zero_rejected(amplitude, phase):
    # E = 1 + A cos(omega s - phase): its minimum 1 - A is < 0. (A = 1 exactly touches
    # zero; with a phase, rounding can leave the computed minimum at +1e-17, so the margin.)
    c, d = amplitude * math.cos(phase), amplitude * math.sin(phase)
    with pytest.raises(ValueError, match=r"reach .* <= 0; the modulus must stay positive"):
        FourierModulus(omega=0.3, cos_coeffs=(c,), sin_coeffs=(d,))


def test_fourier_touching_zero_rejected():
    with pytest.raises(ValueError, match=r"reach 0 <= 0"):
        FourierModulus(omega=0.3, cos_coeffs=(1.0,))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-0.8, 0.8), min_size=3, max_size=3))
def test_fourier_positivity_matches_a_dense_scan(coeffs):
    c1, c2, d1 = coeffs
    x = np.linspace(0, 2 * np.pi, 50001)
    e = 1 + c1 * np.cos(x) + c2 * np.cos(2 * x) + d1 * np.sin(x)
    true_min = e.min()  # grid spacing 1.3e-4: error <= |E''| h^2/8 < 1e-8
    assume(abs(true_min) > 1e-6)  # skip the borderline
    if true_min > 0:
        m = FourierModulus(omega=0.5, cos_coeffs=(c1, c2), sin_coeffs=(d1,))
        assert m.min_modulus == pytest.approx(true_min, abs=2e-8)
    else:
        with pytest.raises(ValueError, match="must stay positive"):
            FourierModulus(omega=0.5, cos_coeffs=(c1, c2), sin_coeffs=(d1,))


# ----------------------------------------------------------- numbers and structure


PROFILES = [
    CosineModulus(alpha=0.1, omega=0.12),
    CosineModulus(alpha=0.66, omega=1.7),
    FourierModulus(omega=0.2, cos_coeffs=(0.1, 0.05)),
    FourierModulus(omega=0.9, cos_coeffs=(0.2, -0.1, 0.05), sin_coeffs=(0.1,)),
]


@pytest.fixture(scope="module")
def compiled():
    """One heyoka cfunc per profile, with the profile's numbers as runtime parameters."""
    s = hy.make_vars("s")
    out = []
    for prof in PROFILES:
        pars = [hy.par[i] for i in range(len(prof.values))]
        e, de = prof.expressions(pars, s)
        out.append(hy.cfunc([e, de], [s]))
    return out


@pytest.mark.parametrize("i", range(len(PROFILES)))
def test_numpy_matches_heyoka(compiled, i):
    prof = PROFILES[i]
    s = np.linspace(-3 * prof.period, 3 * prof.period, 501)
    pars = np.tile(np.asarray(prof.values, dtype=float)[:, None], (1, s.size))
    e, de = compiled[i](s[None, :], pars=pars)
    # Both evaluate the same sums of sines and cosines in double precision: a few ulp of the
    # largest term (E ~ 1, dE ~ omega * sum k |c_k|).
    scale = prof.omega * (1 + sum(range(1, 4)))
    np.testing.assert_allclose(prof(s), e, rtol=0, atol=1e-14)
    np.testing.assert_allclose(prof.derivative(s), de, rtol=0, atol=1e-14 * scale)


@pytest.mark.parametrize("prof", PROFILES)
def test_derivative_matches_finite_differences(prof):
    s = np.linspace(0, 2 * prof.period, 301)
    h = 1e-5 / prof.omega
    fd = (prof(s + h) - prof(s - h)) / (2 * h)
    # Truncation h^2/6 |E'''| <= (1e-10/6) * omega * 27 * sum|c|; rounding 1e-16/h.
    np.testing.assert_allclose(prof.derivative(s), fd, rtol=0, atol=1e-9 * prof.omega + 1e-10)


def test_fourier_values_against_direct_sum():
    prof = PROFILES[3]
    s = np.linspace(0, 10, 11)
    w = prof.omega
    direct = (1 + 0.2 * np.cos(w * s) - 0.1 * np.cos(2 * w * s) + 0.05 * np.cos(3 * w * s)
              + 0.1 * np.sin(w * s))
    np.testing.assert_allclose(prof(s), direct, rtol=0, atol=1e-15)
    assert prof(np.zeros((2, 3))).shape == (2, 3)


def test_structure_and_properties():
    cos = CosineModulus(alpha=0.1, omega=0.12)
    assert cos.values == (0.12, 0.1) and cos.structure == ("cosine",)
    assert cos.period == pytest.approx(2 * math.pi / 0.12)
    assert cos.min_modulus == pytest.approx(0.9) and cos.is_even
    assert float(cos(0.0)) == pytest.approx(1.1)
    four = FourierModulus(omega=0.2, cos_coeffs=(0.1,), sin_coeffs=(0.0, 0.05))
    assert four.cos_coeffs == (0.1, 0.0) and four.n_harmonics == 2
    assert four.structure == ("fourier", 2) and not four.is_even
    assert four.values == (0.2, 0.1, 0.0, 0.0, 0.05, 1.0)  # omega, c, d, the amplitude
    assert "cos" in four.describe() and "sin" in four.describe()
