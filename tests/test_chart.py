"""Continuation in any rod parameter, two-parameter loci and the resonance chart.

Independent references: the continuation in omega (one parameter, central differences in
omega, integrated in s), `fixed_point` (2-D Newton on the strobe map) and the closed forms of
the homogeneous rod (the trace of the helix at alpha = 0).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import cli


@pytest.fixture(scope="module")
def left_fold() -> kt.Bifurcation:
    """The birth of the paper's left island at alpha = 0.1 (omega/omega0 ~ 0.817411)."""
    br = kt.continuation(kt.Rod.paper(0.82, 0.1), 0.72, [0.82, 0.80], max_step=0.005)
    return br.folds[0]


@pytest.fixture(scope="module")
def left_locus(left_fold: kt.Bifurcation) -> kt.Locus:
    return kt.locus(left_fold, "alpha", (0.05, 0.2), max_step=0.02)


def test_alpha_branch_meets_the_fold_locus(left_locus: kt.Locus) -> None:
    # continuation in alpha at omega = 0.82 omega0 folds where the omega-alpha fold locus
    # passes omega = 0.82: two different computations of the same point
    pb = kt.continuation(kt.Rod.paper(0.82, 0.1), 0.72, [0.1, 0.2], parameter="alpha")
    assert isinstance(pb, kt.ParameterBranch) and pb.parameter == "alpha"
    assert pb.values[0] == 0.1 and np.all(pb.omega_ratio == pytest.approx(0.82))
    fold = [b for b in pb.bifurcations if b.kind == "fold"][0]
    assert fold.parameter == "alpha" and fold.rod is not None
    hits = left_locus.at(fold.value, omega_ratio=0.82)
    assert len(hits) == 1
    w, theta, trace = hits[0]
    assert abs(w - 0.82) < 1e-8
    assert abs(theta - fold.theta_line) < 1e-6
    assert abs(trace - 2) < 1e-9


def test_locus_is_a_fold_everywhere(left_locus: kt.Locus, left_fold: kt.Bifurcation) -> None:
    loc = left_locus
    assert loc.ok and loc.status == "ok", loc.message
    assert loc.kind == "fold" and loc.parameter == "alpha"
    assert np.all(loc.alpha == loc.values)
    assert loc.values.min() == pytest.approx(0.05) and loc.values.max() == pytest.approx(0.2)
    assert np.abs(loc.trace - 2).max() < 1e-9
    # it passes the bifurcation it started from
    (w, _, _), = loc.at(0.1)
    assert abs(w - left_fold.omega_ratio) < 1e-9
    # an independent Newton run at two points of the locus: parabolic, trace 2
    for i in (3, len(loc.values) - 4):
        po = kt.fixed_point(loc.rod_at(i), (float(loc.theta[i]), 0.0))
        assert po.converged and abs(po.trace - 2) < 1e-8


def test_period_doubling_locus_roots_at_two_omega0() -> None:
    br = kt.continuation(kt.Rod.paper(1.9, 0.1), 2.03, [1.9, 2.1], max_step=0.01)
    pd = br.period_doublings[0]
    loc = kt.locus(pd, "alpha", (0.0, 0.12), omega_range=(1.5, 2.5), max_step=0.03)
    assert loc.ok, loc.message
    assert np.abs(loc.trace + 2).max() < 1e-9
    roots = [c for c in loc.codim2 if c.kind == "root"]
    # at alpha = 0 the helix's trace is 2 cos(2 pi omega0/omega): -2 at omega = 2 omega0
    assert len(roots) == 1 and abs(roots[0].omega_ratio - 2.0) < 1e-4
    assert 2.0 in kt.axis_roots()["period-doubling"]


def test_resonance_points_have_their_trace() -> None:
    br = kt.continuation(kt.Rod.paper(1.2, 0.1), kt.Rod.paper().theta0, [1.2, 1.7],
                         max_step=0.02)
    pts = kt.resonance_points(br)
    kinds = [b.kind for b in pts]
    assert "1:3" in kinds and "1:4" in kinds
    for b in pts:
        target = -1.0 if b.kind == "1:3" else 0.0
        po = kt.fixed_point(b.rod.with_omega_ratio(b.omega_ratio),
                            (b.theta, b.p_theta))
        assert abs(po.trace - target) < 1e-8


def test_axis_roots() -> None:
    r = kt.axis_roots((0.2, 5.0))
    assert r["fold"][-1] == 1.0 and 0.5 in r["fold"]
    assert r["period-doubling"][-1] == 2.0 and 2 / 3 in r["period-doubling"]
    assert 3.0 in r["1:3"] and 4.0 in r["1:4"]
    for kind, target in (("fold", 2), ("period-doubling", -2), ("1:3", -1), ("1:4", 0)):
        for w in r[kind]:
            assert abs(2 * math.cos(2 * math.pi / w) - target) < 1e-9


