"""The engine and the result convention: bit-identical numbers whatever the progress bar and
the thread count, the restart schedule as an explicit recorded option, one batch lane's
failure kept to itself, typed provenance, statuses, wrong types, deprecated names."""

from __future__ import annotations

import warnings

import heyoka as hy
import numpy as np
import pytest

import kirchtaylor as kt

STARTS = np.c_[np.linspace(1.9, 2.3, 9), np.linspace(-0.004, 0.004, 9)]


@pytest.mark.parametrize("method", ["event", "grid"])
@pytest.mark.parametrize("batch", [False, True])
def test_progress_and_threads_do_not_change_strobe_points(rod06: kt.Rod, method: str,
                                                          batch: bool) -> None:
    # 230 periods: with the old progress-dependent chunking the bar alone moved points by
    # up to 1e-10 (issue 10)
    base = kt.strobe(rod06, STARTS, 230, method=method, batch=batch, threads=1)
    for kw in ({"progress": True}, {"threads": 2}, {"threads": 2, "progress": True}):
        other = kt.strobe(rod06, STARTS, 230, method=method, batch=batch,
                          **{"threads": 1, **kw})
        np.testing.assert_array_equal(other.points, base.points, err_msg=str(kw))
        np.testing.assert_array_equal(other.steps, base.steps)


def test_progress_and_threads_do_not_change_indicators(rod_sea: kt.Rod) -> None:
    base = kt.indicators(rod_sea, STARTS, 60, threads=1)
    for kw in ({"progress": True}, {"threads": 2}):
        other = kt.indicators(rod_sea, STARTS, 60, **{"threads": 1, **kw})
        for name in ("lyapunov", "fli", "megno", "log_norm", "final"):
            np.testing.assert_array_equal(getattr(other, name), getattr(base, name))


def test_restart_schedule_is_an_explicit_recorded_option(rod06: kt.Rod) -> None:
    a = kt.strobe(rod06, STARTS[:2], 120)
    b = kt.strobe(rod06, STARTS[:2], 120, restart_every=40)
    assert a.provenance["restart_every"] == 100 and b.provenance["restart_every"] == 40
    again = kt.strobe(rod06, STARTS[:2], 120, restart_every=40)
    np.testing.assert_array_equal(again.points, b.points)
    # a different schedule rounds differently, at round-off level only
    assert 0 < np.max(np.abs(a.points - b.points)) < 1e-12
    with pytest.warns(DeprecationWarning, match="restart_every"):
        c = kt.strobe(rod06, STARTS[:2], 120, chunk=40)
    np.testing.assert_array_equal(c.points, b.points)


def test_a_batch_lane_out_of_steps_keeps_its_failure_to_itself() -> None:
    # issue 14: theta = 1e-3 sits against the wall and needs far more steps than the budget,
    # its SIMD neighbours ~30 a period; before, every lane of the batch ended "max-steps"
    rod = kt.Rod.paper(1.0)
    init = [[1e-3, 0.0], [0.5, 0.0], [1.0, 0.0], [2.0, 0.0]]
    batch = kt.strobe(rod, init, 10, batch=True, max_steps=3000)
    alone = kt.strobe(rod, init, 10, batch=False, max_steps=3000)
    assert list(batch.status) == ["max-steps", "ok", "ok", "ok"]
    assert "orbit 0" in batch.message and "max_steps" in batch.message
    np.testing.assert_array_equal(batch.points[1:], alone.points[1:])
    ci = kt.indicators(rod, init, 10, batch=True, max_steps=3000)
    assert list(ci.status) == ["max-steps", "ok", "ok", "ok"]


def test_provenance_is_typed_and_round_trips(rod06: kt.Rod) -> None:
    sm = kt.strobe(rod06, STARTS[:1], 3, fp_type=np.longdouble, tol=1e-15)
    prov = sm.provenance
    assert isinstance(prov, kt.Provenance)
    assert prov.fp_type == "longdouble" and prov.tol_requested == 1e-15
    assert prov["method"] == "event" and prov.get("nothing", 7) == 7
    back = kt.Provenance.from_dict(prov.to_dict())
    assert back == prov
    assert back.rod() == rod06
    assert back.float_type() == (np.longdouble, None)
    ref = kt.strobe(back.rod(), STARTS[:1], 3, fp_type=back.float_type()[0],
                    tol=back.tol_requested)
    np.testing.assert_array_equal(ref.points, sm.points)


