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

from .. import homogeneous
from .._checks import check_count, check_positive
from ..engine.compiled import Spec, checkout, integrator, pack_pars
from ..engine.fp import FloatType, resolve_fp
from ..engine.options import check_tol
from ..engine.runner import outcome_status
from ..model.profiles import CosineModulus, FourierModulus
from ..model.rod import Rod
from ..results import Provenance
from .branches import (
    Bifurcation,
    Branch,
    _Equation,
    _evaluate,
    _follow,
    _solve_theta,
    _start_from,
)
from .fixed_points import LINES, Line, PeriodicOrbit, _Flow, _line_h0, check_order, symmetric_orbit

__all__ = ["LOCUS_KINDS", "PARAMETERS", "Codim2", "Locus", "ParameterBranch", "locus",
           "parameter_continuation", "resonance_points"]

PARAMETERS = ("omega_ratio", "alpha", "force", "p_psi", "p_phi", "amplitude")
"""The rod parameters a branch or a locus can be continued in ("amplitude": the overall
factor of a `FourierModulus` profile, 0 the helix's E = 1, 1 the profile as given)."""
LOCUS_KINDS = ("fold", "period-doubling", "pitchfork", "1:3", "1:4")
"""What a locus follows: the trace condition on the monodromy of the orbit (trace 2, -2,
2, -1 and 0)."""
#: The trace of the monodromy on each kind of locus.
LOCUS_TRACE = {"fold": 2.0, "pitchfork": 2.0, "period-doubling": -2.0, "1:3": -1.0, "1:4": 0.0}

_PAR_INDEX = {"p_psi": 0, "p_phi": 1, "force": 2, "omega_ratio": 3, "alpha": 5}


def _par_index(name: str, rod: Rod) -> int:
    """The runtime parameter a continuation moves (a Fourier profile's amplitude is its last
    value, after the 2 n coefficients)."""
    if name == "amplitude":
        return 4 + len(rod.modulus.values) - 1  # type: ignore[union-attr]
    return _PAR_INDEX[name]
_MAX_STEPS = 200_000
_THETA_MARGIN = 1e-3
_EPS = float(np.finfo(float).eps)
_AXIS = 0.01  # a locus that stops this close (relative to the range) to its lower end: a root


def _check_parameter(name: str, parameter: Any, rod: Rod) -> str:
    if parameter not in PARAMETERS:
        raise ValueError(f"{name} must be one of {PARAMETERS}, but it is {parameter!r}"
                         " instead")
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


def _check_domain(parameter: str, values: np.ndarray, rod: Rod) -> None:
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


def _check_values(values: Any, *, at_least: int = 2) -> np.ndarray:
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

