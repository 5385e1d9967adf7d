"""kt.plot_rod: the tube drawn along the page at equal scale, the stripe on d1, the paired
theta(s) - theta0 figure, argument checks."""

from __future__ import annotations

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor.present.figures import plot_rod_figure, tube_mesh


@pytest.fixture(scope="module")
def helix() -> kt.Orbit:
    rod = kt.Rod(kt.RodParameters())
    return kt.orbit(rod, (rod.theta0, 0.0), 300.0, 1201)


def test_long_rod_lies_along_the_page_at_equal_scale(helix: kt.Orbit) -> None:
    ax = kt.plot_rod(helix)
    fig = ax.figure
    fig.canvas.draw()
    box = ax.get_window_extent()
    # 300 long (136 along the force), 13 wide: a wide panel, not a thin column
    assert box.width > 5 * box.height
    x0, x1 = sorted(ax.get_xlim())
    y0, y1 = ax.get_ylim()
    z = helix.xyz[:, 2]
    assert x0 <= z.min() and x1 >= z.max() and (x1 - x0) < 1.1 * np.ptp(z)
    assert np.ptp(helix.xyz[:, 0]) <= y1 - y0 < 1.5 * np.ptp(helix.xyz[:, 0])
    # equal scale: data units per pixel the same both ways
    assert (x1 - x0) / box.width == pytest.approx((y1 - y0) / box.height, rel=0.02)
    coll = ax.collections[0]
    colours = coll.get_facecolors()[:, :3]
    red = colours[:, 0] > colours[:, 2]  # the stripe
    assert 0 < red.sum() < 0.3 * len(colours)


def test_stripe_faces_follow_d1(helix: kt.Orbit) -> None:
    pts, nrm = tube_mesh(helix.xyz, helix.frame, 0.5, 8)
    np.testing.assert_allclose(nrm[:, 0], helix.frame[:, 0], atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(pts - helix.xyz[:, None], axis=-1), 0.5)


def test_figure_pairs_rod_and_theta_deviation(helix: kt.Orbit) -> None:
    rod = kt.Rod.paper(omega_ratio=1.0, alpha=0.001)
    o = kt.orbit(rod, (rod.theta0, 0.0), 300.0, 601)
    fig = plot_rod_figure([("helix", helix), ("alpha = 0.001", o), ("none", None)],
                          rod.theta0)
    axes = fig.axes
    assert len(axes) == 4  # two rods, two theta panels; the missing orbit only a title
    theta_axes = [ax for ax in axes if "theta" in ax.get_ylabel()]
    assert len(theta_axes) == 2
    line = theta_axes[1].lines[0]
    np.testing.assert_allclose(line.get_ydata(), o.theta - rod.theta0)
    lo, hi = theta_axes[1].get_ylim()
    dev = o.theta - rod.theta0
    assert hi < 1.5 * dev.max() and lo > 1.5 * dev.min()  # scaled to the deviation
    titles = [sub.get_suptitle() for sub in fig.subfigs]
    assert "alpha = 0.001" in titles[1] and "no such orbit" in titles[2]


def test_plot_rod_rejects_bad_arguments(helix: kt.Orbit) -> None:
    with pytest.raises(ValueError, match="radius must be positive"):
        kt.plot_rod(helix, radius=-1.0)
    with pytest.raises(ValueError, match="n_around must be at least 4"):
        kt.plot_rod(helix, n_around=2)


def test_very_long_rod_is_cut_into_pieces_one_under_another() -> None:
    rod = kt.Rod(kt.RodParameters())
    o = kt.orbit(rod, (rod.theta0, 0.0), 1000.0, 2001)  # 454 along the force, 14 wide
    fig = plot_rod_figure([("long", o)], rod.theta0)
    rods = [ax for ax in fig.axes if ax.get_title(loc="left").startswith("s = ")]
    assert len(rods) == 3
    spans = [sorted(ax.get_xlim()) for ax in rods]
    assert spans[0][1] > spans[1][1] > spans[2][1]  # consecutive pieces down the force axis
    z = o.xyz[:, 2]
    assert spans[2][0] <= z.min() and spans[0][1] >= z.max()
