"""Continuation of symmetric periodic orbits in omega: folds, period doublings, the
period-2 branch, and the command line.

Independent references: `find_fixed_points` and `fixed_point` at fixed omega (grid scan plus
2-D Newton, no continuation), and the plain strobe map (`kirchtaylor.strobe`).
"""

from __future__ import annotations

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import (
    Branch,
    cli,
    continuation,
    find_fixed_points,
    fixed_point,
    period_doubling_branch,
)


@pytest.fixture(scope="module")
def left_branch() -> Branch:
    """The left island at 0.82 omega0, followed down in omega: it must meet its fold."""
    rod = kt.Rod.paper(0.82, 0.1)
    return continuation(rod, 0.72, [0.82, 0.80], max_step=0.005)


@pytest.fixture(scope="module")
def pd_branch() -> Branch:
    """The island near theta0 around omega = 2 omega0."""
    rod = kt.Rod.paper(1.9, 0.1)
    return continuation(rod, 2.03, np.linspace(1.9, 2.1, 11))


def test_fold_left_island(left_branch: Branch) -> None:
    br = left_branch
    assert br.status == "ok", br.message
    assert [b.kind for b in br.bifurcations] == ["fold"]
    fold = br.folds[0]
    assert fold.refined and 0.80 < fold.omega_ratio < 0.82
    # the branch turns around: omega decreases to the fold, then increases again
    i = fold.index
    assert np.all(np.diff(br.omega_ratio[: i + 1]) < 0)
    assert np.all(np.diff(br.omega_ratio[i + 1 :]) > 0)
    assert br.omega_ratio[: i + 2].min() >= fold.omega_ratio * (1 - 1e-12)
    assert set(br.stability[: i + 1]) == {"elliptic"}
    assert set(br.stability[i + 1 :]) == {"hyperbolic"}
    assert fold.trace == pytest.approx(2.0, abs=1e-8)
    rod = br.rod
    # Independently, at fixed omega: the elliptic/hyperbolic pair exists just above the fold
    # and not below it. 2e-7 relative checks the promised 1e-7 refinement with margin; the
    # pair is then ~1e-3 apart in theta (sqrt of the distance to the fold), well resolved
    # by a 400-point grid over 0.01.
    for rel, width in ((1e-3, 0.15), (2e-7, 0.005)):
        window = (fold.theta - width, fold.theta + width)
        below = find_fixed_points(rod.with_omega_ratio(fold.omega_ratio * (1 - rel)),
                                  theta_range=window, n_grid=400)
        above = find_fixed_points(rod.with_omega_ratio(fold.omega_ratio * (1 + rel)),
                                  theta_range=window, n_grid=400)
        assert below == []
        assert sorted(po.stability for po in above) == ["elliptic", "hyperbolic"]
    # the end of the branch is the hyperbolic twin found by the fixed-omega search
    twin = [po for po in find_fixed_points(rod.with_omega_ratio(0.82), theta_range=(0.3, 1.0))
            if po.stability == "hyperbolic"]
    assert len(twin) == 1
    end = br.at(0.82)
    assert len(end) == 2
    assert end[0].theta == pytest.approx(twin[0].theta, abs=1e-11)


