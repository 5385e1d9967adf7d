"""A pseudo-arclength follower that knows nothing of rods.

A *problem* is ``n`` equations ``F(z) = 0`` in ``n + 1`` unknowns ``z`` (a curve), with its
Jacobian; optionally named *test functions* (scalars whose sign changes mark special points
to be located and recorded: folds, period doublings, ...) and named *events* (scalars whose
zero ends the curve: the edges of a window, a pole). `follow` traces the curve from a point
on it, `correct` puts a point onto it, `locate` finds a zero of a scalar along it between two
of its points, and `solve` is Newton's method for a square system (a codim-2 point on its own
extended system).

The protocol (what `follow` calls)::

    class MyProblem(Problem):
        def evaluate(self, z):            # z: ndarray (n + 1,)
            ...                           # None when F cannot be evaluated at z
            return Evaluation(residual,   # (n,)
                              jacobian,   # (n, n + 1), exact or accurate
                              data)       # anything: handed back to the hooks below
        # optional, with these defaults:
        def tangent(self, z, ev):         # a vector spanning the null space of ev.jacobian
        def test_functions(self, z, ev):  # {} ; {name: float}, located where they change sign
        def events(self, z, ev):          # {} ; {name: float}, located; the curve ends there
        def stop(self, z, ev):            # None ; a message: the curve ends at this point
        def converged(self, z, dz, ev):   # None ; "continue" / "updated" / "current":
                                          # the problem's own stopping rule for Newton

Only `Problem.evaluate` is required; the unknowns should be scaled so that a step of
``max_step`` means about the same in every coordinate.

Step control. From a point ``z0`` with unit tangent ``t0`` a step of length h predicts ``zp
= z0 + h t0`` and corrects by Newton's method on ``F(z) = 0, t0 . (z - zp) = 0``. The step is
rejected (and h halved) unless

1. Newton's method converges within ``max_iter`` iterations, each contracting the update by
   at least ``max_contraction`` (an update shrinking only by half per iteration is the
   signature of a nearly double root: the defining function vanishes on two curves close to
   each other, and the corrector is about to land on either);
2. the corrected point lies within ``max_distance * h`` of the prediction;
3. the tangent turned by at most ``max_angle``;
4. the chord ``z1 - z0`` points along the mean of the two tangents, to within
   ``chord_ratio`` of the angle they make (plus ``chord_floor``, plus the tilt the
   corrector's tolerance allows, ``10 newton_tol |z| / |z1 - z0|``): on a smooth curve the
   chord's deviation from the bisector is O(h^2), while a corrector that lands on a
   neighbouring curve a distance delta away tilts the chord by delta/h.

Each rejection is counted by reason in `Curve.rejected`, so a run shows which bound acted.

Location. A sign change of a test function (or an event) between two accepted points is
refined on the curve by the Illinois variant of regula falsi in the chord parameter ``tau``:
each trial point ``z0 + tau (z1 - z0)`` is corrected onto the curve in the plane normal to
the chord, until the bracket is shorter than ``locate_tol`` (in the scaled unknowns).

References
----------
.. [1] H. B. Keller, "Numerical solution of bifurcation and nonlinear eigenvalue problems",
   in *Applications of Bifurcation Theory*, Academic Press (1977).
.. [2] P. Deuflhard, *Newton Methods for Nonlinear Problems*, Springer (2004), ch. 5
   (step control of continuation by the contraction of Newton's method).
.. [3] E. L. Allgower and K. Georg, *Introduction to Numerical Continuation Methods*, SIAM
   (2003), ch. 6.

Examples
--------
The unit circle, from (1, 0) counter-clockwise, with a test function that changes sign at
the top:

>>> import numpy as np
>>> class Circle(Problem):
...     def evaluate(self, z):
...         return Evaluation(np.array([z @ z - 1.0]), 2.0 * z[None, :])
...     def test_functions(self, z, ev):
...         return {"x = 0": float(z[0])}
>>> c = follow(Circle(), [1.0, 0.0], direction=[0.0, 1.0],
...            settings=ContinuationSettings(max_step=0.1))
>>> c.status
'closed'
>>> top = c.specials[0]
>>> top.kind, bool(abs(top.z[0]) < 1e-10 and abs(top.z[1] - 1) < 1e-10)
('x = 0', True)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import MAX_POINTS, check_count, check_positive

__all__ = [
    "CURVE_STATUSES",
    "Curve",
    "Evaluation",
    "Point",
    "Problem",
    "ContinuationSettings",
    "Solution",
    "Special",
    "correct",
    "follow",
    "illinois",
    "locate",
    "null_vector",
    "solve",
]

#: How a curve ends: "event" (an event function reached zero: `Curve.end` says which),
#: "stopped" (`Problem.stop` asked for it at the last point), "closed" (it came back to its
#: start), "max-points" (the budget), "failed" (no step down to ``min_step`` was accepted;
#: `Curve.message` says why) or "start" (the start could not be evaluated).
_EPS = float(np.finfo(float).eps)
CURVE_STATUSES = ("event", "stopped", "closed", "max-points", "failed", "start")


# --------------------------------------------------------------------------- the protocol


@dataclass(frozen=True)
class Evaluation:
    """What a problem returns at a point: ``F(z)``, its Jacobian and any payload.

    Attributes
    ----------
    residual : ndarray, shape (n,)
    jacobian : ndarray, shape (n, n + 1)
    data : object
        Problem-specific (e.g. a monodromy matrix); handed back to the problem's hooks and
        kept on each `Point`.
    """

    residual: np.ndarray
    jacobian: np.ndarray
    data: Any = None


class Problem:
    """A curve ``F(z) = 0`` of ``n`` equations in ``n + 1`` unknowns (see the module's
    docstring). Subclass it and implement `evaluate`; the other hooks are optional."""

    def evaluate(self, z: np.ndarray) -> Evaluation | None:
        """``F(z)`` and its Jacobian, or None when ``z`` is outside the problem's domain or
        the evaluation failed (the follower then takes a smaller step)."""
        raise NotImplementedError

    def tangent(self, z: np.ndarray, ev: Evaluation) -> np.ndarray:
        """A vector spanning the null space of ``ev.jacobian`` (any length, any sign)."""
        return null_vector(ev.jacobian)

    def test_functions(self, z: np.ndarray, ev: Evaluation) -> Mapping[str, float]:
        """Named scalars whose sign changes along the curve are located and recorded."""
        return {}

    def events(self, z: np.ndarray, ev: Evaluation) -> Mapping[str, float]:
        """Named scalars whose sign change is located and ends the curve there."""
        return {}

    def stop(self, z: np.ndarray, ev: Evaluation) -> str | None:
        """A message when the curve is to end at this accepted point (status "stopped"),
        without locating anything; None to go on."""
        return None

    def converged(self, z: np.ndarray, dz: np.ndarray, ev: Evaluation) -> str | None:
        """The problem's own stopping rule for the corrector, after the Newton update
        ``dz`` computed at ``z`` (where ``ev`` was evaluated): "updated" (converged at ``z
        + dz``, which is evaluated once more), "current" (converged at ``z`` itself),
        "continue"; None (the default) uses ``ContinuationSettings.newton_tol``."""
        return None


def null_vector(jac: np.ndarray) -> np.ndarray:
    """The unit vector spanning the null space of an ``(n, n + 1)`` matrix of full rank
    (signed cofactors: the generalised cross product, so its orientation is continuous in
    the matrix)."""
    a = np.asarray(jac, dtype=float)
    n = a.shape[0]
    if a.shape != (n, n + 1):
        raise ValueError(f"jac must have shape (n, n + 1), but it has {a.shape}")
    if n == 1:
        t = np.array([-a[0, 1], a[0, 0]])
    elif n == 2:
        t = np.cross(a[0], a[1])
    else:
        t = np.array([(-1) ** j * np.linalg.det(np.delete(a, j, axis=1))
                      for j in range(n + 1)])
    norm = float(np.linalg.norm(t))
    return t / norm if norm > 0 and math.isfinite(norm) else np.full(n + 1, math.nan)


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class Point:
    """An accepted point of a curve: the unknowns, the unit tangent (oriented along the
    direction of travel) and the problem's evaluation there."""

    z: np.ndarray
    tangent: np.ndarray
    evaluation: Evaluation = field(repr=False)
    tests: Mapping[str, float] = field(default_factory=dict, repr=False)
    events: Mapping[str, float] = field(default_factory=dict, repr=False)


