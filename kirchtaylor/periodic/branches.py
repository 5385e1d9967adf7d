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
from dataclasses import dataclass, field, replace
from typing import Any, Literal, cast

import numpy as np

from .. import homogeneous
from .._checks import (
    MAX_POINTS,
    BadTypeError,
    check_choice,
    check_count,
    check_positive,
    check_real_array,
    check_reals,
    deprecated,
    short_repr,
)
from ..engine.compiled import Spec, checkout, integrator, pack_pars
from ..engine.fp import FloatType, resolve_fp
from ..engine.options import Options, check_tol
from ..engine.runner import outcome_status
from ..model.profiles import CosineModulus, FourierModulus
from ..model.rod import READINGS, Rod
from ..results import Provenance
from .core import ContinuationSettings, Evaluation, Point, Problem, Special, correct, follow, locate
from .fixed_points import (
    LINES,
    Flow,
    Line,
    PeriodicOrbit,
    check_order,
    classify,
    line_h0,
    symmetric_orbit,
)

__all__ = ["BIFURCATIONS", "PARAMETERS", "Bifurcation", "Branch", "BranchProblem",
           "ParameterBranch", "VariationalFlow", "check_domain", "check_parameter",
           "check_values", "continuation", "parameter_continuation", "period_doubling_branch",
           "rod_with"]

#: What the continuation detects between two branch points.
BIFURCATIONS = ("fold", "period-doubling", "pitchfork", "branch-point")
BifurcationKind = Literal["fold", "period-doubling", "pitchfork", "branch-point"]

_KINDS: tuple[BifurcationKind, ...] = ("fold", "period-doubling", "pitchfork")
_EPS = float(np.finfo(float).eps)
_THETA_MARGIN = 1e-3  # a branch that gets this close to a pole is stopped

PARAMETERS = ("omega_ratio", "alpha", "force", "p_psi", "p_phi", "amplitude")
"""The rod parameters a branch or a locus can be continued in ("amplitude": the overall
factor of a `FourierModulus` profile, 0 the helix's E = 1, 1 the profile as given)."""
_PAR_INDEX = {"p_psi": 0, "p_phi": 1, "force": 2, "omega_ratio": 3, "alpha": 5}


def _par_index(name: str, rod: Rod) -> int:
    """The runtime parameter a continuation moves (a Fourier profile's amplitude is its last
    value, after the 2 n coefficients)."""
    if name == "amplitude":
        return 4 + len(rod.modulus.values) - 1  # type: ignore[union-attr]
    return _PAR_INDEX[name]

_MAX_STEPS = 200_000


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
        deprecated("Branch.period is now .order (the strobe period T is rod.period)", stacklevel=2)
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
        flow = Flow(self.rod_at(w), fp, tol)
        return _orbits_at(flow, self, self.omega_ratio, w, _solve_theta)


def _orbits_at(flow: Flow, br: Branch, vs: np.ndarray, v: float, solver: Any
               ) -> list[PeriodicOrbit]:
    """The orbits of ``br`` where its parameter ``vs`` crosses ``v`` (one per crossing
    between two points), each solved on its line by ``solver`` and polished in 2-D."""
    h0, ths = line_h0(br.line), br.theta_line
    out = []
    for i in range(len(vs) - 1):
        if (vs[i] - v) * (vs[i + 1] - v) > 0 or vs[i] == vs[i + 1]:
            continue
        if vs[i + 1] == v and i + 2 < len(vs):
            continue  # counted in the next segment
        t0 = ths[i] + (ths[i + 1] - ths[i]) * (v - vs[i]) / (vs[i + 1] - vs[i])
        t, ok = solver(flow, t0, h0, br.order)
        if ok:
            out.append(symmetric_orbit(flow, t, h0, br.order, method="continuation"))
    return sorted(out, key=lambda q: float(q.theta))


# --------------------------------------------------------------------------- the equation


class _Equation:
    """``G(theta, w)`` with its exact ``dG/dtheta`` and a central-difference ``dG/dw``."""

    def __init__(self, rod: Rod, fp: Any, tol: float | None, k: int, h0: int,
                 omega_ref: float) -> None:
        self.flow = Flow(rod, fp, tol)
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


