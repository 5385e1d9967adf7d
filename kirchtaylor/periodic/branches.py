"""Continuation of symmetric periodic orbits in the profile's frequency: branches, folds and
period doublings.

A symmetric period-k orbit of an even profile is a zero of one scalar function of two
unknowns, ``G(theta, w) = P_theta(s1 + k T/2; theta, P_theta = 0 at s1)`` with ``w =
omega/omega0`` and ``T = 2 pi/omega`` (see `find_fixed_points`). Pseudo-arclength
continuation follows the curve ``G = 0`` in the ``(theta, w)`` plane, so it turns around
folds instead of stopping at them.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._checks import check_count, check_positive
from ..engine.options import Options
from ..model.rod import READINGS, Rod
from ..results import Provenance
from .fixed_points import (
    LINES,
    Line,
    PeriodicOrbit,
    _Flow,
    _line_h0,
    check_order,
    classify,
    symmetric_orbit,
)

__all__ = ["BIFURCATIONS", "Bifurcation", "Branch", "continuation", "period_doubling_branch"]

#: What the continuation detects between two branch points.
BIFURCATIONS = ("fold", "period-doubling", "pitchfork", "branch-point")
BifurcationKind = Literal["fold", "period-doubling", "pitchfork", "branch-point"]

_KINDS: tuple[BifurcationKind, ...] = ("fold", "period-doubling", "pitchfork")
_EPS = float(np.finfo(float).eps)
_THETA_MARGIN = 1e-3  # a branch that gets this close to a pole is stopped


@dataclass(frozen=True)
class Bifurcation:
    """A bifurcation point on a branch.

    Attributes
    ----------
    kind : {"fold", "period-doubling", "pitchfork", "branch-point"}
        "fold": the branch turns back in omega (``dG/dtheta = 0``, trace through +2, an
        elliptic and a hyperbolic orbit meet and disappear). "period-doubling": the trace
        passes -2 (a period-2k orbit branches off). "pitchfork": the trace passes +2 without
        a fold (non-symmetric orbits branch off the symmetric one). "branch-point": another
        family of symmetric orbits crosses the branch (``dG/dtheta`` and ``dG/domega``
        vanish together; the trace touches +2, e.g. at the resonances omega = omega0/n,
        where the monodromy is close to the identity); the refinement there is less
        accurate because the corrector is singular at the crossing.
    omega_ratio : float
        ``omega/omega0`` of the bifurcation, refined along the branch.
    theta, p_theta : float
        The strobe point at ``s = 0`` of the orbit there.
    theta_line : float
        Where that orbit crosses its symmetry line.
    trace : float
        Trace of the monodromy at the refined point (``+2`` or ``-2`` up to the refinement).
    index : int
        The bifurcation lies between branch points ``index`` and ``index + 1``.
    half_jacobian : ndarray, shape (2, 2)
        ``[[a, b], [c, d]]``, the Jacobian of the half orbit there (``a d = 0`` at a period
        doubling tells which symmetry line the period-2k orbit is born on).
    order : int
        k, the period of the branch's orbits (in strobe periods).
    line : {"0", "T/2"}
        The symmetry line of the branch.
    refined : bool
        Whether the refinement met its tolerance; ``message`` says more.
    message : str
        How the refinement ended.
    value : float
        The continuation parameter there (``omega_ratio`` for a branch in omega).
    parameter : str
        Which parameter the branch was continued in.
    rod : Rod
        The rod at the bifurcation's parameter (its frequency as on the branch's start):
        what `kirchtaylor.locus` starts from.
    omega_ref : float
        The omega of ``omega/omega0 = 1`` under the branch's reading.
    """

    kind: BifurcationKind
    omega_ratio: float
    theta: float
    p_theta: float
    theta_line: float
    trace: float
    index: int
    order: int
    line: Line
    half_jacobian: np.ndarray = field(repr=False)
    refined: bool = True
    message: str = ""
    value: float = math.nan
    parameter: str = "omega_ratio"
    rod: Rod | None = field(default=None, repr=False, compare=False)
    omega_ref: float = field(default=math.nan, repr=False)


@dataclass(frozen=True)
class Branch:
    """A branch of symmetric period-k orbits followed in ``omega/omega0``.

    Attributes
    ----------
    omega_ratio, theta, p_theta : ndarray, shape (n,)
        The branch points in the order of the continuation: ``omega/omega0`` and the strobe
        point ``(theta, P_theta)`` at ``s = 0``.
    theta_line : ndarray, shape (n,)
        Where each orbit crosses the symmetry line ``line``.
    trace : ndarray, shape (n,)
        Trace of the monodromy, ``2 + 4 b c`` from the half-orbit Jacobian.
    stability : ndarray of str, shape (n,)
        `classify` of each trace.
    residual : ndarray, shape (n,)
        ``|G|`` at each point.
    bifurcations : tuple of Bifurcation
        In the order met along the branch.
    order : int
        k (``.period`` is its deprecated name).
    line : {"0", "T/2"}
        The symmetry line the branch is parametrised on.
    status : str
        One of `kirchtaylor.BRANCH_STATUSES`: "ok" (the branch reached an end of the
        omega range), "max-points", "pole", "closed" (the branch
        came back to its start: an isola) or "failed"; ``message`` says more.
    rod : Rod
        The rod (its profile's frequency is replaced along the branch).
    reading : str
        How omega0 is read (see `kirchtaylor.READINGS`).
    message : str
        Why the branch ended.
    omega_ref : float
        The omega0 that ``omega_ratio`` multiplies (under ``reading``).
    evaluations : int
        Evaluations of the half-orbit function G made along the branch.
    provenance : dict
        Rod, profile, tolerance, precision, versions and the continuation's settings.
    """

    omega_ratio: np.ndarray
    theta: np.ndarray
    p_theta: np.ndarray
    theta_line: np.ndarray
    trace: np.ndarray
    stability: np.ndarray
    residual: np.ndarray
    bifurcations: tuple[Bifurcation, ...]
    order: int
    line: Line
    status: str
    message: str
    rod: Rod = field(repr=False)
    reading: str = "frequency"
    omega_ref: float = field(default=math.nan, repr=False)
    evaluations: int = 0
    provenance: Provenance | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        """The branch ended well: at an end of the range, or closed on itself."""
        return self.status in ("ok", "closed")

    @property
    def period(self) -> int:
        """Deprecated name of `order`."""
        warnings.warn("Branch.period is now .order (the strobe period T is rod.period)",
                      DeprecationWarning, stacklevel=2)
        return self.order

    @property
    def parameter(self) -> str:
        """What the branch was continued in: "omega_ratio" here."""
        return "omega_ratio"

    @property
    def values(self) -> np.ndarray:
        """The continuation parameter along the branch (here ``omega_ratio``)."""
        return self.omega_ratio

    @property
    def folds(self) -> tuple[Bifurcation, ...]:
        """The bifurcations of kind "fold", in the order met."""
        return tuple(b for b in self.bifurcations if b.kind == "fold")

    @property
    def period_doublings(self) -> tuple[Bifurcation, ...]:
        """The bifurcations of kind "period-doubling", in the order met."""
        return tuple(b for b in self.bifurcations if b.kind == "period-doubling")

    def rod_at(self, omega_ratio: float) -> Rod:
        """The branch's rod with ``omega/omega0 = omega_ratio``."""
        return self.rod.with_omega_ratio(omega_ratio, reading=self.reading)  # type: ignore[arg-type]

    def at(self, omega_ratio: float, **options: Any) -> list[PeriodicOrbit]:
        """Every orbit of the branch at exactly ``omega_ratio`` (one per crossing of that
        value between two branch points), as PeriodicOrbit objects sorted by theta.

        ``options``: ``tol``, ``fp_type``, ``prec`` for the final Newton polish (default:
        as the continuation).
        """
        w = check_positive("omega_ratio", omega_ratio)
        prov = self.provenance
        own_type, own_prec = prov.float_type() if prov is not None else (float, None)
        fp_type = options.pop("fp_type", own_type)
        opts = Options(fp_type=fp_type, prec=options.pop("prec", own_prec if fp_type is
                                                          own_type else None),
                       tol=options.pop("tol", prov.tol_requested if prov else None))
        fp, tol = opts.fp, opts.tol
        if options:
            raise ValueError(f"unknown options {sorted(options)}")
        rod = self.rod_at(w)
        flow = _Flow(rod, fp, tol)
        h0 = _line_h0(self.line)
        ws, ths = self.omega_ratio, self.theta_line
        out = []
        for i in range(len(ws) - 1):
            if (ws[i] - w) * (ws[i + 1] - w) > 0 or ws[i] == ws[i + 1]:
                continue
            if ws[i + 1] == w and i + 2 < len(ws):
                continue  # counted in the next segment
            t0 = ths[i] + (ths[i + 1] - ths[i]) * (w - ws[i]) / (ws[i + 1] - ws[i])
            t, ok = _solve_theta(flow, t0, h0, self.order)
            if ok:
                out.append(symmetric_orbit(flow, t, h0, self.order, method="continuation"))
        return sorted(out, key=lambda q: float(q.theta))


# --------------------------------------------------------------------------- the equation


class _Equation:
    """``G(theta, w)`` with its exact ``dG/dtheta`` and a central-difference ``dG/dw``."""

    def __init__(self, rod: Rod, fp: Any, tol: float | None, k: int, h0: int,
                 omega_ref: float) -> None:
        self.flow = _Flow(rod, fp, tol)
        self.k, self.h0, self.omega_ref = k, h0, omega_ref
        # the unknowns (theta, omega) are doubles whatever the integration's type
        self.eps = max(fp.eps, _EPS)

    def half(self, theta: float, w: float) -> tuple[np.ndarray, np.ndarray, str]:
        self.flow.set_omega(w * self.omega_ref)
        y, jac, st = self.flow((theta, 0), self.h0, self.k)
        return y.astype(float), jac.astype(float), st

    def g(self, theta: float, w: float) -> tuple[float, float, np.ndarray, str]:
        """``G``, ``dG/dtheta`` and the half-orbit Jacobian."""
        y, jac, st = self.half(theta, w)
        return float(y[1]), float(jac[1, 0]), jac, st

    def g_w(self, theta: float, w: float) -> tuple[float, str]:
        # NOTE: central difference with the step eps^(1/3) w, which balances the O(h^2)
        # truncation against the O(eps/h) rounding; the error (~1e-10 relative) only slows
        # the corrector slightly: the points of the branch solve G = 0 to rounding anyway.
        h = self.eps ** (1 / 3) * w
        yp, _, s1 = self.half(theta, w + h)
        ym, _, s2 = self.half(theta, w - h)
        if s1 != "ok" or s2 != "ok":
            return math.nan, s1 if s1 != "ok" else s2
        return float(yp[1] - ym[1]) / (2 * h), "ok"

    def strobe_point(self, theta: float, w: float) -> tuple[float, float]:
        """The orbit's strobe point at ``s = 0``."""
        if self.h0 == 0:
            return theta, 0.0
        self.flow.set_omega(w * self.omega_ref)
        x, _, st = self.flow((theta, 0), 1, -1)
        return (float(x[0]), float(x[1])) if st == "ok" else (math.nan, math.nan)


@dataclass
class _Point:
    theta: float
    w: float
    g: float
    g_theta: float
    g_w: float
    jac: np.ndarray

    @property
    def y(self) -> np.ndarray:
        return np.array([self.theta, self.w])

    @property
    def trace(self) -> float:
        return 2.0 + 4.0 * float(self.jac[0, 1] * self.jac[1, 0])

    def tangent(self) -> np.ndarray:
        t = np.array([-self.g_w, self.g_theta])
        return t / math.hypot(*t)


def _evaluate(eq: _Equation, theta: float, w: float) -> _Point | None:
    g, gt, jac, st = eq.g(theta, w)
    if st != "ok":
        return None
    gw, st = eq.g_w(theta, w)
    if st != "ok" or not math.isfinite(gw):
        return None
    return _Point(theta, w, g, gt, gw, jac)


def _g_tol(eq: _Equation, pt: _Point) -> float:
    return 16 * eq.eps * max(1.0, float(np.abs(pt.jac).sum(1).max()))


def _correct(eq: _Equation, y_pred: np.ndarray, normal: np.ndarray, *,
             max_iter: int = 12) -> tuple[_Point | None, int]:
    """Newton's method on ``G(y) = 0``, ``normal . (y - y_pred) = 0``."""
    y = y_pred.copy()
    for it in range(1, max_iter + 1):
        if not (_THETA_MARGIN < y[0] < math.pi - _THETA_MARGIN and y[1] > 0):
            return None, it
        pt = _evaluate(eq, float(y[0]), float(y[1]))
        if pt is None:
            return None, it
        a = np.array([[pt.g_theta, pt.g_w], [normal[0], normal[1]]])
        rhs = -np.array([pt.g, float(normal @ (y - y_pred))])
        try:
            dy = np.linalg.solve(a, rhs)
        except np.linalg.LinAlgError:
            return None, it
        y = y + dy
        if abs(pt.g) <= _g_tol(eq, pt) and np.abs(dy).max() <= 1e-9:
            # one more evaluation so the stored derivatives belong to the final point
            final = _evaluate(eq, float(y[0]), float(y[1]))
            return final, it
        if np.abs(dy).max() <= 4 * eq.eps * max(1.0, float(np.abs(y).max())):
            return pt, it
    return None, max_iter


def _solve_theta(flow: _Flow, theta: float, h0: int, k: int, *,
                 max_iter: int = 30) -> tuple[float, bool]:
    """Newton's method in theta on ``G(theta) = 0`` at the flow's frequency."""
    t = float(theta)
    for _ in range(max_iter):
        if not _THETA_MARGIN < t < math.pi - _THETA_MARGIN:
            return t, False
        y, jac, st = flow((t, 0), h0, k)
        if st != "ok" or float(jac[1, 0]) == 0.0:
            return t, False
        step = float(y[1]) / float(jac[1, 0])
        step = max(-0.05, min(0.05, step))
        t -= step
        # NOTE: theta is iterated as a double (the branch is stored in doubles), so the
        # stop cannot ask for less than double rounding; extended types polish later
        # (symmetric_orbit's 2-D Newton runs in the integration's type)
        if abs(step) <= 4 * max(flow.fp.eps, _EPS) * max(1.0, abs(t)):
            return t, True
    return t, False


def _illinois(f: Any, fa: float, fb: float, *, xtol: float, max_iter: int = 80
              ) -> tuple[float, Any, bool]:
    """A root of ``f`` on ``[0, 1]`` (``f(0) = fa``, ``f(1) = fb`` of opposite signs) by the
    Illinois variant of regula falsi; ``f`` returns ``(value, payload)``."""
    a, b = 0.0, 1.0
    side = 0
    payload = None
    for _ in range(max_iter):
        c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not a < c < b:
            c = 0.5 * (a + b)
        fc, pay = f(c)
        if pay is None:  # the corrector failed here: fall back to bisection
            return c, payload, False
        payload = pay
        if fc == 0 or b - a <= xtol:
            return c, payload, True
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
            return c, payload, True
    return c, payload, False


def _indicator(kind: BifurcationKind, pt: _Point) -> float:
    if kind == "fold":
        return pt.g_theta
    if kind == "period-doubling":
        return 1.0 + float(pt.jac[0, 1] * pt.jac[1, 0])  # (tr + 2)/4
    return float(pt.jac[0, 1])  # pitchfork: b = 0 puts the trace at +2


def _on_chord(eq: _Equation, p0: _Point, p1: _Point, tau: float) -> _Point | None:
    """The branch point on the plane normal to the chord ``p0 -> p1`` through ``p0 + tau
    (p1 - p0)``."""
    d = p1.y - p0.y
    return _correct(eq, p0.y + tau * d, d)[0]


def _fold_or_crossing(p0: _Point, p1: _Point, kind: BifurcationKind) -> BifurcationKind:
    """A sign change of dG/dtheta is a fold unless dG/domega changes sign too: then the
    gradient of G flips, as it does where two solution curves of G = 0 cross."""
    if kind == "fold" and (p0.g_w > 0) != (p1.g_w > 0):
        return "branch-point"
    return kind


def _refine(eq: _Equation, kind: BifurcationKind, p0: _Point, p1: _Point, index: int,
            bif_tol: float) -> Bifurcation:
    """Locate the zero of the kind's indicator between two branch points, on the branch:
    points ``p0 + tau (p1 - p0)`` corrected back onto ``G = 0`` along the normal plane of
    the chord."""
    d = p1.y - p0.y

    def f(tau: float) -> tuple[float, _Point | None]:
        pt = _on_chord(eq, p0, p1, tau)
        return (_indicator(kind, pt), pt) if pt is not None else (math.nan, None)

    # tau to bif_tol relative in omega: w changes by about |d_w| per unit tau, and near a
    # fold w is quadratic in tau, so this is conservative
    xtol = bif_tol * max(p0.w, p1.w) / max(abs(d[1]), abs(d[0]), 1e-300)
    tau, pt, ok = _illinois(f, _indicator(kind, p0), _indicator(kind, p1),
                            xtol=min(xtol, 1e-6))
    if pt is None:
        pt = p0 if tau < 0.5 else p1
        ok = False
    th, pth = eq.strobe_point(pt.theta, pt.w)
    msg = "refined" if ok else "the refinement did not meet its tolerance"
    kind = _fold_or_crossing(p0, p1, kind)
    return Bifurcation(kind, pt.w, th, pth, pt.theta, pt.trace, index, eq.k, LINES[eq.h0],
                       pt.jac.copy(), ok, msg, pt.w, rod=getattr(eq.flow, "rod", None),
                       omega_ref=eq.omega_ref)


def _hidden_pair(eq: _Equation, kind: BifurcationKind, p: list[_Point], index: int, bif_tol: float
                 ) -> list[Bifurcation]:
    """Two zeros of the indicator between the last three points, which all have the same
    sign (e.g. a narrow period-doubling window: the trace dips below -2 and comes back
    within one step).

    # NOTE: triggered when the middle point is the nearest to zero and the parabola
    # through the three values dips at least halfway further towards zero; a golden-section
    # search along the two chords then looks for a point of the opposite sign. A pair
    # narrower than the parabola can resolve is still missed: a smaller max_step is the
    # remedy.
    """
    f = np.array([_indicator(kind, q) for q in p])
    sgn = 1.0 if f[1] > 0 else -1.0
    g = sgn * f
    if not (np.all(g > 0) and g[1] < g[0] and g[1] < g[2]):
        return []
    sig = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff([q.y for q in p],
                                                                   axis=0), axis=1))])
    a, b, c = np.polyfit(sig, g, 2)
    if a <= 0 or c - b * b / (4 * a) > 0.5 * g[1]:
        return []

    def at(u: float) -> tuple[float, _Point | None]:  # u in [0, 2]: along both chords
        j = 0 if u < 1 else 1
        q = _on_chord(eq, p[j], p[j + 1], u - j)
        return (sgn * _indicator(kind, q), q) if q is not None else (math.inf, None)

    lo, hi = 0.0, 2.0
    r = (math.sqrt(5) - 1) / 2
    u1, u2 = hi - r * (hi - lo), lo + r * (hi - lo)
    (g1, q1), (g2, q2) = at(u1), at(u2)
    found: tuple[float, _Point] | None = None
    for _ in range(40):
        for u, gv, q in ((u1, g1, q1), (u2, g2, q2)):
            if gv < 0 and q is not None:
                found = (u, q)
                break
        if found is not None or hi - lo < 1e-6:
            break
        if g1 < g2:
            hi, u2, g2, q2 = u2, u1, g1, q1
            u1 = hi - r * (hi - lo)
            g1, q1 = at(u1)
        else:
            lo, u1, g1, q1 = u1, u2, g2, q2
            u2 = lo + r * (hi - lo)
            g2, q2 = at(u2)
    if found is None:
        return []
    u, mid = found
    j = 0 if u < 1 else 1
    return [_refine(eq, kind, p[j], mid, index + j, bif_tol),
            _refine(eq, kind, mid, p[j + 1], index + j, bif_tol)]


