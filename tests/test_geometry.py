"""Geometry along the rod (Orbit.curvature, torsion, twist, writhe, frame): the E = 1 helix
against its closed forms, a non-helical orbit against independent computations from the
centreline alone (finite differences, a polygon form of Fuller's writhe, the Gauss double
integral of the open centreline)."""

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
    # Fuller about the direction of advance, -e3 here (theta0 > pi/2):
    # 2 pi Wr = -psi' (1 + cos theta0) L, negative (left-handed), |Wr| < 1 per turn
    assert o.advance == -1 and o.xyz[-1, 2] < 0
    wr = -w * (1 + c0) * L / (2 * math.pi)
    assert abs(o.writhe - wr) / abs(wr) < 1e-10, (o.writhe, wr)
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


def _fuller_polygon(xyz: np.ndarray, t0: np.ndarray, t1: np.ndarray, pole: float) -> float:
    """Fuller's writhe about ``pole * e3`` of the polygon through ``xyz`` (turns), written
    independently of the package: the tangent path is the edge directions (with the end
    tangents) on the unit sphere, and 2 pi Wr is the signed area between that path and the
    pole, summed as spherical triangles (pole, t_i, t_i+1) (Van Oosterom-Strackee)."""
    e = np.diff(xyz, axis=0)
    tan = np.vstack([t0, e / np.linalg.norm(e, axis=1, keepdims=True), t1])
    a, b = tan[:-1], tan[1:]
    z = np.array([0.0, 0.0, pole])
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
        pole = 1.0 if o.xyz[-1, 2] >= o.xyz[0, 2] else -1.0  # the way the rod advances
        errs.append(abs(_fuller_polygon(o.xyz, f[0], f[-1], pole) - ref.writhe))
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(1.9 < q < 2.1 for q in orders), (errs, orders)
    assert errs[-1] < 1e-3 * abs(ref.writhe)


def test_linking_number_is_the_end_frame_rotation(wavy: kt.Rod) -> None:
    o = kt.orbit(wavy, (2.3, 0.0), 200.0, 501)
    # the rod advances along -e3 (theta ~ 2.3): near theta = pi the frame is
    # Rz(psi - phi) Ry(pi), a rotation by phi - psi about -e3
    assert o.advance == -1
    lk = (-(o.psi[-1] - o.psi[0]) + o.phi[-1] - o.phi[0]) / (2 * math.pi)
    assert abs(o.linking_number - lk) < 1e-12 * abs(lk)
    assert abs(o.linking_number - (o.twist_number + o.writhe)) < 1e-12 * abs(lk)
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


# Four helices: advancing along -e3 (theta0 = 2.043, the paper's) and +e3 (theta0 = 1.0),
# each in both hands (P_psi, P_phi -> -P_psi, -P_phi mirrors the helix).
HELICES = {
    "paper, left, advancing -e3": (0.086, 0.043, None),
    "mirror, right, advancing -e3": (-0.086, -0.043, None),
    "theta0 = 1, right, advancing +e3": (0.086, 0.08, 1.0),
    "theta0 = 1, left, advancing +e3": (-0.086, -0.08, 1.0),
}


def _helix_rod(a: float, b: float, theta0: float | None) -> kt.Rod:
    params = kt.RodParameters(p_psi=a, p_phi=b)
    if theta0 is not None:
        params = kt.RodParameters(p_psi=a, p_phi=b,
                                  force=float(hom.force_for_theta0(params, theta0)))
    return kt.Rod(params)