class BranchProblem(Problem):
    """``G(theta, w) = 0`` of a symmetric period-k orbit as a problem for the continuation
    core (``z = (theta, w)``, ``w`` omega/omega0 or a parameter in units of its range): the
    fold, period-doubling and pitchfork indicators as test functions, the range and the
    poles as stop conditions, and the corrector's own stopping rule (``|G|`` at rounding
    with an update below 1e-9, or an update at rounding)."""

    def __init__(self, eq: _Equation, w_range: tuple[float, float]) -> None:
        self.eq, self.w_range = eq, w_range

    def evaluate(self, z: np.ndarray) -> Evaluation | None:
        if not (_THETA_MARGIN < z[0] < math.pi - _THETA_MARGIN and z[1] > 0):
            return None
        pt = _evaluate(self.eq, float(z[0]), float(z[1]))
        if pt is None:
            return None
        return Evaluation(np.array([pt.g]), np.array([[pt.g_theta, pt.g_w]]), pt)

    def tangent(self, z: np.ndarray, ev: Evaluation) -> np.ndarray:
        return cast(_Point, ev.data).tangent()

    def test_functions(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        return {k: _indicator(k, cast(_Point, ev.data)) for k in _KINDS}

    def converged(self, z: np.ndarray, dz: np.ndarray, ev: Evaluation) -> str | None:
        pt = cast(_Point, ev.data)
        step = float(np.abs(dz).max())
        if abs(pt.g) <= _g_tol(self.eq, pt) and step <= 1e-9:
            return "updated"
        if step <= 4 * self.eq.eps * max(1.0, float(np.abs(z + dz).max())):
            return "current"
        return "continue"

    def stop(self, z: np.ndarray, ev: Evaluation) -> str | None:
        w_lo, w_hi = self.w_range
        if not w_lo <= z[1] <= w_hi:
            return (f"the branch left the range [{w_lo:.6g}, {w_hi:.6g}] at omega/omega0 ="
                    f" {z[1]:.10g}")
        if not 2 * _THETA_MARGIN < z[0] < math.pi - 2 * _THETA_MARGIN:
            return f"the branch reached theta = {z[0]:.6g}"
        return None


def _solve_theta(flow: Flow, theta: float, h0: int, k: int, *,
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


def _indicator(kind: BifurcationKind, pt: _Point) -> float:
    if kind == "fold":
        return pt.g_theta
    if kind == "period-doubling":
        return 1.0 + float(pt.jac[0, 1] * pt.jac[1, 0])  # (tr + 2)/4
    return float(pt.jac[0, 1])  # pitchfork: b = 0 puts the trace at +2


def _fold_or_crossing(p0: _Point, p1: _Point, kind: BifurcationKind) -> BifurcationKind:
    """A sign change of dG/dtheta is a fold unless dG/domega changes sign too: then the
    gradient of G flips, as it does where two solution curves of G = 0 cross."""
    if kind == "fold" and (p0.g_w > 0) != (p1.g_w > 0):
        return "branch-point"
    return kind


def _bifurcation(eq: _Equation, kind: BifurcationKind, sp: Special, p0: _Point, p1: _Point
                 ) -> Bifurcation:
    """A located indicator zero as a Bifurcation (the nearer end point if it failed)."""
    pt = cast(_Point, sp.evaluation.data) if sp.evaluation is not None else None
    ok = sp.converged and pt is not None
    if pt is None:
        pt = p0 if float(np.linalg.norm(sp.z - p0.y)) <= float(np.linalg.norm(sp.z - p1.y)) \
            else p1
    th, pth = eq.strobe_point(pt.theta, pt.w)
    msg = "refined" if ok else f"the refinement did not meet its tolerance: {sp.message}"
    kind = _fold_or_crossing(p0, p1, kind)
    return Bifurcation(kind, pt.w, th, pth, pt.theta, pt.trace, sp.index, eq.k,
                       LINES[eq.h0], pt.jac.copy(), ok, msg, pt.w,
                       rod=getattr(eq.flow, "rod", None), omega_ref=eq.omega_ref)


def _hidden_pair(prob: BranchProblem, kind: BifurcationKind, p: list[Point], index: int,
                 settings: ContinuationSettings) -> list[Bifurcation]:
    """Two zeros of the indicator between three consecutive points, which all have the same
    sign (e.g. a narrow period-doubling window: the trace dips below -2 and comes back
    within one step).

    # NOTE: triggered when the middle point is the nearest to zero and the parabola
    # through the three values dips at least halfway further towards zero; a golden-section
    # search along the two chords then looks for a point of the opposite sign. A pair
    # narrower than the parabola can resolve is still missed: a smaller max_step is the
    # remedy.
    """
    eq = prob.eq
    pts = [cast(_Point, q.evaluation.data) for q in p]
    f = np.array([_indicator(kind, q) for q in pts])
    sgn = 1.0 if f[1] > 0 else -1.0
    g = sgn * f
    if not (np.all(g > 0) and g[1] < g[0] and g[1] < g[2]):
        return []
    sig = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff([q.z for q in p],
                                                                   axis=0), axis=1))])
    a, b, c = np.polyfit(sig, g, 2)
    if a <= 0 or c - b * b / (4 * a) > 0.5 * g[1]:
        return []

    def at(u: float) -> tuple[float, Point | None]:  # u in [0, 2]: along both chords
        j = 0 if u < 1 else 1
        d = p[j + 1].z - p[j].z
        sol = correct(prob, p[j].z + (u - j) * d, d, max_iter=12)
        if not sol.converged or sol.evaluation is None:
            return math.inf, None
        q = Point(sol.z, prob.tangent(sol.z, sol.evaluation), sol.evaluation,
                  prob.test_functions(sol.z, sol.evaluation))
        return sgn * _indicator(kind, cast(_Point, sol.evaluation.data)), q

    lo, hi = 0.0, 2.0
    r = (math.sqrt(5) - 1) / 2
    u1, u2 = hi - r * (hi - lo), lo + r * (hi - lo)
    (g1, q1), (g2, q2) = at(u1), at(u2)
    found: tuple[float, Point] | None = None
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

    def fn(z: np.ndarray, ev: Evaluation) -> float:
        return _indicator(kind, cast(_Point, ev.data))

    out = []
    for q0, q1_ in ((p[j], mid), (mid, p[j + 1])):
        sp = locate(prob, q0, q1_, fn, name=kind, index=index + j, settings=settings)
        out.append(_bifurcation(eq, kind, sp, cast(_Point, q0.evaluation.data),
                                cast(_Point, q1_.evaluation.data)))
    return out


