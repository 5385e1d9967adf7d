"""Finite rods (`kt.bvp`, `kt.bvp_continuation`): closed forms, exact Jacobians, stability,
files and the arguments they refuse.

Closed forms: the first buckled mode of a clamped-clamped elastica (elliptic functions,
mpmath), the homogeneous helix (from `kt.homogeneous.helix` and `kt.orbit`), the straight
twisted rod of the tweezers (torque ``2 pi C turns / L``), and the clamped-sliding column's
conjugate point ``pi sqrt(B / F)``.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor.finite import shooting as sh


def _elastica(k: float, length: float = 1.0) -> dict[str, float]:
    """Love's clamped-clamped first mode: ``F = lambda^2``, ``m(0) = 2 k lambda``,
    ``D = L (2 E / K - 1)``, ``x(L/4) = (2k/lambda)(1 - cn(K))``, ``lambda = 4 K / L``."""
    with mpmath.workdps(30):
        m = mpmath.mpf(k) ** 2
        big_k, big_e = mpmath.ellipk(m), mpmath.ellipe(m)
        lam = 4 * big_k / length
        return {"force": float(lam**2), "m0": float(2 * k * lam),
                "distance": float(length * (2 * big_e / big_k - 1)),
                "x_quarter": float(2 * k / lam)}  # cn(K) = 0


@pytest.fixture(scope="module")
def elastica_eq() -> tuple[kt.Equilibrium, dict[str, float]]:
    ref = _elastica(0.5)
    eq = kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.0, ref["distance"])),
                guess=((0.0, 0.0, -0.8 * ref["force"]), (0.0, 0.9 * ref["m0"], 0.0)),
                n_samples=13)
    return eq, ref


def test_elastica_matches_the_elliptic_closed_form(elastica_eq) -> None:
    eq, ref = elastica_eq
    assert eq.ok, eq.message
    assert eq.residual < 1e-13
    assert abs(-eq.force[2] - ref["force"]) / ref["force"] < 1e-12
    assert abs(eq.moment[0, 1] - ref["m0"]) / ref["m0"] < 1e-12
    # s = L/4 is sample 3 of 13: the largest excursion
    assert eq.s[3] == pytest.approx(0.25, abs=1e-15)
    assert abs(eq.xyz[3, 0] - ref["x_quarter"]) < 1e-12
    assert abs(eq.xyz[-1, 2] - ref["distance"]) < 1e-13
    assert np.abs(eq.xyz[:, 1]).max() < 1e-13  # planar
    assert eq.frame_defect < 1e-13
    assert eq.stable is True  # the first clamped mode is a minimum


@pytest.mark.parametrize("segments", [1, 3])
def test_multiple_shooting_gives_the_same_rod(elastica_eq, segments: int) -> None:
    eq1, ref = elastica_eq
    eq = kt.bvp(kt.Rod(), 1.0, eq1.ends, guess=((0.0, 0.0, -0.8 * ref["force"]),
                                               (0.0, 0.9 * ref["m0"], 0.0)),
                segments=segments, n_samples=13, stability=False)
    assert eq.ok
    assert np.abs(eq.xyz - eq1.xyz).max() < 1e-13


def test_shooting_jacobian_is_exact() -> None:
    """The assembled Jacobian (variational equations composed over segments) against
    central differences, for a cosine profile, Gamma0 != 1 and three segments."""
    rng = np.random.default_rng(1)
    length, k = 3.0, 3
    h = length / k
    prob = sh.Problem(("cosine",), (0.7, 0.3), 1 / 0.8, length, k, "clamped",
                      np.array([0.3, 0.2, 2.5]) / h, sh.rotation(np.array([0.2, -0.1, 0.4])),
                      None, None)
    it = sh.propagate(prob, rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.3)
    assert it is not None
    it = it.step(prob, rng.normal(size=prob.n_unknowns) * 0.05)
    ev = sh.evaluate(prob, it)
    assert ev.ok and ev.jacobian is not None
    eps = 1e-6
    fd = np.zeros_like(ev.jacobian)
    for j in range(prob.n_unknowns):
        d = np.zeros(prob.n_unknowns)
        d[j] = eps
        fd[:, j] = (sh.evaluate(prob, it.step(prob, d), False).residual
                    - sh.evaluate(prob, it.step(prob, -d), False).residual) / (2 * eps)
    # central differences are accurate to ~eps^2 * third derivative ~ 1e-10 here
    assert np.abs(fd - ev.jacobian).max() < 1e-8 * np.abs(fd).max()


def test_public_jacobi_matrix_against_differences() -> None:
    """`Equilibrium.jacobi_matrix` (physical units, two segments) against central
    differences of the end position and frame rotation in the start moment and the force
    (initial-value solutions: no Newton step)."""
    length, n0, m0 = 3.0, np.array([0.2, -0.1, -0.5]), np.array([0.3, 0.6, 0.2])
    ends = kt.Clamped(position=(0.5, 0.2, 2.0))

    def shoot(n: np.ndarray, m: np.ndarray) -> kt.Equilibrium:
        return kt.bvp(kt.Rod(), length, ends, guess=(n, m), segments=2, max_iterations=0,
                      stability=False, n_samples=3)

    def end(e: kt.Equilibrium) -> tuple[np.ndarray, np.ndarray]:
        return e.xyz[-1], e.frame[-1]

    eps = 1e-6
    fd = np.zeros((6, 6))
    for j in range(6):
        d = np.zeros(6)
        d[j] = eps
        (rp, fp), (rm, fm) = (end(shoot(n0 + sg * d[3:], m0 + sg * d[:3])) for sg in (1, -1))
        fd[0:3, j] = (rp - rm) / (2 * eps)
        fd[3:6, j] = 0.5 * sum(np.cross(fm[i], fp[i]) for i in range(3)) / (2 * eps)
    eq = shoot(n0, m0)
    # the ends are not met: an unconverged rod has no Jacobi matrix; clamp the ends where
    # this initial-value rod ends instead (the same rod, converged at once)
    with pytest.raises(ValueError, match="did not converge"):
        eq.jacobi_matrix()
    free = kt.bvp(kt.Rod(), length, kt.Clamped(position=eq.xyz[-1], frame=_orthonormal(
        eq.frame[-1])), guess=(n0, m0), segments=2, stability=False, n_samples=3)
    assert free.ok
    jm = free.jacobi_matrix()
    assert jm.shape == (6, 6)
    assert np.abs(jm - fd).max() < 1e-7 * np.abs(fd).max()
    assert np.abs(free.jacobi_matrix(0.0)).max() == 0.0
    with pytest.raises(ValueError, match="s must lie"):
        free.jacobi_matrix(3.5)


def _orthonormal(f: np.ndarray) -> np.ndarray:
    u, _, vt = np.linalg.svd(f)
    return u @ vt


def test_helix_is_an_exact_solution_from_its_orbit() -> None:
    """The paper's homogeneous helix, clamped at the ends `kt.orbit` reaches: `kt.bvp`
    started from that orbit is converged at once (zero Newton steps), and its force is
    F e3 of the orbit's start frame with |n| = the rod's force."""
    rod = kt.Rod(kt.RodParameters())
    h = kt.homogeneous.helix(rod.params)
    length = float(h.pitch) / abs(math.cos(rod.theta0))  # one turn
    o = kt.orbit(rod, (rod.theta0, 0.0), length, 5)
    f0 = o.frame[0]
    ends = kt.Clamped(position=f0 @ (o.xyz[-1] - o.xyz[0]), frame=o.frame[-1] @ f0.T)
    eq = kt.bvp(rod, length, ends, guess=o, stability=False)
    assert eq.ok and eq.iterations == 0, eq.message
    assert eq.residual < 1e-13
    assert abs(np.linalg.norm(eq.force) - rod.params.force) < 1e-15
    # twist density P_phi / Gamma0 (mu = 1) along the rod
    assert np.abs(eq.twist_density - rod.params.p_phi).max() < 1e-13


def test_clamped_sliding_column_conjugate_point() -> None:
    """A straight rod under compression F, start clamped, end frame clamped, end free to
    slide (tweezers' ends with a negative force): stable below pi^2 B / L^2, and above it a
    double conjugate point at pi sqrt(B / F)."""
    length = 2.0
    fc = math.pi**2 / length**2
    below = kt.bvp(kt.Rod(), length, kt.Tweezers(force=-0.9 * fc))
    assert below.ok and below.stable is True
    above = kt.bvp(kt.Rod(), length, kt.Tweezers(force=-1.5 * fc))
    assert above.ok and above.stable is False
    expect = math.pi / math.sqrt(1.5 * fc)
    assert len(above.conjugate_points) == 2
    assert max(abs(p - expect) for p in above.conjugate_points) < 1e-8 * expect


def test_twisted_rod_with_slack_folds_and_loses_stability() -> None:
    """A clamped elastica (k = 0.7) twisted about the line of its ends (``end_twist``):
    the branch turns back at a fold (the snap-through), located with a vanishing tangent
    component and a singular Jacobi-field matrix at s = L, and one conjugate point enters
    the rod across it (stable before, unstable after)."""
    ref = _elastica(0.7)
    eq = kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.0, ref["distance"])),
                guess=((0.0, 0.0, -0.97 * ref["force"]), (0.0, 0.97 * ref["m0"], 0.0)),
                n_samples=11)
    br = kt.bvp_continuation(eq, "end_twist", [0.0, 3.0], stability=False, n_samples=11,
                             max_points=60)
    assert br.folds, br.message
    f = br.folds[0]
    assert f.converged and f.parameter == "end_twist" and abs(f.test_value) < 1e-6
    assert f.message.startswith("located on the branch"), f.message
    i = f.index
    # a turning point: both neighbours on the same side of the fold's twist
    assert (br.values[i] - f.value) * (br.values[i + 1] - f.value) > 0
    a, b = br.equilibria[i].with_stability(), br.equilibria[i + 1].with_stability()
    assert (a.stable, b.stable) == (True, False)
    assert len(b.conjugate_points) == 1
    assert f.equilibrium is not None
    q_fold = f.equilibrium.with_stability().q_end
    assert q_fold < 1e-5 and min(a.q_end, b.q_end) > 100 * q_fold


def test_twisted_rod_reports_no_bifurcation_where_the_jacobian_is_regular() -> None:
    """The stable part of the same twisted branch, 0 to 0.6 turns, has no branch point: the
    Jacobian at fixed twist keeps one null direction only (the rotation about the line of
    the ends) and its next singular value stays near 6e-3 of its largest. With the
    unfolding vector fixed at the start the determinant of the extended system changed sign
    at 0.42 turns all the same (the vector fell into the Jacobian's range there) and a
    bifurcation was reported, unconverged, where the rod has none."""
    ref = _elastica(0.7)
    eq = kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.0, ref["distance"])),
                guess=((0.0, 0.0, -0.97 * ref["force"]), (0.0, 0.97 * ref["m0"], 0.0)),
                n_samples=11, stability=False)
    br = kt.bvp_continuation(eq, "end_twist", [0.0, 0.6], stability=False, n_samples=11,
                             max_points=40, max_step=12.0)
    assert br.ok, br.message
    assert br.values.max() >= 0.6 - 1e-9
    assert not br.folds
    assert not br.bifurcations, [b.value for b in br.bifurcations]
    for e in br.equilibria:
        jac = sh.evaluate(e.problem, e.iterate).jacobian
        sv = np.linalg.svd(jac[:-1], compute_uv=False)  # the pinning row left out
        assert sv[-1] < 1e-12 * sv[0] and sv[-2] > 1e-3 * sv[0]


@pytest.mark.parametrize("angle", [0.35, -0.35])
def test_conjugate_point_between_grid_points_near_the_end(angle: float) -> None:
    """The clamped elastica (k = 0.7) with its end frame turned by +-0.35 rad about e2
    stays planar. Turned one way it has a conjugate point at s = 0.9675 inside a V of q
    narrower than the scan's grid, on a slope of q that falls all the way to s = L: the
    scan's minimum was the last grid point and the rod was called stable. ``det J(s)``
    changes sign across the point (read from `Equilibrium.jacobi_matrix`, not the scan);
    turned the other way it keeps its sign, and the rod is stable."""
    ref = _elastica(0.7)
    start = kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.0, ref["distance"])),
                   guess=((0.0, 0.0, -0.97 * ref["force"]), (0.0, 0.97 * ref["m0"], 0.0)),
                   n_samples=11, stability=False)
    c, sn = math.cos(angle), math.sin(angle)
    ry = np.array([[c, 0.0, sn], [0.0, 1.0, 0.0], [-sn, 0.0, c]])
    eq = kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.0, ref["distance"]), frame=ry.T),
                guess=start, n_samples=11)
    assert eq.ok
    dets = [np.linalg.det(eq.jacobi_matrix(s)) for s in (0.9, 0.95, 0.98, 1.0)]
    if angle > 0:
        assert eq.stable is False and len(eq.conjugate_points) == 1
        s_star = eq.conjugate_points[0]
        assert 0.95 < s_star < 0.98
        assert np.sign(dets[1]) != np.sign(dets[2])
        sv = np.linalg.svd(eq.jacobi_matrix(s_star), compute_uv=False)
        assert sv[-1] < 1e-8 * sv[0]
    else:
        assert eq.stable is True and eq.conjugate_points == ()
        assert len({float(np.sign(d)) for d in dets}) == 1


def test_end_angle_branch_from_the_symmetric_elastica_folds() -> None:
    """The clamped elastica (k = 0.7) with its end frame turned about e2: the symmetry of
    the start (end on the axis) is broken at once, so the unfolding vector must stay as it
    was (re-taken as the Jacobian's smallest left singular vector, a soft in-plane mode the
    pinning row does not see, it made the extended system singular and the branch failed at
    1.26 rad). The branch turns back at a fold at 1.2714 rad and returns to 0."""
    ref = _elastica(0.7)
    start = kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.0, ref["distance"])),
                   guess=((0.0, 0.0, -0.97 * ref["force"]), (0.0, 0.97 * ref["m0"], 0.0)),
                   n_samples=11, stability=False)
    br = kt.bvp_continuation(start, "end_angle", [0.0, 6.5], max_points=200, n_samples=11,
                             stability=False)
    assert br.status == "left-range", br.message
    assert len(br.folds) == 1 and not br.bifurcations
    assert br.folds[0].value == pytest.approx(1.27145, abs=1e-4)


def test_michell_ring_above_critical_twist_has_two_simple_conjugate_points() -> None:
    """Michell's ring (L = 10, Lk = 2) at 1.002 times its critical Gamma0: two conjugate
    points, at s = 9.4572 and 9.9800, each simple: ``det J`` changes sign across each (read
    from `Equilibrium.jacobi_matrix`) and one singular value vanishes there. The second was
    counted twice (the next singular value, 4e-5 of the largest near s = L, passed the old
    multiplicity bound 3e-4), and a third time once sign changes were counted too; the
    differenced-flow count of validation/bvp_stability.py finds these two."""
    gc = math.sqrt(3) / 2
    eq = kt.bvp(kt.Rod(kt.RodParameters(gamma0=gc * (1 + 2e-3))), 10.0, kt.Ring(2),
                n_samples=11)
    assert eq.ok and eq.stable is False
    assert len(eq.conjugate_points) == 2
    for p, (a, b) in zip(eq.conjugate_points, ((9.45, 9.47), (9.975, 9.985)), strict=True):
        assert a < p < b
        da, db = (np.linalg.det(eq.jacobi_matrix(x)) for x in (a, b))
        assert np.sign(da) != np.sign(db)
        sv = np.linalg.svd(eq.jacobi_matrix(p), compute_uv=False)
        assert sv[-1] < 1e-8 * sv[0] < sv[-2]


def test_gently_bent_arc_is_stable() -> None:
    """A rod of length 10 clamped on a circular arc of small curvature (pure bending, no
    force: the constant-curvature start is exact). Its Jacobi-field ratio q tends to 0 at
    s -> 0 faster than the scaling removes (the axial row), and stays below the conjugate
    tolerance over the first grid interval: that approach is not a conjugate point (the
    test reported one at s = 0.104 for curvatures 0.01 and 0.03, at 0.22 for 0.003)."""
    length = 10.0
    for kappa in (3e-3, 1e-2, 3e-2):
        a = length * kappa
        c, sn = math.cos(a), math.sin(a)
        ends = kt.Clamped(position=((1 - c) / kappa, 0.0, sn / kappa),
                          frame=[[c, 0.0, -sn], [0.0, 1.0, 0.0], [sn, 0.0, c]])
        eq = kt.bvp(kt.Rod(), length, ends, n_samples=3)
        assert eq.ok and np.abs(eq.force).max() < 1e-12
        assert eq.stable is True, (kappa, eq.stability_message)


def test_tweezers_straight_branch_torque_and_linking() -> None:
    """Continuation in the end rotation of a straight rod under tension: the torque is the
    twisted straight rod's ``2 pi C turns / L`` and Lk = Tw + Wr equals the turns."""
    gamma0, length = 1.3, 4.0
    rod = kt.Rod(kt.RodParameters(gamma0=gamma0))
    eq = kt.bvp(rod, length, kt.Tweezers(force=1.0), stability=False)
    br = kt.bvp_continuation(eq, "turns", [0.0, 0.6], stability=False, n_samples=11)
    assert br.ok, br.message
    assert br.values[-1] == pytest.approx(0.6, abs=1e-6)
    assert len(br.values) >= 5
    torque = 2 * math.pi * gamma0 * br.values / length
    assert np.abs(br.end_torque - torque).max() < 1e-11
    assert np.abs(br.linking_number - br.values).max() < 1e-11
    assert np.abs(br.extension - length).max() < 1e-12
    assert not br.folds


def test_tweezers_buckled_branch_closes_with_branch_points_only_at_the_straight_rod(
        ) -> None:
    """The tweezers' straight rod (L = 4, T = 1) buckles at 1.619 turns; the buckled branch
    switched onto there is a closed loop back to it (at 1.619 and, the other way round, at
    2 - 1.619 = 0.381 turns). Its only branch points are those two, where it meets the
    straight rod (extension L; the apex is located to ~1e-5 in the bending moment). The
    loop is several curves of the follower (restarted where the unfolding vector is taken
    afresh), so its closure is seen across them; with the unfolding vector fixed at the
    start it reported a bifurcation at 1.118 turns as well (extension 0.845, not
    converged), twice.

    Issue 24: those two points were reported with converged=False (the fold test on the
    pinned branch cannot be refined at the pitchfork's apex, where the extended Jacobian
    has a two-dimensional null space and the corrector fails or lands on the straight
    rod). They are now located on the straight rod, on a doubly bordered system, and
    must converge with the residuals of that system at round-off and agree with the
    straight branch's own bifurcation (found there by another method, the golden-section
    minimum of the smallest singular value) to 1e-9."""
    length = 4.0
    eq0 = kt.bvp(kt.Rod(), length, kt.Tweezers(force=1.0), stability=False, n_samples=11)
    straight = kt.bvp_continuation(eq0, "turns", [0.0, 2.0], stability=True, n_samples=11)
    assert len(straight.bifurcations) == 1
    bif = straight.bifurcations[0]
    assert bif.value == pytest.approx(1.618993, abs=1e-5)
    start = kt.switch_branch(bif, parameter_offset=-1e-3)
    assert start.ok, start.message
    buckled = kt.bvp_continuation(start, "turns", [2.0, 0.0], stability=False,
                                  n_samples=11, max_points=200)
    assert buckled.ok and buckled.message == "the branch came back to its start"
    assert len(buckled.values) < 120
    values = sorted(b.value for b in buckled.bifurcations)
    assert len(values) == 2, values
    assert values[0] == pytest.approx(2 - bif.value, abs=1e-9)
    assert values[1] == pytest.approx(bif.value, abs=1e-9)
    assert all(abs(b.extension - length) < 1e-8 * length for b in buckled.bifurcations)
    for b in (*buckled.bifurcations, *buckled.folds, bif):
        assert b.converged, b.message
        assert b.equilibrium is not None and b.equilibrium.residual < 1e-12, b.message
        assert "located on the" in b.message
    # the linearised tweezers rod (tangent fixed at both ends, no transverse force)
    # buckles where its torque reaches M^2 = 4 B T + (2 pi B / L)^2 (B = C = T = 1)
    turns_c = length / (2 * math.pi) * math.sqrt(4 + (2 * math.pi / length) ** 2)
    assert bif.value == pytest.approx(turns_c, abs=1e-10)
    for b in buckled.bifurcations:
        assert min(abs(b.value - turns_c), abs(b.value - (2 - turns_c))) < 1e-10
        assert b.test_value < 1e-12, b.message  # |G| of the bordered system
        assert "meets the straight rod" in b.message
        # the straight rod's torque there, 2 pi C Lk / L with Lk = -(2 - turns) at the
        # lower point: the loop joins the rod with the opposite twist
        lk = b.value if b.value > 1 else b.value - 2
        assert b.end_torque == pytest.approx(2 * math.pi * lk / length, abs=1e-12)


def test_branch_closure_needs_the_parameter_back_too() -> None:
    """The closure seen across the follower's curves: a loop of points in the unknowns
    closes when the parameter is back too; the same unknowns at a parameter 2 further on
    (the twisted rod with slack at 2 turns: the same force and moments, another linking
    number) are not a closed branch, though that difference is below half a step in all the
    numbers together (the tracker once stopped the snap branch there, at 109 points)."""
    from kirchtaylor.finite.branch import _CLOSED, _Closure

    def it(a: float) -> sh.Iterate:
        return sh.Iterate(np.zeros(3), np.zeros((1, 3)), np.eye(3)[None],
                          np.array([[10 * math.cos(a), 10 * math.sin(a), 0.0]]))

    for shift, expect in ((0.0, _CLOSED), (2.0, None)):
        tracker = _Closure(closed_after=10)
        angles = np.linspace(0.0, 2 * math.pi, 13)
        got = [tracker.accept(it(a), float(shift * k / 12 + 0.01 * math.sin(a)))
               for k, a in enumerate(angles)]
        assert got[-1] == expect and not any(got[:-1])


def test_failed_solve_is_a_status_not_an_exception() -> None:
    eq = kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0.0, 0.3, 0.9)), max_iterations=1,
                stability=False)
    assert not eq.ok
    assert eq.status == "max-iterations"
    assert "residual" in eq.message and eq.residual > 1e-6
    assert eq.stable is None


