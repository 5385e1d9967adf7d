"""The continuation core on model problems with exact solutions (no rods): circles, a fold,
two curves a hair apart, events, a square Newton solve, and the arguments it refuses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kirchtaylor.periodic.core import ContinuationSettings as Settings
from kirchtaylor.periodic.core import (
    Evaluation,
    Problem,
    correct,
    follow,
    null_vector,
    solve,
)


class Circle(Problem):
    """``|z - c|^2 = r^2``; the test function ``x - c_x`` vanishes at the top and bottom."""

    def __init__(self, r: float = 1.0, c: tuple[float, float] = (0.0, 0.0),
                 x_min: float = -math.inf) -> None:
        self.r, self.c, self.x_min = r, np.array(c), x_min

    def evaluate(self, z: np.ndarray) -> Evaluation | None:
        if z[0] < self.x_min:
            return None
        d = z - self.c
        return Evaluation(np.array([d @ d - self.r**2]), 2.0 * d[None, :])

    def test_functions(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        return {"vertical": float(z[0] - self.c[0])}


class TwoCurves(Problem):
    """``u (u - delta) = 0`` with ``u = y - sin(3x)``: two curves ``delta`` apart, the
    product an ill-conditioned defining function of either (the 2/3-tongue situation);
    ``factor=True`` gives the well-conditioned ``u = 0`` alone."""

    def __init__(self, delta: float, factor: bool = False) -> None:
        self.delta, self.factor = delta, factor

    def evaluate(self, z: np.ndarray) -> Evaluation | None:
        u = z[1] - math.sin(3 * z[0])
        du = np.array([-3 * math.cos(3 * z[0]), 1.0])
        if self.factor:
            return Evaluation(np.array([u]), du[None, :])
        return Evaluation(np.array([u * (u - self.delta)]), ((2 * u - self.delta) * du)[None, :])

    def events(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        return {"x = 2": float(z[0] - 2.0)}


class Fold(Problem):
    """``x^2 - lam = 0`` in ``z = (x, lam)``: a fold in lam at the origin, where the
    tangent's lam component changes sign."""

    def evaluate(self, z: np.ndarray) -> Evaluation | None:
        return Evaluation(np.array([z[0] ** 2 - z[1]]), np.array([[2 * z[0], -1.0]]))

    def test_functions(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        return {"fold": float(null_vector(ev.jacobian)[1])}

    def events(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        return {"lam = 1": float(z[1] - 1.0)}


def test_circle_closes_and_locates_the_top_and_bottom() -> None:
    c = follow(Circle(), [1.0, 0.01], direction=[0.0, 1.0], settings=Settings(max_step=0.1))
    assert c.status == "closed", c.message
    z = c.z
    assert np.abs(np.hypot(z[:, 0], z[:, 1]) - 1).max() < 1e-12
    kinds = [(sp.kind, sp.converged) for sp in c.specials]
    assert kinds == [("vertical", True), ("vertical", True)]
    top, bottom = (sp.z for sp in c.specials)
    # exact: (0, 1) then (0, -1), counter-clockwise from (1, 0)
    assert np.abs(top - [0.0, 1.0]).max() < 1e-10
    assert np.abs(bottom - [0.0, -1.0]).max() < 1e-10
    # tangents are unit, oriented along the travel
    t = np.array([p.tangent for p in c.points])
    assert np.allclose(np.linalg.norm(t, axis=1), 1.0)
    assert np.all(np.einsum("ij,ij->i", t[:-1], t[1:]) > 0)


def test_small_circle_with_a_large_step_is_followed_by_rejecting_steps() -> None:
    c = follow(Circle(r=0.05), [0.05, 0.0], direction=[0.0, 1.0],
               settings=Settings(max_step=0.2))
    assert c.status == "closed", c.message
    assert np.abs(np.hypot(*c.z.T) - 0.05).max() < 1e-12
    assert c.rejected["angle"] + c.rejected["distance"] > 0


def test_fold_located_on_the_curve_and_event_ends_it() -> None:
    c = follow(Fold(), [-1.0, 1.0], direction=[1.0, 0.0], settings=Settings(max_step=0.07))
    assert c.status == "event" and c.end is not None and c.end.kind == "lam = 1"
    assert [sp.kind for sp in c.specials] == ["fold"]
    fold = c.specials[0]
    assert fold.converged
    assert np.abs(fold.z).max() < 1e-10  # the exact fold is at the origin
    # the last point is the event, on the curve at lam = 1, x = +1
    assert np.abs(c.z[-1] - [1.0, 1.0]).max() < 1e-11
    assert np.all(np.abs(c.z[:, 0] ** 2 - c.z[:, 1]) < 1e-12)


@pytest.mark.parametrize("delta", [1e-6, 1e-5])
def test_corrector_landing_on_a_neighbouring_curve_is_rejected(delta: float) -> None:
    """Two curves delta apart on one product function: the unguarded follower (contraction
    and chord bounds off) hops to the other curve within a few steps; the default step
    control rejects those steps and stays on the curve it started on."""
    loose = Settings(max_step=0.05, max_points=150, max_contraction=1e9, chord_ratio=1e9)
    c = follow(TwoCurves(delta), [0.0, 0.0], direction=[1.0, 0.0], settings=loose)
    u = c.z[:, 1] - np.sin(3 * c.z[:, 0])
    assert np.any(np.abs(u - delta) < 1e-3 * delta)  # it jumped
    guarded = Settings(max_step=0.05, max_points=150)
    c = follow(TwoCurves(delta), [0.0, 0.0], direction=[1.0, 0.0], settings=guarded)
    u = c.z[:, 1] - np.sin(3 * c.z[:, 0])
    assert np.abs(u).max() < 1e-3 * delta, c.rejected
    assert c.z[-1, 0] > 0.01
    assert c.rejected["contraction"] + c.rejected["chord"] > 0
    # the factor u alone is well conditioned: no corrector trouble (the curvature of
    # sin(3x), 9 at its crests, turns the tangent by more than max_angle in a full step,
    # and at its inflections the chord bound asks for a shorter step a few times)
    c = follow(TwoCurves(delta, factor=True), [0.0, 0.0], direction=[1.0, 0.0],
               settings=Settings(max_step=0.05))
    assert c.status == "event" and abs(c.z[-1, 0] - 2.0) < 1e-11
    assert c.rejected["contraction"] == c.rejected["newton"] == 0
    assert c.rejected["chord"] <= 0.05 * len(c.points)
    assert np.abs(c.z[:, 1] - np.sin(3 * c.z[:, 0])).max() < 1e-13


def test_domain_edge_ends_the_curve_as_failed_with_a_message() -> None:
    c = follow(Circle(x_min=-0.5), [1.0, 0.0], direction=[0.0, 1.0],
               settings=Settings(max_step=0.1, min_step=1e-6))
    assert c.status == "failed"
    assert "min_step" in c.message
    assert c.rejected["evaluation"] > 0
    assert -0.5 <= c.z[-1, 0] < -0.49


def test_start_outside_the_domain() -> None:
    c = follow(Circle(x_min=0.0), [-1.0, 0.0])
    assert c.status == "start" and c.points == ()


def test_correct_and_solve() -> None:
    sol = correct(Circle(), [0.9, 0.5], [0.0, 1.0])  # the circle at y = 0.5
    assert sol.converged and abs(sol.z[0] - math.sqrt(0.75)) < 1e-14 and sol.z[1] == 0.5

    def crossing(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # the unit circle and the line y = 2x: (1, 2)/sqrt(5)
        return (np.array([z @ z - 1, z[1] - 2 * z[0]]),
                np.array([2 * z, [-2.0, 1.0]]))

    sol = solve(crossing, [1.0, 1.0])
    assert sol.converged and sol.reason == "converged"
    assert np.abs(sol.z - np.array([1.0, 2.0]) / math.sqrt(5)).max() < 1e-15
    assert sol.residual < 1e-15

    sol = solve(lambda z: (np.array([z[0] ** 2 + 1.0]), np.array([[2 * z[0]]])), [0.0])
    assert not sol.converged and sol.reason in ("singular", "max-iter")


def test_null_vector() -> None:
    a = np.array([[1.0, 2.0, 3.0], [0.0, 1.0, 4.0]])
    t = null_vector(a)
    assert np.abs(a @ t).max() < 1e-15 and abs(np.linalg.norm(t) - 1) < 1e-15
    a4 = np.random.default_rng(1).normal(size=(3, 4))
    assert np.abs(a4 @ null_vector(a4)).max() < 1e-14
    with pytest.raises(ValueError, match="jac must have shape"):
        null_vector(np.eye(2))


@pytest.mark.parametrize(("kw", "match"), [
    ({"max_step": 0.0}, "max_step"),
    ({"min_step": 1.0, "max_step": 0.1}, "min_step must not exceed max_step"),
    ({"max_points": 0}, "max_points"),
    ({"grow": 0.5}, "grow"),
    ({"max_angle": -1.0}, "max_angle"),
])
def test_settings_refuse_bad_values(kw: dict[str, float], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        Settings(**kw)  # type: ignore[arg-type]


class StopAtY(Circle):
    """The circle with the problem's own hooks: stop beyond y = 0.5 and a looser
    corrector rule (converged when the update is below 1e-9)."""

    def stop(self, z: np.ndarray, ev: Evaluation) -> str | None:
        return "y > 0.5" if z[1] > 0.5 else None

    def converged(self, z: np.ndarray, dz: np.ndarray, ev: Evaluation) -> str | None:
        return "updated" if np.abs(dz).max() <= 1e-9 else "continue"


def test_stop_and_converged_hooks() -> None:
    c = follow(StopAtY(), [1.0, 0.0], direction=[0.0, 1.0], settings=Settings(max_step=0.1),
               on_curve=True)
    assert c.status == "stopped" and c.message == "y > 0.5"
    assert c.z[-1, 1] > 0.5 and np.all(c.z[:-1, 1] <= 0.5)
    assert c.points[0].z.tolist() == [1.0, 0.0]  # on_curve: the start kept as given
    assert np.abs(np.hypot(*c.z.T) - 1).max() < 1e-12