def test_branch_points_solve_the_symmetric_equation(left_branch: Branch) -> None:
    br = left_branch
    for i in range(0, len(br.omega_ratio), max(1, len(br.omega_ratio) // 6)):
        rod = br.rod_at(br.omega_ratio[i])
        x = (br.theta[i], br.p_theta[i])
        half = kt.map_jacobian(rod, x, 0.5)
        assert half.status == "ok"
        assert abs(half.x[1]) <= 1e-12  # P_theta = 0 half a period later
        tr_full = np.trace(kt.map_jacobian(rod, x, 1).jacobian)
        assert br.trace[i] == pytest.approx(tr_full, abs=1e-10)


def test_main_island_ends_in_a_fold() -> None:
    rod = kt.Rod.paper(0.6, 0.1)
    br = continuation(rod, 2.088, [0.6, 1.0], max_step=0.05)
    folds = br.folds
    assert folds, br.message
    first = folds[0]
    # the paper: the large island shrinks and is gone by omega ~ omega0
    assert 0.9 < first.omega_ratio < 1.0
    above = find_fixed_points(rod.with_omega_ratio(first.omega_ratio * 1.001),
                              theta_range=(first.theta - 0.2, first.theta + 0.2))
    assert above == []


def test_period_doubling(pd_branch: Branch) -> None:
    br = pd_branch
    pds = br.period_doublings
    assert pds, br.message
    rod = br.rod
    for pd in pds:
        assert pd.refined
        assert pd.trace == pytest.approx(-2.0, abs=1e-8)
        # independently: the 2-D Newton trace at omega*(1 -+ 2e-7) lies on both sides of -2
        # (its slope in omega is ~0.05, so 2e-7 moves it by ~2e-8, far above its 1e-12
        # error)
        traces = []
        for rel in (-2e-7, 2e-7):
            po = fixed_point(rod.with_omega_ratio(pd.omega_ratio * (1 + rel)),
                             (pd.theta, pd.p_theta))
            assert po.converged
            traces.append(po.trace + 2)
        assert traces[0] * traces[1] < 0
    # near 2 omega0, as the paper says
    assert 1.95 < pds[0].omega_ratio < 2.05


def test_period_two_orbit_born_at_the_doubling(pd_branch: Branch) -> None:
    pd = pd_branch.period_doublings[0]
    b2 = period_doubling_branch(pd_branch, pd, [pd.omega_ratio - 0.03, pd.omega_ratio + 0.03],
                                max_step=0.01)
    assert b2.order == 2 and len(b2.omega_ratio) >= 3, b2.message
    # born at the doubling: the multipliers of P^2 there are (-1)^2 = +1
    assert b2.trace[0] == pytest.approx(2.0, abs=1e-3)
    assert abs(b2.omega_ratio[0] - pd.omega_ratio) <= 1e-4
    p1 = np.array([pd.theta, pd.p_theta])
    assert np.hypot(*(np.array([b2.theta[0], b2.p_theta[0]]) - p1)) <= 3e-3
    for i in (1, len(b2.omega_ratio) // 2):
        rod = b2.rod_at(b2.omega_ratio[i])
        x = np.array([b2.theta[i], b2.p_theta[i]])
        pts = kt.strobe(rod, [x], 2, method="grid").points[0].astype(float)
        assert np.abs(pts[2] - x).max() <= 1e-11  # P^2(x) = x
        assert np.abs(pts[1] - x).max() >= 1e-3  # P(x) != x: a genuine period-2 point
        po = fixed_point(rod, x, order=2)
        assert po.converged and po.trace == pytest.approx(b2.trace[i], abs=1e-9)


def test_bad_inputs(pd_branch: Branch, left_branch: Branch) -> None:
    rod = kt.Rod.paper(0.82, 0.1)
    odd = kt.Rod(kt.RodParameters(), kt.FourierModulus(omega=0.1, sin_coeffs=(0.05,)))
    with pytest.raises(ValueError, match="not even"):
        continuation(odd, 2.0, [0.6, 0.7])
    with pytest.raises(ValueError, match="homogeneous rod"):
        continuation(kt.Rod(), 2.0, [0.6, 0.7])
    with pytest.raises(ValueError, match="at least two"):
        continuation(rod, 0.72, [0.82])
    with pytest.raises(ValueError, match="span a range"):
        continuation(rod, 0.72, [0.82, 0.9, 0.82])
    with pytest.raises(ValueError, match="symmetry line"):
        continuation(rod, (0.72, 0.01), [0.82, 0.9])
    with pytest.raises(ValueError, match="line must be one of"):
        continuation(rod, 0.72, [0.82, 0.9], line="T")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="reading must be one of"):
        continuation(rod, 0.72, [0.82, 0.9], reading="square")
    with pytest.raises(ValueError, match="period-doubling Bifurcation"):
        period_doubling_branch(left_branch, left_branch.folds[0], [0.8, 0.82])
    # running out of budget is an outcome, not an exception
    br = continuation(rod, 0.72, [0.82, 0.9], max_points=3)
    assert br.status == "max-points" and len(br.omega_ratio) == 3
    assert "max_points" in br.message


def _run(argv: list[str]) -> int:
    args = cli.build_parser().parse_args(argv)
    return int(args.func(args))


def test_cli_fixed_points(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["fixed-points", "--omega-ratio", "0.82", "--theta-min", "0.3",
                 "--theta-max", "2.75"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if not line.startswith("#")][1:]
    expected = find_fixed_points(kt.Rod.paper(0.82, 0.1), theta_range=(0.3, 2.75))
    assert len(rows) == len(expected)
    for row, po in zip(rows, expected, strict=True):
        assert float(row[0]) == pytest.approx(po.theta, abs=1e-13)
        assert row[3] == po.stability


def test_cli_continuation(tmp_path: object, capsys: pytest.CaptureFixture[str]) -> None:
    from pathlib import Path

    out = Path(str(tmp_path)) / "fig5.png"
    assert _run(["continuation", "--omega-ratio", "0.82", "--to", "0.80", "--steps", "4",
                 "--start", "0.72", "--out", str(out)]) == 0
    assert out.exists() and out.with_suffix(".npz").exists()
    data = np.load(out.with_suffix(".npz"))
    assert data["theta"].shape == data["omega_ratio"].shape == data["stability"].shape
    csv_text = (out.parent / "fig5_bifurcations.csv").read_text()
    assert "fold" in csv_text
    assert "fold" in capsys.readouterr().out
    with pytest.raises(ValueError, match="--to must differ"):
        _run(["continuation", "--omega-ratio", "0.8", "--to", "0.8", "--out", str(out)])


def test_narrow_doubling_window_inside_one_step(pd_branch: Branch) -> None:
    # the trace dips below -2 over a window of ~0.018 in omega/omega0; with steps of 0.07
    # both crossings fall between two branch points and must still be found
    coarse = continuation(kt.Rod.paper(1.6, 0.1), 2.02, [1.6, 2.2], max_step=0.07)
    fine = sorted(b.omega_ratio for b in pd_branch.period_doublings)
    got = sorted(b.omega_ratio for b in coarse.period_doublings)
    assert len(fine) == 2 and len(got) == 2
    assert np.allclose(got, fine, rtol=1e-9)
    assert np.abs(np.diff(coarse.omega_ratio)).max() > fine[1] - fine[0]
