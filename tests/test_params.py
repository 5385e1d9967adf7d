"""RodParameters: defaults, validation messages, the degenerate poles."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kirchtaylor import PAPER_THETA0, RodParameters, helix_force
from kirchtaylor import homogeneous as hom

FIELDS = ["p_psi", "p_phi", "force", "gamma0"]
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])


def test_defaults_are_the_paper_with_the_inferred_force():
    p = RodParameters()
    assert (p.p_psi, p.p_phi, p.gamma0) == (0.086, 0.043, 1.0)
    assert p.force == helix_force(0.086, 0.043, PAPER_THETA0)
    # The closed form of V'(theta0) = 0 evaluated independently at 30 digits.
    assert p.force == pytest.approx(0.013780291431161003, rel=1e-15)
    assert hom.theta0(p) == pytest.approx(PAPER_THETA0, abs=1e-14)
    assert not p.degenerate and p.pole == 0


@settings(deadline=None)
@given(st.floats(0.05, 3.0), st.floats(-1, 1), st.floats(-1, 1))
def test_helix_force_is_a_critical_point(theta, a, b):
    f = helix_force(a, b, theta)
    c, s = math.cos(theta), math.sin(theta)
    # dV/du = F - (a - b u)(b - a u)/(1 - u^2)^2 vanishes; scale by the size of each term.
    term = (a - b * c) * (b - a * c) / s**4
    assert abs(f - term) <= 1e-15 * max(abs(term), 1e-300)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(FIELDS), NON_FINITE)
def test_non_finite_fields_rejected(name, value):
    with pytest.raises(ValueError, match=rf"{name} must be finite, but it is {value!r}"):
        RodParameters(**{name: value})


# NOTE: a numeric string such as "0.1" is accepted (float("0.1") succeeds).
@settings(deadline=None)
@given(st.sampled_from(FIELDS), st.sampled_from(["abc", None, [1.0], 1j]))
def test_non_numbers_rejected(name, value):
    with pytest.raises(ValueError, match=rf"{name} must be a real number"):
        RodParameters(**{name: value})


@settings(deadline=None)
@given(st.floats(max_value=0.0, allow_nan=False, allow_infinity=False))
def test_gamma0_must_be_positive(gamma0):
    with pytest.raises(ValueError, match=r"gamma0 must be positive, but it is"):
        RodParameters(gamma0=gamma0)


@settings(deadline=None)
@given(st.floats(1e-3, 1.0), st.floats(0.0, 1.0, exclude_min=True), st.sampled_from([1, -1]))
def test_degenerate_momenta_without_helix_rejected(m, t, pole):
    # |p_psi| = |p_phi| = m needs 0 < m^2 < 4*pole*force; force = pole*t*m^2/4 with
    # 0 < t <= 1 violates it (t = 1 is the boundary, where the helix merges with the pole).
    with pytest.raises(ValueError, match=r"there is no helix minimum"):
        RodParameters(p_psi=m, p_phi=pole * m, force=pole * t * (m * m / 4))


@settings(deadline=None)
@given(st.floats(-1.0, 0.0), st.sampled_from([1, -1]))
def test_degenerate_momenta_with_the_wrong_force_sign_rejected(scale, pole):
    with pytest.raises(ValueError, match=r"only the straight rod is an equilibrium"):
        RodParameters(p_psi=0.1, p_phi=pole * 0.1, force=pole * scale)


def test_zero_momenta_rejected():
    with pytest.raises(ValueError, match="no helix minimum"):
        RodParameters(p_psi=0.0, p_phi=0.0, force=1.0)


@pytest.mark.parametrize(("b", "force", "pole"), [(0.1, 0.004, 1), (-0.1, -0.004, -1)])
def test_degenerate_poles(b, force, pole):
    p = RodParameters(p_psi=0.1, p_phi=b, force=force)
    assert p.degenerate and p.pole == pole


def test_replace_revalidates_and_instances_are_frozen():
    p = RodParameters()
    q = p.replace(force=0.02)
    assert q.force == 0.02 and q.p_psi == p.p_psi
    with pytest.raises(ValueError, match="force must be finite"):
        p.replace(force=math.inf)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.force = 1.0  # type: ignore[misc]


def test_fields_are_converted_to_float():
    p = RodParameters(p_psi=1, p_phi=0, force=2, gamma0=1)
    assert all(type(getattr(p, n)) is float for n in FIELDS)
