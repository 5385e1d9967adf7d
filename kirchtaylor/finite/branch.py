"""`bvp_continuation`: a branch of equilibria of a finite rod as an end condition or the
profile's amplitude changes, traced by the pseudo-arclength follower of
`kirchtaylor.periodic.core`, with its folds and bifurcations located and the stability of
every point.

The problem handed to the follower is the multiple-shooting residual of
`kirchtaylor.finite.shooting` in ``z = (x, [beta], lambda)``: the shooting unknowns, for
axisymmetric ends an unfolding parameter ``beta`` (the residual is ``F(x) + beta w`` with
``w`` the left null vector of the Jacobian at the start, next to the equation that pins the
rotation about e3; ``beta = 0`` on every solution, and keeps the system of full rank where
the symmetry makes one equation redundant), and the parameter. The node frames are
coordinates relative to reference frames (rotation vectors), a chart that degenerates at a
rotation of pi: an event ends the follower's curve when a node has turned by 1 rad, and the
branch goes on from there in a chart centred on that point.

The unfolding vector ``w`` must not lie in the range of the Jacobian ``J`` at fixed
parameter: with ``l`` the left null vector of ``J`` (the symmetry's, ``l^T J = 0``), the
extended system is singular where ``l . w = 0``, and its determinant (the test function
below) has a factor ``l . w``. A ``w`` fixed at the start fails as the branch moves on: on
the twisted clamped rod of ``validation/bvp_snap.py`` ``l`` turns away from it and ``l . w``
crosses 0 at 0.42, 0.76 and 1.24 turns, where ``det`` changed sign with ``J`` regular (its
second-smallest singular value 6e-3, 4e-3 and 4e-3 of its largest) and three bifurcations
were reported that are not the rod's. So ``w`` is the left null vector of ``J`` at the
start of each curve, and while the ends keep the symmetry an event ends the curve when
``|l . w|`` falls to 1/2; the branch goes on from there with ``w`` taken afresh.

Test function: ``det`` of the Jacobian at fixed parameter (normalised by its columns),
which changes sign at every fold and simple bifurcation; a located zero is a fold when the
tangent's parameter component vanishes there, a bifurcation otherwise.

Where a pinned branch turns at the straight rod (the apex of a pitchfork: the tweezers'
buckled loop meets the straight rod there) the fold test cannot be refined on the branch,
whose extended Jacobian has a two-dimensional null space at that point; the point is
located on the straight rod instead, as the zero of a doubly bordered test matrix (the
straight rod's Jacobian loses rank two at once, by the rotation about e3), and its
``SpecialPoint.message`` says so.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import (
    MAX_POINTS,
    BadTypeError,
    check_choice,
    check_count,
    check_finite,
    check_flag,
    check_positive,
    check_reals,
)
from ..model.profiles import CosineModulus
from ..model.rod import Rod
from ..periodic import core
from ..results import Provenance, ResultRepr
from . import shooting as sh
from .ends import Clamped, Ends, Tweezers, rotation_about_z
from .solve import Equilibrium, equilibrium, problem_for
from .stability import golden_min
from .stability import stability as stability_of

__all__ = ["BVP_PARAMETERS", "BvpBranch", "SpecialPoint", "bvp_continuation", "switch_branch"]

BVP_PARAMETERS: dict[str, str] = {
    "turns": "the tweezers' end rotation about e3 (turns)",
    "force": "the tweezers' tension (scaled force)",
    "distance": "a clamped end's distance from the start, along its given direction",
    "end_angle": "a clamped end's frame turned about e2 (radians, from the given frame)",
    "end_twist": "a clamped end's frame turned about e3 (turns, from the given frame)",
    "alpha": "the amplitude of a cosine profile E(s) = 1 + alpha cos(omega s)",
}
"""What `bvp_continuation` can vary."""


@dataclass(frozen=True)
class SpecialPoint:
    """A fold or a bifurcation located on a branch.

    Attributes
    ----------
    kind : str
        "fold" (the parameter turns back) or "bifurcation" (another branch crosses: a zero
        of the test function where the tangent's parameter component does not vanish, a
        pitchfork's apex on a pinned branch, or a stability change of a symmetric one).
    value : float
        The parameter there.
    index : int
        It lies between the branch's points ``index`` and ``index + 1``.
    extension, end_torque : float
        ``z(L)`` and ``m(L) . e3`` there.
    converged : bool
        Whether its location converged (on the branch, or for a pitchfork where a pinned
        branch meets the straight rod, on the straight rod: see ``message``).
    equilibrium : Equilibrium or None
        The rod there.
    parameter : str
        The branch's parameter (one of `BVP_PARAMETERS`).
    test_value : float
        The test function at the located point, the residual of its condition: for a fold
        the parameter component of the branch's unit tangent (0 at a fold), for a
        bifurcation found by the follower the normalised determinant of the Jacobian at
        fixed parameter; for a bifurcation of the straight rod (a symmetric branch's, or
        where a pinned branch meets it) the smallest singular value of the shooting
        Jacobian (normalised by its largest) or the norm of the bordered test matrix
        ``G`` it was located on (0 at the bifurcation; ``message`` says which).
    message : str
        How it was located, with the residuals of the system it was solved on, or why
        its location did not converge.
    """

    kind: str  # "fold" or "bifurcation"
    value: float  # the parameter there
    index: int  # between the branch's points index and index + 1
    extension: float
    end_torque: float
    converged: bool
    equilibrium: Equilibrium | None = field(default=None, repr=False)
    parameter: str = "turns"
    test_value: float = math.nan
    message: str = ""


@dataclass(frozen=True, repr=False)
class BvpBranch(ResultRepr):
    """A branch of equilibria.

    Attributes
    ----------
    parameter : str
        One of `BVP_PARAMETERS`.
    values : ndarray, shape (m,)
        The parameter at each point.
    extension, end_torque, linking_number, energy : ndarray, shape (m,)
        ``z(L)``, ``m(L) . e3``, ``Tw + Wr`` (turns) and the elastic energy per point.
    force : ndarray, shape (m, 3)
        The contact force per point.
    stable : ndarray of object, shape (m,)
        True, False or None (not computed / indeterminate) per point.
    n_conjugate : ndarray of int, shape (m,)
        Conjugate points in (0, L) per point (-1 when not known).
    folds, bifurcations : tuple of SpecialPoint
    equilibria : tuple of Equilibrium
    status, message : str
        "ok" (reached the end of the range), "left-range", "max-points", "failed".
    provenance : Provenance
    """

    parameter: str
    values: np.ndarray
    extension: np.ndarray
    end_torque: np.ndarray
    linking_number: np.ndarray
    energy: np.ndarray
    force: np.ndarray
    stable: np.ndarray
    n_conjugate: np.ndarray
    folds: tuple[SpecialPoint, ...]
    bifurcations: tuple[SpecialPoint, ...]
    equilibria: tuple[Equilibrium, ...] = field(repr=False)
    status: str = "ok"
    message: str = ""
    provenance: Provenance | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        """The branch covered the requested range (possibly leaving it at the far end
        after folds)."""
        return self.status in ("ok", "left-range")

    def stability_changes(self) -> list[int]:
        """Indices ``i`` where ``stable`` differs between points ``i`` and ``i + 1``."""
        st = self.stable
        return [i for i in range(len(st) - 1)
                if st[i] is not None and st[i + 1] is not None and st[i] != st[i + 1]]

    def plot(self, **kw: Any) -> Any:
        """Extension and end torque against the parameter (`figures.plot_branch`)."""
        from .figures import plot_branch

        return plot_branch(self, **kw)

    def save(self, path: Any) -> Any:
        """The branch's curves as ``.csv``, ``.npz`` or ``.h5`` (`files.save_branch`)."""
        from .files import save_branch

        return save_branch(self, path)


def _value_of(eq: Equilibrium, parameter: str) -> float:
    ends = eq.ends
    if parameter in ("turns", "force"):
        if not isinstance(ends, Tweezers):
            raise ValueError(f"parameter {parameter!r} needs Tweezers ends, but the"
                             f" equilibrium has {type(ends).__name__}")
        return float(getattr(ends, parameter))
    if parameter == "distance":
        if not isinstance(ends, Clamped):
            raise ValueError("parameter 'distance' needs Clamped ends, but the equilibrium"
                             f" has {type(ends).__name__}")
        d = float(np.linalg.norm(ends.position))
        if d == 0:
            raise ValueError("parameter 'distance' needs an end away from the start (its"
                             " direction is what stays fixed)")
        return d
    if parameter in ("end_angle", "end_twist"):
        if not isinstance(ends, Clamped):
            raise ValueError(f"parameter {parameter!r} needs Clamped ends, but the"
                             f" equilibrium has {type(ends).__name__}")
        return 0.0
    if parameter == "alpha":
        if not isinstance(eq.rod.modulus, CosineModulus):
            raise ValueError("parameter 'alpha' needs a rod with a CosineModulus profile")
        return float(eq.rod.modulus.alpha)
    raise ValueError(f"parameter must be one of {tuple(BVP_PARAMETERS)}, but it is"
                     f" {parameter!r}")


class _Curve(core.Problem):
    """The continuation problem in one chart (reference iterate)."""

    def __init__(self, eq: Equilibrium, parameter: str, ref: sh.Iterate,
                 w: np.ndarray | None) -> None:
        self.eq, self.parameter, self.ref, self.w = eq, parameter, ref, w
        self.base = eq.problem
        self.n = self.base.n_unknowns
        self.sym = self.base.phase is not None
        pos = np.asarray(getattr(eq.ends, "position", np.zeros(3)), dtype=float)
        self.direction = pos / np.linalg.norm(pos) if parameter == "distance" else None

    # ------------------------------------------------------------------ the rod at lambda
    def ends_rod(self, lam: float) -> tuple[Ends, Rod]:
        ends, rod = self.eq.ends, self.eq.rod
        if self.parameter == "turns":
            assert isinstance(ends, Tweezers)
            return Tweezers(force=ends.force, turns=lam), rod
        if self.parameter == "force":
            assert isinstance(ends, Tweezers)
            return Tweezers(force=lam, turns=ends.turns), rod
        if self.parameter == "distance":
            assert isinstance(ends, Clamped) and self.direction is not None
            return Clamped(position=lam * self.direction, frame=ends.frame), rod
        if self.parameter == "end_angle":
            assert isinstance(ends, Clamped)
            c, sn = math.cos(lam), math.sin(lam)
            ry = np.array([[c, 0.0, sn], [0.0, 1.0, 0.0], [-sn, 0.0, c]])
            return Clamped(position=ends.position, frame=ends.frame @ ry.T), rod
        if self.parameter == "end_twist":
            assert isinstance(ends, Clamped)
            return Clamped(position=ends.position,
                           frame=ends.frame @ rotation_about_z(2 * math.pi * lam)), rod
        assert isinstance(rod.modulus, CosineModulus)
        return ends, rod.with_alpha(lam)

    def problem(self, lam: float) -> sh.Problem | None:
        try:
            ends, rod = self.ends_rod(lam)
        except ValueError:
            return None  # e.g. alpha outside [0, 1)
        p = problem_for(rod, self.eq.length, ends, self.base.n_segments, self.base.tol,
                        self.base.phase)
        return p

    def split(self, z: np.ndarray) -> tuple[np.ndarray, float, float]:
        x = z[:self.n]
        beta = float(z[self.n]) if self.sym else 0.0
        return x, beta, float(z[-1])

    def iterate(self, z: np.ndarray) -> tuple[sh.Problem, sh.Iterate] | None:
        x, _, lam = self.split(z)
        prob = self.problem(lam)
        if prob is None:
            return None
        return prob, self.ref.step(prob, x)

    # ------------------------------------------------------------------ the protocol
    def evaluate(self, z: np.ndarray) -> core.Evaluation | None:
        got = self.iterate(z)
        if got is None:
            return None
        prob, it = got
        ev = sh.evaluate(prob, it)
        if not ev.ok or ev.jacobian is None or ev.jac_nu is None:
            return None
        dlam = self._d_lambda(prob, it, ev, float(z[-1]))
        if dlam is None:
            return None
        r, j = ev.residual, ev.jacobian
        if self.sym:
            assert self.w is not None
            beta = float(z[self.n])
            res = r.copy()
            res[:-1] += beta * self.w
            wcol = np.append(self.w, 0.0)[:, None]
            jac = np.hstack([j, wcol, dlam[:, None]])
        else:
            res = r
            jac = np.hstack([j, dlam[:, None]])
        return core.Evaluation(res, jac, (prob, it))

    def _d_lambda(self, prob: sh.Problem, it: sh.Iterate, ev: sh.Evaluation, lam: float
                  ) -> np.ndarray | None:
        assert ev.jac_nu is not None and ev.ends is not None
        d = np.zeros_like(ev.residual)
        row = 9 * (prob.n_segments - 1)
        if self.parameter == "turns":
            _, _, d_target = sh._mismatch(prob.target_frame, ev.ends[1])
            d[row:row + 3] = d_target @ np.array([0.0, 0.0, 2 * math.pi])
        elif self.parameter == "force":
            d = ev.jac_nu @ np.array([0.0, 0.0, prob.h**2])
        elif self.parameter == "distance":
            assert self.direction is not None
            d[row:row + 3] = -self.direction / prob.h
        elif self.parameter == "end_angle":
            _, _, d_target = sh._mismatch(prob.target_frame, ev.ends[1])
            d[row + 3:row + 6] = d_target @ np.array([0.0, 1.0, 0.0])
        elif self.parameter == "end_twist":
            _, _, d_target = sh._mismatch(prob.target_frame, ev.ends[1])
            d[row + 3:row + 6] = d_target @ np.array([0.0, 0.0, 2 * math.pi])
        else:
            # NOTE: the amplitude is a profile value, not among the variational equations'
            # arguments: a central difference (step 1e-6, error ~1e-12 against residuals of
            # O(1)) is the one derivative here that is not exact.
            step = 1e-6
            vals = []
            for sgn in (1.0, -1.0):
                p2 = self.problem(lam + sgn * step)
                if p2 is None:
                    return None
                e2 = sh.evaluate(p2, it, jacobian=False)
                if not e2.ok:
                    return None
                vals.append(e2.residual)
            d = (vals[0] - vals[1]) / (2 * step)
        return d

    def tangent(self, z: np.ndarray, ev: core.Evaluation) -> np.ndarray:
        return _null(ev.jacobian)

    def test_functions(self, z: np.ndarray, ev: core.Evaluation) -> Mapping[str, float]:
        jx = ev.jacobian[:, :-1]
        norms = np.linalg.norm(jx, axis=0)
        norms[norms == 0] = 1.0
        sign, logdet = np.linalg.slogdet(jx / norms)
        return {"det": float(sign * math.exp(logdet)) if sign != 0 else 0.0}

    def events(self, z: np.ndarray, ev: core.Evaluation) -> Mapping[str, float]:
        x = z[:self.n]
        out = {"chart": 1.0 - _max_rotation(self.base, x)}
        if self.sym and self.ends_rod(float(z[-1]))[0].axisymmetric:
            # NOTE: only while the ends keep the symmetry: an end frame turned about e2
            # ("end_angle") breaks it, J is regular off the start, and a w re-taken as its
            # smallest left singular vector (a soft in-plane mode of a planar rod, which
            # the pinning row does not see) makes the extended system singular: that
            # branch from the clamped elastica failed at 1.26 rad so.
            assert self.w is not None
            out["unfolding"] = _unfolding_overlap(ev.jacobian[:-1, :self.n], self.w) - 0.5
        out.update(self.range_events(float(z[-1])))
        return out

    range_events: Callable[[float], dict[str, float]] = staticmethod(lambda lam: {})
    closure: _Closure | None = None

    def stop(self, z: np.ndarray, ev: core.Evaluation) -> str | None:
        if self.closure is None:
            return None
        prob, it = ev.data
        return self.closure.accept(it, float(z[-1]))


_CLOSED = "the branch came back to its start"


class _Closure:
    """Whether a branch has come back to its start, over all its curves: the follower's own
    test compares chart coordinates within one curve, and a branch restarted at events (a
    new chart, a new unfolding vector) is several curves. Points are compared by their
    shooting unknowns in the lab (force, moments, node positions and frames) and the
    parameter: closed at a point nearer the start than half its step from the previous
    one, in the unknowns and in the parameter, heading the way the branch left the
    start."""

    def __init__(self, closed_after: int = 10) -> None:
        self.closed_after = closed_after
        self.first: np.ndarray | None = None
        self.first_step: np.ndarray | None = None
        self.prev: np.ndarray | None = None
        self.count = 0

    @staticmethod
    def _vector(it: sh.Iterate, lam: float) -> np.ndarray:
        return np.concatenate([it.nu, it.rho.ravel(), it.frames.ravel(), it.mu.ravel(),
                               [lam]])

    def accept(self, it: sh.Iterate, lam: float) -> str | None:
        v = self._vector(it, lam)
        prev, self.prev = self.prev, v
        self.count += 1
        if prev is None:
            self.first = v
            return None
        step = v - prev
        if self.first_step is None:
            self.first_step = step
        assert self.first is not None
        # NOTE: the unknowns and the parameter each within half the step: the twisted rod
        # of validation/bvp_snap.py is the same rod again (same force and moments) at 2
        # turns, with another linking number; its branch is not closed there
        d = v - self.first
        if (self.count > self.closed_after
                and float(np.linalg.norm(d[:-1])) < 0.5 * float(np.linalg.norm(step[:-1]))
                and abs(float(d[-1])) <= 0.5 * abs(float(step[-1]))
                and float(step @ self.first_step) > 0):
            return _CLOSED
        return None


def _left_null(j: np.ndarray) -> np.ndarray:
    """The left singular vector of ``j`` of its smallest singular value (unit)."""
    u, _, _ = np.linalg.svd(j)
    return u[:, -1]


def _unfolding_overlap(j: np.ndarray, w: np.ndarray) -> float:
    """The length of the projection of the unit vector ``w`` on the left null space of the
    Jacobian ``j`` at fixed parameter: the singular vectors of its smallest singular value
    and of any other below 1e-8 of the largest (at a fold or bifurcation the null space has
    two dimensions: the projection only grows there)."""
    u, sv, _ = np.linalg.svd(j)
    small = sv <= 1e-8 * sv[0]
    small[-1] = True
    return float(np.linalg.norm(u[:, small].T @ w))


def _null(jac: np.ndarray) -> np.ndarray:
    _, _, vt = np.linalg.svd(jac)
    return vt[-1]


def _max_rotation(prob: sh.Problem, x: np.ndarray) -> float:
    m = 0.0
    for k in range(1, prob.n_segments):
        d = x[prob.node_columns(k)][3:6]
        m = max(m, float(np.linalg.norm(d)))
    return m


def bvp_continuation(eq: Equilibrium, parameter: str, values: Any, *,
                     max_step: float | None = None, max_points: int = 400,
                     stability: bool = True, n_samples: int = 101) -> BvpBranch:
    """Follow the branch of equilibria through ``eq`` as ``parameter`` changes.

    Parameters
    ----------
    eq : Equilibrium
        A converged equilibrium (from `kirchtaylor.bvp`) at the branch's start.
    parameter : str
        One of `BVP_PARAMETERS`: "turns", "force" (tweezers), "distance" (a clamped end
        moving along its direction), "end_angle" / "end_twist" (a clamped end's frame
        turned about e2, in radians / about e3, in turns), "alpha" (a cosine profile's
        amplitude).
    values : array_like, shape (m,), m >= 2
        The parameter's range: the branch heads from ``eq``'s value towards
        ``values[-1]`` and ends when it leaves the interval spanned by ``values`` and
        ``eq``'s value (it may turn at folds and cross it several times).
    max_step : float, optional
        Largest pseudo-arclength step (in the scaled unknowns and the parameter); default
        a fiftieth of the range.
    max_points : int
        Budget of branch points.
    stability : bool
        Compute each point's conjugate points (the dominant cost of a branch).
    n_samples : int
        Samples of each point's shape.

    Returns
    -------
    BvpBranch
        With ``.folds`` and ``.bifurcations`` located on the branch and ``.stable`` per
        point. A failure of the follower is a status, never an exception.

    Raises
    ------
    TypeError, ValueError
        For ``eq`` not a converged `Equilibrium`, an unknown parameter or one the ends do
        not have, fewer than two values or values not finite.
    """
    if not isinstance(eq, Equilibrium):
        raise BadTypeError(f"eq must be an Equilibrium (from kirchtaylor.bvp), but it is"
                           f" {type(eq).__name__}")
    if not eq.ok:
        raise ValueError(f"eq must be a converged equilibrium, but its status is"
                         f" {eq.status!r}")
    check_choice("parameter", parameter, tuple(BVP_PARAMETERS))
    lam0 = _value_of(eq, parameter)
    vals = check_reals("values", values)
    if vals.size < 2:
        raise ValueError("values must hold at least two finite numbers")
    max_points = check_count("max_points", max_points, 2, MAX_POINTS)
    stability = check_flag("stability", stability)
    n_samples = check_count("n_samples", n_samples, 2, 10**7)
    lo, hi = float(min(vals.min(), lam0)), float(max(vals.max(), lam0))
    if hi <= lo:
        raise ValueError("values must span an interval of positive length")
    if max_step is not None:
        max_step = check_positive("max_step", max_step)
    target = float(vals[-1]) if vals[-1] != lam0 else float(vals[0])
    sign = 1.0 if target > lam0 else -1.0
    length = eq.length

    def range_events(lam: float) -> dict[str, float]:
        ev = {"lower end": lam - lo + 1e-12 * (hi - lo),
              "upper end": hi - lam + 1e-12 * (hi - lo)}
        if parameter == "distance":
            ev["distance = L"] = length - lam
        return ev

    ref = eq.iterate
    base = eq.problem
    w = None
    if base.phase is not None:
        ev0 = sh.evaluate(base, ref)
        assert ev0.jacobian is not None
        u, sv, _ = np.linalg.svd(ev0.jacobian[:-1])
        if sv[-1] > 1e-9 * sv[0]:
            # NOTE: no symmetry kernel: the start is fixed by the rotation about e3 (a
            # straight rod). The branch is followed without the pinning equation; its
            # bifurcations into the circle of rotated solutions are double, found from the
            # conjugate points (`_symmetric_bifurcations`), and `switch_branch` leaves them.
            base = dataclasses.replace(base, phase=None)
            eq = dataclasses.replace(eq, problem=base)
        else:
            w = u[:, -1]
    if max_step is None:
        # NOTE: the arclength of the range is that of the shooting unknowns too (node
        # rotations and moments move with the parameter): the default step is a
        # fortieth of the range's arclength estimated from the start's tangent.
        ev1 = _Curve(eq, parameter, ref, w).evaluate(
            np.append(np.zeros(base.n_unknowns + (1 if base.phase is not None else 0)),
                      lam0))
        t_lam = abs(float(_null(ev1.jacobian)[-1])) if ev1 is not None else 1.0
        max_step = (hi - lo) / max(t_lam, 1e-3) / 40
    step = float(max_step)
    settings = core.ContinuationSettings(max_step=step, min_step=step * 1e-6,
                                         first_step=step / 4, max_points=max_points,
                                         newton_tol=1e-11, locate_tol=1e-9)
    points: list[tuple[sh.Problem, sh.Iterate, float]] = []
    specials: list[tuple[str, sh.Problem, sh.Iterate, float, int, bool, float, str]] = []
    status, message = "max-points", f"the budget of max_points = {max_points} was spent"
    budget_message = message
    direction_lam = sign
    prev_tangent: np.ndarray | None = None
    closure = _Closure()
    while len(points) < max_points:
        curve = _Curve(eq, parameter, ref, w)
        curve.range_events = range_events
        curve.closure = closure
        n = base.n_unknowns + (1 if base.phase is not None else 0)
        z0 = np.zeros(n + 1)
        lam_start = points[-1][2] if points else lam0
        z0[-1] = lam_start
        if prev_tangent is None:
            direction = np.zeros(n + 1)
            direction[-1] = direction_lam
            ev_start = curve.evaluate(z0)
            if ev_start is None:
                status, message = "failed", "the start could not be evaluated"
                break
            t = _null(ev_start.jacobian)
            direction = t if float(t[-1]) * direction_lam > 0 else -t
        else:
            direction = prev_tangent
        remaining = max_points - len(points) + (1 if points else 0)
        c = core.follow(curve, z0, direction=direction,
                        settings=dataclasses.replace(settings, max_points=max(2, remaining)))
        if c.status == "start" or not c.points:
            status, message = "failed", c.message
            break
        new_pts = c.points if not points else c.points[1:]
        base_index = len(points) - (0 if not points else 1)
        for p in new_pts:
            prob, it = p.evaluation.data
            points.append((prob, it, float(p.z[-1])))
        for sp in c.specials:
            if sp.evaluation is None:
                continue
            prob, it = sp.evaluation.data
            t = _null(sp.evaluation.jacobian)
            if abs(float(t[-1])) < 1e-4:
                continue  # a fold: located below from the tangent
            specials.append(("bifurcation", prob, it, float(sp.z[-1]), base_index + sp.index,
                             sp.converged, float(sp.value), sp.message))
        for j in range(len(c.points) - 1):
            p0, p1 = c.points[j], c.points[j + 1]
            if (p0.tangent[-1] > 0) == (p1.tangent[-1] > 0):
                continue
            chord = p1.z - p0.z

            def fold_fn(z: np.ndarray, ev: core.Evaluation, chord: np.ndarray = chord
                        ) -> float:
                t = _null(ev.jacobian)
                return float(t[-1] if t @ chord > 0 else -t[-1])

            sp = core.locate(curve, p0, p1, fold_fn, name="fold", index=j, settings=settings)
            if sp.evaluation is not None:
                prob, it = sp.evaluation.data
                specials.append(("fold", prob, it, float(sp.z[-1]), base_index + j,
                                 sp.converged, float(sp.value), sp.message))
        if c.status == "event" and c.end is not None and c.end.kind in ("chart",
                                                                         "unfolding"):
            last = c.points[-1]
            prob, it = last.evaluation.data
            if w is not None and c.end.kind == "unfolding":
                # the unfolding vector taken afresh: the symmetry's left null vector here
                ev_w = sh.evaluate(prob, it)
                assert ev_w.jacobian is not None
                w = _left_null(ev_w.jacobian[:-1])
            # the tangent in the new chart: to first order the same vector (the rotation
            # vectors are re-centred, the rest are plain coordinates)
            prev_tangent = last.tangent.copy()
            ref = it
            base = prob
            continue
        if c.status == "event" and c.end is not None:
            status = "ok" if ((c.end.kind == "upper end") == (sign > 0)) else "left-range"
            message = f"the branch reached the {c.end.kind} of the range" if c.end.kind in (
                "lower end", "upper end") else f"event {c.end.kind!r}"
            if c.end.kind == "distance = L":
                status = "ok"
        elif c.status == "failed":
            status, message = "failed", c.message
        elif c.status == "closed" or (c.status == "stopped" and c.message == _CLOSED):
            status, message = "ok", _CLOSED
        else:
            status, message = c.status, (budget_message if c.status == "max-points"
                                         else c.message)
        break
    br = _assemble(eq, parameter, points, specials, status, message, stability, n_samples)
    if eq.problem.phase is None and eq.ends.axisymmetric and stability:
        br = _symmetric_bifurcations(br, eq, parameter)
    return br


def _fixed_lambda(curve: _Curve, it: sh.Iterate, lam: float
                  ) -> tuple[sh.Problem, sh.Newton] | None:
    prob = curve.problem(lam)
    if prob is None:
        return None
    res = sh.newton(prob, it, max_iterations=20)
    return (prob, res) if res.status == "converged" else None


def _smallest(prob: sh.Problem, it: sh.Iterate) -> tuple[float, np.ndarray]:
    ev = sh.evaluate(prob, it)
    assert ev.jacobian is not None
    _, sv, vt = np.linalg.svd(ev.jacobian)
    return float(sv[-1] / sv[0]), vt


def _first_minimum(q: Callable[[float], float], a: float, b: float) -> tuple[float, float]:
    """The first local minimum of ``q`` met from ``a`` towards ``b`` on 9 points, refined by
    golden-section search between its neighbours: ``(lambda, q)``."""
    grid = np.linspace(a, b, 9)
    qs = [q(float(x)) for x in grid]
    j = next((j for j in range(1, 8) if qs[j] <= qs[j - 1] and qs[j] <= qs[j + 1]),
             int(np.argmin(qs)))
    lo_, hi_ = float(grid[max(j - 1, 0)]), float(grid[min(j + 1, 8)])
    return golden_min(q, min(lo_, hi_), max(lo_, hi_))


def _symmetric_bifurcations(br: BvpBranch, eq: Equilibrium, parameter: str) -> BvpBranch:
    """The bifurcations of a branch fixed by the rotation about e3 (a straight rod): at
    each change of its stability, the zero of the smallest singular value of the shooting
    Jacobian (a double zero: two rotated copies of one mode), by golden-section search in
    the parameter, each trial corrected onto the branch at fixed parameter."""
    curve = _Curve(eq, parameter, eq.iterate, None)
    found = list(br.bifurcations)
    for i in br.stability_changes():
        e0 = br.equilibria[i]
        a, b = float(br.values[i]), float(br.values[i + 1])
        cache: dict[float, tuple[sh.Problem, sh.Iterate]] = {}

        def q(lam: float, e0: Equilibrium = e0, cache: dict[float, Any] = cache) -> float:
            got = _fixed_lambda(curve, e0.iterate, lam)
            if got is None:
                return math.inf
            cache[lam] = (got[0], got[1].iterate)
            return _smallest(got[0], got[1].iterate)[0]

        # NOTE: a wide bracket (a long step) may hold several bifurcations (each a zero of
        # q); the stability changes at the first one met, so q is scanned on 9 points from
        # a towards b and the first local minimum is refined.
        lam_b, q_b = _first_minimum(q, a, b)
        # the zero found must be the first one from point i: just before it the rod must
        # still have point i's stability (else look again between point i and it)
        for _ in range(3):
            if lam_b not in cache or not q_b < 1e-6:
                break
            before = lam_b - 1e-6 * (b - a)
            got = _fixed_lambda(curve, e0.iterate, before)
            if got is None:
                break
            st = stability_of(got[0], got[1].iterate, True)
            if st.stable == br.stable[i]:
                break
            lam_b, q_b = _first_minimum(q, a, before)
        if lam_b not in cache or not q_b < 1e-6:
            continue
        prob, it = cache[lam_b]
        ends, rod = curve.ends_rod(lam_b)
        ev_b = sh.evaluate(prob, it, jacobian=False)
        r_b = float(np.abs(ev_b.residual).max()) if ev_b.ok else math.inf
        res = sh.Newton("converged", "a bifurcation point", it, r_b, 0)
        e = equilibrium(rod, eq.length, ends, prob, res, 101, False)
        found.append(SpecialPoint(
            "bifurcation", lam_b, i, e.extension, e.end_torque, True, e, parameter, q_b,
            "located on the symmetric branch: the zero of the shooting Jacobian's smallest"
            f" singular value (golden-section search; sigma_min / sigma_max = {q_b:.2e},"
            f" shooting residual {r_b:.2e})"))
    return dataclasses.replace(br, bifurcations=tuple(found))




def _symmetric_iterate(it: sh.Iterate) -> sh.Iterate:
    """``it`` projected onto the rods fixed by the rotation about e3: force, moments and
    node positions along e3, node frames turned about it."""
    nu, rho, mu = it.nu.copy(), it.rho.copy(), it.mu.copy()
    nu[:2] = 0.0
    rho[:, :2] = 0.0
    mu[:, :2] = 0.0
    frames = np.array([rotation_about_z(math.atan2(f[0, 1], f[0, 0])) for f in it.frames])
    return sh.Iterate(nu, rho, frames, mu)


def _bordered(jac: np.ndarray, scale: float, u2: np.ndarray, v2: np.ndarray
              ) -> np.ndarray | None:
    """The 2 x 2 block ``G`` of the bordered system ``[[J / scale, U], [V^T, 0]] [X; G] =
    [0; I]``; ``G = 0`` exactly where ``J`` has a two-dimensional null
    space, and ``G`` is smooth in the parameter while the bordered matrix is regular."""
    n = jac.shape[1]
    m = np.block([[jac / scale, u2], [v2.T, np.zeros((2, 2))]])
    rhs = np.vstack([np.zeros((n, 2)), np.eye(2)])
    try:
        return np.linalg.solve(m, rhs)[n:]
    except np.linalg.LinAlgError:
        return None


def _straight_bifurcation(eq: Equilibrium, parameter: str, it: sh.Iterate, lam_est: float,
                          index: int, neighbours: list[float], n_samples: int
                          ) -> SpecialPoint | None:
    """The bifurcation of the straight rod near ``lam_est``, where a pinned branch of
    ``eq`` (its point ``it`` there nearly straight) meets it, located on the straight rod.

    The rotation about e3 makes the straight rod's bending modes come in pairs: its
    shooting Jacobian ``J`` (unpinned) loses rank two at once, its determinant and
    smallest singular value have no sign change. A doubly bordered system (borders: the
    singular vectors of the two smallest singular values at ``lam_est``) gives a 2 x 2
    ``G(lambda)``, smooth and zero at the bifurcation; its Frobenius product with
    ``G`` at the bracket's lower end has a simple zero there, found by Illinois regula
    falsi in the parameter, each trial the straight rod solved by Newton at fixed
    parameter. The system solved is the shooting residual and ``G = 0``; both residuals
    are in the message, ``|G|`` in ``test_value``. None if the straight rod cannot be
    solved or no sign change is bracketed."""
    base = dataclasses.replace(eq.problem, phase=None)
    curve = _Curve(dataclasses.replace(eq, problem=base), parameter, eq.iterate, None)
    got0 = _fixed_lambda(curve, _symmetric_iterate(it), lam_est)
    if got0 is None:
        return None
    prob0, res0 = got0
    ev0 = sh.evaluate(prob0, res0.iterate)
    assert ev0.jacobian is not None
    # NOTE: one scale for the whole Jacobian, not one per column: in single shooting
    # of the tweezers the bending moment's two columns are the whole null space and
    # vanish at the bifurcation, and normalising them away hides the zero of G.
    u, sv0, vt = np.linalg.svd(ev0.jacobian)
    scale = float(sv0[0]) if sv0[0] > 0 else 1.0
    u2, v2 = u[:, -2:], vt[-2:].T
    it_c = res0.iterate

    def g_at(lam: float) -> tuple[np.ndarray, sh.Problem, sh.Newton] | None:
        got = _fixed_lambda(curve, it_c, lam)
        if got is None:
            return None
        ev = sh.evaluate(got[0], got[1].iterate)
        if ev.jacobian is None:
            return None
        g = _bordered(ev.jacobian, scale, u2, v2)
        return None if g is None else (g, got[0], got[1])

    half = max([abs(v - lam_est) for v in neighbours] + [1e-9 * max(1.0, abs(lam_est))])
    for _ in range(4):
        a, b = lam_est - half, lam_est + half
        ga, gb = g_at(a), g_at(b)
        if ga is None or gb is None:
            return None
        g_ref = ga[0]
        fa, fb = float(np.sum(ga[0] * g_ref)), float(np.sum(gb[0] * g_ref))
        if fa * fb < 0:
            break
        half *= 4
    else:
        return None

    def f(tau: float) -> tuple[float, Any]:
        got = g_at(a + tau * (b - a))
        if got is None:
            return math.nan, None
        return float(np.sum(got[0] * g_ref)), got

    xtol = 1e-13 * max(1.0, abs(lam_est)) / (b - a)
    tau, pay, ok, how = core.illinois(f, fa, fb, xtol=xtol)
    if pay is None:
        return None
    g, prob, res = pay
    lam = a + tau * (b - a)
    g_norm = float(np.linalg.norm(g))
    ends, rod = curve.ends_rod(lam)
    e = equilibrium(rod, eq.length, ends, prob, res, n_samples, False)
    return SpecialPoint(
        "bifurcation", lam, index, e.extension, e.end_torque, ok, e, parameter, g_norm,
        f"where the branch meets the straight rod: located on the straight rod, the zero of"
        f" the bordered test matrix G ({how}; |G| = {g_norm:.2e}, shooting residual"
        f" {res.residual:.2e})")


def switch_branch(bif: SpecialPoint, *, amplitude: float = 0.05, side: float = 1.0,
                  parameter_offset: float = 0.0) -> Equilibrium:
    """An equilibrium on the branch that bifurcates at ``bif`` (of a symmetric branch):
    the bifurcation point moved by ``amplitude`` along a null vector of its shooting
    Jacobian, then Newton's method at the parameter ``bif.value + parameter_offset``, with
    the rotation about e3 pinned on the new branch. The result's status says whether it
    converged (and `bvp_continuation` follows it from there).

    Parameters
    ----------
    bif : SpecialPoint
        A located bifurcation (``kind == "bifurcation"``, from a `BvpBranch`).
    amplitude : float
        The largest change of a scaled shooting unknown in the first guess, in (0, 1].
    side : float
        +1 or -1: which way along the null vector (the two halves of a pitchfork).
    parameter_offset : float
        Where the new branch is sought, relative to ``bif.value`` in the branch's
        parameter; at most half of ``max(1, |bif.value|)`` away.

    Raises
    ------
    TypeError, ValueError
        For ``bif`` not a located bifurcation, or an argument outside its range.
    """
    if not isinstance(bif, SpecialPoint):
        raise BadTypeError(f"bif must be a SpecialPoint (from a BvpBranch's bifurcations),"
                           f" but it is {type(bif).__name__}")
    if bif.kind != "bifurcation":
        raise ValueError(f"bif must be a bifurcation, but it is a {bif.kind!r}")
    amplitude = check_positive("amplitude", amplitude)
    if amplitude > 1.0:
        raise ValueError(f"amplitude must lie within (0, 1] (scaled unknowns), but it is"
                         f" {amplitude!r}")
    side = check_finite("side", side)
    if side not in (1.0, -1.0):
        raise ValueError(f"side must be +1 or -1, but it is {side!r}")
    parameter_offset = check_finite("parameter_offset", parameter_offset)
    reach = 0.5 * max(1.0, abs(float(bif.value)))
    if abs(parameter_offset) > reach:
        raise ValueError(f"parameter_offset must be within +-{reach:.6g} of the bifurcation"
                         f" (a step onto the new branch), but it is {parameter_offset!r}")
    e = bif.equilibrium
    if e is None:
        raise ValueError("bif carries no equilibrium (it was not located)")
    prob0 = e.problem
    _, vt = _smallest(prob0, e.iterate)
    v = vt[-1] * side
    guess = e.iterate.step(prob0, amplitude * v / max(float(np.abs(v).max()), 1e-300))
    m0 = guess.mu[0]
    perp = np.array([-m0[1], m0[0], 0.0])
    phase = perp / np.linalg.norm(perp) if np.linalg.norm(perp) > 0 else None
    parameter = bif.parameter
    # an end angle is measured from the equilibrium's own end frame (`_value_of`)
    lam = (parameter_offset if parameter in ("end_angle", "end_twist")
           else bif.value + parameter_offset)
    curve = _Curve(e, parameter, e.iterate, None)
    ends, rod = curve.ends_rod(lam) if parameter_offset else (e.ends, e.rod)
    prob = problem_for(rod, e.length, ends, prob0.n_segments, prob0.tol, phase)
    from .solve import solve

    return solve(rod, e.length, ends, prob, guess, n_samples=e.s.size)


def _assemble(eq: Equilibrium, parameter: str,
              points: list[tuple[sh.Problem, sh.Iterate, float]],
              specials: list[tuple[str, sh.Problem, sh.Iterate, float, int, bool, float,
                                   str]],
              status: str, message: str, with_stability: bool, n_samples: int) -> BvpBranch:
    curve = _Curve(eq, parameter, eq.iterate, None)

    def make(prob: sh.Problem, it: sh.Iterate, lam: float, stab: bool) -> Equilibrium:
        ends, rod = curve.ends_rod(lam)
        res = sh.Newton("converged", "a point of a continuation", it, 0.0, 0)
        e = equilibrium(rod, eq.length, ends, prob, res, n_samples, stab)
        ev = sh.evaluate(prob, it, jacobian=False)
        r = float(np.abs(ev.residual).max()) if ev.ok else math.inf
        return dataclasses.replace(e, residual=r)

    eqs = tuple(make(p, i, lam, with_stability) for p, i, lam in points)
    sp_out: list[SpecialPoint] = []
    for kind, p, i, lam, idx, conv, test, how in specials:
        test_is_fold = kind == "fold"
        if p.phase is not None:
            bend = np.array([i.mu[0][0], i.mu[0][1], 0.0])
            gen = np.cross([0.0, 0.0, 1.0], i.mu[0])
            if np.linalg.norm(bend) <= 1e-3 * max(1.0, float(np.linalg.norm(i.mu[0]))):
                # NOTE: a turning point of the pinned branch at the symmetric (straight) rod
                # is the apex of a pitchfork: the branch goes on into its mirror image, and
                # the straight rod crosses it there. The fold test (the tangent's parameter
                # component) cannot be refined onto that point on this branch: within
                # ~1e-6 in the bending moment of the apex the extended Jacobian has a
                # two-dimensional null space, the corrector fails or lands on the straight
                # rod (tangent +-0.16, measured on the tweezers' loop), and the bracket never
                # closes. So the point is located on the straight rod, the other branch
                # through it, as a regular zero (`_straight_bifurcation`).
                sp = _straight_bifurcation(eq, parameter, i, lam, idx,
                                           [points[k][2] for k in (idx, idx + 1)
                                            if 0 <= k < len(points)], n_samples)
                if sp is not None:
                    sp_out.append(dataclasses.replace(sp, message=(
                        f"{sp.message}; the fold test on this branch gave {lam:.12g}"
                        f" ({'converged' if conv else 'not converged: ' + how})")))
                    continue
                kind = "bifurcation"
                how = ("where the branch meets the straight rod; located neither on this"
                       f" branch ({how}) nor on the straight rod")
            elif abs(float(gen @ p.phase)) <= 1e-6 * float(np.linalg.norm(bend)):
                # the pinning equation is tangent to the rotation there (the start's bending
                # moment has turned a right angle): a zero of the test function that is the
                # slice's, not the rod's
                continue
        if not how.startswith("where"):
            how = ("located on the branch: " + ("the tangent's parameter component refined"
                                                " to 0" if test_is_fold else
                                                "a sign change of det J") + f" ({how})")
        e = make(p, i, lam, False)
        sp_out.append(SpecialPoint(kind, lam, idx, e.extension, e.end_torque, conv, e,
                                   parameter, test, how))
    stable = np.array([e.stable for e in eqs], dtype=object)
    n_conj = np.array([len(e.conjugate_points) if e.stable is not None else -1 for e in eqs])
    prov = eq.provenance.with_settings(parameter=parameter, points=len(eqs))
    return BvpBranch(
        parameter, np.array([lam for *_, lam in points]),
        np.array([e.extension for e in eqs]), np.array([e.end_torque for e in eqs]),
        np.array([e.linking_number for e in eqs]), np.array([e.energy for e in eqs]),
        np.array([e.force for e in eqs]).reshape(-1, 3), stable, n_conj,
        tuple(s for s in sp_out if s.kind == "fold"),
        tuple(s for s in sp_out if s.kind == "bifurcation"), eqs, status, message, prov)