def _check_ratios(omega_ratios: Any) -> np.ndarray:
    w = check_reals("omega_ratios", omega_ratios)
    if w.size < 2 or not np.all(w > 0):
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
    arr = check_real_array("start", start).ravel()
    if arr.size == 2:
        if arr[1] != 0:
            raise ValueError("start must lie on a symmetry line (p_theta = 0), but it is"
                             f" {short_repr(start, 60)}; pass a PeriodicOrbit from"
                             " find_fixed_points for an orbit that crosses P_theta = 0 at"
                             " s = T/2 only")
        arr = arr[:1]
    if arr.size != 1 or not math.isfinite(arr[0]) or not 0 < arr[0] < math.pi:
        raise ValueError("start must be a theta in (0, pi), a (theta, 0) pair or a"
                         f" PeriodicOrbit, but it is {short_repr(start, 60)}")
    ln: Line = "0" if line is None else line
    line_h0(ln)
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
        # equation from a (theta, p_theta) start)
        check_choice("parameter", parameter, PARAMETERS)
        return parameter_continuation(
            rod, start, omega_ratios, parameter=parameter, order=order, period=period, line=line,
            reading=reading, tol=tol, fp_type=fp_type, prec=prec, max_step=max_step,
            min_step=min_step, max_points=max_points, bif_tol=bif_tol,
            parabolic_tol=parabolic_tol)
    if not isinstance(rod, Rod):
        raise BadTypeError(f"rod must be a Rod, but it is {rod!r} instead")
    if rod.modulus is None:
        raise ValueError("a homogeneous rod has no frequency to continue in; give the rod a"
                         " modulus profile")
    if not rod.is_even:
        raise ValueError(f"the profile {rod.modulus.describe()} is not even in s, so there"
                         " are no symmetric orbits to continue")
    check_choice("reading", reading, READINGS)
    k = check_order(order, period, "continuation")
    if isinstance(start, PeriodicOrbit) and start.order != k:
        raise ValueError(f"start is an orbit of order {start.order} but order = {k}; pass"
                         f" order={start.order}")
    ws = _check_ratios(omega_ratios)
    theta0, ln = _start_from(start, line)
    h0 = line_h0(ln)
    opts = Options(tol=tol, fp_type=fp_type, prec=prec)
    fp, tol_ = opts.fp, opts.tol
    max_points = check_count("max_points", max_points, 2, MAX_POINTS)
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
    """The pseudo-arclength branch from ``first`` traced by the continuation core;
    ``direction`` orients the first tangent by its omega component, or ``t_first`` gives
    the first tangent's orientation."""
    prob = BranchProblem(eq, w_range)
    # NOTE: the step control of the branches predates the core and is kept (growth 1.5, a
    # tangent turn below 30 degrees, a corrector within h/2 of the prediction; 12 Newton
    # iterations) so that the branches, and the regression arrays made from them, are the
    # same bit for bit. The core's hop guards (chord, contraction) are off here: G = 0 has
    # no close twin curve on one defining function, and with them on the chart's seed
    # branches cost 15 % more integrations (67580 against 58726)
    settings = ContinuationSettings(
        max_step=max_step, min_step=min(min_step, max_step), max_points=max_points,
        max_iter=12, grow=1.5, shrink=0.7, max_distance=0.5, max_angle=math.acos(0.866),
        max_contraction=1e300, chord_ratio=1e300,
        locate_tol=bif_tol * max(abs(w_range[1]), 1.0))
    orient = t_first if t_first is not None else np.array([0.0, direction])
    curve = follow(prob, first.y, direction=orient, settings=settings, on_curve=True)
    pts = list(curve.points)
    bifs: list[Bifurcation] = []
    for sp in curve.specials:
        kind = cast(BifurcationKind, sp.kind)
        p0 = cast(_Point, pts[sp.index].evaluation.data)
        p1 = cast(_Point, pts[sp.index + 1].evaluation.data)
        if kind == "pitchfork" and (p0.g_theta > 0) != (p1.g_theta > 0):
            continue  # b and c both changed sign: the trace need not pass 2
        bifs.append(_bifurcation(eq, kind, sp, p0, p1))
    for i in range(1, len(pts) - 1):
        for kind in ("fold", "period-doubling"):
            q = [cast(_Point, x.evaluation.data) for x in pts[i - 1:i + 2]]
            i0, i1 = _indicator(kind, q[1]), _indicator(kind, q[2])
            if (i0 > 0) != (i1 > 0) and i0 != 0:
                continue  # a sign change on the last chord: located by the core
            bifs += _hidden_pair(prob, kind, pts[i - 1:i + 2], i - 1, settings)
    status = {"stopped": "ok", "max-points": "max-points", "closed": "closed"}.get(
        curve.status, "failed")
    message = curve.message
    if curve.status == "stopped" and message.startswith("the branch reached theta"):
        status = "pole"
    elif status == "failed" and pts:
        cur = cast(_Point, pts[-1].evaluation.data)
        message = (f"the corrector failed at omega/omega0 = {cur.w:.10g}, theta ="
                   f" {cur.theta:.10g} with the step down below min_step")
    elif curve.status == "closed":
        message = "the branch came back to its start (a closed loop)"
    order = {id(b): j for j, b in enumerate(bifs)}
    bifs.sort(key=lambda b: (b.index, order[id(b)]))
    return _make_branch(eq, [cast(_Point, p.evaluation.data) for p in pts], bifs, status,
                        message, rod, reading, eq.omega_ref, parabolic_tol, tol, fp)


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
        raise BadTypeError(f"branch must be a Branch, but it is {branch!r} instead")
    if not isinstance(bifurcation, Bifurcation) or bifurcation.kind != "period-doubling":
        raise BadTypeError(f"bifurcation must be a period-doubling Bifurcation, but it is"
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
    max_points = check_count("max_points", options.pop("max_points", 5000), 2, MAX_POINTS)
    bif_tol = check_positive("bif_tol", options.pop("bif_tol", 1e-10))
    parabolic_tol = check_positive("parabolic_tol", options.pop("parabolic_tol", 1e-9))
    if options:
        raise ValueError(f"unknown options {sorted(options)}")
    k = branch.order
    w_star = bifurcation.omega_ratio
    j = bifurcation.half_jacobian
    a, d = abs(float(j[0, 0])), abs(float(j[1, 1]))
    h0_old = line_h0(branch.line)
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


# --------------------------------------------------------------------------- other parameters


def check_parameter(name: str, parameter: Any, rod: Rod) -> str:
    check_choice(name, parameter, PARAMETERS)
    if parameter == "alpha" and not isinstance(rod.modulus, CosineModulus):
        raise ValueError(f"{name} = 'alpha' needs a CosineModulus profile, but the rod's is"
                         f" {rod.modulus!r}")
    if parameter == "amplitude" and not isinstance(rod.modulus, FourierModulus):
        raise ValueError(f"{name} = 'amplitude' needs a FourierModulus profile (for a cosine"
                         " profile continue in 'alpha')")
    if parameter in ("p_psi", "p_phi") and rod.params.pole != 0:
        raise ValueError(f"{name} = {parameter!r}: the rod has p_psi = +-p_phi (a regular"
                         " pole), and moving one momentum changes the equations' form")
    return str(parameter)


def check_domain(parameter: str, values: np.ndarray, rod: Rod) -> None:
    """ValueError when ``values`` leave the parameter's domain."""
    bad = None
    if parameter == "alpha" and not np.all((values >= 0) & (values < 1)):
        bad = "0 <= alpha < 1 (E(s) = 1 + alpha cos(omega s) must stay positive)"
    elif parameter == "omega_ratio" and not np.all(values > 0):
        bad = "omega_ratio > 0"
    elif parameter == "amplitude":
        m = rod.modulus
        assert isinstance(m, FourierModulus)
        top = float(values.max()) / m.amplitude if m.amplitude else math.inf
        if values.min() < 0 or not (m.amplitude and 1 + top * (m.min_modulus - 1) > 0):
            bad = ("0 <= amplitude and E(s) > 0 (the profile's E reaches"
                   f" {m.min_modulus:.4g} at amplitude {m.amplitude:g})")
    elif parameter in ("force", "p_psi", "p_phi"):
        for v in (values.min(), values.max()):
            try:
                rod.params.replace(**{parameter: float(v)})
            except ValueError as exc:
                bad = f"a helix to exist ({exc})"
                break
    if bad is not None:
        raise ValueError(f"values must satisfy {bad}, but they span [{values.min():.6g},"
                         f" {values.max():.6g}]")


def check_values(values: Any, *, at_least: int = 2) -> np.ndarray:
    try:
        v = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"values must be an array of numbers, but it is {values!r}") from None
    if v.size < at_least or not np.all(np.isfinite(v)):
        raise ValueError(f"values must hold at least {at_least} finite numbers, but it is"
                         f" {values!r}")
    if v[0] == v[-1]:
        raise ValueError(f"values must span a range (first != last), but it is {values!r}")
    return v