class _VFlow:
    """The half orbit from ``(theta, 0)`` with its derivatives in theta, P_theta and the
    moving parameters ``names`` (order 1 or 2), the parameters set by `set_values`.

    Duck-types the parts of `_Flow` the continuation loop uses (call, ``fp``,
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

    def __init__(self, flow: _VFlow, k: int, h0: int, lo: float, scale: float) -> None:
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


def _rod_with(rod: Rod, parameter: str, value: float, omega_ref: float) -> Rod:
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
        return _rod_with(self.rod, self.parameter, float(value), self.omega_ref)

    def at(self, value: float, **options: Any) -> list[PeriodicOrbit]:  # type: ignore[override]
        """Every orbit of the branch at exactly ``parameter = value``, sorted by theta
        (``options``: ``tol``, as for the continuation)."""
        v = float(value)
        _check_domain(self.parameter, np.array([v]), self.rod)
        tol = check_tol(options.pop("tol", self.provenance.tol_requested
                                    if self.provenance is not None else None))
        if options:
            raise ValueError(f"unknown options {sorted(options)}")
        flow = _Flow(self.rod_at(v), resolve_fp(float), tol)
        h0 = _line_h0(self.line)
        vs, ths = self.values, self.theta_line
        out = []
        for i in range(len(vs) - 1):
            if (vs[i] - v) * (vs[i + 1] - v) > 0 or vs[i] == vs[i + 1]:
                continue
            if vs[i + 1] == v and i + 2 < len(vs):
                continue
            t0 = ths[i] + (ths[i + 1] - ths[i]) * (v - vs[i]) / (vs[i + 1] - vs[i])
            t, ok = _solve_on_line(flow, t0, h0, self.order)
            if ok:
                out.append(symmetric_orbit(flow, t, h0, self.order, method="continuation"))
        return sorted(out, key=lambda q: float(q.theta))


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
    from ..model.rod import READINGS

    if not isinstance(rod, Rod):
        raise ValueError(f"rod must be a Rod, but it is {rod!r} instead")
    if rod.modulus is None:
        raise ValueError("a homogeneous rod has no periodic orbits to continue; give the rod"
                         " a modulus profile")
    parameter = _check_parameter("parameter", parameter, rod)
    if reading not in READINGS:
        raise ValueError(f"reading must be one of {READINGS}, but it is {reading!r} instead")
    k = check_order(order, period, "continuation")
    if isinstance(start, PeriodicOrbit) and start.order != k:
        raise ValueError(f"start is an orbit of order {start.order} but order = {k}; pass"
                         f" order={start.order}")
    vs = _check_values(values)
    _check_domain(parameter, vs, rod)
    if not rod.is_even:
        return _full_continuation(
            rod, start, vs, parameter, k, tol=check_tol(tol), max_step=max_step,
            min_step=check_positive("min_step", min_step),
            max_points=check_count("max_points", max_points, 2),
            parabolic_tol=check_positive("parabolic_tol", parabolic_tol), reading=reading)
    if isinstance(start, PeriodicOrbit) and not start.converged:
        raise ValueError(f"start is not a periodic orbit: its Newton iteration did not"
                         f" converge ({start.message})")
    theta0, ln = _start_from(start, line)
    h0 = _line_h0(ln)
    fp = resolve_fp(fp_type, prec)
    tol_ = check_tol(tol)
    max_points = check_count("max_points", max_points, 2)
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
    rod0 = _rod_with(rod, parameter, float(vs[0]), omega_ref)
    flow = _VFlow(rod0, fp, tol_, (parameter,), 1, omega_ref)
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
            r: Rod | None = _rod_with(rod, parameter, v, eq.omega_ref)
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


# --------------------------------------------------------------------------- loci


@dataclass(frozen=True)
class Codim2:
    """A special point of a locus.

    Attributes
    ----------
    kind : {"turn-omega", "turn-parameter", "cusp", "root"}
        "turn-omega" / "turn-parameter": the locus turns back in omega/omega0 / in the
        parameter (an extremum of the curve in the plane, placed by linear interpolation
        of the tangent between two points); "cusp": both at once (two branches of the
        locus meet in a cusp of the plane curve, e.g. two fold loci meeting); "root": the
        locus reaches the lower end of the parameter range (for alpha from 0, the tongue's
        root on the alpha = 0 axis), solved on the bordered system at that value.
    omega_ratio, value : float
        Where it is: omega/omega0 and the locus's second parameter.
    theta : float
        theta of the orbit on its symmetry line there.
    index : int
        The locus point it follows.
    """

    kind: str
    omega_ratio: float
    value: float
    theta: float
    index: int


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
        Turning points, cusps and roots met along the locus.
    status : str
        "ok" (both ends left the ranges) or the first end's failure: "pole", "failed",
        "max-points", "closed" (the locus is a closed curve).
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
        flow = _VFlow(self.rod, resolve_fp(float), tol, ("omega_ratio", self.parameter), 2,
                      self._omega_ref)
        eq = _Bordered(flow, self.kind, self.order, _line_h0(self.line), 1.0)
        out = []
        for i in np.nonzero((v[:-1] < 0) != (v[1:] < 0))[0]:
            s = v[i] / (v[i] - v[i + 1])
            w = self.omega_ratio[i] + s * (self.omega_ratio[i + 1] - self.omega_ratio[i])
            if omega_ratio is not None and abs(w - omega_ratio) > 1e-3:
                continue
            t = self.theta[i] + s * (self.theta[i + 1] - self.theta[i])
            got = _newton3(eq, np.array([t, w, float(value)]), np.array([0.0, 0.0, 1.0]))
            if got is not None:
                out.append((float(got[0][1]), float(got[0][0]), float(got[2])))
        return sorted(out)

    def rod_at(self, i: int) -> Rod:
        """The rod at point ``i`` of the locus."""
        r = _rod_with(self.rod, "omega_ratio", float(self.omega_ratio[i]),
                      self._omega_ref)
        return _rod_with(r, self.parameter, float(self.values[i]), 1.0)


class _Bordered:
    """``F(z) = (G, condition)`` of ``z = (theta, w, v/scale)`` with its exact Jacobian
    (order-2 variational equations)."""

    def __init__(self, flow: _VFlow, kind: str, k: int, h0: int, scale: float) -> None:
        self.flow, self.kind, self.k, self.h0, self.scale = flow, kind, k, h0, scale
        self.beta = (LOCUS_TRACE[kind] - 2.0) / 4.0  # b c on the locus

    def __call__(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, float] | None:
        f = self.flow
        if not _THETA_MARGIN < z[0] < math.pi - _THETA_MARGIN:
            return None
        f.set_values((z[1], z[2] * self.scale))
        st, status = f.integrate((z[0], 0.0), self.h0, self.k)
        if status != "ok":
            return None
        b, c = f.first(st, 0, 1), f.first(st, 1, 0)
        # derivatives along z: theta0 is variable 0, the parameters 2 and 3 (P0 is 1)
        zs = (0, 2, 3)
        dg = np.array([f.first(st, 1, j) for j in zs])
        db = np.array([f.second(st, 0, 1, j) for j in zs])
        dc = np.array([f.second(st, 1, 0, j) for j in zs])
        dg[2] *= self.scale
        db[2] *= self.scale
        dc[2] *= self.scale
        if self.kind == "fold":
            cond, dcond = c, dc
        elif self.kind == "pitchfork":
            cond, dcond = b, db
        else:
            cond, dcond = b * c - self.beta, c * db + b * dc
        return (np.array([float(st[1]), cond]), np.vstack([dg, dcond]), 2.0 + 4.0 * b * c)


def _tangent(jac: np.ndarray) -> np.ndarray:
    t = np.cross(jac[0], jac[1])
    return t / np.linalg.norm(t)


def _newton3(eq: Any, z_pred: np.ndarray, normal: np.ndarray, *, max_iter: int = 10
             ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray] | None:
    """Newton's method on ``F(z) = 0, normal . (z - z_pred) = 0``."""
    z = z_pred.copy()
    for _ in range(max_iter):
        out = eq(z)
        if out is None:
            return None
        fz, jac, tr = out
        a = np.vstack([jac, normal])
        rhs = -np.array([fz[0], fz[1], float(normal @ (z - z_pred))])
        try:
            dz = np.linalg.solve(a, rhs)
        except np.linalg.LinAlgError:
            return None
        z = z + dz
        if np.abs(dz).max() <= 1e-12 * max(1.0, float(np.abs(z).max())):
            out = eq(z)
            if out is None:
                return None
            return z, out[1], out[2], out[0]
    return None