@dataclass(frozen=True)
class Special:
    """A zero of a test function or an event located on the curve.

    Attributes
    ----------
    kind : str
        The test function's (or event's) name.
    z : ndarray, shape (n + 1,)
        The located point (on the curve when ``converged``).
    index : int
        It lies between the curve's points ``index`` and ``index + 1``.
    value : float
        The function's value there.
    converged : bool
        Whether the bracket shrank below ``locate_tol`` with every trial point on the curve.
    message : str
    evaluation : Evaluation or None
        The problem's evaluation at ``z`` (None if not converged).
    """

    kind: str
    z: np.ndarray
    index: int
    value: float
    converged: bool
    message: str
    evaluation: Evaluation | None = field(default=None, repr=False)


@dataclass(frozen=True)
class Curve:
    """A curve traced by `follow`.

    Attributes
    ----------
    points : tuple of Point
        In the order followed (the first is the corrected start).
    specials : tuple of Special
        Zeros of the test functions, in the order met.
    status : str
        One of `CURVE_STATUSES`.
    message : str
    end : Special or None
        The event that ended the curve (status "event").
    rejected : dict
        Rejected steps by reason ("newton", "contraction", "distance", "angle", "chord",
        "evaluation").
    evaluations : int
        Calls of `Problem.evaluate`.
    """

    points: tuple[Point, ...]
    specials: tuple[Special, ...]
    status: str
    message: str
    end: Special | None = None
    rejected: dict[str, int] = field(default_factory=dict)
    evaluations: int = 0

    @property
    def z(self) -> np.ndarray:
        """The points' unknowns, shape (m, n + 1)."""
        if not self.points:
            return np.zeros((0, 0))
        return np.array([p.z for p in self.points])