def _check_ratios(omega_ratios: Any) -> np.ndarray:
    try:
        w = np.asarray(omega_ratios, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError("omega_ratios must be an array of positive numbers, but it is"
                         f" {omega_ratios!r}") from None
    if w.size < 2 or not np.all(np.isfinite(w)) or not np.all(w > 0):
        raise ValueError("omega_ratios must hold at least two positive finite values, but it"
                         f" is {omega_ratios!r}")
    if w[0] == w[-1]:
        raise ValueError(f"omega_ratios must span a range (first != last), but it is"
                         f" {omega_ratios!r}")
    return w


def _start_from(start: Any, line: Line | None) -> tuple[float, Line]:
    if isinstance(start, PeriodicOrbit):
        if start.symmetry is not None and start.theta_line is not None:
            return float(start.theta_line), start.symmetry
        if abs(float(start.p_theta)) <= 1e-10:  # e.g. from fixed_point, on P_theta = 0
            return float(start.theta), "0"
        raise ValueError("start is a PeriodicOrbit off P_theta = 0 without a known symmetry"
                         " line; take it from find_fixed_points or pass its theta")
    arr = np.asarray(start, dtype=float).ravel()
    if arr.size == 2:
        if arr[1] != 0:
            raise ValueError("start must lie on a symmetry line (p_theta = 0), but it is"
                             f" {start!r}; pass a PeriodicOrbit from find_fixed_points for an"
                             " orbit that crosses P_theta = 0 at s = T/2 only")
        arr = arr[:1]
    if arr.size != 1 or not math.isfinite(arr[0]) or not 0 < arr[0] < math.pi:
        raise ValueError("start must be a theta in (0, pi), a (theta, 0) pair or a"
                         f" PeriodicOrbit, but it is {start!r}")
    ln: Line = "0" if line is None else line
    _line_h0(ln)
    return float(arr[0]), ln


def continuation(
    rod: Rod,
    start: Any,
    omega_ratios: Any,
    *,
    order: int = 1,
    line: Line | None = None,
    reading: str = "frequency",
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    max_step: float | None = None,
    min_step: float = 1e-7,
    max_points: int = 5000,
    bif_tol: float = 1e-10,
    parabolic_tol: float = 1e-9,
    period: int | None = None,
    parameter: str = "omega_ratio",
    start_tol: float = 0.1,
) -> Branch:
    """Follow one branch of symmetric period-k orbits as ``omega/omega0`` (or another rod
    parameter) changes.

    Parameters
    ----------
    rod : Rod
        Constants and profile (an even profile); its frequency is replaced along the branch.
    start : float, (float, 0.0) or PeriodicOrbit
        The orbit to start from, at ``omega_ratios[0]``: theta on the symmetry line
        ``line``, or a PeriodicOrbit (e.g. from `find_fixed_points`), which carries its
        line. It is corrected at fixed omega first.
    omega_ratios : array_like, shape (m,), m >= 2
        ``omega/omega0`` values to cover: the branch starts at ``omega_ratios[0]``, heads
        towards ``omega_ratios[-1]`` and ends when it leaves the interval they span (it may
        turn at folds and cross the interval several times). Their largest spacing, and a
        hundredth of the interval, bound the step (unless ``max_step`` is given).
    period : int
        k of the orbits.
    line : {"0", "T/2"}, optional
        The symmetry line of a theta ``start`` (default "0": ``P_theta = 0`` at ``s = 0``).
    reading : {"frequency", "eq5"}
        How omega0 is read (see `kirchtaylor.READINGS`).
    tol, fp_type, prec
        Taylor tolerance and floating-point type.
    max_step, min_step : float
        Largest and smallest pseudo-arclength step in the ``(theta, omega/omega0)`` plane.
        Two bifurcations closer than a step can hide each other; a pair of sign changes of
        the same indicator within two steps is looked for (see Notes), but a smaller
        ``max_step`` is the sure remedy.
    max_points : int
        Budget of branch points.
    bif_tol : float
        Relative accuracy in omega of the bifurcation points (at most 1e-7 is promised).
    parabolic_tol : float
        As for `classify`.
    parameter : {"omega_ratio", "alpha", "force", "p_psi", "p_phi", "amplitude"}
        What moves ("amplitude": a `FourierModulus` profile's overall factor, 0 the
        helix's E = 1; `kirchtaylor.helix_born` follows the helix along it for any
        profile): ``omega_ratios`` then holds that parameter's values (it must be named:
        alpha-like values never give an omega branch by accident). For a parameter other
        than omega_ratio the result is a `kirchtaylor.ParameterBranch` (``.values`` the
        parameter, ``.omega_ratio`` each point's omega/omega0; omega stays fixed), its
        steps are in units of the values' range, and the derivative in the parameter comes
        from the variational equations (see `kirchtaylor.locus`). A profile that is not
        even, with a ``(theta, p_theta)`` or PeriodicOrbit start, is followed on the full
        2-D equation ``P^k(x) = x`` (in any parameter, omega_ratio included).
    start_tol : float
        How far (in theta, rad) the correction of ``start`` at fixed omega may move it: a
        start that Newton's method carries further has found another orbit, and the branch
        ends at once with status "failed" and a message saying where it went.

    Returns
    -------
    Branch
        ``status``/``message`` say why it ended (left the range, pole, corrector failure,
        budget); bifurcations are in ``bifurcations``.

    Raises
    ------
    ValueError
        For a rod that is not even or homogeneous, a bad ``start``, fewer than two or
        non-positive ``omega_ratios``, an unknown line or reading, or bad options.

    Notes
    -----
    With ``G(theta, w) = P_theta(s1 + k T/2)`` from ``(theta, 0)`` at ``s1 = 0`` or ``T/2``
    (``T = 2 pi/(w omega0)``), a step of length h from a point y of the branch with unit
    tangent ``t``, ``t . grad G = 0``, predicts ``y + h t`` and corrects by Newton's method
    in the unknown ``Y`` on::

        G(Y) = 0,   t . (Y - y - h t) = 0.

    ``dG/dtheta`` is exact (variational equations); ``dG/dw`` is a central finite
    difference (its small error only slows the corrector; the points solve ``G = 0`` to
    rounding). With the half-orbit Jacobian ``[[a, b], [c, d]]`` the trace of the
    monodromy is ``2 + 4 b c``. Between consecutive points a sign change of ``c =
    dG/dtheta`` is a fold (the trace touches +2 and the elliptic and hyperbolic orbits
    meet; but if ``dG/dw`` changes sign too, the gradient flipped because another curve
    of ``G = 0`` crosses: a branch point), of ``1 + b c`` a period doubling (trace -2),
    of ``b`` alone a pitchfork (trace +2, symmetry breaking). Each is refined by regula
    falsi (Illinois) along the chord between the two points, each trial point corrected
    back onto the branch, to ``bif_tol`` relative in omega. When three consecutive points
    have the same sign of an indicator but the middle one is nearest zero and the
    parabola through them dips further, a golden-section search along the chords looks
    for a hidden pair of crossings (a narrow period-doubling window, for instance).

    References
    ----------
    .. [1] H. B. Keller, "Numerical solution of bifurcation and nonlinear eigenvalue
       problems", in *Applications of Bifurcation Theory*, Academic Press (1977).
    .. [2] Yu. A. Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., Springer
       (2004), ch. 10.

    Examples
    --------
    The left island of the paper's Fig. 1 followed down from 0.82 omega0 to its birth:

    >>> br = continuation(Rod.paper(omega_ratio=0.82), 0.72, [0.82, 0.80])
    >>> [(b.kind, round(b.omega_ratio, 6)) for b in br.bifurcations]
    [('fold', 0.817411)]
    >>> str(br.stability[0]), str(br.stability[-1])
    ('elliptic', 'hyperbolic')
    """
    full = isinstance(rod, Rod) and not rod.is_even and (
        isinstance(start, PeriodicOrbit) or np.ndim(start) > 0)
    if parameter != "omega_ratio" or full:
        # other parameters, and profiles that are not even (the full 2-D fixed-point
        # equation from a (theta, p_theta) start): kirchtaylor.periodic.loci
        from .loci import PARAMETERS, parameter_continuation

        if parameter not in PARAMETERS:
            raise ValueError(f"parameter must be one of {PARAMETERS}, but it is"
                             f" {parameter!r} instead")
        return parameter_continuation(
            rod, start, omega_ratios, parameter=parameter, order=order, period=period, line=line,
            reading=reading, tol=tol, fp_type=fp_type, prec=prec, max_step=max_step,
            min_step=min_step, max_points=max_points, bif_tol=bif_tol,
            parabolic_tol=parabolic_tol)
    if not isinstance(rod, Rod):
        raise ValueError(f"rod must be a Rod, but it is {rod!r} instead")
    if rod.modulus is None:
        raise ValueError("a homogeneous rod has no frequency to continue in; give the rod a"
                         " modulus profile")
    if not rod.is_even:
        raise ValueError(f"the profile {rod.modulus.describe()} is not even in s, so there"
                         " are no symmetric orbits to continue")
    if reading not in READINGS:
        raise ValueError(f"reading must be one of {READINGS}, but it is {reading!r} instead")
    k = check_order(order, period, "continuation")
    if isinstance(start, PeriodicOrbit) and start.order != k:
        raise ValueError(f"start is an orbit of order {start.order} but order = {k}; pass"
                         f" order={start.order}")
    ws = _check_ratios(omega_ratios)
    theta0, ln = _start_from(start, line)
    h0 = _line_h0(ln)
    opts = Options(tol=tol, fp_type=fp_type, prec=prec)
    fp, tol_ = opts.fp, opts.tol
    max_points = check_count("max_points", max_points, 2)
    min_step = check_positive("min_step", min_step)
    bif_tol = check_positive("bif_tol", bif_tol)
    parabolic_tol = check_positive("parabolic_tol", parabolic_tol)
    w_lo, w_hi = float(ws.min()), float(ws.max())
    if max_step is None:
        max_step = min(float(np.abs(np.diff(ws)).max()), (w_hi - w_lo) / 100)
    max_step = check_positive("max_step", max_step)
    if min_step > max_step:
        raise ValueError(f"min_step must not exceed max_step, but they are {min_step!r} and"
                         f" {max_step!r}")
    start_tol = check_positive("start_tol", start_tol)
    omega_ref = rod.with_omega_ratio(1.0, reading=reading).omega  # type: ignore[arg-type]
    if omega_ref is None:  # pragma: no cover - with_omega_ratio refuses a homogeneous rod
        raise ValueError("continuation needs a rod with a modulus profile")
    eq = _Equation(rod, fp, tol_, k, h0, omega_ref)

    eq.flow.set_omega(ws[0] * omega_ref)
    t_start, ok = _solve_theta(eq.flow, theta0, h0, k)
    if ok and abs(float(t_start) - theta0) > start_tol:
        # NOTE: damped Newton from a poor guess can land on another orbit (1.1 rad away
        # at 0.6 omega0 from theta = 1.0): following that one under status ok would be a
        # silently different branch.
        msg = (f"Newton's method moved the start from theta = {theta0:.10g} to"
               f" {float(t_start):.10g} ({abs(float(t_start) - theta0):.3g} rad, more than"
               f" start_tol = {start_tol:g}): that is another orbit; start nearer to the one"
               " wanted (find_fixed_points lists them) or raise start_tol")
        return _make_branch(eq, [], [], "failed", msg, rod, reading, omega_ref,
                            parabolic_tol, tol_, fp)
    first = _evaluate(eq, t_start, float(ws[0])) if ok else None
    if first is None:
        msg = (f"no symmetric period-{k} orbit near theta = {theta0:.10g} on the line"
                     f" s = {ln} at omega/omega0 = {ws[0]:.10g} (Newton's method in theta"
                     " failed)")
        return _make_branch(eq, [], [], "failed", msg, rod, reading, omega_ref,
                            parabolic_tol, tol_, fp)
    direction = 1.0 if ws[-1] > ws[0] else -1.0
    return _follow(eq, first, direction, (w_lo, w_hi), max_step=max_step,
                   min_step=min_step, max_points=max_points, bif_tol=bif_tol, rod=rod,
                   reading=reading, parabolic_tol=parabolic_tol, tol=tol_, fp=fp)


def _follow(eq: _Equation, first: _Point, direction: float, w_range: tuple[float, float], *,
            max_step: float, min_step: float, max_points: int, bif_tol: float, rod: Rod,
            reading: str, parabolic_tol: float, tol: float | None, fp: Any,
            t_first: np.ndarray | None = None) -> Branch:
    """The pseudo-arclength loop from ``first``; ``direction`` orients the first tangent by
    its omega component, or ``t_first`` gives the first tangent's orientation."""
    w_lo, w_hi = w_range
    pts = [first]
    t = first.tangent()
    if t_first is not None:
        t = t if t @ t_first >= 0 else -t
    elif t[1] * direction < 0:
        t = -t
    h = max_step
    bifs: list[Bifurcation] = []
    status, message = "max-points", f"the budget of max_points = {max_points} was spent"
    while len(pts) < max_points:
        cur = pts[-1]
        new, iters = _correct(eq, cur.y + h * t, t)
        t_new = new.tangent() if new is not None else None
        if new is not None and t_new is not None:
            if t_new @ t < 0:
                t_new = -t_new
            # NOTE: reject a step whose tangent turned by more than ~30 degrees or whose
            # corrector moved far from the prediction: a sign that it jumped to another
            # branch or cut a sharp turn
            good = t_new @ t > 0.866 and np.linalg.norm(new.y - cur.y - h * t) < 0.5 * h
        else:
            good = False
        if not good or new is None or t_new is None:
            h /= 2
            if h < min_step:
                status = "failed"
                message = (f"the corrector failed at omega/omega0 = {cur.w:.10g}, theta ="
                           f" {cur.theta:.10g} with the step down to {h:.3g} < min_step")
                break
            continue
        for k_ in _KINDS:
            i0, i1 = _indicator(k_, cur), _indicator(k_, new)
            if (i0 > 0) != (i1 > 0) and i0 != 0:
                if k_ == "pitchfork" and (cur.g_theta > 0) != (new.g_theta > 0):
                    continue  # b and c both changed sign: the trace need not pass 2
                bifs.append(_refine(eq, k_, cur, new, len(pts) - 1, bif_tol))
            elif len(pts) >= 2 and k_ != "pitchfork":
                bifs += _hidden_pair(eq, k_, [pts[-2], cur, new], len(pts) - 2, bif_tol)
        pts.append(new)
        t = t_new
        if iters <= 2:
            h = min(1.5 * h, max_step)
        elif iters >= 5:
            h *= 0.7
        if not w_lo <= new.w <= w_hi:
            status, message = "ok", (f"the branch left the range [{w_lo:.6g}, {w_hi:.6g}] at"
                                     f" omega/omega0 = {new.w:.10g}")
            break
        if not 2 * _THETA_MARGIN < new.theta < math.pi - 2 * _THETA_MARGIN:
            status, message = "pole", f"the branch reached theta = {new.theta:.6g}"
            break
        if len(pts) > 10 and np.linalg.norm(new.y - first.y) < 0.5 * h:
            status, message = "closed", "the branch came back to its start (a closed loop)"
            break
    order = {id(b): j for j, b in enumerate(bifs)}
    bifs.sort(key=lambda b: (b.index, order[id(b)]))
    return _make_branch(eq, pts, bifs, status, message, rod, reading, eq.omega_ref,
                        parabolic_tol, tol, fp)


def _make_branch(eq: _Equation, pts: list[_Point], bifs: list[Bifurcation], status: str,
                 message: str, rod: Rod, reading: str, omega_ref: float,
                 parabolic_tol: float, tol: float | None, fp: Any) -> Branch:
    n = len(pts)
    w = np.array([p.w for p in pts])
    th_line = np.array([p.theta for p in pts])
    strobe = np.array([eq.strobe_point(p.theta, p.w) for p in pts]).reshape(n, 2)
    tr = np.array([p.trace for p in pts])
    stab = np.array([classify(x, parabolic_tol=parabolic_tol) for x in tr], dtype=object)
    res = np.array([abs(p.g) for p in pts])
    prov = Provenance.of(rod, fp, eq.flow.actual_tol, tol, order=eq.k, line=LINES[eq.h0],
                         reading=reading, method="pseudo-arclength")
    return Branch(w, strobe[:, 0], strobe[:, 1], th_line, tr, stab, res, tuple(bifs), eq.k,
                  LINES[eq.h0], status, message, rod, reading, omega_ref,
                  eq.flow.evaluations, prov)


def period_doubling_branch(
    branch: Branch,
    bifurcation: Bifurcation,
    omega_ratios: Any,
    *,
    offset: float = 1e-3,
    **options: Any,
) -> Branch:
    """The branch of period-2k orbits born at a period doubling of ``branch``.

    Parameters
    ----------
    branch : Branch
        The period-k branch.
    bifurcation : Bifurcation
        One of ``branch.period_doublings``.
    omega_ratios : array_like
        The range to cover, as for `continuation` (the new branch starts at the
        bifurcation; its first step goes away from the period-k orbit).
    offset : float
        How far from the period-k orbit, along the flip eigenvector (theta on the symmetry
        line), the first period-2k point is sought.
    options
        ``max_step``, ``min_step``, ``max_points``, ``bif_tol``, ``parabolic_tol``,
        ``tol``, ``fp_type``, ``prec`` as for `continuation`.

    Returns
    -------
    Branch
        Period 2k; its first point is within about ``offset`` of the period-k orbit.

    Raises
    ------
    ValueError
        If ``bifurcation`` is not a period doubling of ``branch`` or the options are bad.
        (No period-2k orbit at the offset is an outcome: a Branch with status "failed".)

    Notes
    -----
    At the doubling ``a d = 0`` for the half-orbit Jacobian ``[[a, b], [c, d]]`` of the
    period-k orbit. On the line ``s1`` the period-2k function ``G_2k(theta) = P_theta(s1 +
    k T)`` has the derivative ``2 a c`` (line 0) or ``2 c d`` (line T/2): it vanishes
    where the period-2k orbit branches off, and the flip eigenvector of the monodromy is
    then along theta on that line. The period-2k branch leaves the bifurcation in theta
    (omega depends quadratically on the offset), so the seed is ``theta* + offset`` with
    omega solved from ``G_2k = 0``.
    """
    if not isinstance(branch, Branch):
        raise ValueError(f"branch must be a Branch, but it is {branch!r} instead")
    if not isinstance(bifurcation, Bifurcation) or bifurcation.kind != "period-doubling":
        raise ValueError(f"bifurcation must be a period-doubling Bifurcation, but it is"
                         f" {bifurcation!r}")
    if bifurcation.order != branch.order:
        raise ValueError(f"the bifurcation (order {bifurcation.order}) does not belong to a"
                         f" branch of order {branch.order}")
    offset = check_positive("offset", offset)
    ws = _check_ratios(omega_ratios)
    prov = branch.provenance
    opts = Options(fp_type=options.pop("fp_type", float), prec=options.pop("prec", None),
                   tol=options.pop("tol", prov.tol_requested if prov else None))
    fp, tol = opts.fp, opts.tol
    max_step = options.pop("max_step", None)
    min_step = check_positive("min_step", options.pop("min_step", 1e-7))
    max_points = check_count("max_points", options.pop("max_points", 5000), 2)
    bif_tol = check_positive("bif_tol", options.pop("bif_tol", 1e-10))
    parabolic_tol = check_positive("parabolic_tol", options.pop("parabolic_tol", 1e-9))
    if options:
        raise ValueError(f"unknown options {sorted(options)}")
    k = branch.order
    w_star = bifurcation.omega_ratio
    j = bifurcation.half_jacobian
    a, d = abs(float(j[0, 0])), abs(float(j[1, 1]))
    h0_old = _line_h0(branch.line)
    # which line the doubled orbit is symmetric about: the one whose derivative 2ac / 2cd
    # vanishes; the crossing of the period-k orbit with that line is theta*
    if a <= d:
        h0, theta_star = h0_old, bifurcation.theta_line
    else:
        h0 = 1 - h0_old
        eq_k = _Equation(branch.rod, fp, tol, k, h0_old, branch.omega_ref)
        y, _, st = eq_k.half(bifurcation.theta_line, w_star)
        if st != "ok":
            raise ValueError("the period-k orbit at the bifurcation could not be integrated")
        theta_star = float(y[0])
    eq = _Equation(branch.rod, fp, tol, 2 * k, h0 % 2, branch.omega_ref)
    if max_step is None:
        max_step = min(float(np.abs(np.diff(ws)).max()), (ws.max() - ws.min()) / 100)
    max_step = check_positive("max_step", max_step)
    w_lo, w_hi = float(min(ws.min(), w_star)), float(max(ws.max(), w_star))
    for sign in (1.0, -1.0):
        theta = theta_star + sign * offset
        w = w_star
        first = None
        for _ in range(30):  # Newton in omega at fixed theta
            pt = _evaluate(eq, theta, w)
            if pt is None or pt.g_w == 0:
                break
            dw = -pt.g / pt.g_w
            w += dw
            if abs(dw) <= 1e-13 * w:
                first = _evaluate(eq, theta, w)
                break
        if first is None:
            continue
        return _follow(eq, first, 1.0, (w_lo, w_hi), max_step=max_step, min_step=min_step,
                       max_points=max_points, bif_tol=bif_tol, rod=branch.rod,
                       reading=branch.reading, parabolic_tol=parabolic_tol, tol=tol, fp=fp,
                       t_first=np.array([sign, 0.0]))
    return _make_branch(eq, [], [], "failed",
                        f"no period-{2 * k} orbit found at offset = {offset:g} from the"
                        f" period-{k} orbit at omega/omega0 = {w_star:.10g} (Newton's method"
                        " in omega failed on both sides); try a smaller offset",
                        branch.rod, branch.reading, branch.omega_ref, parabolic_tol, tol, fp)