def locus(bifurcation: Bifurcation, parameter: str = "alpha", values: Any = (0.0, 0.66), *,
          omega_range: tuple[float, float] = (0.05, 10.0), tol: float | None = None,
          max_step: float = 0.02, min_step: float = 1e-6, max_points: int = 2000
          ) -> Locus:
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

    Returns
    -------
    Locus
        A locus that cannot be continued (step below ``min_step``, a pole) ends with that
        status and message; the points computed are kept.

    Raises
    ------
    ValueError
        For an unknown parameter or kind, values outside the parameter's domain, or a
        bifurcation without a rod.

    Notes
    -----
    With ``z = (theta, w, v)`` (w = omega/omega0, v the parameter over its range) and the
    half-orbit Jacobian ``J = [[a, b], [c, d]]`` the bordered system is::

        G(z) = P_theta(s1 + k T/2) = 0,   C(z) = 0,
        C = c (fold), b (pitchfork), b c - (tr* - 2)/4 (tr* = -2, -1, 0),

    since ``tr M = 2 + 4 b c``. Its Jacobian needs ``dG/dz`` and the derivatives of b and
    c: second-order variational equations in (theta, P, omega, v), exact to the Taylor
    tolerance, so the corrector converges quadratically. A step from ``z`` with unit
    tangent ``t`` (the cross product of the rows of ``DF``) predicts ``z + h t`` and
    corrects on ``F = 0, t . (Z - z - h t) = 0``. A sign change of the tangent's w or v
    component between two points is a turn; of both together, a cusp of the plane curve.

    Examples
    --------
    >>> import kirchtaylor as kt
    >>> br = kt.continuation(kt.Rod.paper(omega_ratio=0.82), 0.72, [0.82, 0.80])
    >>> loc = kt.locus(br.folds[0], "alpha", (0.09, 0.11))
    >>> loc.status, bool(abs(loc.trace - 2).max() < 1e-9)
    ('ok', True)
    """
    if not isinstance(bifurcation, Bifurcation):
        raise ValueError(f"bifurcation must be a Bifurcation, but it is {bifurcation!r}")
    kind = str(bifurcation.kind)
    if kind not in LOCUS_KINDS:
        raise ValueError(f"bifurcation.kind must be one of {LOCUS_KINDS}, but it is {kind!r}")
    rod = bifurcation.rod
    if rod is None:
        raise ValueError("bifurcation carries no rod; take it from a Branch's bifurcations")
    theta, w = float(bifurcation.theta_line), float(bifurcation.omega_ratio)
    parameter = _check_parameter("parameter", parameter, rod)
    if parameter == "omega_ratio":
        raise ValueError("parameter must differ from omega_ratio (the locus moves in"
                         " omega_ratio and parameter)")
    vs = _check_values(values)
    _check_domain(parameter, vs, rod)
    w_lo, w_hi = (float(x) for x in omega_range)
    if not 0 < w_lo < w_hi:
        raise ValueError(f"omega_range must be (low, high) with 0 < low < high, but it is"
                         f" {omega_range!r}")
    tol_ = check_tol(tol)
    max_step = check_positive("max_step", max_step)
    min_step = check_positive("min_step", min_step)
    max_points = check_count("max_points", max_points, 2)
    lo, hi = float(vs.min()), float(vs.max())
    scale = max(hi - lo, 1e-300)
    omega_ref = bifurcation.omega_ref if math.isfinite(bifurcation.omega_ref) else rod.omega0
    k, h0 = bifurcation.order, _line_h0(bifurcation.line)
    fp = resolve_fp(float)
    flow = _VFlow(rod, fp, tol_, ("omega_ratio", parameter), 2, omega_ref)
    eq = _Bordered(flow, kind, k, h0, scale)
    v0 = flow.value_of(parameter)
    z0 = np.array([theta, w, v0 / scale])
    first = _newton3(eq, z0, np.array([0.0, 0.0, 1.0]))

    def result(pts: list[Any], cod: list[Codim2], status: str, msg: str) -> Locus:
        z = np.array([p[0] for p in pts]).reshape(-1, 3)
        prov = Provenance.of(rod, fp, flow.actual_tol, tol_, order=k, line=LINES[h0], kind=kind,
                             parameter=parameter, omega_ref=omega_ref,
                             method="pseudo-arclength, bordered")
        return Locus(kind, parameter, z[:, 1], z[:, 2] * scale, z[:, 0],
                     np.array([p[2] for p in pts]),
                     np.array([p[3] for p in pts]).reshape(-1, 2), tuple(cod), k,
                     LINES[h0], status, msg, rod, flow.evaluations, prov)

    if first is None:
        return result([], [], "failed", f"the {kind} at omega/omega0 = {w:.10g}, theta ="
                      f" {theta:.10g} could not be refined on the bordered system")
    halves = []
    t0 = _tangent(first[1])
    bounds = (w_lo, w_hi, lo / scale, hi / scale)
    for sign in (1.0, -1.0):
        halves.append(_follow_locus(eq, first, sign * t0, bounds, max_step=max_step,
                                    min_step=min_step, max_points=max_points))
    (p1, c1, s1, m1), (p2, c2, s2, m2) = halves
    pts = p2[::-1] + p1[1:]
    n2 = len(p2)
    cod = [replace(c, index=n2 - 1 - c.index) for c in c2] + \
        [replace(c, index=c.index + n2 - 1) for c in c1]
    cod = [replace(c, value=c.value * scale) for c in cod]
    cod.sort(key=lambda c: c.index)
    status = s1 if s1 != "ok" else s2
    if s1 == "closed":
        pts, cod, status = p1, [replace(c, value=c.value * scale) for c in c1], "closed"
    return result(pts, cod, status, f"one end: {m1}; the other: {m2}")


def _follow_locus(eq: Any, first: tuple[Any, ...], t: np.ndarray,
                  bounds: tuple[float, float, float, float], *, max_step: float,
                  min_step: float, max_points: int
                  ) -> tuple[list[Any], list[Codim2], str, str]:
    w_lo, w_hi, v_lo, v_hi = bounds
    pts = [first]
    cod: list[Codim2] = []
    h = max_step
    status, message = "max-points", f"the budget of max_points = {max_points} was spent"
    while len(pts) < max_points:
        z = pts[-1][0]
        new = _newton3(eq, z + h * t, t)
        good = False
        if new is not None:
            t_new = _tangent(new[1])
            if t_new @ t < 0:
                t_new = -t_new
            good = bool(t_new @ t > 0.9 and np.linalg.norm(new[0] - z - h * t) < 0.3 * h)
        if not good:
            h /= 2
            if h < min_step:
                status = "failed"
                message = (f"the corrector failed at omega/omega0 = {z[1]:.10g}, theta ="
                           f" {z[0]:.10g} with the step down to {h:.3g} < min_step")
                if z[2] - v_lo < _AXIS * (v_hi - v_lo):
                    # NOTE: seen on the tongues of order n >= 2 (omega0/n, 2 omega0/n): the
                    # orbit approaches the helix, where G vanishes for every omega at
                    # alpha = 0, so the bordered system degenerates just above the axis;
                    # the end is within 1e-6 of the root in omega (measured on the chart)
                    status = "ok"
                    message = (f"reached the axis: the corrector stops at {eq.flow.names[-1]}"
                               f" = {z[2] * eq.scale:.3g}, omega/omega0 = {z[1]:.10g}, where"
                               " the bordered system degenerates")
                    cod.append(Codim2("root", float(z[1]), float(z[2]), float(z[0]),
                                      len(pts) - 1))
                break
            continue
        if new is None:  # pragma: no cover - good implies a point
            break
        zn = new[0]
        inside = v_lo <= zn[2] <= v_hi and w_lo <= zn[1] <= w_hi
        turn_w = (t[1] > 0) != (t_new[1] > 0)
        turn_v = (t[2] > 0) != (t_new[2] > 0)
        # NOTE: no turn is reported on the step that leaves the range: at alpha = 0 every
        # locus turns in omega by symmetry (alpha -> -alpha is the forcing shifted by half
        # a period, so omega is even in alpha along the locus)
        if (turn_w or turn_v) and inside:
            # the turning point by linear interpolation of the tangent component: to
            # O(h^2), enough to place it on the chart
            j = 1 if turn_w else 2
            s = t[j] / (t[j] - t_new[j])
            zz = z + s * (zn - z)
            kind = "cusp" if turn_w and turn_v else ("turn-omega" if turn_w else
                                                     "turn-parameter")
            cod.append(Codim2(kind, float(zz[1]), float(zz[2]), float(zz[0]), len(pts) - 1))
        pts.append(new)
        t = t_new
        h = min(1.3 * h, max_step)
        if not inside:
            # the last point is put on the edge it crossed: the bordered system with that
            # coordinate fixed at the edge, from the chord's crossing
            j, edge = ((2, v_lo) if zn[2] < v_lo else (2, v_hi) if zn[2] > v_hi else
                       (1, w_lo) if zn[1] < w_lo else (1, w_hi))
            s = (edge - z[j]) / (zn[j] - z[j])
            z_edge = z + s * (zn - z)
            z_edge[j] = edge
            on = _newton3(eq, z_edge, np.eye(3)[j])
            if on is not None:
                pts[-1] = on
                zn = on[0]
            else:
                # NOTE: a tongue rooted on the helix (omega0/n, 2 omega0/n, ...) meets alpha
                # = 0 where the helix and the family born from it cross: G's gradient
                # vanishes and the bordered system is singular. The point beyond the edge is
                # dropped and the root placed on the chord.
                pts.pop()
                zn = z_edge
            status = "ok"
            message = (f"left the range at omega/omega0 = {zn[1]:.8g},"
                       f" {eq.flow.names[-1]} = {zn[2] * eq.scale:.6g}")
            if j == 2 and edge == v_lo:
                cod.append(Codim2("root", float(zn[1]), float(zn[2]), float(zn[0]),
                                  len(pts) - 1))
            break
        if not 2 * _THETA_MARGIN < zn[0] < math.pi - 2 * _THETA_MARGIN:
            status, message = "pole", f"the locus reached theta = {zn[0]:.6g}"
            break
        if len(pts) > 10 and np.linalg.norm(zn - first[0]) < 0.5 * h:
            status, message = "closed", "the locus came back to its start (a closed curve)"
            break
    return pts, cod, status, message


# --------------------------------------------------------------------------- resonances


def resonance_points(branch: Branch, kinds: tuple[str, ...] = ("1:3", "1:4")
                     ) -> tuple[Bifurcation, ...]:
    """Where the trace along ``branch`` (an omega branch) passes -1 (1:3: a period-3 island
    chain is born) or 0 (1:4), refined on the bordered system at the branch's alpha.

    Returns Bifurcation objects of kind "1:3" / "1:4" (usable with `locus`), in the order
    met along the branch.
    """
    if not isinstance(branch, Branch) or isinstance(branch, ParameterBranch):
        raise ValueError(f"branch must be a Branch in omega_ratio, but it is {branch!r}")
    out = []
    rod = branch.rod
    for kind in kinds:
        if kind not in ("1:3", "1:4"):
            raise ValueError(f"kinds must be among ('1:3', '1:4'), but it holds {kind!r}")
        tr = branch.trace - LOCUS_TRACE[kind]
        h0 = _line_h0(branch.line)
        for i in np.nonzero(np.sign(tr[:-1]) * np.sign(tr[1:]) < 0)[0]:
            s = tr[i] / (tr[i] - tr[i + 1])
            th = branch.theta_line[i] + s * (branch.theta_line[i + 1] - branch.theta_line[i])
            w = branch.omega_ratio[i] + s * (branch.omega_ratio[i + 1] - branch.omega_ratio[i])
            param = "alpha" if isinstance(rod.modulus, CosineModulus) else "force"
            tol = branch.provenance.tol_requested if branch.provenance is not None else None
            flow = _VFlow(rod, resolve_fp(float), tol,
                          ("omega_ratio", param), 2, branch.omega_ref)
            eq = _Bordered(flow, kind, branch.order, h0, 1.0)
            got = _newton3(eq, np.array([th, w, flow.value_of(param)]),
                           np.array([0.0, 0.0, 1.0]))
            if got is None:
                continue
            z, jac, trace, _ = got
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


# --------------------------------------------------------------------------- not even


class _Full:
    """``F(z) = P^k(x) - x`` of ``z = (theta, P, u)`` (``u`` the parameter in units of the
    range) with its exact Jacobian ``[M - I, dP^k/du]``: the fixed-point equation of a
    profile without the reversing symmetry."""

    def __init__(self, flow: _VFlow, k: int, lo: float, scale: float) -> None:
        self.flow, self.k, self.lo, self.scale = flow, k, lo, scale

    def value(self, u: float) -> float:
        return self.lo + (u - 1.0) * self.scale

    def __call__(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, float] | None:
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
        return st[:2] - z[:2], jac, float(m[0, 0] + m[1, 1])


def _full_continuation(rod: Rod, start: Any, vs: np.ndarray, parameter: str, k: int, *,
                       tol: float | None, max_step: float | None, min_step: float,
                       max_points: int, parabolic_tol: float, reading: str
                       ) -> ParameterBranch:
    """Pseudo-arclength continuation of ``P^k(x) = x`` in ``(theta, P_theta, u)`` for a
    profile that is not even (see `kirchtaylor.continuation`)."""
    from .branches import _illinois
    from .fixed_points import classify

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
    rod0 = _rod_with(rod, parameter, float(vs[0]), omega_ref)
    flow = _VFlow(rod0, fp, tol, (parameter,), 1, omega_ref)
    eq = _Full(flow, k, lo, scale)
    u0 = 1.0 + (float(vs[0]) - lo) / scale
    first = _newton3(eq, np.array([*x0, u0]), np.array([0.0, 0.0, 1.0]), max_iter=30)
    if first is None:
        raise ValueError(f"start is not a periodic orbit: Newton's method on P^{k}(x) = x"
                         f" from {x0} at {parameter} = {vs[0]:.10g} failed")
    t = _tangent(first[1])
    if t[2] * (vs[-1] - vs[0]) < 0:
        t = -t
    pts, _, status, message = _follow_locus(
        eq, first, t, (-math.inf, math.inf, 1.0, 2.0), max_step=step,
        min_step=min_step, max_points=max_points)
    z = np.array([p[0] for p in pts])
    tr = np.array([p[2] for p in pts])
    vals = np.array([eq.value(u) for u in z[:, 2]])
    bifs = []
    for i in range(len(pts) - 1):
        for kind, target in (("fold", 2.0), ("period-doubling", -2.0)):
            fa, fb = tr[i] - target, tr[i + 1] - target
            if (fa > 0) == (fb > 0):
                continue
            d = z[i + 1] - z[i]

            def f(tau: float, i: int = i, d: np.ndarray = d, target: float = target
                  ) -> tuple[float, Any]:
                got = _newton3(eq, z[i] + tau * d, d)
                return (got[2] - target, got) if got is not None else (math.nan, None)

            _, got, ok = _illinois(f, fa, fb, xtol=1e-9)
            if got is None:
                continue
            zz = got[0]
            v = eq.value(zz[2])
            m = got[1][:, :2] + np.eye(2)
            bifs.append(Bifurcation(
                cast(Any, kind), _omega_ratio_of(rod0, parameter, v, omega_ref),
                float(zz[0]), float(zz[1]), float(zz[0]), float(got[2]), i, k, "0", m, ok,
                "refined" if ok else "the refinement did not meet its tolerance", v,
                parameter, _rod_with(rod0, parameter, v, omega_ref), omega_ref))
    msg = message.replace("omega/omega0", "P_theta").replace(f"{parameter} = ", f"{parameter}"
                                                               " (scaled) = ")
    if status == "ok":
        msg = f"the branch left the range [{lo:.6g}, {hi:.6g}] at {parameter} = {vals[-1]:.10g}"
    prov = Provenance.of(rod0, fp, flow.actual_tol, tol, order=k, parameter=parameter,
                         reading=reading, equation="full 2-D", method="pseudo-arclength")
    ratios = np.array([_omega_ratio_of(rod0, parameter, v, omega_ref) for v in vals])
    stab = np.array([classify(x, parabolic_tol=parabolic_tol) for x in tr], dtype=object)
    res = np.array([float(np.hypot(*p[3])) for p in pts])
    return ParameterBranch(ratios, z[:, 0], z[:, 1], z[:, 0], tr, stab, res, tuple(bifs), k,
                           "0", status, msg, rod0, reading, omega_ref, flow.evaluations, prov,
                           param_name=parameter, param_values=vals)