def test_bad_input() -> None:
    rod = kt.Rod.paper(0.82, 0.1)
    with pytest.raises(ValueError, match="'beta'"):
        kt.continuation(rod, 0.72, [0.1, 0.2], parameter="beta")
    with pytest.raises(ValueError, match="alpha < 1"):
        kt.continuation(rod, 0.72, [0.1, 1.2], parameter="alpha")
    with pytest.raises(ValueError, match="omega_ratios"):
        kt.continuation(rod, 0.72, [0.5, -0.2])
    not_periodic = kt.fixed_point(rod, (1.2, 0.3), max_iter=1)
    assert not not_periodic.converged
    with pytest.raises(ValueError, match="start is not a periodic orbit"):
        kt.continuation(rod, not_periodic, [0.1, 0.2], parameter="alpha")
    with pytest.raises(ValueError, match="at least 2"):
        kt.continuation(rod, 0.72, [0.1], parameter="alpha")
    fold = kt.continuation(rod, 0.72, [0.82, 0.80], max_step=0.01).folds[0]
    with pytest.raises(ValueError, match="parameter"):
        kt.locus(fold, "gamma")
    with pytest.raises(ValueError, match="alpha < 1"):
        kt.locus(fold, "alpha", (0.0, 1.5))


def test_locus_that_cannot_continue_keeps_its_points(left_fold: kt.Bifurcation) -> None:
    loc = kt.locus(left_fold, "alpha", (0.05, 0.2), max_step=0.02, max_points=4)
    assert not loc.ok and loc.status == "max-points"
    assert len(loc.values) == 7 and "max_points" in loc.message


def test_force_continuation_moves_omega_ratio() -> None:
    rod = kt.Rod.paper(0.82, 0.1)
    f0 = rod.params.force
    pb = kt.continuation(rod, 0.72, [f0, 1.02 * f0], parameter="force")
    assert pb.status == "ok", pb.message
    assert pb.values[0] == f0
    # omega is fixed and omega0 moves with the force
    assert pb.omega_ratio[0] == pytest.approx(0.82)
    assert abs(pb.omega_ratio.min() - 0.82) > 1e-5
    # the left island dies in a fold as the force grows: the branch turns back
    fold = pb.folds[0]
    assert f0 < fold.value < 1.02 * f0 and fold.rod.params.force == fold.value
    v = 0.5 * (f0 + fold.value)
    orbits = pb.at(v)
    assert {po.stability for po in orbits} == {"elliptic", "hyperbolic"}
    for po in orbits:
        ref = kt.fixed_point(pb.rod_at(v), (float(po.theta) + 1e-4, 0.0))
        assert abs(float(po.theta) - float(ref.theta)) < 1e-10


