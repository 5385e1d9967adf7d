"""Geometry along the rod (Orbit.curvature, torsion, twist, writhe, frame): the E = 1 helix
against its closed forms, a non-helical orbit against independent computations from the
centreline alone (finite differences, a polygon form of Fuller's writhe)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import homogeneous as hom

L = 300.0


@pytest.fixture(scope="module")
def helix_orbit() -> kt.Orbit:
    rod = kt.Rod(kt.RodParameters())
    return kt.orbit(rod, (rod.theta0, 0.0), L, 601)


@pytest.fixture(scope="module")
def wavy() -> kt.Rod:
    """A rod whose centre-island orbit is far from a helix (theta swings by ~0.4)."""
    return kt.Rod.paper(omega_ratio=0.92, alpha=0.1)


def _rel(a: np.ndarray, b: float) -> float:
    return float(np.max(np.abs(np.asarray(a, dtype=float) - b)) / abs(b))


def test_helix_geometry_matches_closed_forms(helix_orbit: kt.Orbit) -> None:
    o = helix_orbit
    h = hom.helix(o.rod.params)
    k, tau, w = float(h.curvature), float(h.torsion), float(h.psi_rate)
    c0 = math.cos(o.rod.theta0)
    p_phi = o.rod.params.p_phi
    assert _rel(o.curvature, k) < 1e-10
    assert _rel(o.torsion, tau) < 1e-10
    assert _rel(o.twist, p_phi) < 1e-10  # u3 = P_phi / Gamma0, Gamma0 = 1
    assert _rel(o.accumulated_twist[-1], p_phi * L) < 1e-10
    # Fuller about the force axis: 2 pi Wr = psi' (1 - cos theta0) L
    wr = w * (1 - c0) * L / (2 * math.pi)
    assert abs(o.writhe - wr) / wr < 1e-10, (o.writhe, wr)
    assert abs(o.twist_number - p_phi * L / (2 * math.pi)) < 1e-10 * o.twist_number
    # phi itself: phi' = P_phi - psi' cos theta0
    assert _rel(o.phi[1:] / o.s[1:], p_phi - w * c0) < 1e-10


def test_helix_torsion_sign_is_the_handedness(helix_orbit: kt.Orbit) -> None:
    h = hom.helix(helix_orbit.rod.params)
    assert h.handedness == ("right" if np.all(helix_orbit.torsion > 0) else "left")


def test_frame_is_orthonormal_right_handed_with_d3_the_tangent(wavy: kt.Rod) -> None:
    o = kt.orbit(wavy, (2.3, 0.0), 100.0, 2001)
    f = o.frame
    assert np.max(np.abs(np.einsum("mij,mkj->mik", f, f) - np.eye(3))) < 1e-14
    assert np.max(np.abs(np.cross(f[:, 0], f[:, 1]) - f[:, 2])) < 1e-14
    # d3 against a 4th-order central difference of x(s) (h = 0.05: error ~ kappa^3 h^4)
    h = float(o.s[1] - o.s[0])
    x = o.xyz
    dx = (-x[4:] + 8 * x[3:-1] - 8 * x[1:-3] + x[:-4]) / (12 * h)
    assert np.max(np.abs(dx - f[2:-2, 2])) < 1e-8


def _d(y: np.ndarray, h: float) -> np.ndarray:
    """4th-order central first derivative (the two end points on each side dropped)."""
    return (-y[4:] + 8 * y[3:-1] - 8 * y[1:-3] + y[:-4]) / (12 * h)


def test_curvature_torsion_twist_against_finite_differences(wavy: kt.Rod) -> None:
    """The analytic formulas against derivatives of the sampled centreline and frame."""
    o = kt.orbit(wavy, (2.3, 0.0), 100.0, 4001)
    h = float(o.s[1] - o.s[0])
    t = o.frame[:, 2]
    dt = _d(t, h)
    ddt = _d(dt, h)
    t, dt = t[4:-4], dt[2:-2]
    kappa = np.linalg.norm(dt, axis=1)
    cr = np.cross(t, dt)
    tau = np.einsum("ij,ij->i", cr, ddt) / kappa**2
    assert np.max(np.abs(kappa - o.curvature[4:-4])) < 1e-8
    assert np.max(np.abs(tau - o.torsion[4:-4])) < 1e-6 * np.max(np.abs(o.torsion))
    assert np.ptp(o.torsion) > 0.05  # not a helix: the check is not the constant case
    # twist density: u3 = d1' . d2 of the material frame
    d1, d2 = o.frame[:, 0], o.frame[:, 1]
    u3 = np.einsum("ij,ij->i", _d(d1, h), d2[2:-2])
    assert np.max(np.abs(u3 - o.twist[2:-2])) < 1e-9


def _fuller_polygon(xyz: np.ndarray, t0: np.ndarray, t1: np.ndarray) -> float:
    """Fuller's writhe about e3 of the polygon through ``xyz`` (turns), written
    independently of the package: the tangent path is the edge directions (with the end
    tangents) on the unit sphere, and 2 pi Wr is the signed area between that path and the
    pole e3, summed as spherical triangles (pole, t_i, t_i+1) (Van Oosterom-Strackee)."""
    e = np.diff(xyz, axis=0)
    tan = np.vstack([t0, e / np.linalg.norm(e, axis=1, keepdims=True), t1])
    a, b = tan[:-1], tan[1:]
    z = np.array([0.0, 0.0, 1.0])
    num = np.cross(a, b) @ z
    den = 1 + a @ z + b @ z + np.einsum("ij,ij->i", a, b)
    return float(np.sum(2 * np.arctan2(num, den)) / (2 * math.pi))


def test_writhe_against_independent_polygon_sum_with_second_order(wavy: kt.Rod) -> None:
    """A non-helical orbit: the package's writhe (from the integrated angles) against the
    polygon Fuller sum of the centreline at three resolutions; the error falls as h^2."""
    po = kt.fixed_point(wavy, (2.3, 0.0))
    assert po.converged
    ref = po.shape(n_periods=L / wavy.period, n_samples=20001)
    assert np.ptp(ref.theta) > 0.2  # far from the helix
    errs = []
    for n in (751, 1501, 3001):
        o = po.shape(n_periods=L / wavy.period, n_samples=n)
        assert abs(o.writhe - ref.writhe) < 1e-10 * abs(ref.writhe)  # same integration
        f = o.frame[:, 2]
        errs.append(abs(_fuller_polygon(o.xyz, f[0], f[-1]) - ref.writhe))
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(1.9 < q < 2.1 for q in orders), (errs, orders)
    assert errs[-1] < 1e-3 * abs(ref.writhe)


def test_linking_number_is_the_end_frame_rotation(wavy: kt.Rod) -> None:
    o = kt.orbit(wavy, (2.3, 0.0), 200.0, 501)
    lk = (o.psi[-1] - o.psi[0] + o.phi[-1] - o.phi[0]) / (2 * math.pi)
    assert abs(o.linking_number - lk) < 1e-12 * abs(lk)
    assert o.writhe_along[0] == 0.0 and o.writhe_along[-1] == o.writhe


def test_geometry_of_regular_pole_rod_is_finite() -> None:
    """a = b: the regularised rates (theta near 0 is no 0/0 for the geometry either)."""
    params = kt.RodParameters(p_psi=0.05, p_phi=0.05, force=0.01)
    o = kt.orbit(kt.Rod(params), (0.3, 0.0), 50.0, 201)
    assert o.ok
    for v in (o.curvature, o.torsion, o.twist, o.writhe_along):
        assert np.all(np.isfinite(v))


def test_empty_orbit_geometry_is_empty_and_writhe_nan(helix_orbit: kt.Orbit) -> None:
    from dataclasses import replace

    empty = replace(helix_orbit, s=helix_orbit.s[:0], theta=helix_orbit.theta[:0],
                    p_theta=helix_orbit.p_theta[:0], psi=helix_orbit.psi[:0],
                    phi=helix_orbit.phi[:0], xyz=helix_orbit.xyz[:0])
    assert empty.curvature.shape == (0,)
    assert math.isnan(empty.writhe)