_MAX_ITER = 10_000  # Newton iterations per correction: more is a mistake, not a need


@dataclass(frozen=True)
class ContinuationSettings:
    """Step control of the continuation core (lengths in the problem's scaled unknowns),
    for `kirchtaylor.locus`'s ``settings=`` (its ``max_step``, ``min_step`` and
    ``max_points`` options build one). Every field is checked at construction (ValueError
    or TypeError naming it).

    Attributes
    ----------
    max_step, min_step : float
        Bounds of the pseudo-arclength step.
    first_step : float, optional
        The first step (default ``max_step``).
    max_points : int
        Budget of accepted points.
    max_iter : int
        Newton iterations per correction.
    newton_tol : float
        Newton stops when the update is below ``newton_tol * max(1, |z|)`` (max norm).
    max_contraction : float
        Largest accepted ratio of successive Newton updates (after the first).
    max_distance : float
        Largest distance of the corrected point from the prediction, relative to the step.
    max_angle : float
        Largest turn of the tangent per step (radians).
    chord_ratio, chord_floor : float
        Largest angle of the chord to the tangents' bisector: ``chord_ratio`` times the
        angle between the tangents plus ``chord_floor`` (radians).
    grow, shrink : float
        Step factors after an easy correction (at most 2 iterations) and a hard one (5 or
        more); a rejected step is halved.
    locate_tol : float
        Length of the final bracket when a special point is located (scaled unknowns).
    closed_after : int
        A curve is "closed" when, after this many points, a step brings it back within half a
        step of its start.
    """

    max_step: float = 0.02
    min_step: float = 1e-7
    first_step: float | None = None
    max_points: int = 5000
    max_iter: int = 10
    newton_tol: float = 1e-12
    max_contraction: float = 0.3
    max_distance: float = 0.3
    max_angle: float = 0.35
    chord_ratio: float = 0.05
    chord_floor: float = 1e-5
    grow: float = 1.3
    shrink: float = 0.7
    locate_tol: float = 1e-11
    closed_after: int = 10

    def __post_init__(self) -> None:
        for name in ("max_step", "min_step", "newton_tol", "max_contraction", "max_distance",
                     "max_angle", "chord_ratio", "chord_floor", "grow", "shrink",
                     "locate_tol"):
            check_positive(name, getattr(self, name))
        if self.first_step is not None:
            check_positive("first_step", self.first_step)
        check_count("max_points", self.max_points, 1, MAX_POINTS)
        check_count("max_iter", self.max_iter, 1, _MAX_ITER)
        check_count("closed_after", self.closed_after, 2, MAX_POINTS)
        if self.min_step > self.max_step:
            raise ValueError(f"min_step must not exceed max_step, but they are"
                             f" {self.min_step!r} and {self.max_step!r}")
        if self.grow < 1 or self.shrink > 1:
            raise ValueError(f"grow must be >= 1 and shrink <= 1, but they are {self.grow!r}"
                             f" and {self.shrink!r}")