def test_chart_cli(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "c.png"
    rc = cli.main(["chart", "--quick", "--omega-min", "0.85", "--omega-max", "0.95",
                   "--alpha-max", "0.2", "--shade", "3", "3", "--out", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "fold" in text and "0.922246" in text
    for suffix in (".png", ".pdf", ".npz"):
        assert out.with_suffix(suffix).is_file()
    assert (tmp_path / "c_loci.csv").read_text().startswith("locus,kind")
    assert cli.main(["chart", "--out", str(tmp_path / "c.txt")]) == 2
    assert "must end in .png" in capsys.readouterr().err


def test_profile_that_is_not_even_uses_the_full_equation() -> None:
    p = kt.RodParameters()
    w0 = kt.homogeneous.omega0(p)
    rod = kt.Rod(p, kt.FourierModulus(omega=0.88 * w0, cos_coeffs=(0.1,), sin_coeffs=(0.05,)))
    po = kt.fixed_point(rod, (2.2, 0.0))
    assert po.converged and abs(float(po.p_theta)) > 1e-3  # off any symmetry line
    br = kt.continuation(rod, po, [0.88, 0.95], max_step=0.05)
    assert br.status == "ok", br.message
    assert br.provenance["equation"] == "full 2-D"
    (fold,) = br.folds
    assert abs(fold.trace - 2) < 1e-9 and 0.9 < fold.omega_ratio < 0.93
    # the branch turned at the fold: the orbits there are found by an independent Newton run
    for i in (1, len(br.values) - 2):
        q = kt.fixed_point(br.rod_at(float(br.values[i])), (br.theta[i] + 1e-4, br.p_theta[i]))
        assert q.converged and abs(q.theta - br.theta[i]) < 1e-10
        assert abs(q.trace - br.trace[i]) < 1e-9
    with pytest.raises(ValueError, match="not even"):
        kt.continuation(rod, 2.2, [0.88, 0.95])


ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="module")
def tongue_23() -> tuple[kt.Locus, kt.Locus]:
    """Both edges of the period-doubling tongue rooted at omega = 2/3 omega0 (~alpha^3
    wide: 7e-7 at alpha = 0.05), each from its seed at alpha = 0.1, default settings."""
    rod = kt.Rod.paper(0.6665, 0.1)
    br = kt.continuation(rod, 2.094, [0.6665, 0.6670], max_step=2e-4)
    pds = br.period_doublings
    assert len(pds) == 2
    loci = [kt.locus(b, "alpha", (0.0, 0.66), omega_range=(0.2, 5.0)) for b in pds]
    return loci[0], loci[1]


def test_tongue_edges_each_on_its_own_factor(tongue_23: tuple[kt.Locus, kt.Locus]) -> None:
    """Issue 22: with default settings, each edge agrees with an independent solve of its
    own factor (fixed_point + map_jacobian + brentq, no locus code) to 1e-9 at every alpha;
    on the product a d = 0 the locus hopped between the edges (errors up to 2.7e-3)."""
    from validation.chart import edge_by_fixed_points

    assert sorted(loc.condition for loc in tongue_23) == ["a", "d"]
    for loc in tongue_23:
        assert loc.status == "ok", loc.message
        assert loc.ends == ("root", "left") or loc.ends == ("left", "root")
        for alpha in (0.05, 0.1, 0.2, 0.3, 0.5, 0.66):
            (w, theta, trace), = loc.at(alpha)
            w_ind, th_ind = edge_by_fixed_points(loc.condition, alpha, w, theta)
            assert abs(w - w_ind) < 1e-9, (loc.condition, alpha, w, w_ind)
            assert abs(theta - th_ind) < 1e-7
            assert trace == pytest.approx(-2.0, abs=1e-9)
    a_edge, d_edge = sorted(tongue_23, key=lambda q: q.condition)
    # the two edges are distinct curves: 7e-7 apart at alpha = 0.05, 2.2e-3 at 0.66
    gap = abs(a_edge.at(0.05)[0][0] - d_edge.at(0.05)[0][0])
    assert 1e-7 < gap < 1e-5


def test_tongue_roots_and_the_minus_identity_crossing(
        tongue_23: tuple[kt.Locus, kt.Locus]) -> None:
    crossings = []
    for loc in tongue_23:
        roots = [c for c in loc.codim2 if c.kind == "root"]
        assert len(roots) == 1 and roots[0].status == "refined"
        # exact: the helix's monodromy is a rotation by 2 pi omega0/omega, -I at 2/3
        assert abs(roots[0].omega_ratio - 2 / 3) < 1e-9 and abs(roots[0].value) < 1e-9
        assert roots[0].residual < 1e-12
        crossings += [c for c in loc.codim2 if c.kind == "M=-I"]
    # both edges find the crossing where the monodromy is -I, solved on (G, a, d) = 0
    assert len(crossings) == 2 and all(c.status == "refined" for c in crossings)
    assert all(c.residual < 1e-12 for c in crossings)
    c0, c1 = crossings
    assert abs(c0.omega_ratio - c1.omega_ratio) < 1e-11 and abs(c0.value - c1.value) < 1e-9
    # independently: the orbit there has M = -I (fixed_point's monodromy, integrated in s)
    rod = kt.Rod.paper(omega_ratio=c0.omega_ratio, alpha=c0.value)
    po = kt.fixed_point(rod, (c0.theta, 0.0))
    assert po.converged and np.abs(po.monodromy + np.eye(2)).max() < 1e-8


def test_cusp_and_roots_of_the_primary_fold_locus() -> None:
    """The fold locus of the primary resonance (0.922246 omega0 at alpha = 0.1) runs from
    its root at omega0 up to the cusp near (0.774, 0.568), where it turns into the fold
    curve of the left island's partner, and down to that one's root at 0.8022 omega0 (the
    extremal frequency of the homogeneous rod)."""
    br = kt.continuation(kt.Rod.paper(0.90, 0.1), 2.2, [0.90, 0.93], max_step=0.005)
    loc = kt.locus(br.folds[0], "alpha", (0.0, 0.66), omega_range=(0.2, 5.0))
    assert loc.status == "ok" and loc.ends == ("root", "root"), loc.message
    cusps = [c for c in loc.codim2 if c.kind == "cusp"]
    assert len(cusps) == 1
    cusp = cusps[0]
    assert cusp.status == "refined" and cusp.residual < 1e-9
    assert abs(cusp.omega_ratio - 0.774) < 1e-3 and abs(cusp.value - 0.568) < 1e-3
    # independently of the location: the cusp is the locus's highest alpha and a turn in
    # omega at once, so the sampled points straddle it in omega and none lies above it
    i = int(np.argmax(loc.values))
    assert 0 <= cusp.value - loc.values[i] < 1e-3
    assert (loc.omega_ratio[i - 3] - cusp.omega_ratio) * (
        loc.omega_ratio[i + 3] - cusp.omega_ratio) > 0
    roots = sorted(c.omega_ratio for c in loc.codim2 if c.kind == "root")
    assert len(roots) == 2 and abs(roots[1] - 1.0) < 1e-9  # the primary resonance
    assert abs(roots[0] - 0.8022487) < 1e-6
