"""Continuation in any rod parameter, and two-parameter loci of bifurcations and resonances.

Both work on the symmetric equation of an even profile (see `find_fixed_points`),
``G(theta, u) = P_theta(s1 + k T/2; theta, P_theta = 0 at s1) = 0``, with ``u`` the rod
parameters that move. The flow is integrated in the scaled arc length ``sigma = omega s``,
so the half orbit always ends at ``sigma = k pi`` whatever omega is, and heyoka's
variational equations give the derivatives in omega, alpha, the force and the momenta
exactly, with the derivatives in theta (order 1 for a branch, order 2 for a locus, whose
trace condition needs the derivatives of the Jacobian).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, cast

import numpy as np

from .._checks import (
    MAX_POINTS,
    BadTypeError,
    check_choice,
    check_count,
    check_positive,
    check_range,
    short_repr,
)
from ..engine.fp import resolve_fp
from ..engine.options import check_tol
from ..model.profiles import CosineModulus
from ..model.rod import Rod
from ..results import Provenance
from .branches import (
    Bifurcation,
    Branch,
    ParameterBranch,
    VariationalFlow,
    check_domain,
    check_parameter,
    check_values,
    rod_with,
)
from .core import ContinuationSettings, Evaluation, Problem, Special, correct, follow, solve
from .fixed_points import LINES, Line, line_h0

__all__ = ["CODIM2_KINDS", "CONDITIONS", "LOCUS_KINDS", "LOCUS_TRACE", "Codim2", "Locus",
           "LocusProblem", "locus", "resonance_points"]

LOCUS_KINDS = ("fold", "period-doubling", "pitchfork", "1:3", "1:4")
"""What a locus follows: the trace condition on the monodromy of the orbit (trace 2, -2,
2, -1 and 0)."""
#: The trace of the monodromy on each kind of locus.
LOCUS_TRACE = {"fold": 2.0, "pitchfork": 2.0, "period-doubling": -2.0, "1:3": -1.0, "1:4": 0.0}

_THETA_MARGIN = 1e-3
_EPS = float(np.finfo(float).eps)
_AXIS = 0.01  # a locus that stops this close (relative to the range) to its lower end: a root
# NOTE: a locus that stops within this fraction of the range above alpha = 0, within 0.05
# rad of the helix and 2 % of an exact helix root, ends at that root (measured: the fold
# locus of the superharmonic resonance at omega0/3 stalls at alpha = 0.012, where the
# bordered system is nearly singular because the helix's family solves G = 0 at alpha = 0)
_HELIX_AXIS = 0.05


# --------------------------------------------------------------------------- loci

CONDITIONS = ("c", "b", "a", "d", "trace")
"""The defining condition of a locus besides ``G = 0``, in the half-orbit Jacobian ``J =
[[a, b], [c, d]]`` (``det J = 1``, ``tr M = 2 + 4 b c = 4 a d - 2``): "c" (a fold, ``dG/
dtheta = 0``), "b" (a pitchfork), "a" and "d" (the two edges of a period-doubling tongue,
each a simple zero of its own factor of ``a d = (tr M + 2)/4``), "trace" (``b c = (tr* -
2)/4``: the 1:3 and 1:4 resonances, and a period doubling on the product ``a d``)."""
#: The conditions a kind may be followed on ("auto" picks the first, or for a period
#: doubling the factor that vanishes at the seed).
KIND_CONDITIONS = {"fold": ("c",), "pitchfork": ("b",), "period-doubling": ("a", "d", "trace"),
                   "1:3": ("trace",), "1:4": ("trace",)}
CODIM2_KINDS = ("root", "cusp", "turn-omega", "turn-parameter", "M=-I", "M=+I")
"""The special points of a locus (`Codim2.kind`)."""


@dataclass(frozen=True)
class Codim2:
    """A special point of a locus, refined on its own system.

    Attributes
    ----------
    kind : str
        One of `CODIM2_KINDS`. "turn-omega" / "turn-parameter": the locus turns back in
        omega/omega0 / in the parameter (a component of its tangent vanishes: located on
        the locus as the zero of that cofactor of the bordered Jacobian). "cusp": a fold
        locus whose orbit has ``G = dG/dtheta = d^2G/dtheta^2 = 0`` (the locus's tangent
        is along theta, so its projection on the plane has a cusp: two fold curves meet).
        "root": the locus reaches the lower end of the parameter (alpha = 0): either
        located on the locus there, or, where the locus ends on the helix (whose family
        solves ``G = 0`` for every omega at alpha = 0, so the bordered system degenerates),
        the root of the trace condition on the helix, solved exactly (``2 cos(2 pi k
        omega0/omega) = tr*``) and its residual checked on the locus's system. "M=-I": the
        two edges of a period-doubling tongue cross (``a = d = 0``), solved by Newton's
        method on ``(G, a, d) = 0``; "M=+I": a fold and a pitchfork locus cross (``b = c =
        0``), on ``(G, b, c) = 0``.
    omega_ratio, value : float
        Where it is: omega/omega0 and the locus's second parameter.
    theta : float
        theta of the orbit on its symmetry line there.
    index : int
        The locus point it follows.
    residual : float
        Max norm of its own system there (``(G, condition, extra)``).
    status : str
        "refined" (the system solved to its tolerance), "analytic" (a root from the exact
        condition on the helix) or "failed" (``message`` says why).
    message : str
    """

    kind: str
    omega_ratio: float
    value: float
    theta: float
    index: int
    residual: float = math.nan
    status: str = "refined"
    message: str = ""


@dataclass(frozen=True)
class Locus:
    """A bifurcation (or resonance) followed in two parameters: omega/omega0 and
    ``parameter``.

    Attributes
    ----------
    kind : str
        One of `LOCUS_KINDS`; the orbit's monodromy has the trace ``LOCUS_TRACE[kind]``
        at every point.
    omega_ratio, values, theta, trace : ndarray, shape (n,)
        The locus in the order followed: omega/omega0, the parameter, theta where the
        orbit crosses its symmetry line, and the trace there.
    alpha : ndarray, shape (n,)
        ``values`` when the parameter is alpha (otherwise the rod's constant alpha).
    residual : ndarray, shape (n, 2)
        ``(G, condition)`` at each point.
    codim2 : tuple of Codim2
        Turning points, cusps, roots and crossings met along the locus.
    status : str
        "ok" (both ends left the ranges or reached a root) or the first end's failure:
        "pole", "failed", "max-points", "closed" (the locus is a closed curve).
    message : str
        How both ends ended.
    parameter : str
        The second parameter (one of `PARAMETERS`).
    order, line
        The orbits' order k and the symmetry line they are parametrised on.
    rod : Rod
        The rod the locus started from.
    evaluations : int
        Integrations spent.
    provenance : Provenance
        Rod, precision, settings (``omega_ref`` among them).
    condition : str
        One of `CONDITIONS`: the factor the locus was followed on.
    ends : (str, str)
        How each end ended (first point, last point): "left" (the window's edge), "root",
        or the failure.
    rejected : dict
        Steps the continuation core rejected, by reason (both directions together).
    """

    kind: str
    parameter: str
    omega_ratio: np.ndarray
    values: np.ndarray
    theta: np.ndarray
    trace: np.ndarray
    residual: np.ndarray
    codim2: tuple[Codim2, ...]
    order: int
    line: Line
    status: str
    message: str
    rod: Rod = field(repr=False)
    evaluations: int = 0
    provenance: Provenance | None = field(default=None, repr=False)
    condition: str = "trace"
    ends: tuple[str, str] = ("", "")
    rejected: dict[str, int] = field(default_factory=dict, repr=False)

    @property
    def ok(self) -> bool:
        """Both ends left the ranges, or the locus closed on itself."""
        return self.status in ("ok", "closed")

    @property
    def _omega_ref(self) -> float:
        if self.provenance is None:
            raise ValueError("the locus carries no provenance (omega_ref)")
        return float(self.provenance.settings["omega_ref"])

    @property
    def alpha(self) -> np.ndarray:
        """alpha along the locus, shape (n,): ``values`` when the parameter is alpha,
        otherwise the rod's constant alpha."""
        if self.parameter == "alpha":
            return self.values
        a = self.rod.modulus.alpha if isinstance(self.rod.modulus, CosineModulus) else math.nan
        return np.full(len(self.values), a)

    def at(self, value: float, *, omega_ratio: float | None = None
           ) -> list[tuple[float, float, float]]:
        """Where the locus crosses ``parameter = value``: ``(omega_ratio, theta_line,
        trace)`` per crossing, each refined on the bordered system at that value (Newton
        from the interpolated point). ``omega_ratio``: keep only crossings within 1e-3 of
        it."""
        v = self.values - float(value)
        tol = self.provenance.tol_requested if self.provenance is not None else None
        flow = VariationalFlow(self.rod, resolve_fp(float), tol, ("omega_ratio", self.parameter), 2,
                      self._omega_ref)
        prob = LocusProblem(flow, self.kind, self.order, line_h0(self.line), 1.0,
                            condition=self.condition)
        out = []
        for i in np.nonzero((v[:-1] < 0) != (v[1:] < 0))[0]:
            s = v[i] / (v[i] - v[i + 1])
            w = self.omega_ratio[i] + s * (self.omega_ratio[i + 1] - self.omega_ratio[i])
            if omega_ratio is not None and abs(w - omega_ratio) > 1e-3:
                continue
            t = self.theta[i] + s * (self.theta[i + 1] - self.theta[i])
            sol = correct(prob, np.array([t, w, float(value)]), np.array([0.0, 0.0, 1.0]))
            if sol.converged and sol.evaluation is not None:
                out.append((float(sol.z[1]), float(sol.z[0]),
                            float(sol.evaluation.data["trace"])))
        return sorted(out)

    def rod_at(self, i: int) -> Rod:
        """The rod at point ``i`` of the locus."""
        r = rod_with(self.rod, "omega_ratio", float(self.omega_ratio[i]),
                      self._omega_ref)
        return rod_with(r, self.parameter, float(self.values[i]), 1.0)


class LocusProblem(Problem):
    """The bordered system ``F(z) = (G, C)`` of ``z = (theta, w, v/scale)`` (see `locus`),
    with its exact Jacobian from order-2 variational equations, as a problem for the
    continuation core: test functions for its turns, cusps and crossings, events at the
    window's edges.

    ``condition`` is one of `CONDITIONS` (default: the kind's first); ``bounds`` is
    ``(w_lo, w_hi, v_lo, v_hi)`` in the scaled unknowns (no events when None).
    """

    def __init__(self, flow: VariationalFlow, kind: str, k: int, h0: int, scale: float, *,
                 condition: str | None = None,
                 bounds: tuple[float, float, float, float] | None = None) -> None:
        self.flow, self.kind, self.k, self.h0, self.scale = flow, kind, k, h0, scale
        self.condition = KIND_CONDITIONS[kind][0] if condition is None else condition
        if self.condition not in KIND_CONDITIONS[kind]:
            raise ValueError(f"condition must be one of {KIND_CONDITIONS[kind]} for a {kind}"
                             f" locus, but it is {condition!r}")
        self.beta = (LOCUS_TRACE[kind] - 2.0) / 4.0  # b c on the locus
        self.bounds = bounds

    def evaluate(self, z: np.ndarray) -> Evaluation | None:
        f = self.flow
        if not _THETA_MARGIN < z[0] < math.pi - _THETA_MARGIN:
            return None
        f.set_values((z[1], z[2] * self.scale))
        st, status = f.integrate((z[0], 0.0), self.h0, self.k)
        if status != "ok":
            return None
        # derivatives along z: theta0 is variable 0, the parameters 2 and 3 (P0 is 1)
        zs = (0, 2, 3)
        sc = np.array([1.0, 1.0, self.scale])
        ent = {"a": (0, 0), "b": (0, 1), "c": (1, 0), "d": (1, 1)}
        val = {n: f.first(st, i, j) for n, (i, j) in ent.items()}
        grad = {n: np.array([f.second(st, i, j, q) for q in zs]) * sc
                for n, (i, j) in ent.items()}
        dg = np.array([f.first(st, 1, q) for q in zs]) * sc
        if self.condition == "trace":
            cond = val["b"] * val["c"] - self.beta
            dcond = val["c"] * grad["b"] + val["b"] * grad["c"]
        else:
            cond, dcond = val[self.condition], grad[self.condition]
        jac = np.vstack([dg, dcond])
        data = {"trace": 2.0 + 4.0 * val["b"] * val["c"], "G": float(st[1]), **val,
                **{f"d{n}": g for n, g in grad.items()}, "dG": dg}
        return Evaluation(np.array([float(st[1]), cond]), jac, data)

    def test_functions(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        if self.bounds is not None and z[2] - self.bounds[2] < _AXIS * (
                self.bounds[3] - self.bounds[2]):
            # NOTE: at alpha = 0 every locus turns in omega (alpha -> -alpha is a shift by
            # half a period) and a root on the helix has M = +-I: the turns and crossings met
            # this close to the axis are the root's own, so they are not located (each cost
            # ~10 corrections of the order-2 flow, and was then merged into the root)
            return {}
        t = np.cross(ev.jacobian[0], ev.jacobian[1])
        out = {"turn-omega": float(t[1]), "turn-parameter": float(t[2])}
        d = ev.data
        if self.condition == "c":
            out["cusp"] = float(d["dc"][0])  # d^2 G/dtheta^2
            out["M=+I"] = float(d["b"])
        elif self.condition == "b":
            out["M=+I"] = float(d["c"])
        elif self.condition in ("a", "d"):
            out["M=-I"] = float(d["d" if self.condition == "a" else "a"])
        return out

    def events(self, z: np.ndarray, ev: Evaluation) -> dict[str, float]:
        if self.bounds is None:
            return {}
        w_lo, w_hi, v_lo, v_hi = self.bounds
        return {"omega-low": z[1] - w_lo, "omega-high": w_hi - z[1], "root": z[2] - v_lo,
                "parameter-high": v_hi - z[2],
                "pole": min(z[0] - 2 * _THETA_MARGIN, math.pi - 2 * _THETA_MARGIN - z[0])}

    def extended(self, kind: str) -> Any:
        """The square system of a crossing (``M=-I``: ``(G, a, d)``; ``M=+I``: ``(G, b,
        c)``) for `kirchtaylor.periodic.core.solve`."""
        names = ("a", "d") if kind == "M=-I" else ("b", "c")

        def fun(z: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
            ev = self.evaluate(z)
            if ev is None:
                return None
            d = ev.data
            return (np.array([d["G"], d[names[0]], d[names[1]]]),
                    np.vstack([d["dG"], d["d" + names[0]], d["d" + names[1]]]))

        return fun


def _trace_roots(kind: str, k: int, w_near: float) -> float:
    """omega/omega0 nearest ``w_near`` where the helix's k-th iterate has the kind's trace:
    ``2 cos(2 pi k/w) = tr*`` (alpha = 0, the homogeneous rod's monodromy is a rotation by
    ``2 pi k omega0/omega``)."""
    phi = math.acos(max(-1.0, min(1.0, LOCUS_TRACE[kind] / 2))) / (2 * math.pi)
    best = math.nan
    j0 = int(k / w_near)
    for j in range(max(0, j0 - 2), j0 + 3):
        for x in (j + phi, j + 1 - phi):
            if x > 0:
                w = k / x
                if not math.isfinite(best) or abs(w - w_near) < abs(best - w_near):
                    best = w
    return best


def _codim2(prob: LocusProblem, sp: Special, scale: float) -> Codim2 | None:
    """A located special point as a Codim2, crossings polished on their extended system."""
    z, ev = sp.z, sp.evaluation
    if sp.kind in ("M=-I", "M=+I"):
        sol = solve(prob.extended(sp.kind), z)
        if sol.converged:
            return Codim2(sp.kind, float(sol.z[1]), float(sol.z[2]) * scale, float(sol.z[0]),
                          sp.index, sol.residual, "refined", "Newton on its extended system")
        return Codim2(sp.kind, float(z[1]), float(z[2]) * scale, float(z[0]), sp.index,
                      math.nan, "failed", f"Newton on the extended system: {sol.reason}")
    if ev is None or not sp.converged:
        return Codim2(sp.kind, float(z[1]), float(z[2]) * scale, float(z[0]), sp.index,
                      math.nan, "failed", sp.message)
    res = max(float(np.abs(ev.residual).max()), abs(sp.value))
    return Codim2(sp.kind, float(z[1]), float(z[2]) * scale, float(z[0]), sp.index, res,
                  "refined", "located on the locus")


def locus(bifurcation: Bifurcation, parameter: str = "alpha", values: Any = (0.0, 0.66), *,
          omega_range: tuple[float, float] = (0.05, 10.0), tol: float | None = None,
          max_step: float = 0.02, min_step: float = 1e-7, max_points: int = 2000,
          condition: str = "auto", settings: ContinuationSettings | None = None) -> Locus:
    """Follow a fold, period doubling, pitchfork or 1:3 / 1:4 resonance of a branch in
    omega/omega0 and a second rod parameter.

    Parameters
    ----------
    bifurcation : Bifurcation
        From ``Branch.bifurcations`` (kinds "fold", "period-doubling", "pitchfork") or
        from `resonance_points` ("1:3", "1:4"). It carries its rod and symmetry line.
    parameter : str
        The second parameter: "alpha" (default), "force", "p_psi", "p_phi" or (a Fourier
        profile) "amplitude".
    values : array_like
        The range of the parameter to cover (its min and max are used); the locus is
        followed both ways from the bifurcation until it leaves this range or
        ``omega_range``.
    omega_range : (float, float)
        omega/omega0 bounds.
    tol : float, optional
        Taylor tolerance.
    max_step, min_step : float
        Pseudo-arclength step bounds in ``(theta, omega/omega0, parameter/range)``.
    max_points : int
        Budget of points per direction.
    condition : str
        What the locus is followed on (`CONDITIONS`): "auto" (default) takes "c" for a
        fold, "b" for a pitchfork, "trace" for 1:3 and 1:4, and for a period doubling the
        factor ("a" or "d") of the half-orbit Jacobian that vanishes at the seed: each edge
        of a tongue on its own factor. "trace" follows a period doubling on the product
        ``a d = 0`` (ill-conditioned where the two edges are close; kept for comparison).
    settings : kirchtaylor.ContinuationSettings, optional
        The core's whole step control (then ``max_step``, ``min_step`` and ``max_points``
        are ignored): e.g. to switch its bounds off and see what they guard against.

    Returns
    -------
    Locus
        A locus that cannot be continued (step below ``min_step``, a pole) ends with that
        status and message; the points computed are kept.

    Raises
    ------
    ValueError
        For an unknown parameter, kind or condition, values outside the parameter's
        domain, or a bifurcation without a rod.

    Notes
    -----
    With ``z = (theta, w, v)`` (w = omega/omega0, v the parameter over its range) and the
    half-orbit Jacobian ``J = [[a, b], [c, d]]`` the bordered system is::

        G(z) = P_theta(s1 + k T/2) = 0,   C(z) = 0,
        C = c (fold), b (pitchfork), a or d (period doubling), b c - (tr* - 2)/4 (1:3, 1:4),

    since ``tr M = 2 + 4 b c = 4 a d - 2`` (``det J = 1``). Its Jacobian needs ``dG/dz``
    and the derivatives of a, b, c, d: second-order variational equations in (theta, P,
    omega, v), exact to the Taylor tolerance, so the corrector converges quadratically. The
    curve is traced by `kirchtaylor.periodic.core.follow`, whose step control rejects a
    corrector that lands on a neighbouring curve; turns, cusps and crossings are zeros of
    test functions located on the locus, the crossings then solved on their own extended
    systems (see `Codim2`).

    Examples
    --------
    >>> import kirchtaylor as kt
    >>> br = kt.continuation(kt.Rod.paper(omega_ratio=0.82), 0.72, [0.82, 0.80])
    >>> loc = kt.locus(br.folds[0], "alpha", (0.09, 0.11))
    >>> loc.status, bool(abs(loc.trace - 2).max() < 1e-9)
    ('ok', True)
    """
    if not isinstance(bifurcation, Bifurcation):
        raise BadTypeError(f"bifurcation must be a Bifurcation, but it is {bifurcation!r}")
    kind = str(bifurcation.kind)
    check_choice("bifurcation.kind", kind, LOCUS_KINDS)
    rod = bifurcation.rod
    if rod is None:
        raise ValueError("bifurcation carries no rod; take it from a Branch's bifurcations")
    check_choice("condition", condition, ("auto", *KIND_CONDITIONS[kind]))
    if condition == "auto":
        condition = KIND_CONDITIONS[kind][0]
        if kind == "period-doubling":
            j = np.asarray(bifurcation.half_jacobian, dtype=float)
            condition = "a" if abs(j[0, 0]) <= abs(j[1, 1]) else "d"
    theta, w = float(bifurcation.theta_line), float(bifurcation.omega_ratio)
    parameter = check_parameter("parameter", parameter, rod)
    if parameter == "omega_ratio":
        raise ValueError("parameter must differ from omega_ratio (the locus moves in"
                         " omega_ratio and parameter)")
    vs = check_values(values)
    check_domain(parameter, vs, rod)
    w_lo, w_hi = check_range("omega_range", omega_range)
    if not 0 < w_lo < w_hi:
        raise ValueError(f"omega_range must be (low, high) with 0 < low < high, but it is"
                         f" {omega_range!r}")
    tol_ = check_tol(tol)
    max_step = check_positive("max_step", max_step)
    min_step = check_positive("min_step", min_step)
    max_points = check_count("max_points", max_points, 2, MAX_POINTS)
    if settings is None:
        settings = ContinuationSettings(max_step=max_step, min_step=min(min_step, max_step),
                                        max_points=max_points)
    elif not isinstance(settings, ContinuationSettings):
        raise TypeError(f"settings must be a kirchtaylor.ContinuationSettings, but it is"
                        f" {short_repr(settings, 60)}")
    lo, hi = float(vs.min()), float(vs.max())
    scale = max(hi - lo, 1e-300)
    omega_ref = bifurcation.omega_ref if math.isfinite(bifurcation.omega_ref) else rod.omega0
    k, h0 = bifurcation.order, line_h0(bifurcation.line)
    fp = resolve_fp(float)
    flow = VariationalFlow(rod, fp, tol_, ("omega_ratio", parameter), 2, omega_ref)
    bounds = (w_lo, w_hi, lo / scale, hi / scale)
    prob = LocusProblem(flow, kind, k, h0, scale, condition=condition, bounds=bounds)
    v0 = flow.value_of(parameter)
    start = correct(prob, np.array([theta, w, v0 / scale]), np.array([0.0, 0.0, 1.0]))

    def result(z: np.ndarray, tr: np.ndarray, res: np.ndarray, cod: list[Codim2],
               status: str, msg: str, ends: tuple[str, str],
               rejected: dict[str, int] | None = None) -> Locus:
        prov = Provenance.of(rod, fp, flow.actual_tol, tol_, order=k, line=LINES[h0],
                             kind=kind, parameter=parameter, omega_ref=omega_ref,
                             condition=condition, method="pseudo-arclength, bordered")
        return Locus(kind, parameter, z[:, 1], z[:, 2] * scale, z[:, 0], tr, res,
                     tuple(cod), k, LINES[h0], status, msg, rod, flow.evaluations, prov,
                     condition, ends, dict(rejected or {}))

    if not start.converged or start.evaluation is None:
        empty = np.zeros((0, 3))
        return result(empty, np.zeros(0), np.zeros((0, 2)), [], "failed",
                      f"the {kind} at omega/omega0 = {w:.10g}, theta = {theta:.10g} could"
                      f" not be refined on the bordered system ({start.reason})",
                      ("failed", "failed"))
    t0 = prob.tangent(start.z, start.evaluation)
    halves = [_half_locus(prob, start.z, sign * t0, settings, scale) for sign in (1.0, -1.0)]
    (c1, cod1, s1, m1), (c2, cod2, s2, m2) = halves
    if s1 == "closed":
        pts, cod, status = list(c1.points), cod1, "closed"
        ends = ("closed", "closed")
    else:
        pts = list(c2.points[::-1]) + list(c1.points[1:])
        n2 = len(c2.points)
        cod = [replace(c, index=n2 - 1 - c.index) for c in cod2] + \
            [replace(c, index=c.index + n2 - 1) for c in cod1]
        status = "ok" if s1 in ("left", "root") and s2 in ("left", "root") else (
            s1 if s1 not in ("left", "root") else s2)
        ends = (s2, s1)
    cod = _unique(_merge_roots(sorted(cod, key=lambda c: c.index), scale))
    z = np.array([p.z for p in pts])
    tr = np.array([p.evaluation.data["trace"] for p in pts])
    res = np.array([p.evaluation.residual for p in pts]).reshape(-1, 2)
    rejected = {r: c1.rejected.get(r, 0) + c2.rejected.get(r, 0)
                for r in set(c1.rejected) | set(c2.rejected)}
    return result(z, tr, res, cod, status, f"one end: {m1}; the other: {m2}", ends, rejected)


def _merge_roots(cod: list[Codim2], scale: float) -> list[Codim2]:
    """Special points that coincide with a root on the helix are the root itself: there
    the monodromy is +-I (the helix's rotation by a multiple of pi), every locus turns in
    omega by the symmetry alpha -> -alpha, and two tongue edges or a fold and a pitchfork
    meet. They are dropped and named in the root's message."""
    roots = [c for c in cod if c.kind == "root"]
    if not roots:
        return cod
    out: list[Codim2] = []
    merged: dict[int, list[str]] = {id(r): [] for r in roots}
    for c in cod:
        r = min(roots, key=lambda q: abs(q.omega_ratio - c.omega_ratio))
        if c.kind != "root" and abs(c.value - r.value) <= _AXIS * scale and \
                abs(c.omega_ratio - r.omega_ratio) <= 1e-4 * r.omega_ratio:
            merged[id(r)].append(c.kind)
            continue
        out.append(c)
    return [replace(c, message=f"{c.message} (with {', '.join(sorted(set(merged[id(c)])))}"
                    " there)") if c.kind == "root" and merged.get(id(c)) else c for c in out]


def _unique(cod: list[Codim2]) -> list[Codim2]:
    """Drop a turn that is a cusp (both tangent components vanish there) and repeats."""
    out: list[Codim2] = []
    for c in cod:
        near = [q for q in out if abs(q.omega_ratio - c.omega_ratio) < 1e-7
                and abs(q.value - c.value) < 1e-7 and abs(q.theta - c.theta) < 1e-7]
        if any(q.kind == c.kind for q in near):
            continue
        if c.kind.startswith("turn") and any(q.kind == "cusp" for q in near):
            continue
        if c.kind == "cusp":
            out = [q for q in out if not (q in near and q.kind.startswith("turn"))]
        out.append(c)
    return out


def _half_locus(prob: LocusProblem, z0: np.ndarray, direction: np.ndarray,
                settings: ContinuationSettings, scale: float) -> tuple[Any, list[Codim2], str, str]:
    """One direction of a locus: the core's curve, its special points as Codim2 objects,
    how it ended ("left", "root", "closed" or a failure status) and a message."""
    curve = follow(prob, z0, direction=direction, settings=settings, on_curve=True)
    cod = [c for sp in curve.specials if (c := _codim2(prob, sp, scale)) is not None]
    names = prob.flow.names
    last = curve.points[-1].z if curve.points else z0
    v_lo = prob.bounds[2] if prob.bounds is not None else 0.0
    v_hi = prob.bounds[3] if prob.bounds is not None else 1.0
    if curve.status == "event" and curve.end is not None:
        end = curve.end
        if end.kind == "pole":
            return curve, cod, "pole", f"the locus reached theta = {end.z[0]:.6g}"
        if end.kind == "root" and end.converged and end.evaluation is not None:
            res = float(np.abs(end.evaluation.residual).max())
            cod.append(Codim2("root", float(end.z[1]), float(end.z[2]) * scale,
                              float(end.z[0]), len(curve.points) - 1, res, "refined",
                              "the locus located on the lower end of the parameter"))
            return curve, cod, "root", (f"reached {names[-1]} = {end.z[2] * scale:.6g} at"
                                        f" omega/omega0 = {end.z[1]:.10g}")
        if end.converged:
            return curve, cod, "left", (f"left the range at omega/omega0 = {end.z[1]:.8g},"
                                        f" {names[-1]} = {end.z[2] * scale:.6g}")
        if end.kind != "root":
            return curve, cod, "failed", f"the {end.kind} edge was not located: {end.message}"
    if curve.status == "closed":
        return curve, cod, "closed", "the locus came back to its start (a closed curve)"
    near_axis = last[2] - v_lo < _HELIX_AXIS * (v_hi - v_lo)
    if (curve.status == "failed" or curve.status == "event") and near_axis:
        # NOTE: a tongue rooted on the helix (omega0/n, 2 omega0/n, ...) reaches alpha = 0
        # where the helix's family solves G = 0 for every omega: G's gradient and the
        # bordered system degenerate there. The root is the exact one on the helix, and its
        # residual on the locus's own system is checked.
        root = _helix_root(prob, last, scale)
        if root is not None:
            root = replace(root, index=len(curve.points) - 1)
            cod.append(root)
            return curve, cod, "root", (
                f"reached the axis: the helix root at omega/omega0 = {root.omega_ratio:.12g}"
                f" (residual {root.residual:.2g}; the locus stops {last[2] * scale:.2g}"
                f" above it, at omega/omega0 = {last[1]:.10g})")
    status = curve.status if curve.status != "event" else "failed"
    return curve, cod, status, curve.message.replace("z = ", "(theta, omega/omega0, v) = ")


def _helix_root(prob: LocusProblem, last: np.ndarray, scale: float) -> Codim2 | None:
    """The root on alpha = 0 of a locus that ends on the helix: exact, checked on the
    locus's system (None when the locus is not near the helix or the parameter is not
    alpha)."""
    if prob.flow.names[-1] != "alpha":
        return None
    th0 = prob.flow.rod.theta0
    if abs(last[0] - th0) > 0.05:
        return None
    w = _trace_roots(prob.kind, prob.k, float(last[1]))
    if not math.isfinite(w) or abs(w - last[1]) > 0.02 * w:
        return None
    ev = prob.evaluate(np.array([th0, w, 0.0]))
    res = float(np.abs(ev.residual).max()) if ev is not None else math.nan
    ok = math.isfinite(res) and res < 1e-9
    return Codim2("root", w, 0.0, th0, 0, res, "analytic" if ok else "failed",
                  "2 cos(2 pi k/w) = tr* on the helix" + ("" if ok else
                                                          ": the residual is not small"))


# --------------------------------------------------------------------------- resonances


def resonance_points(branch: Branch, kinds: tuple[str, ...] = ("1:3", "1:4")
                     ) -> tuple[Bifurcation, ...]:
    """Where the trace along ``branch`` (an omega branch) passes -1 (1:3: a period-3 island
    chain is born) or 0 (1:4), refined on the bordered system at the branch's alpha.

    Returns Bifurcation objects of kind "1:3" / "1:4" (usable with `locus`), in the order
    met along the branch.
    """
    if not isinstance(branch, Branch) or isinstance(branch, ParameterBranch):
        raise BadTypeError(f"branch must be a Branch in omega_ratio, but it is {branch!r}")
    out = []
    rod = branch.rod
    if isinstance(kinds, (str, bytes)) or not hasattr(kinds, "__iter__"):
        raise BadTypeError(f"kinds must be a tuple of names among ('1:3', '1:4'), but it is"
                           f" {short_repr(kinds, 60)}")
    for kind in kinds:
        check_choice("kinds", kind, ("1:3", "1:4"))
        tr = branch.trace - LOCUS_TRACE[kind]
        h0 = line_h0(branch.line)
        for i in np.nonzero(np.sign(tr[:-1]) * np.sign(tr[1:]) < 0)[0]:
            s = tr[i] / (tr[i] - tr[i + 1])
            th = branch.theta_line[i] + s * (branch.theta_line[i + 1] - branch.theta_line[i])
            w = branch.omega_ratio[i] + s * (branch.omega_ratio[i + 1] - branch.omega_ratio[i])
            param = "alpha" if isinstance(rod.modulus, CosineModulus) else "force"
            tol = branch.provenance.tol_requested if branch.provenance is not None else None
            flow = VariationalFlow(rod, resolve_fp(float), tol,
                          ("omega_ratio", param), 2, branch.omega_ref)
            prob = LocusProblem(flow, kind, branch.order, h0, 1.0)
            sol = correct(prob, np.array([th, w, flow.value_of(param)]),
                          np.array([0.0, 0.0, 1.0]))
            if not sol.converged or sol.evaluation is None:
                continue
            z, trace = sol.z, float(sol.evaluation.data["trace"])
            flow.set_values((z[1], z[2]))
            y, j, _st = flow((z[0], 0.0), h0, branch.order)
            x = (z[0], 0.0) if h0 == 0 else flow((z[0], 0.0), 1, -1)[0]
            out.append((int(i), Bifurcation(
                cast(Any, kind), float(z[1]), float(x[0]), float(x[1]), float(z[0]),
                float(trace), int(i), branch.order, branch.line, j, True, "refined",
                value=float(z[1]), rod=branch.rod_at(float(z[1])),
                omega_ref=branch.omega_ref)))
    out.sort(key=lambda p: p[0])
    return tuple(b for _, b in out)