# --------------------------------------------------------------------------- the flow

class VariationalFlow:
    """The half orbit from ``(theta, 0)`` with its derivatives in theta, P_theta and the
    moving parameters ``names`` (order 1 or 2), the parameters set by `set_values`.

    Duck-types the parts of `Flow` the continuation loop uses (call, ``fp``,
    ``evaluations``, ``actual_tol``, ``rod``).
    """

    def __init__(self, rod: Rod, fp: FloatType, tol: float | None, names: tuple[str, ...],
                 order: int, omega_ref: float) -> None:
        self.rod, self.fp, self.tol, self.names = rod, fp, tol, names
        self.order, self.omega_ref = order, omega_ref
        self.idx = tuple(_par_index(n, rod) for n in names)
        if rod.modulus is None:
            raise ValueError("a homogeneous rod has no frequency")
        self.spec = Spec(rod.modulus.structure, rod.params.pole, "param-var", fp, tol,
                         var_pars=self.idx, var_order=order)
        self.ta = integrator(self.spec)  # this thread's: for the layout of the state
        self.pole = rod.params.pole
        self.evaluations = 0
        self._m = 2 + len(names)
        self._where = {tuple(self.ta.get_mindex(i)): i for i in range(len(self.ta.state))}
        init = np.zeros(len(self.ta.state))
        init[self._at(0, 0)] = init[self._at(1, 1)] = 1.0
        self._init = fp.array(init)
        self.base = pack_pars(rod, rod.omega)
        self.values: tuple[float, ...] = tuple(self.value_of(n) for n in names)
        self.set_values(self.values)

    @property
    def actual_tol(self) -> float:
        return float(self.ta.tol)

    def value_of(self, name: str) -> float:
        if name == "omega_ratio":
            return float(self.base[3]) / self.omega_ref
        return float(self.base[_par_index(name, self.rod)])

    def _at(self, comp: int, *wrt: int) -> int:
        """State index of d(x_comp)/d(z_wrt...) (z = theta, P, parameters...)."""
        mi = [0] * self._m
        for j in wrt:
            mi[j] += 1
        return int(self._where[(comp, *mi)])

    def set_values(self, values: Any) -> None:
        pars = list(self.base)
        self.values = tuple(float(v) for v in values)
        for name, v in zip(self.names, self.values, strict=True):
            if name == "omega_ratio":
                pars[3] = pars[4] = v * self.omega_ref
            else:
                pars[_par_index(name, self.rod)] = v
        self.pars = self.fp.array(pars)
        # outside these the equations are singular (E <= 0, no period): a failed point
        self.valid = pars[3] > 0 and (not isinstance(self.rod.modulus, CosineModulus)
                                      or -1 < pars[5] < 1)

    def integrate(self, x: Any, h0: int, nh: int) -> tuple[np.ndarray, str]:
        """The whole variational state from ``x`` at ``sigma = h0 pi`` to ``(h0 + nh) pi``."""
        fp = self.fp
        if not self.valid:
            return np.full(len(self._init), np.nan), "domain"
        st0 = self._init.copy()
        st0[0], st0[1] = fp.scalar(x[0]), fp.scalar(x[1])
        with checkout(self.spec, h0 * fp.pi(), st0, self.pars) as ta:
            res = ta.propagate_until((h0 + nh) * fp.pi(),
                                     max_steps=_MAX_STEPS * max(1, abs(nh)))
            st = np.array(ta.state).astype(float)
        self.evaluations += 1
        status = outcome_status(res[0])
        if status == "ok":
            if not np.isfinite(st).all():
                status = "non-finite"
            elif self.pole == 0 and not 0 < st[0] < math.pi:
                status = "pole"
        return st, status

    def __call__(self, x: Any, h0: int, nh: int) -> tuple[np.ndarray, np.ndarray, str]:
        st, status = self.integrate(x, h0, nh)
        jac = np.array([[st[self._at(0, 0)], st[self._at(0, 1)]],
                        [st[self._at(1, 0)], st[self._at(1, 1)]]])
        return st[:2], jac, status

    def _factor(self, j: int) -> float:
        # the variational argument is omega itself: d/d(omega/omega0) = omega_ref d/domega
        return self.omega_ref if j >= 2 and self.names[j - 2] == "omega_ratio" else 1.0

    def first(self, st: np.ndarray, comp: int, j: int) -> float:
        """d(x_comp)/dz_j (z = theta0, P0, the parameters in ``names``)."""
        return float(st[self._at(comp, j)]) * self._factor(j)

    def second(self, st: np.ndarray, comp: int, i: int, j: int) -> float:
        """d^2(x_comp)/dz_i dz_j."""
        return float(st[self._at(comp, i, j)]) * self._factor(i) * self._factor(j)