def _gauss_writhe(xyz: np.ndarray) -> float:
    """The Gauss double integral ``(1/4 pi) sum_i!=j (e_i x e_j) . (m_i - m_j) / |m_i -
    m_j|^3`` over the polygon's edges ``e`` and midpoints ``m`` (turns), written apart from
    the package (it sees only the centreline points): second order in the spacing (the
    integrand vanishes on the diagonal)."""
    e = np.diff(xyz, axis=0)
    m = 0.5 * (xyz[1:] + xyz[:-1])
    r = m[:, None, :] - m[None, :, :]
    d = np.sqrt(np.einsum("ijk,ijk->ij", r, r))
    np.fill_diagonal(d, np.inf)
    c = np.cross(e[:, None, :], e[None, :, :])
    return float((np.einsum("ijk,ijk->ij", c, r) / d**3).sum() / (4 * math.pi))


@pytest.mark.parametrize("name", list(HELICES))
def test_helix_writhe_sign_is_handedness_and_below_one_per_turn(name: str) -> None:
    """Regression (issue 21): Fuller's reference pointed against the advance of the paper's
    helix, giving +1.454 per turn (more than one: no helix writhes that much)."""
    rod = _helix_rod(*HELICES[name])
    h = hom.helix(rod.params)
    turns = 8.0
    o = kt.orbit(rod, (rod.theta0, 0.0), turns * 2 * math.pi / abs(float(h.psi_rate)), 401)
    per_turn = o.writhe / turns
    hand = {"right": 1, "left": -1}[h.handedness]
    assert np.sign(per_turn) == hand == np.sign(o.torsion[0])
    assert 0 < abs(per_turn) < 1
    # gamma, the tangent's angle to the direction of advance: cos gamma = |cos theta0|
    assert abs(abs(per_turn) - (1 - abs(math.cos(rod.theta0)))) < 1e-10
    assert o.advance == int(np.sign(math.cos(rod.theta0)))
    assert abs(o.linking_number - (o.twist_number + o.writhe)) < 1e-12 * abs(o.linking_number)


@pytest.mark.parametrize("name", list(HELICES))
def test_helix_writhe_against_gauss_double_integral(name: str) -> None:
    """The Gauss double integral of the open helix (Richardson-extrapolated from 40 and 80
    points per turn) grows per turn as the package's writhe (to 1%), with its sign, and
    the two differ by an end term that does not grow with the length."""
    rod = _helix_rod(*HELICES[name])
    period = 2 * math.pi / abs(float(hom.helix(rod.params).psi_rate))
    gauss, fuller = {}, {}
    for turns in (6, 12):
        g = [_gauss_writhe(kt.orbit(rod, (rod.theta0, 0.0), turns * period,
                                    turns * ppt + 1).xyz) for ppt in (40, 80)]
        gauss[turns] = g[1] + (g[1] - g[0]) / 3
        fuller[turns] = kt.orbit(rod, (rod.theta0, 0.0), turns * period, 11).writhe
    slope_gauss = (gauss[12] - gauss[6]) / 6
    slope = fuller[12] / 12
    assert abs(slope_gauss - slope) < 0.01 * abs(slope), (slope_gauss, slope)
    ends = [fuller[n] - gauss[n] for n in (6, 12)]
    assert all(0 < abs(e) < 0.5 and np.sign(e) == np.sign(slope) for e in ends), ends
    assert abs(ends[1] - ends[0]) < 0.03, ends


def test_looped_orbit_writhe_against_gauss_double_integral() -> None:
    """A looped periodic orbit advancing along +e3 (left island, 0.82 omega0): the Gauss
    sum of the open piece is within the end term of the package's writhe, and about 12
    turns from Fuller's formula about the opposite reference."""
    rod = kt.Rod.paper(omega_ratio=0.82, alpha=0.1)
    po = kt.fixed_point(rod, (0.72, 0.0))
    assert po.converged
    o = kt.orbit(rod, (float(po.theta), 0.0), 300.0, 801)
    assert o.advance == 1 and np.ptp(o.theta) > 1.5
    g = _gauss_writhe(o.xyz)
    other = o.writhe - float(o.psi[-1] - o.psi[0]) / math.pi
    assert abs(o.writhe - g) < 1, (o.writhe, g)
    assert abs(other - g) > 5, (other, g)
