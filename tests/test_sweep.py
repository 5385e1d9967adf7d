"""Sweeps over omega/omega0 x alpha: cells equal the direct verbs, any executor gives the
same numbers (a dask LocalCluster with two worker processes included), bad inputs."""

from __future__ import annotations

import pickle
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import kirchtaylor as kt
from kirchtaylor import InlineExecutor, SweepCell, SweepResult, indicators, run_cell, sweep

INIT = [[2.08, 0.0], [0.6, 0.1], [1.0, 0.2]]
RATIOS, ALPHAS = [0.6, 1.0], [0.1, 0.5]
FIELDS = ("points", "strobe_status", "lyapunov", "fli", "megno", "indicator_status", "period")


@pytest.fixture(scope="module")
def local() -> SweepResult:
    return sweep(RATIOS, ALPHAS, INIT, 25, what=("strobe", "indicators"))


def _assert_equal(a: SweepResult, b: SweepResult) -> None:
    for name in FIELDS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.shape == y.shape and np.array_equal(x, y), name


def test_cells_equal_the_direct_verbs(local: SweepResult) -> None:
    assert local.points is not None and local.fli is not None
    assert local.points.shape == (2, 2, 3, 26, 2) and local.fli.shape == (2, 2, 3)
    for i, r in enumerate(RATIOS):
        for j, a in enumerate(ALPHAS):
            rod = kt.Rod.paper(r, a)
            # sweeps default to the grid method (the bulk workloads' method)
            np.testing.assert_array_equal(local.points[i, j],
                                          kt.strobe(rod, INIT, 25, method="grid").points)
            ci = indicators(rod, INIT, 25, every=25)
            np.testing.assert_array_equal(local.lyapunov[i, j], ci.lyapunov)
            np.testing.assert_array_equal(local.megno[i, j], ci.megno)
            assert local.period[i, j] == rod.period
    np.testing.assert_array_equal(local.omega_ratio, RATIOS)
    assert local.provenance["executor"] == "InlineExecutor"


def test_chaotic_fraction_per_cell(local: SweepResult) -> None:
    frac = local.chaotic_fraction()
    assert frac.shape == (2, 2) and np.all((frac >= 0) & (frac <= 1))
    assert local.megno is not None
    np.testing.assert_array_equal(frac, (local.megno > 4.0).mean(-1))
    assert np.all(local.chaotic_fraction(indicator="fli", threshold=-1.0) == 1.0)
    only_strobe = sweep([0.6], [0.1], INIT[:1], 2, what=("strobe",))
    with pytest.raises(ValueError, match="computed no indicators"):
        only_strobe.chaotic_fraction()


def test_thread_pool_executor_gives_the_same(local: SweepResult) -> None:
    with ThreadPoolExecutor(2) as ex:
        _assert_equal(sweep(RATIOS, ALPHAS, INIT, 25, what=("strobe", "indicators"),
                            executor=ex), local)


def test_dask_local_cluster_gives_exactly_the_local_result(local: SweepResult) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = sweep(RATIOS, ALPHAS, INIT, 25, what=("strobe", "indicators"),
                       executor=client.get_executor())
    _assert_equal(remote, local)
    assert remote.provenance["executor"] == "ClientExecutor"


def test_cells_are_plain_picklable_data() -> None:
    cell = SweepCell(kt.RodParameters(), 0.6, 0.1, "frequency", np.array(INIT), 3,
                     ("indicators",))
    back = pickle.loads(pickle.dumps(cell))
    out = run_cell(back)
    assert out["fli"].shape == (3,) and out["index"] == (0, 0)
    np.testing.assert_array_equal(out["fli"], run_cell(cell)["fli"])


def test_inline_executor_passes_exceptions() -> None:
    fut = InlineExecutor().submit(int, "x")
    with pytest.raises(ValueError, match="invalid literal"):
        fut.result()


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        (([0.0], [0.1], INIT, 2), {}, "omega_ratios must be positive"),
        (([0.6], [1.0], INIT, 2), {}, "alphas must satisfy 0 <= alpha < 1"),
        (([], [0.1], INIT, 2), {}, "omega_ratios must be a non-empty"),
        (([0.6], [0.1], [[1.0, 2.0, 3.0]], 2), {}, r"initial must have shape \(n, 2\)"),
        (([0.6], [0.1], INIT, 0), {}, "n_periods must be >= 1"),
        (([0.6], [0.1], INIT, 2), {"what": ("fli",)}, "what must be a non-empty subset"),
        (([0.6], [0.1], INIT, 2), {"reading": "square"}, "reading must be one of"),
        (([0.6], [0.1], INIT, 2), {"method": "rk4"}, "method must be one of"),
        (([0.6], [0.1], INIT, 2), {"params": "paper"}, "params must be a RodParameters"),
    ],
)
def test_bad_arguments(args: tuple, kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        sweep(*args, **kwargs)