# --------------------------------------------------------------------------- one parameter


class _ParamEquation(_Equation):
    """`_Equation` with the second unknown a rod parameter in units of the range: ``u = 1 +
    (v - lo)/scale``, so the pseudo-arclength steps in (theta, u) are balanced whatever the
    parameter's size (the force is ~0.01, omega/omega0 ~1)."""

    def __init__(self, flow: VariationalFlow, k: int, h0: int, lo: float, scale: float) -> None:
        self.flow = flow  # type: ignore[assignment]
        self.k, self.h0, self.omega_ref = k, h0, flow.omega_ref
        self.eps = max(flow.fp.eps, float(np.finfo(float).eps))
        self.lo, self.scale = lo, scale
        self._last: tuple[float, float, np.ndarray, str] | None = None

    def value(self, u: float) -> float:
        return self.lo + (u - 1.0) * self.scale

    def _run(self, theta: float, u: float) -> tuple[np.ndarray, str]:
        if self._last is not None and self._last[:2] == (theta, u):
            return self._last[2], self._last[3]
        self.flow.set_values((self.value(u),))  # type: ignore[attr-defined]
        st, status = self.flow.integrate((theta, 0.0), self.h0, self.k)  # type: ignore[attr-defined]
        self._last = (theta, u, st, status)
        return st, status

    def half(self, theta: float, w: float) -> tuple[np.ndarray, np.ndarray, str]:
        # one integration serves G, dG/dtheta (here) and dG/du (g_w, from the same state)
        st, status = self._run(theta, w)
        f = self.flow
        jac = np.array([[f.first(st, i, j) for j in (0, 1)] for i in (0, 1)])  # type: ignore[attr-defined]
        return st[:2], jac, status

    def g_w(self, theta: float, w: float) -> tuple[float, str]:
        st, status = self._run(theta, w)
        if status != "ok":
            return math.nan, status
        return self.flow.first(st, 1, 2) * self.scale, "ok"  # type: ignore[attr-defined]

    def strobe_point(self, theta: float, w: float) -> tuple[float, float]:
        if self.h0 == 0:
            return theta, 0.0
        self.flow.set_values((self.value(w),))  # type: ignore[attr-defined]
        x, _, st = self.flow((theta, 0), 1, -1)
        return (float(x[0]), float(x[1])) if st == "ok" else (math.nan, math.nan)