# --------------------------------------------------------------------------- Newton


@dataclass(frozen=True)
class Solution:
    """The outcome of `correct` or `solve`.

    Attributes
    ----------
    z : ndarray
        The last iterate.
    evaluation : Evaluation or None
        The problem's evaluation at ``z`` (None when it failed).
    converged : bool
    iterations : int
    contraction : float
        Largest ratio of successive updates after the first (0 for fewer than 3 updates).
    reason : str
        "converged", or why not: "evaluation", "singular", "contraction", "max-iter".
    """

    z: np.ndarray
    evaluation: Evaluation | None
    converged: bool
    iterations: int
    contraction: float
    reason: str

    @property
    def residual(self) -> float:
        """Max norm of the residual at ``z`` (NaN without an evaluation)."""
        if self.evaluation is None:
            return math.nan
        return float(np.abs(self.evaluation.residual).max(initial=0.0))


def _newton(fun: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, Any] | None],
            z0: np.ndarray, *, max_iter: int, tol: float, max_contraction: float | None,
            rule: Callable[[np.ndarray, np.ndarray, Any], str | None] | None = None
            ) -> tuple[np.ndarray, Any, bool, int, float, str]:
    z = np.array(z0, dtype=float)
    last = math.inf
    worst = 0.0
    for it in range(1, max_iter + 1):
        out = fun(z)
        if out is None:
            return z, None, False, it, worst, "evaluation"
        f, jac, payload = out
        try:
            dz = np.linalg.solve(jac, -f)
        except np.linalg.LinAlgError:
            return z, payload, False, it, worst, "singular"
        if not np.all(np.isfinite(dz)):
            return z, payload, False, it, worst, "singular"
        verdict = rule(z, dz, payload) if rule is not None else None
        if verdict == "current":
            return z, payload, True, it, worst, "converged"
        if verdict == "updated":
            z = z + dz
            final = fun(z)
            if final is None:
                return z, None, False, it, worst, "evaluation"
            return z, final[2], True, it, worst, "converged"
        size = float(np.abs(dz).max())
        if it >= 2 and last > 0:
            ratio = size / last
            # NOTE: the contraction of the update is judged from the second ratio on only
            # when the update is still above rounding: at 1e-15 the ratio is noise
            if size > 100 * tol * max(1.0, float(np.abs(z).max())):
                worst = max(worst, ratio)
                if max_contraction is not None and ratio > max_contraction:
                    return z + dz, payload, False, it, worst, "contraction"
        z = z + dz
        last = size
        if verdict is None and size <= tol * max(1.0, float(np.abs(z).max())):
            final = fun(z)
            if final is None:
                return z, None, False, it, worst, "evaluation"
            return z, final[2], True, it, worst, "converged"
    return z, None, False, max_iter, worst, "max-iter"