def test_save_round_trip(tmp_path, elastica_eq) -> None:
    eq, _ = elastica_eq
    p = eq.save(tmp_path / "rod.npz")
    with np.load(p) as z:
        assert np.array_equal(z["x"], eq.xyz[:, 0])
        assert np.array_equal(z["m_y"], eq.moment[:, 1])
    import h5py

    with h5py.File(eq.save(tmp_path / "rod.h5")) as f:
        assert f.attrs["status"] == "converged"
        assert f["z"].attrs["units"] == "scaled length"
    text = eq.save(tmp_path / "rod.csv").read_text()
    assert "# stable: True" in text
    assert (tmp_path / "rod.vtp").exists() is False
    eq.save(tmp_path / "rod.vtp")
    assert "<PolyData>" in (tmp_path / "rod.vtp").read_text()


@pytest.mark.parametrize(("call", "exc", "match"), [
    (lambda: kt.bvp(kt.Rod(), 0.0, kt.Clamped(position=(0, 0, 0.5))), ValueError, "length"),
    (lambda: kt.bvp(kt.Rod(), 1.0, kt.Clamped(position=(0, 0, 1.5))), ValueError,
     "beyond the rod's length"),
    (lambda: kt.bvp(kt.Rod(), 1.0, "clamped"), TypeError, "ends must be"),
    (lambda: kt.bvp("rod", 1.0, kt.Ring(1)), TypeError, "rod must be"),
    (lambda: kt.bvp(kt.Rod(), 1.0, kt.Ring(1), guess=3.0), TypeError, "guess must be"),
    (lambda: kt.bvp(kt.Rod(), 1.0, kt.Ring(1), segments=0), ValueError, "segments"),
    (lambda: kt.Ring(1.5), TypeError, "link must be an integer"),
    (lambda: kt.Clamped(position=(0, 0)), ValueError, "position must have shape"),
    (lambda: kt.Clamped(position=(0, 0, 1), frame=2 * np.eye(3)), ValueError, "orthonormal"),
    (lambda: kt.Tweezers(force=float("nan")), ValueError, "force must be finite"),
])
def test_bad_arguments_raise(call, exc, match) -> None:
    with pytest.raises(exc, match=match):
        call()


def test_continuation_bad_arguments(elastica_eq) -> None:
    eq, _ = elastica_eq
    with pytest.raises(ValueError, match="needs Tweezers"):
        kt.bvp_continuation(eq, "turns", [0, 1])
    with pytest.raises(ValueError, match="parameter must be one of"):
        kt.bvp_continuation(eq, "omega", [0, 1])
    with pytest.raises(ValueError, match="at least two"):
        kt.bvp_continuation(eq, "distance", [0.5])


def test_cli_ring_and_bad_input(tmp_path, capsys) -> None:
    from kirchtaylor.cli import main

    rc = main(["bvp", "--ends", "ring", "--link", "2", "--gamma0", "0.8", "--length", "10",
               "--quick", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0 and "converged" in out and "stable: no conjugate point" in out
    assert (tmp_path / "equilibrium.csv").exists() and (tmp_path / "equilibrium.png").exists()
    rc = main(["bvp", "--ends", "clamped", "--position", "0", "0", "9", "--out",
               str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and "beyond the rod's length" in err and "Traceback" not in err