def rod_with(rod: Rod, parameter: str, value: float, omega_ref: float) -> Rod:
    if rod.modulus is None:
        raise ValueError("a homogeneous rod has no frequency")
    if parameter == "omega_ratio":
        return replace(rod, modulus=replace(rod.modulus, omega=value * omega_ref))
    if parameter == "alpha":
        # a locus ends on alpha = 0 up to rounding
        return rod.with_alpha(0.0 if -1e-12 < value < 0 else value)
    if parameter == "amplitude":
        assert isinstance(rod.modulus, FourierModulus)
        return replace(rod, modulus=replace(rod.modulus, amplitude=max(value, 0.0)))
    return replace(rod, params=rod.params.replace(**{parameter: value}))


@dataclass(frozen=True)
class ParameterBranch(Branch):
    """A branch of symmetric period-k orbits followed in one rod parameter.

    As `Branch`, plus:

    Attributes
    ----------
    parameter : str
        One of `PARAMETERS`.
    values : ndarray, shape (n,)
        The parameter along the branch (``omega_ratio`` holds ``omega/omega0`` of each
        point: constant for ``alpha``, and for the force and the momenta the fixed omega
        over each point's own omega0).
    param_name, param_values
        The stored form of ``parameter`` and ``values``.
    omega_ratio, theta, p_theta, theta_line, trace, stability, residual, bifurcations,
    order, line, status, message, rod, reading, omega_ref, evaluations, provenance
        As for `Branch`.

    Each bifurcation's ``value`` is the parameter there and its ``rod`` the rod there.
    """

    param_name: str = "omega_ratio"
    param_values: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    @property
    def parameter(self) -> str:
        """The parameter the branch was continued in."""
        return self.param_name

    @property
    def values(self) -> np.ndarray:
        """The parameter along the branch, shape (n,)."""
        return self.param_values

    def rod_at(self, value: float) -> Rod:
        """The branch's rod with the parameter set to ``value``."""
        return rod_with(self.rod, self.parameter, float(value), self.omega_ref)

    def at(self, value: float, **options: Any) -> list[PeriodicOrbit]:  # type: ignore[override]
        """Every orbit of the branch at exactly ``parameter = value``, sorted by theta
        (``options``: ``tol``, as for the continuation)."""
        v = float(value)
        check_domain(self.parameter, np.array([v]), self.rod)
        tol = check_tol(options.pop("tol", self.provenance.tol_requested
                                    if self.provenance is not None else None))
        if options:
            raise ValueError(f"unknown options {sorted(options)}")
        flow = Flow(self.rod_at(v), resolve_fp(float), tol)
        return _orbits_at(flow, self, self.values, v, _solve_on_line)


def _solve_on_line(flow: Any, theta: float, h0: int, k: int) -> tuple[float, bool]:
    """`_solve_theta`, accepting a G at rounding level.

    # NOTE: near a resonance dG/dtheta is small and the Newton step cannot drop below the
    # rounding of G over dG/dtheta (~1e-14 at omega = omega0, alpha = 1e-4; 1e-10 at alpha =
    # 1e-6, where the trace is 2 - 4e-8), so the strict step test fails there.
    """
    t, ok = _solve_theta(flow, theta, h0, k)
    if not ok and math.isfinite(t):
        y, jac, st = flow((t, 0), h0, k)
        ok = st == "ok" and abs(float(y[1])) <= 16 * _EPS * max(
            1.0, float(np.abs(np.asarray(jac, dtype=float)).sum(1).max()))
    return t, ok


def _omega_ratio_of(rod: Rod, parameter: str, value: float, omega_ref: float) -> float:
    """omega/omega0 of the rod with the parameter at ``value`` (omega itself fixed; for the
    force and the momenta omega0 is that point's own small-oscillation frequency)."""
    if rod.omega is None:
        raise ValueError("a homogeneous rod has no frequency")
    if parameter in ("force", "p_psi", "p_phi"):
        p = rod.params.replace(**{parameter: value})
        return rod.omega / float(homogeneous.omega0(p))
    return value if parameter == "omega_ratio" else rod.omega / omega_ref