def correct(problem: Problem, z_pred: Any, normal: Any, *, max_iter: int = 10,
            tol: float = 1e-12, max_contraction: float | None = None) -> Solution:
    """Newton's method on ``F(z) = 0, normal . (z - z_pred) = 0``: the point of the curve in
    the hyperplane through ``z_pred`` normal to ``normal``.

    ``max_contraction``: stop ("contraction") when an update is not at least that much
    smaller than the one before (from the second update on); None: no such test.
    """
    zp = np.asarray(z_pred, dtype=float)
    nv = np.asarray(normal, dtype=float)

    def fun(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, Any] | None:
        ev = problem.evaluate(z)
        if ev is None:
            return None
        f = np.append(np.asarray(ev.residual, dtype=float), float(nv @ (z - zp)))
        jac = np.vstack([np.asarray(ev.jacobian, dtype=float), nv])
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(jac))):
            return None
        return f, jac, ev

    own = getattr(problem, "converged", None)
    z, ev, ok, it, worst, reason = _newton(fun, zp, max_iter=max_iter, tol=tol,
                                           max_contraction=max_contraction, rule=own)
    return Solution(z, ev, ok, it, worst, reason)


def solve(fun: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray] | None], z0: Any, *,
          max_iter: int = 20, tol: float = 1e-13) -> Solution:
    """Newton's method for a square system ``fun(z) = (F, DF)`` (``None`` when it cannot be
    evaluated): an extended system for a codim-2 point, say. ``Solution.evaluation`` holds
    ``Evaluation(F, DF)`` at the last iterate."""

    def wrapped(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, Any] | None:
        out = fun(z)
        if out is None:
            return None
        f, jac = (np.asarray(x, dtype=float) for x in out)
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(jac))):
            return None
        return f, jac, Evaluation(f, jac)

    z, ev, ok, it, worst, reason = _newton(wrapped, np.asarray(z0, dtype=float),
                                           max_iter=max_iter, tol=tol, max_contraction=None)
    return Solution(z, ev, ok, it, worst, reason)


# --------------------------------------------------------------------------- location


def illinois(f: Callable[[float], tuple[float, Any]], fa: float, fb: float, *, xtol: float,
             max_iter: int = 100) -> tuple[float, Any, bool, str]:
    """A zero of ``f`` on ``[0, 1]`` (``fa = f(0)``, ``fb = f(1)`` of opposite signs) by
    the Illinois variant of regula falsi; ``f`` returns ``(value, payload)``, payload None
    when it could not be evaluated. Returns ``(x, payload at x, converged, message)``:
    converged when the bracket is below ``xtol`` (or f vanished exactly)."""
    a, b = 0.0, 1.0
    side = 0
    best: tuple[float, Any] = (0.0, None)
    for _ in range(max_iter):
        c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not a < c < b:
            c = 0.5 * (a + b)
        fc, pay = f(c)
        if pay is None or not math.isfinite(fc):
            return c, best[1], False, f"the curve could not be reached at tau = {c:.6g}"
        best = (c, pay)
        if fc == 0:
            return c, pay, True, "exact zero"
        if (fc > 0) == (fb > 0):
            b, fb = c, fc
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb /= 2
            side = 1
        if b - a <= xtol:
            return c, pay, True, "bracket below locate_tol"
    return best[0], best[1], False, f"no convergence in {max_iter} iterations"


def locate(problem: Problem, p0: Point, p1: Point, fn: Callable[[np.ndarray, Evaluation], float],
           *, name: str = "zero", index: int = 0,
           settings: ContinuationSettings | None = None
           ) -> Special:
    """The zero of ``fn(z, evaluation)`` on the curve between two of its points, whose values
    of ``fn`` have opposite signs (see the module's docstring)."""
    s = settings if settings is not None else ContinuationSettings()
    d = p1.z - p0.z
    length = float(np.linalg.norm(d))
    f0, f1 = fn(p0.z, p0.evaluation), fn(p1.z, p1.evaluation)
    if f0 == 0:
        return Special(name, p0.z.copy(), index, 0.0, True, "zero at a curve point",
                       p0.evaluation)
    if f1 == 0:
        return Special(name, p1.z.copy(), index, 0.0, True, "zero at a curve point",
                       p1.evaluation)

    def at(tau: float) -> tuple[float, Any]:
        sol = correct(problem, p0.z + tau * d, d, max_iter=s.max_iter, tol=s.newton_tol)
        if not sol.converged or sol.evaluation is None:
            return math.nan, None
        return fn(sol.z, sol.evaluation), sol

    xtol = s.locate_tol / max(length, 1e-300)
    tau, sol, ok, msg = illinois(at, f0, f1, xtol=xtol)
    if sol is None:
        z = p0.z + tau * d
        return Special(name, z, index, math.nan, False, msg, None)
    return Special(name, sol.z, index, fn(sol.z, sol.evaluation), ok, msg, sol.evaluation)