def test_every_result_has_ok_status_message_and_provenance(rod06: kt.Rod) -> None:
    results = [kt.strobe(rod06, STARTS[:1], 2), kt.orbit(rod06, (2.0, 0.0), 10.0, 5),
               kt.map_jacobian(rod06, (2.0, 0.0), 1), kt.fixed_point(rod06, (2.08, 0.0)),
               kt.indicators(rod06, STARTS[:1], 2),
               kt.indicator_map(rod06, [2.0, 2.1], [0.0], 2)]
    for res in results:
        assert res.ok is True, type(res).__name__
        assert isinstance(res.message, str) and res.message
        assert isinstance(res.provenance, kt.Provenance)
        status = np.atleast_1d(np.asarray(res.status, dtype=object))
        vocab = kt.NEWTON_STATUSES if isinstance(res, kt.PeriodicOrbit) else kt.ORBIT_STATUSES
        assert set(status.ravel()) <= set(vocab), type(res).__name__
        assert len(repr(res)) < 1500  # arrays are summarised, not printed


def test_map_jacobian_returns_a_result(rod06: kt.Rod) -> None:
    mj = kt.map_jacobian(rod06, (2.0, 0.01), 1)
    assert isinstance(mj, kt.MapJacobian) and mj.status == "ok" and mj.steps > 0
    assert abs(np.linalg.det(mj.jacobian.astype(float)) - 1) < 1e-13
    with pytest.warns(DeprecationWarning, match="tuple"):
        x1, jac, info = mj
    np.testing.assert_array_equal(x1, mj.x)
    assert info["status"] == "ok"
    with pytest.raises(ValueError, match="n_periods must be positive"):
        kt.map_jacobian(rod06, (2.0, 0.0), -1)


def test_periodic_orbit_failures_are_statuses_not_numbers(rod06: kt.Rod) -> None:
    po = kt.fixed_point(rod06, (2.08, 0.0))
    assert po.status == "converged" and po.ok
    stuck = kt.fixed_point(rod06, (1.2, 0.05), max_iter=1)
    assert not stuck.ok and stuck.status in ("max-iterations", "line-search")
    assert stuck.status in kt.NEWTON_STATUSES


def test_order_is_the_orbits_order_and_period_is_deprecated(rod06: kt.Rod) -> None:
    po = kt.fixed_point(rod06, (2.08, 0.0), order=1)
    with pytest.warns(DeprecationWarning, match="order"):
        old = kt.fixed_point(rod06, (2.08, 0.0), period=1)
    assert old.theta == po.theta and po.order == 1
    with pytest.warns(DeprecationWarning, match="order"):
        assert po.period == 1
    with pytest.warns(DeprecationWarning, match="trust_radius"):
        kt.fixed_point(rod06, (2.08, 0.0), max_step=0.25)


def test_wrong_types_raise_type_error(rod06: kt.Rod) -> None:
    with pytest.raises(TypeError, match="rod must be a Rod"):
        kt.strobe("rod", STARTS, 2)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="p_psi must be a real number"):
        kt.RodParameters(p_psi="0.1")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="n_periods must be an integer"):
        kt.strobe(rod06, STARTS, 2.5)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="prec must be an integer"):
        kt.strobe(rod06, STARTS, 2, fp_type=hy.real, prec=2.5)  # type: ignore[arg-type]
    # a wrong type is also a ValueError, as 0.1 raised
    with pytest.raises(ValueError):
        kt.map_jacobian(object(), (2.0, 0.0), 1)  # type: ignore[arg-type]


def test_options_validate_once_for_every_verb(rod06: kt.Rod) -> None:
    with pytest.raises(ValueError, match="tol must be below 1"):
        kt.Options(tol=10.0)
    with pytest.raises(ValueError, match="batch=True needs fp_type=float"):
        kt.Options(batch=True, fp_type=np.longdouble)
    for verb in (lambda: kt.strobe(rod06, STARTS, 2, tol=10.0),
                 lambda: kt.orbit(rod06, (2.0, 0.0), 1.0, tol=10.0),
                 lambda: kt.fixed_point(rod06, (2.0, 0.0), tol=10.0),
                 lambda: kt.indicators(rod06, STARTS, 2, tol=10.0)):
        with pytest.raises(ValueError, match="tol must be below 1"):
            verb()


def test_starts_on_a_singular_pole_are_refused(rod06: kt.Rod) -> None:
    for theta in (0.0, np.pi, -0.5, 4.0):
        with pytest.raises(ValueError, match="initial must have 0 < theta"):
            kt.strobe(rod06, [[theta, 0.0]], 2)
        with pytest.raises(ValueError, match="initial must have 0 < theta"):
            kt.orbit(rod06, (theta, 0.0), 1.0)
    # with p_psi = p_phi theta = 0 is a regular point of the equations
    rod = kt.Rod(kt.RodParameters(p_psi=0.05, p_phi=0.05, force=0.01),
                 kt.CosineModulus(alpha=0.1, omega=0.2))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert kt.strobe(rod, [[0.0, 0.01]], 2).ok