def parameter_continuation(rod: Rod, start: Any, values: Any, *, parameter: str,
                           order: int = 1, period: int | None = None,
                           line: Line | None = None,
                           reading: str = "frequency", tol: float | None = None,
                           fp_type: Any = float, prec: int | None = None,
                           max_step: float | None = None, min_step: float = 1e-7,
                           max_points: int = 5000, bif_tol: float = 1e-10,
                           parabolic_tol: float = 1e-9) -> ParameterBranch:
    """`kirchtaylor.continuation` in ``alpha``, the force, ``p_psi`` or ``p_phi`` (what
    ``continuation(..., parameter=...)`` calls; see there).

    The pseudo-arclength steps are taken in ``(theta, u)`` with ``u = (v - v_lo)/(v_hi -
    v_lo)`` the parameter in units of the range: ``max_step`` and ``min_step`` are in those
    units (default ``max_step``: the largest spacing of ``values``, at most 1/100).
    Omega itself stays fixed when the force or a momentum moves.
    """
    if not isinstance(rod, Rod):
        raise ValueError(f"rod must be a Rod, but it is {rod!r} instead")
    if rod.modulus is None:
        raise ValueError("a homogeneous rod has no periodic orbits to continue; give the rod"
                         " a modulus profile")
    parameter = check_parameter("parameter", parameter, rod)
    if reading not in READINGS:
        raise ValueError(f"reading must be one of {READINGS}, but it is {reading!r} instead")
    k = check_order(order, period, "continuation")
    if isinstance(start, PeriodicOrbit) and start.order != k:
        raise ValueError(f"start is an orbit of order {start.order} but order = {k}; pass"
                         f" order={start.order}")
    vs = check_values(values)
    check_domain(parameter, vs, rod)
    if not rod.is_even:
        return _full_continuation(
            rod, start, vs, parameter, k, tol=check_tol(tol), max_step=max_step,
            min_step=check_positive("min_step", min_step),
            max_points=check_count("max_points", max_points, 2, MAX_POINTS),
            parabolic_tol=check_positive("parabolic_tol", parabolic_tol), reading=reading)
    if isinstance(start, PeriodicOrbit) and not start.converged:
        raise ValueError(f"start is not a periodic orbit: its Newton iteration did not"
                         f" converge ({start.message})")
    theta0, ln = _start_from(start, line)
    h0 = line_h0(ln)
    fp = resolve_fp(fp_type, prec)
    tol_ = check_tol(tol)
    max_points = check_count("max_points", max_points, 2, MAX_POINTS)
    min_step = check_positive("min_step", min_step)
    bif_tol = check_positive("bif_tol", bif_tol)
    parabolic_tol = check_positive("parabolic_tol", parabolic_tol)
    lo, hi = float(vs.min()), float(vs.max())
    scale = hi - lo
    if max_step is None:
        max_step = min(float(np.abs(np.diff(vs)).max()) / scale, 0.01)
    max_step = check_positive("max_step", max_step)
    omega_ref = rod.with_omega_ratio(1.0, reading=reading).omega  # type: ignore[arg-type]
    if omega_ref is None:
        raise ValueError("a homogeneous rod has no frequency")
    rod0 = rod_with(rod, parameter, float(vs[0]), omega_ref)
    flow = VariationalFlow(rod0, fp, tol_, (parameter,), 1, omega_ref)
    eq = _ParamEquation(flow, k, h0, lo, scale)
    u0 = 1.0 + (float(vs[0]) - lo) / scale
    flow.set_values((float(vs[0]),))
    t_start, ok = _solve_on_line(flow, theta0, h0, k)
    first = _evaluate(eq, t_start, u0) if ok else None
    if first is None:
        raise ValueError(f"start is not a periodic orbit: no symmetric period-{k} orbit near"
                         f" theta = {theta0:.10g} on the line s = {ln} at {parameter} ="
                         f" {vs[0]:.10g} (Newton's method in theta failed)")
    direction = 1.0 if vs[-1] > vs[0] else -1.0
    br = _follow(eq, first, direction, (1.0, 2.0), max_step=max_step, min_step=min_step,
                 max_points=max_points, bif_tol=bif_tol, rod=rod0, reading=reading,
                 parabolic_tol=parabolic_tol, tol=tol_, fp=fp)
    return _wrap(br, eq, parameter, rod0)


def _wrap(br: Branch, eq: _ParamEquation, parameter: str, rod: Rod) -> ParameterBranch:
    vals = np.array([eq.value(u) for u in br.omega_ratio])
    ratios = np.array([_omega_ratio_of(rod, parameter, v, eq.omega_ref) for v in vals])
    bifs = []
    for b in br.bifurcations:
        v = eq.value(b.omega_ratio)
        try:
            r: Rod | None = rod_with(rod, parameter, v, eq.omega_ref)
        except ValueError:  # a step beyond the domain's edge (alpha a rounding below 0)
            r = None
        bifs.append(replace(b, omega_ratio=_omega_ratio_of(rod, parameter, v, eq.omega_ref),
                            value=v, parameter=parameter, rod=r))
    msg = br.message
    if br.status == "ok":
        msg = (f"the branch left the range [{eq.value(1.0):.6g}, {eq.value(2.0):.6g}] at"
               f" {parameter} = {vals[-1]:.10g}")
    elif br.status == "failed" and len(vals):
        msg = (f"the corrector failed at {parameter} = {vals[-1]:.10g}, theta ="
               f" {br.theta_line[-1]:.10g} with the step below min_step")
    prov = br.provenance.with_settings(parameter=parameter) if br.provenance else None
    fields = {f: getattr(br, f) for f in Branch.__dataclass_fields__}
    fields.update(omega_ratio=ratios, bifurcations=tuple(bifs), provenance=prov, message=msg)
    return ParameterBranch(**fields, param_name=parameter, param_values=vals)


# --------------------------------------------------------------------------- not even