# --------------------------------------------------------------------------- the follower


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    """The angle between two unit vectors, accurate for small angles."""
    return 2.0 * math.atan2(float(np.linalg.norm(u - v)), float(np.linalg.norm(u + v)))


def _point(problem: Problem, z: np.ndarray, ev: Evaluation, orient: np.ndarray | None
           ) -> Point | None:
    t = np.asarray(problem.tangent(z, ev), dtype=float)
    norm = float(np.linalg.norm(t))
    if not (norm > 0 and math.isfinite(norm)):
        return None
    if abs(norm - 1.0) > 4 * _EPS:  # a unit tangent from the problem is used as given
        t = t / norm
    if orient is not None and float(t @ orient) < 0:
        t = -t
    return Point(z, t, ev, dict(problem.test_functions(z, ev)), dict(problem.events(z, ev)))


def follow(problem: Problem, z0: Any, *, direction: Any = None,
           settings: ContinuationSettings | None = None, on_curve: bool = False) -> Curve:
    """Trace the curve ``F(z) = 0`` of ``problem`` from (near) ``z0``.

    Parameters
    ----------
    problem : Problem
    z0 : array_like, shape (n + 1,)
        A point on or near the curve, corrected onto it in the plane through ``z0`` normal
        to ``direction`` (when given) or to the tangent at ``z0``.
    direction : array_like, shape (n + 1,), optional
        Orients the first tangent (``t . direction > 0``); default: the tangent as the
        problem gives it.
    settings : ContinuationSettings, optional
        Step control.
    on_curve : bool
        ``z0`` is already a point of the curve (e.g. refined on an extended system): it is
        kept as it is, not corrected.

    Returns
    -------
    Curve
        ``status`` says how it ended; the specials hold the zeros of the test functions.
    """
    s = settings if settings is not None else ContinuationSettings()
    start = np.asarray(z0, dtype=float).ravel()
    counter = _Counter(problem)
    ev0 = counter.evaluate(start)
    if ev0 is None:
        return Curve((), (), "start", "the problem cannot be evaluated at the start",
                     evaluations=counter.count)
    orient = None if direction is None else np.asarray(direction, dtype=float).ravel()
    t_start = np.asarray(problem.tangent(start, ev0), dtype=float)
    normal = orient if orient is not None else t_start
    if on_curve:
        sol = Solution(start, ev0, True, 0, 0.0, "converged")
    else:
        sol = correct(counter, start, normal, max_iter=s.max_iter, tol=s.newton_tol)
    first = (_point(problem, sol.z, sol.evaluation, orient if orient is not None else t_start)
             if sol.converged and sol.evaluation is not None else None)
    if first is None:
        return Curve((), (), "start", f"the start could not be corrected onto the curve"
                     f" ({sol.reason})", evaluations=counter.count)
    pts = [first]
    specials: list[Special] = []
    rejected = dict.fromkeys(("newton", "contraction", "distance", "angle", "chord",
                              "evaluation"), 0)
    h = s.first_step if s.first_step is not None else s.max_step
    h = min(h, s.max_step)
    status, message = "max-points", f"the budget of max_points = {s.max_points} was spent"
    end: Special | None = None
    while len(pts) < s.max_points:
        cur = pts[-1]
        zp = cur.z + h * cur.tangent
        sol = correct(counter, zp, cur.tangent, max_iter=s.max_iter, tol=s.newton_tol,
                      max_contraction=s.max_contraction)
        reason = None
        new: Point | None = None
        if not sol.converged or sol.evaluation is None:
            reason = {"contraction": "contraction", "evaluation": "evaluation"}.get(
                sol.reason, "newton")
        else:
            new = _point(problem, sol.z, sol.evaluation, cur.tangent)
            if new is None:
                reason = "evaluation"
            elif float(np.linalg.norm(new.z - zp)) > s.max_distance * h:
                reason = "distance"
            else:
                turn = _angle(cur.tangent, new.tangent)
                chord = new.z - cur.z
                clen = float(np.linalg.norm(chord))
                mid = cur.tangent + new.tangent
                mid = mid / float(np.linalg.norm(mid))
                if turn > s.max_angle:
                    reason = "angle"
                elif clen == 0 or _angle(chord / clen, mid) > (
                        s.chord_ratio * turn + s.chord_floor
                        + 10 * s.newton_tol * max(1.0, float(np.abs(new.z).max())) / clen):
                    # (the last term: the points are only known to the corrector's
                    # tolerance, which tilts a chord of length clen by up to tol/clen)
                    reason = "chord"
        if reason is not None or new is None:
            rejected[reason or "newton"] += 1
            h /= 2
            if h < s.min_step:
                status = "failed"
                message = (f"no step was accepted down to min_step = {s.min_step:g} at z ="
                           f" {np.array2string(cur.z, precision=10)} (last rejection:"
                           f" {reason})")
                break
            continue
        idx = len(pts) - 1
        for name, v1 in new.tests.items():
            v0 = cur.tests.get(name)
            if v0 is not None and v0 != 0 and math.isfinite(v0) and math.isfinite(v1) \
                    and (v0 > 0) != (v1 > 0):
                specials.append(locate(counter, cur, new, _named(problem, name, "test"),
                                       name=name, index=idx, settings=s))
        hit = [(name, v1) for name, v1 in new.events.items()
               if (v0 := cur.events.get(name)) is not None and math.isfinite(v1)
               and math.isfinite(v0) and v0 != 0 and (v0 > 0) != (v1 > 0)]
        if hit:
            found = [locate(counter, cur, new, _named(problem, name, "event"), name=name,
                            index=idx, settings=s) for name, _ in hit]
            # the first event met along the chord ends the curve
            d = new.z - cur.z
            end = min(found, key=lambda sp: float((sp.z - cur.z) @ d))
            specials = [sp for sp in specials
                        if float((sp.z - cur.z) @ d) <= float((end.z - cur.z) @ d)
                        or sp.index < idx]
            if end.converged and end.evaluation is not None:
                last = _point(problem, end.z, end.evaluation, cur.tangent)
                if last is not None:
                    pts.append(last)
            status = "event"
            message = f"event {end.kind!r} reached" + ("" if end.converged else
                                                       f" (not refined: {end.message})")
            break
        pts.append(new)
        if sol.iterations <= 2:
            h = min(s.grow * h, s.max_step)
        elif sol.iterations >= 5:
            h = max(s.shrink * h, s.min_step)
        why = problem.stop(new.z, new.evaluation)
        if why is not None:
            status, message = "stopped", why
            break
        if len(pts) > s.closed_after and float(np.linalg.norm(new.z - first.z)) < 0.5 * h \
                and float(new.tangent @ first.tangent) > 0:
            status, message = "closed", "the curve came back to its start"
            break
    return Curve(tuple(pts), tuple(specials), status, message, end, rejected, counter.count)


def _named(problem: Problem, name: str, which: str) -> Callable[[np.ndarray, Evaluation], float]:
    hook = problem.test_functions if which == "test" else problem.events

    def fn(z: np.ndarray, ev: Evaluation) -> float:
        return float(hook(z, ev)[name])

    return fn


class _Counter(Problem):
    """The problem with its evaluations counted."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.count = 0

    def evaluate(self, z: np.ndarray) -> Evaluation | None:
        self.count += 1
        return self.problem.evaluate(z)

    def tangent(self, z: np.ndarray, ev: Evaluation) -> np.ndarray:
        return self.problem.tangent(z, ev)

    def test_functions(self, z: np.ndarray, ev: Evaluation) -> Mapping[str, float]:
        return self.problem.test_functions(z, ev)

    def events(self, z: np.ndarray, ev: Evaluation) -> Mapping[str, float]:
        return self.problem.events(z, ev)

    def stop(self, z: np.ndarray, ev: Evaluation) -> str | None:
        return self.problem.stop(z, ev)

    def converged(self, z: np.ndarray, dz: np.ndarray, ev: Evaluation) -> str | None:
        return self.problem.converged(z, dz, ev)