class _Full(Problem):
    """``F(z) = P^k(x) - x`` of ``z = (theta, P, u)`` (``u`` the parameter in units of the
    range) with its exact Jacobian ``[M - I, dP^k/du]``: the fixed-point equation of a
    profile without the reversing symmetry."""

    def __init__(self, flow: VariationalFlow, k: int, lo: float, scale: float) -> None:
        self.flow, self.k, self.lo, self.scale = flow, k, lo, scale

    def value(self, u: float) -> float:
        return self.lo + (u - 1.0) * self.scale

    def evaluate(self, z: np.ndarray) -> Evaluation | None:
        f = self.flow
        if f.pole == 0 and not _THETA_MARGIN < z[0] < math.pi - _THETA_MARGIN:
            return None
        f.set_values((self.value(z[2]),))
        st, status = f.integrate((z[0], z[1]), 0, 2 * self.k)
        if status != "ok":
            return None
        m = np.array([[f.first(st, i, j) for j in (0, 1)] for i in (0, 1)])
        du = np.array([f.first(st, i, 2) for i in (0, 1)]) * self.scale
        jac = np.c_[m - np.eye(2), du]
        return Evaluation(st[:2] - z[:2], jac, {"trace": float(m[0, 0] + m[1, 1]), "m": m})

    def test_functions(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        tr = float(ev.data["trace"])
        return {"fold": tr - 2.0, "period-doubling": tr + 2.0}

    def events(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        return {"low": float(z[2] - 1.0), "high": float(2.0 - z[2])}


def _full_continuation(rod: Rod, start: Any, vs: np.ndarray, parameter: str, k: int, *,
                       tol: float | None, max_step: float | None, min_step: float,
                       max_points: int, parabolic_tol: float, reading: str
                       ) -> ParameterBranch:
    """Pseudo-arclength continuation of ``P^k(x) = x`` in ``(theta, P_theta, u)`` for a
    profile that is not even (see `kirchtaylor.continuation`)."""
    if isinstance(start, PeriodicOrbit):
        if not start.converged:
            raise ValueError(f"start is not a periodic orbit: its Newton iteration did not"
                             f" converge ({start.message})")
        x0 = (float(start.theta), float(start.p_theta))
    else:
        arr = np.asarray(start, dtype=float).ravel()
        if arr.size != 2 or not np.all(np.isfinite(arr)):
            if rod.modulus is None:
                raise ValueError("a homogeneous rod has no frequency")
            raise ValueError(
                f"the profile {rod.modulus.describe()} is not even in s, so there are no"
                " symmetric orbits on a line; pass start as a (theta, p_theta) point or a"
                f" PeriodicOrbit to follow the full 2-D fixed-point equation, not {start!r}")
        x0 = (float(arr[0]), float(arr[1]))
    fp = resolve_fp(float)
    lo, hi = float(vs.min()), float(vs.max())
    scale = hi - lo
    step = min(float(np.abs(np.diff(vs)).max()) / scale, 0.01) if max_step is None \
        else check_positive("max_step", max_step)
    omega_ref = rod.with_omega_ratio(1.0, reading=reading).omega  # type: ignore[arg-type]
    if omega_ref is None:
        raise ValueError("a homogeneous rod has no frequency")
    rod0 = rod_with(rod, parameter, float(vs[0]), omega_ref)
    flow = VariationalFlow(rod0, fp, tol, (parameter,), 1, omega_ref)
    eq = _Full(flow, k, lo, scale)
    u0 = 1.0 + (float(vs[0]) - lo) / scale
    first = correct(eq, np.array([*x0, u0]), np.array([0.0, 0.0, 1.0]), max_iter=30)
    if not first.converged or first.evaluation is None:
        raise ValueError(f"start is not a periodic orbit: Newton's method on P^{k}(x) = x"
                         f" from {x0} at {parameter} = {vs[0]:.10g} failed")
    t = eq.tangent(first.z, first.evaluation)
    if t[2] * (vs[-1] - vs[0]) < 0:
        t = -t
    curve = follow(eq, first.z, direction=t, on_curve=True,
                   settings=ContinuationSettings(max_step=step, min_step=min(min_step, step),
                                                 max_points=max_points))
    pts = curve.points
    z = np.array([p.z for p in pts])
    tr = np.array([p.evaluation.data["trace"] for p in pts])
    vals = np.array([eq.value(u) for u in z[:, 2]])
    status = {"event": "ok", "stopped": "ok"}.get(curve.status, curve.status)
    message = curve.message
    if status == "failed":
        message = (f"the corrector failed at {parameter} = {vals[-1]:.10g}, theta ="
                   f" {z[-1, 0]:.10g}, P_theta = {z[-1, 1]:.10g} with the step below"
                   " min_step")
    bifs = []
    for sp in curve.specials:
        ev = sp.evaluation
        zz = sp.z
        v = eq.value(zz[2])
        m = ev.data["m"] if ev is not None else np.full((2, 2), math.nan)
        trace = float(ev.data["trace"]) if ev is not None else math.nan
        bifs.append(Bifurcation(
            cast(Any, sp.kind), _omega_ratio_of(rod0, parameter, v, omega_ref),
            float(zz[0]), float(zz[1]), float(zz[0]), trace, sp.index, k, "0", m,
            sp.converged, "refined" if sp.converged else
            f"the refinement did not meet its tolerance: {sp.message}", v,
            parameter, rod_with(rod0, parameter, v, omega_ref), omega_ref))
    msg = message
    if status == "ok":
        msg = f"the branch left the range [{lo:.6g}, {hi:.6g}] at {parameter} = {vals[-1]:.10g}"
    prov = Provenance.of(rod0, fp, flow.actual_tol, tol, order=k, parameter=parameter,
                         reading=reading, equation="full 2-D", method="pseudo-arclength")
    ratios = np.array([_omega_ratio_of(rod0, parameter, v, omega_ref) for v in vals])
    stab = np.array([classify(x, parabolic_tol=parabolic_tol) for x in tr], dtype=object)
    res = np.array([float(np.hypot(*p.evaluation.residual)) for p in pts])
    return ParameterBranch(ratios, z[:, 0], z[:, 1], z[:, 0], tr, stab, res, tuple(bifs), k,
                           "0", status, msg, rod0, reading, omega_ref, flow.evaluations, prov,
                           param_name=parameter, param_values=vals)

