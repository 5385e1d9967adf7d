"""Periodic orbits of the strobe map: Newton's method with the exact monodromy matrix, Floquet
stability, and the search for every symmetric periodic orbit of an even profile.

A period-k orbit of the strobe map P (the state at ``s = 0, T, 2T, ...``, ``T = 2 pi /
omega``) is a zero of ``F(x) = P^k(x) - x``. Its derivative ``M - I``, with the monodromy
``M = dP^k/dx``, comes from heyoka's first-order variational equations, so Newton's method
converges quadratically. For an even profile ``E(-s) = E(s)`` the map is reversible and the
symmetric orbits are found by a 1-D search along the lines ``P_theta = 0``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Literal, cast

import numpy as np

from .._checks import (
    MAX_ORBIT_ORDER,
    MAX_PERIODS,
    BadTypeError,
    check_choice,
    check_count,
    check_finite,
    check_initial,
    check_positive,
    check_theta_inside,
    deprecated,
    short_repr,
)
from ..engine.compiled import checkout, integrator, pack_pars, spec_for
from ..engine.fp import FloatType
from ..engine.options import Options
from ..engine.runner import outcome_status, step_callback
from ..maps.strobe import check_rod
from ..model.equations import N_FIXED_PARS
from ..model.rod import Rod
from ..results import Provenance, ResultRepr
from .core import illinois

if TYPE_CHECKING:
    from ..maps.orbit import Orbit

__all__ = [
    "LINES",
    "STABILITIES",
    "HelixBorn",
    "PeriodicOrbit",
    "classify",
    "find_fixed_points",
    "fixed_point",
    "helix_born",
    "with_amplitude",
]

Stability = Literal["elliptic", "hyperbolic", "flip", "parabolic", "unknown"]
#: Floquet classes by the trace of the monodromy matrix ("unknown": no monodromy could be
#: computed, the orbit's status says why).
STABILITIES = ("elliptic", "hyperbolic", "flip", "parabolic", "unknown")
#: The two symmetry lines of an even profile: ``P_theta = 0`` at ``s = 0`` (mod T) and at
#: ``s = T/2`` (mod T).
Line = Literal["0", "T/2"]
LINES: tuple[Line, Line] = ("0", "T/2")

_DEFAULT_THETA_RANGE = (0.05, math.pi - 0.05)
_MAX_STEPS = 200_000  # Taylor steps per period before an evaluation is declared failed


def classify(trace: float, *, parabolic_tol: float = 1e-9) -> Stability:
    """Floquet class of a periodic orbit of an area-preserving map from the trace of its
    monodromy matrix.

    ``"parabolic"`` when ``| |trace| - 2 | <= parabolic_tol``, otherwise ``"elliptic"``
    (``|trace| < 2``: multipliers on the unit circle, the centre of an island),
    ``"hyperbolic"`` (``trace > 2``: real positive multipliers) or ``"flip"`` (``trace <
    -2``: real negative multipliers, inverse hyperbolic).

    Notes
    -----
    ``parabolic_tol`` is absolute, and the default 1e-9 is only right where ``|trace| - 2``
    is of order one. Near a resonance, or for a small amplitude alpha, it is not: at
    ``alpha = 1e-8`` the elliptic centre near theta0 has ``trace - 2 = -9e-11`` and is
    called "parabolic". The trace itself is good to about ``det_error`` (the rounding of
    the monodromy matrix), so read `PeriodicOrbit.margin` (``|trace| - 2``) beside it, and
    pass a ``parabolic_tol`` a few times ``det_error`` (or 0) when the margin is small.

    Examples
    --------
    >>> classify(0.5), classify(2.5), classify(-2.5), classify(2.0)
    ('elliptic', 'hyperbolic', 'flip', 'parabolic')
    >>> classify(2 - 9e-11), classify(2 - 9e-11, parabolic_tol=1e-14)
    ('parabolic', 'elliptic')
    """
    t = check_finite("trace", trace)
    tol = check_finite("parabolic_tol", parabolic_tol)
    if tol < 0:
        raise ValueError(f"parabolic_tol must be >= 0, but it is {parabolic_tol!r}")
    if abs(abs(t) - 2.0) <= tol:
        return "parabolic"
    if abs(t) < 2.0:
        return "elliptic"
    return "hyperbolic" if t > 0 else "flip"


@dataclass(frozen=True, repr=False)
class PeriodicOrbit(ResultRepr):
    """A period-k orbit of the strobe map and its linear stability.

    Attributes
    ----------
    theta, p_theta : scalar of the integration's type
        The strobe point ``x = (theta, P_theta)`` at ``s = 0`` (a Python float for double).
    order : int
        k: ``P^k(x) = x`` (in periods ``T`` of the profile). ``.period`` is its deprecated
        name.
    points : ndarray, shape (k, 2)
        The orbit's strobe points ``x, P(x), ..., P^{k-1}(x)``, in the integration's type.
    monodromy : ndarray, shape (2, 2)
        ``M = dP^k/dx`` at ``x`` from the variational equations, in the integration's type.
    trace : float
        ``tr M``.
    multipliers : ndarray of complex, shape (2,)
        Eigenvalues of ``M`` (Floquet multipliers; their product is ``det M = 1``).
    residue : float
        Greene's residue ``(2 - tr M)/4``: in ``(0, 1)`` for elliptic orbits, negative for
        hyperbolic, above 1 for flip orbits.
    stability : {"elliptic", "hyperbolic", "flip", "parabolic"}
        See `classify`. Like ``trace`` and ``multipliers``, it describes a periodic orbit
        only when ``converged`` is True.
    det_error : float
        ``|det M - 1|``, computed in the integration's type (area preservation check).
    residual : float
        ``|P^k(x) - x|`` (Euclidean norm) at the returned point.
    residual_history : ndarray, shape (iterations + 1,)
        The residual at the guess and after each Newton iteration.
    iterations : int
        Newton iterations taken.
    converged : bool
        Whether the residual reached the tolerance (or the rounding floor of the map); the
        same as ``ok``.
    message : str
        How Newton's method ended.
    status : str
        One of `kirchtaylor.NEWTON_STATUSES`: "converged", "max-iterations", "line-search",
        "singular", "flow-failed". When the map could not be evaluated at the returned
        point, ``monodromy``, ``trace``, ``multipliers`` and ``residue`` are NaN and
        ``stability`` is "unknown": no number is made up.
    symmetry : {"0", "T/2"} or None
        For a symmetric orbit of an even profile, the symmetry line the search found it on
        (``P_theta = 0`` at ``s = 0`` or at ``s = T/2``); None when not known.
    theta_line : float or None
        Where the orbit crosses that line (theta at ``s = 0`` or ``s = T/2``).
    distance : float
        How far the returned point lies from the guess Newton's method started from
        (Euclidean, in the (theta, P_theta) plane); `fixed_point` says it in ``message``
        and warns when it exceeds the trust radius (see there).
    rod : Rod
        The rod the orbit belongs to.
    provenance : dict
        Rod, profile, tolerance, precision and versions of the computation.
    """

    theta: Any
    p_theta: Any
    order: int
    points: np.ndarray
    monodromy: np.ndarray
    trace: float
    multipliers: np.ndarray
    residue: float
    stability: Stability
    det_error: float
    residual: float
    residual_history: np.ndarray
    iterations: int
    converged: bool
    message: str
    rod: Rod = field(repr=False)
    symmetry: Line | None = None
    theta_line: float | None = None
    provenance: Provenance | None = field(default=None, repr=False)
    status: str = "converged"
    distance: float = math.nan

    @property
    def ok(self) -> bool:
        """Newton's method converged."""
        return self.converged

    @property
    def margin(self) -> float:
        """``|trace| - 2``: negative inside the elliptic range, positive outside; compare
        it with ``det_error`` (how well the trace is known) and with the ``parabolic_tol``
        the stability was classified with (see `classify`). NaN when the map failed."""
        return abs(float(self.trace)) - 2.0

    @property
    def period(self) -> int:
        """Deprecated name of `order`."""
        deprecated("PeriodicOrbit.period is now .order (the strobe period T is"
                   " rod.period)", stacklevel=2)
        return self.order

    @property
    def x(self) -> np.ndarray:
        """``(theta, P_theta)`` as a float array, shape (2,)."""
        return np.array([float(self.theta), float(self.p_theta)])

    def shape(self, n_periods: float | None = None, n_samples: int = 1001,
              **options: Any) -> Orbit:
        """The rod of this orbit: `kirchtaylor.orbit` from the strobe point over ``n_periods``
        profile periods (default: one period of the orbit, ``k T``).

        ``options`` go to `kirchtaylor.orbit` (``tol``, ``fp_type``, ``max_steps``, ...);
        by default the orbit is integrated in the type and tolerance this orbit was found in.
        """
        from ..maps.orbit import orbit

        n = float(self.order if n_periods is None else check_positive("n_periods", n_periods))
        if n > MAX_PERIODS:
            raise ValueError(f"n_periods must be <= {MAX_PERIODS:.3g}, but it is {n_periods!r}")
        period = self.rod.period
        if period is None:  # pragma: no cover - periodic orbits need a profile
            raise ValueError("the orbit's rod has no period")
        if "fp_type" not in options and self.provenance is not None:
            options["fp_type"], prec = self.provenance.float_type()
            if prec is not None:
                options.setdefault("prec", prec)
        if self.provenance is not None:
            options.setdefault("tol", self.provenance.tol_requested)
        return orbit(self.rod, (self.theta, self.p_theta), n * period, n_samples, **options)


# --------------------------------------------------------------------------- the flow


class Flow:
    """The flow of (theta, P_theta) with its Jacobian between multiples of half a period.

    One thread-local variational integrator; the profile's frequency can be changed
    (`set_omega`) without rebuilding anything, which is what continuation needs.
    """

    def __init__(self, rod: Rod, fp: FloatType, tol: float | None) -> None:
        check_rod(rod)
        if rod.modulus is None:
            raise ValueError("a homogeneous rod has no period, so its strobe map and periodic"
                             " orbits are undefined; give the rod a modulus profile")
        self.rod, self.fp, self.tol = rod, fp, tol
        self.spec = spec_for(rod, "var", fp, tol)
        self.pole = rod.params.pole
        self.evaluations = 0
        self._pars_at = pack_pars(rod, rod.modulus.omega, len(integrator(self.spec).pars))
        self.set_omega(rod.modulus.omega)

    @property
    def actual_tol(self) -> float:
        return float(integrator(self.spec).tol)

    def set_omega(self, omega: float) -> None:
        if self.rod.modulus is None:  # pragma: no cover - refused in __init__
            raise ValueError("a homogeneous rod has no frequency")
        if getattr(self, "omega", None) == omega:
            return
        self.omega = float(omega)
        # NOTE: the strobe frequency (par[3]) and the profile's own (its first value) are
        # the omega that changes; a continuation sets it ~10^4 times, so the rest of the
        # parameters are packed once (not through a new Rod each time)
        pars = list(self._pars_at)
        pars[3] = self.omega
        if len(pars) > N_FIXED_PARS:
            pars[N_FIXED_PARS] = self.omega
        self.pars = self.fp.array(pars)
        # NOTE: T/2 in the integration's type from omega exactly as given, so that real128
        # work is not limited by a double-rounded period.
        self.half = self.fp.period(self.omega) / 2

    def __call__(self, x: Any, h0: int, nh: int) -> tuple[np.ndarray, np.ndarray, str]:
        """State and Jacobian ``d x(s1)/d x(s0)`` from ``s0 = h0 T/2`` to ``s1 = (h0 + nh)
        T/2`` (``nh`` may be negative), and "ok" or the failure."""
        fp = self.fp
        with checkout(self.spec, h0 * self.half, fp.array([x[0], x[1], 1, 0, 0, 1]),
                      self.pars) as ta:
            res = ta.propagate_until((h0 + nh) * self.half,
                                     max_steps=_MAX_STEPS * max(1, abs(nh)),
                                     **step_callback())
            st = np.array(ta.state)
        self.evaluations += 1
        status = outcome_status(res[0])
        if status == "ok":
            f = st.astype(float)
            if not np.isfinite(f).all():
                status = "non-finite"
            elif self.pole == 0 and not 0 < f[0] < math.pi:
                status = "pole"
        return st[:2], st[2:6].reshape(2, 2), status

    def map_k(self, x: Any, k: int) -> tuple[np.ndarray, np.ndarray, str]:
        """Strobe points ``x, P(x), ..., P^k(x)`` (shape (k + 1, 2)) and ``dP^k/dx``."""
        pts = np.empty((k + 1, 2), dtype=self.fp.array([0.0]).dtype)
        pts[0] = self.fp.array(x)
        m = _eye(self.fp)
        for j in range(k):
            # E has period T, so each period is integrated over [0, T]: the same map, and s
            # stays small
            y, jac, status = self(pts[j], 0, 2)
            if status != "ok":
                return pts[: j + 1], m, status
            pts[j + 1] = y
            m = _mat2(jac, m)
        return pts, m, "ok"


def _eye(fp: FloatType) -> np.ndarray:
    return fp.array([1, 0, 0, 1]).reshape(2, 2)


def _mat2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for 2x2 arrays of any numpy dtype heyoka registers (no BLAS for real128)."""
    out = np.empty_like(a)
    for i in range(2):
        for j in range(2):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j]
    return out


def _norm(v: np.ndarray) -> float:
    return math.hypot(float(v[0]), float(v[1]))


# --------------------------------------------------------------------------- Newton


@dataclass
class _NewtonResult:
    x: np.ndarray
    points: np.ndarray
    monodromy: np.ndarray
    history: list[float]
    iterations: int
    converged: bool
    message: str
    status: str = "converged"


def _newton(flow: Flow, x0: np.ndarray, k: int, *, max_iter: int, ftol: float | None,
            trust_radius: float) -> _NewtonResult:
    """Damped Newton's method on ``F(x) = P^k(x) - x`` with Jacobian ``M - I``.

    # NOTE: the Newton step is capped at ``trust_radius`` and then halved until
    # |F| decreases (Armijo on |F|), so a guess well inside an island, where the full step
    # can overshoot because of the twist, still converges; near the solution the full step
    # is always accepted and convergence is quadratic.
    """
    fp = flow.fp
    eps = fp.eps
    x = fp.array(x0)
    pts, m, status = flow.map_k(x, k)
    if status != "ok":
        return _NewtonResult(x, pts, _nan2(fp), [math.inf], 0, False,
                             f"the map could not be evaluated at the guess ({status})",
                             "flow-failed")

    def scale(v: np.ndarray) -> float:
        return max(1.0, abs(float(v[0])), abs(float(v[1])))

    def default_ftol(v: np.ndarray, jac: np.ndarray) -> float:
        # NOTE: a few ulps of x, times the amplification of the map: an error of one ulp in
        # x shows in P^k(x) multiplied by |M|, so a strongly unstable orbit cannot have a
        # residual below eps |M| |x|
        return 8 * eps * scale(v) * max(1.0, float(np.abs(jac.astype(float)).sum(1).max()))

    f = pts[k] - x
    r = _norm(f)
    hist = [r]
    for it in range(1, max_iter + 1):
        tol_f = ftol if ftol is not None else default_ftol(x, m)
        if r <= tol_f:
            return _NewtonResult(x, pts, m, hist, it - 1, True,
                                 f"converged: |P^k(x) - x| = {r:.3g} <= {tol_f:.3g}")
        a00, a01, a10, a11 = m[0, 0] - 1, m[0, 1], m[1, 0], m[1, 1] - 1
        det = a00 * a11 - a01 * a10
        if not (math.isfinite(float(det)) and float(det) != 0.0):
            return _NewtonResult(x, pts, m, hist, it - 1, False,
                                 "M - I is singular (a parabolic orbit, trace = 2):"
                                 " Newton's method cannot proceed", "singular")
        dx = fp.array([-(a11 * f[0] - a01 * f[1]) / det, -(-a10 * f[0] + a00 * f[1]) / det])
        n_dx = _norm(dx)
        if n_dx <= 4 * eps * scale(x):
            return _NewtonResult(x, pts, m, hist, it - 1, True,
                                 f"converged: the Newton correction {n_dx:.3g} is at rounding"
                                 f" level (|P^k(x) - x| = {r:.3g})")
        if n_dx > trust_radius:
            dx = dx * fp.scalar(trust_radius / n_dx)
        lam = 1.0
        accepted = False
        # in the quadratic basin a full step that does not decrease |F| means the rounding
        # floor of the map is reached: halving it would only waste integrations
        lam_min = 1.0 if n_dx <= math.sqrt(eps) * scale(x) else 2.0**-30
        while lam >= lam_min:
            xt = x + dx * fp.scalar(lam)
            if flow.pole == 0 and not 0 < float(xt[0]) < math.pi:
                lam /= 2
                continue
            pts_t, m_t, st_t = flow.map_k(xt, k)
            if st_t == "ok":
                ft = pts_t[k] - xt
                rt = _norm(ft)
                if rt <= (1 - 1e-4 * lam) * r:
                    accepted = True
                    break
            lam /= 2
        if not accepted:
            if n_dx <= math.sqrt(eps) * scale(x):
                return _NewtonResult(x, pts, m, hist, it - 1, True,
                                     f"converged to the rounding floor of the map: |P^k(x) -"
                                     f" x| = {r:.3g} cannot be reduced further")
            return _NewtonResult(x, pts, m, hist, it - 1, False,
                                 f"the line search failed at |P^k(x) - x| = {r:.3g}: no"
                                 " fixed point near the guess, or the guess is outside the"
                                 " basin of Newton's method", "line-search")
        x, pts, m, f, r = xt, pts_t, m_t, ft, rt
        hist.append(r)
    tol_f = ftol if ftol is not None else default_ftol(x, m)
    ok = r <= tol_f
    return _NewtonResult(x, pts, m, hist, max_iter, ok,
                         f"converged: |P^k(x) - x| = {r:.3g} <= {tol_f:.3g}" if ok else
                         f"max_iter = {max_iter} iterations reached with |P^k(x) - x| ="
                         f" {r:.3g}", "converged" if ok else "max-iterations")


def _orbit_from(flow: Flow, nr: _NewtonResult, k: int, *, parabolic_tol: float,
                symmetry: Line | None = None, theta_line: float | None = None,
                guess: Any = None, **extra: Any) -> PeriodicOrbit:
    fp = flow.fp
    dist = math.nan
    if guess is not None:
        dist = math.hypot(float(nr.x[0]) - float(guess[0]), float(nr.x[1]) - float(guess[1]))
    m = nr.monodromy
    mf = m.astype(float)
    tr = float(m[0, 0] + m[1, 1])
    known = bool(np.isfinite(mf).all())
    det_err = abs(float((m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]) - 1)) if known else math.nan
    mult = (np.linalg.eigvals(mf).astype(complex) if known
            else np.full(2, complex(math.nan, math.nan)))
    stab: Stability = (classify(tr, parabolic_tol=parabolic_tol) if math.isfinite(tr)
                       else "hyperbolic" if known else "unknown")
    prov = Provenance.of(flow.rod, fp, flow.actual_tol, flow.tol, order=k, **extra)
    scalar = float if fp.name == "double" else (lambda v: v)
    return PeriodicOrbit(
        theta=scalar(nr.x[0]), p_theta=scalar(nr.x[1]), order=k,
        points=np.array(nr.points[:k]), monodromy=m, trace=tr, multipliers=mult,
        residue=(2.0 - tr) / 4.0, stability=stab, det_error=det_err,
        residual=nr.history[-1], residual_history=np.array(nr.history),
        iterations=nr.iterations, converged=nr.converged, message=nr.message, rod=flow.rod,
        symmetry=symmetry, theta_line=theta_line, provenance=prov, status=nr.status,
        distance=dist)


def _nan2(fp: FloatType) -> np.ndarray:
    return fp.array([math.nan] * 4).reshape(2, 2)


def check_order(order: Any, period: Any, owner: str) -> int:
    """The orbit's order k from ``order``, or from its deprecated name ``period``."""
    if period is not None:
        deprecated(f"{owner}(period=k) is now order=k (the strobe period T is"
                   " rod.period)", stacklevel=3)
        order = period
        return check_count("period", order, 1, MAX_ORBIT_ORDER)
    return check_count("order", order, 1, MAX_ORBIT_ORDER)


def _trust_radius(trust_radius: Any, max_step: Any) -> float:
    if max_step is not None:
        deprecated("fixed_point(max_step=) is now trust_radius= (max_step is the Taylor"
                   " step budget elsewhere)", stacklevel=3)
        return check_positive("max_step", max_step)
    return check_positive("trust_radius", trust_radius)


def fixed_point(
    rod: Rod,
    guess: Any,
    order: int = 1,
    *,
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    max_iter: int = 50,
    ftol: float | None = None,
    trust_radius: float = 0.25,
    parabolic_tol: float = 1e-9,
    period: int | None = None,
    max_step: float | None = None,
) -> PeriodicOrbit:
    """A period-k point of the strobe map by damped Newton's method from ``guess``.

    Parameters
    ----------
    rod : Rod
        A rod with a periodic modulus profile.
    guess : array_like, shape (2,)
        ``(theta, P_theta)`` at ``s = 0``.
    order : int
        k >= 1: solve ``P^k(x) = x``.
    tol : float, optional
        Taylor tolerance (default: the type's epsilon).
    fp_type, prec
        Floating-point type of the integration and of the Newton iteration: float (default),
        numpy.longdouble, heyoka.real128, or heyoka.real with ``prec`` bits.
    max_iter : int
        Newton iterations allowed.
    ftol : float, optional
        Stop when ``|P^k(x) - x| <= ftol``. Default ``8 eps max(1, |x|) max(1, |M|_inf)``:
        a few ulps, widened by the monodromy M because round-off in x is amplified by it.
    trust_radius : float
        Largest Newton step in the (theta, P_theta) plane.
    parabolic_tol : float
        ``||tr M| - 2|`` below which the orbit is called "parabolic". Absolute: scale it
        when the margin ``|tr M| - 2`` is small (small alpha, near resonance), see
        `classify`; the result's ``margin`` reports it.
    period, max_step
        Deprecated names of ``order`` and ``trust_radius``.

    Returns
    -------
    PeriodicOrbit
        ``status``, ``converged`` and ``message`` say how the iteration ended; a failure
        (no fixed point near the guess, a pole reached, the iteration budget spent) is
        reported there, not raised. ``distance`` is how far the point lies from the guess,
        also given in ``message``.

    Warns
    -----
    RuntimeWarning
        When the point is farther from the guess than ``trust_radius``: farther than one
        Newton step may go, so the iteration walked, and from a poor guess it can land on
        another orbit (1.05 rad away at 0.6 omega0 from theta = 1.0, ``converged=True``).
        The orbit is returned all the same; compare it with the one meant.

    Raises
    ------
    ValueError
        If ``rod`` is not a Rod or is homogeneous (no period), ``guess`` is not one finite
        pair (or theta is on or beyond a singular pole), ``order``/``max_iter`` is not a
        positive integer, ``trust_radius``/``ftol``/
        ``tol`` is not positive, or ``fp_type``/``prec`` is invalid.

    Notes
    -----
    Newton's iteration on ``F(x) = P^k(x) - x``::

        x_{n+1} = x_n - lambda_n (M(x_n) - I)^{-1} F(x_n),   M = dP^k/dx,

    with ``M`` integrated exactly (to the Taylor tolerance) by heyoka's first-order
    variational equations and ``lambda_n = 1, 1/2, 1/4, ...`` the first that decreases
    ``|F|`` (the step first capped at ``trust_radius``). Away from parabolic orbits (``tr M !=
    2``, where ``M - I`` is singular) the convergence is quadratic, ``r_{n+1} <= C r_n^2``.
    The map is area preserving, so ``det M = 1``: ``det_error`` measures how well.

    References
    ----------
    .. [1] J. M. Greene, "A method for determining a stochastic transition", J. Math. Phys.
       20, 1183 (1979) (the residue).
    .. [2] J. E. Dennis and R. B. Schnabel, *Numerical Methods for Unconstrained
       Optimization and Nonlinear Equations*, SIAM (1996), ch. 6 (damped Newton).

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> po = fixed_point(rod, (2.0, 0.0))
    >>> po.converged, po.stability, round(po.theta, 4)
    (True, 'elliptic', 2.0878)
    """
    opts = Options(tol=tol, fp_type=fp_type, prec=prec)
    fp = opts.fp
    k = check_order(order, period, "fixed_point")
    max_iter = check_count("max_iter", max_iter, 1, MAX_NEWTON)
    radius = _trust_radius(trust_radius, max_step)
    if ftol is not None:
        ftol = check_positive("ftol", ftol)
    parabolic_tol = check_positive("parabolic_tol", parabolic_tol)
    flow = Flow(rod, fp, opts.tol)
    x0 = check_initial(guess, fp, name="guess", pairs=False)
    check_theta_inside("guess", x0, rod.params.pole)
    nr = _newton(flow, x0[0], k, max_iter=max_iter, ftol=ftol, trust_radius=radius)
    po = _orbit_from(flow, nr, k, parabolic_tol=parabolic_tol, method="newton", guess=x0[0])
    far = po.distance > radius
    note = (f"; the point is {po.distance:.3g} from the guess" + (
        f", more than the trust radius {radius:g}: Newton's method walked there and may"
        " have found another orbit than the one meant" if far else ""))
    if far:
        warnings.warn(f"fixed_point: {po.message}{note}", RuntimeWarning, stacklevel=2)
    return replace(po, message=po.message + note)


# --------------------------------------------------------------------------- symmetric search


def line_h0(line: Any) -> int:
    check_choice("line", line, LINES)
    return LINES.index(line)


def half_orbit(flow: Flow, theta: Any, h0: int, k: int) -> tuple[np.ndarray, np.ndarray, str]:
    """From ``(theta, 0)`` at ``s = h0 T/2`` over ``k T/2``: the end state and its Jacobian.

    A zero of the end state's P_theta is a symmetric period-k orbit (see `find_fixed_points`).
    """
    return flow((theta, 0), h0, k)


def _root_on_line(flow: Flow, h0: int, k: int, lo: float, hi: float, g_lo: float,
                  g_hi: float, max_iter: int = 60) -> tuple[float, bool]:
    """Zero of ``G(theta) = P_theta(h0 T/2 + k T/2; theta, 0)`` inside the bracket [lo, hi]
    by Newton's method (exact dG/dtheta) safeguarded by bisection."""
    eps = 4 * flow.fp.eps
    a, b, ga = lo, hi, g_lo
    t = lo - g_lo * (hi - lo) / (g_hi - g_lo)  # secant start
    for _ in range(max_iter):
        if not a < t < b:
            t = 0.5 * (a + b)
        y, jac, status = half_orbit(flow, t, h0, k)
        if status != "ok":
            return t, False
        g, dg = float(y[1]), float(jac[1, 0])
        if g == 0.0:
            return t, True
        if (g > 0) == (ga > 0):
            a, ga = t, g
        else:
            b = t
        step = g / dg if dg != 0 else math.inf
        t_new = t - step
        if not a < t_new < b:
            t_new = 0.5 * (a + b)
        if abs(t_new - t) <= eps * max(1.0, abs(t)) or b - a <= eps * max(1.0, abs(t)):
            return t_new, True
        t = t_new
    return t, False


def _scan_line(rod: Rod, k: int, h0: int, thetas: np.ndarray, *, tol: float | None,
               failures: list[str] | None = None) -> list[tuple[float, float, float, float]]:
    """Brackets ``(lo, hi, G(lo), G(hi))`` of sign changes of G on the grid ``thetas``.

    # NOTE: the scan is a double-precision strobe run of all grid points at once (SIMD
    # batches and threads); only the refinement runs in the requested type.
    """
    from ..maps.strobe import strobe, strobe_period

    sm = strobe(rod, np.c_[thetas, np.zeros_like(thetas)], k, period=strobe_period(rod, None) / 2,
                first_period=h0, method="grid", tol=tol)
    g = sm.points[:, k, 1].astype(float)
    ok = (sm.status == "ok") & np.isfinite(g)
    if failures is not None:
        failures += _scan_failures(thetas, sm.status, g, f"the line {LINES[h0]}")
    out = []
    for i in range(len(thetas) - 1):
        if ok[i] and ok[i + 1] and (g[i] == 0 or (g[i] > 0) != (g[i + 1] > 0)):
            out.append((float(thetas[i]), float(thetas[i + 1]), float(g[i]), float(g[i + 1])))
        elif 0 < i and ok[i - 1] and ok[i] and ok[i + 1] and (g[i - 1] > 0) == (g[i] > 0) \
                == (g[i + 1] > 0) and abs(g[i]) <= abs(g[i - 1]) and abs(g[i]) <= abs(g[i + 1]):
            # |G| dips at a grid point: a pair of zeros may hide within the two cells
            out.append((float(thetas[i - 1]), float(thetas[i + 1]), float(g[i - 1]),
                        float(g[i + 1])))
    return out


def _extremum(flow: Flow, h0: int, k: int, a: float, b: float, ca: float, cb: float
              ) -> tuple[float, float] | None:
    """The zero of ``dG/dtheta`` between a and b (of opposite signs ``ca``, ``cb`` there),
    by regula falsi on the exact derivative: ``(theta, G)`` at the extremum of G, or None
    if an integration failed."""

    def f(tau: float) -> tuple[float, Any]:
        t = a + tau * (b - a)
        y, jac, status = half_orbit(flow, t, h0, k)
        if status != "ok":
            return math.nan, None
        return float(jac[1, 0]), (t, float(y[1]))

    xtol = 4 * flow.fp.eps * max(1.0, abs(a)) / (b - a)
    _, found, _, _ = illinois(f, ca, cb, xtol=xtol)
    return cast("tuple[float, float] | None", found)


def _brackets(flow: Flow, h0: int, k: int, a: float, b: float, ga: float, gb: float
              ) -> list[tuple[float, float, float, float]]:
    """The sign-change brackets of G inside a scan interval, refined adaptively.

    # NOTE: G is sampled on a grid, so two zeros closer than the grid spacing (the pair an
    # elliptic and a hyperbolic orbit form just before they meet at a fold, 9e-6 apart
    # 4e-11 below it) show no sign change, and three zeros in one cell show one. Where
    # dG/dtheta (exact, variational) changes sign over the interval, the extremum of G in
    # it is found and the interval split there, so each part is monotone (assuming at
    # most one extremum per interval, i.e. a grid that resolves the oscillation of G).
    """
    ya, ja, sa = half_orbit(flow, a, h0, k)
    yb, jb, sb = half_orbit(flow, b, h0, k)
    change = (ga == 0 or (ga > 0) != (gb > 0))
    if sa != "ok" or sb != "ok":
        return [(a, b, ga, gb)] if change else []
    ca, cb = float(ja[1, 0]), float(jb[1, 0])
    if (ca > 0) == (cb > 0) or ca == 0 or cb == 0:
        return [(a, b, ga, gb)] if change else []
    ext = _extremum(flow, h0, k, a, b, ca, cb)
    if ext is None:
        return [(a, b, ga, gb)] if change else []
    t, g = ext
    out = []
    for lo, hi, g_lo, g_hi in ((a, t, ga, g), (t, b, g, gb)):
        if g_lo == 0 or (g_lo > 0) != (g_hi > 0):
            out.append((lo, hi, g_lo, g_hi))
    return out


class FixedPoints(list["PeriodicOrbit"]):
    """The list `find_fixed_points` returns, with what the search could not look at.

    Attributes
    ----------
    failures : list of str
        One line per scan point whose integration failed (its status and theta), and per
        bracket whose refinement failed: orbits may be missing there. Empty when the whole
        range was searched.
    order : int or None
        The period k searched (None when unknown, e.g. a list built by hand).
    theta_range : tuple of float or None
        The theta range searched.
    method : str or None
        "symmetric" or "grid".

    Its repr names the search and lists each orbit (theta, P_theta, stability), so an
    empty result reads as "none found in this range", not as a bare ``[]``.
    """

    failures: list[str]

    def __init__(self, orbits: Any = (), failures: Any = (), *, order: int | None = None,
                 theta_range: tuple[float, float] | None = None,
                 method: str | None = None) -> None:
        super().__init__(orbits)
        self.failures = list(failures)
        self.order = order
        self.theta_range = theta_range
        self.method = method
        self._search: tuple[Rod, float | None, float] | None = None
        self._born: HelixBorn | None = None

    def __repr__(self) -> str:
        what = [f"period {self.order}" if self.order is not None else "",
                (f"theta in [{self.theta_range[0]:.6g}, {self.theta_range[1]:.6g}]"
                 if self.theta_range is not None else ""),
                f"{self.method} search" if self.method else ""]
        head = ", ".join(w for w in what if w)
        orbits = "; ".join(f"theta = {float(po.theta):.6g}, P_theta = {float(po.p_theta):.3g}"
                           f" {po.stability}" + ("" if po.converged else " (not converged)")
                           for po in self[:8])
        if len(self) > 8:
            orbits += f"; and {len(self) - 8} more"
        found = f"{len(self)} found" + (f": {orbits}" if orbits else "")
        fails = (f"; {len(self.failures)} failure(s): " + "; ".join(self.failures[:3])
                 + ("; ..." if len(self.failures) > 3 else "")) if self.failures else (
            "; the whole range was searched")
        return f"FixedPoints({head + '; ' if head else ''}{found}{fails})"

    def helix_born(self) -> PeriodicOrbit | None:
        """The orbit of this list that is born from the helix: the one `helix_born`
        reaches by continuing the helix from amplitude 0 to the rod's profile (computed
        on the first call). None when that continuation fails (its `HelixBorn` is in
        ``helix_born_path``) or its end is not in the list. Period-1 searches only."""
        born = self.helix_born_path
        if born is None or born.orbit is None:
            return None
        same_tol = self._search[2] if self._search is not None else 1e-9
        for po in self:
            if _same_orbit(po, born.orbit, max(same_tol, 1e-7)):
                return po
        return None

    @property
    def helix_born_path(self) -> HelixBorn | None:
        """The continuation from the helix behind `helix_born` (None before a call, or for
        a list not made by `find_fixed_points` of period 1)."""
        if self._born is None and self._search is not None:
            rod, tol, _ = self._search
            self._born = helix_born(rod, tol=tol)
        return self._born

    @property
    def complete(self) -> bool:
        """Every scan point and every refinement ran (no orbit can be missing for that
        reason)."""
        return not self.failures


def _scan_failures(thetas: np.ndarray, status: np.ndarray, g: np.ndarray, what: str
                   ) -> list[str]:
    bad = np.flatnonzero((status != "ok") | ~np.isfinite(g))
    if bad.size == 0:
        return []
    kinds = ", ".join(f"{c} {k}" for k, c in zip(*np.unique(status[bad].astype(str),
                                                           return_counts=True), strict=True))
    return [f"{bad.size} of {thetas.size} scan points on {what} failed ({kinds}), theta"
            f" {float(thetas[bad[0]]):.6g} to {float(thetas[bad[-1]]):.6g}: orbits there"
            " are not searched"]


#: Most points of a search grid (each an orbit over k periods), and most Newton iterations.
MAX_GRID = 10**6
MAX_NEWTON = 10_000


def _check_range(name: str, rng: Any, lo: float, hi: float) -> tuple[float, float]:
    if isinstance(rng, (str, bytes)) or not hasattr(rng, "__len__") or len(rng) != 2:
        raise BadTypeError(f"{name} must be a pair (low, high), but it is"
                           f" {short_repr(rng, 60)}")
    a, b = check_finite(name, rng[0]), check_finite(name, rng[1])
    if not lo <= a < b <= hi:
        raise ValueError(f"{name} must satisfy {lo:g} <= low < high <= {hi:g}, but it is"
                         f" {rng!r}")
    return a, b


def _lowest_period(po: PeriodicOrbit, flow: Flow, same_tol: float) -> int:
    """The smallest divisor j of k with ``P^j(x) = x`` (to ``same_tol``)."""
    k = po.order
    for j in range(1, k):
        if k % j == 0 and _norm((po.points[j] - po.points[0]).astype(float)) <= same_tol:
            return j
    return k


def _same_orbit(a: PeriodicOrbit, b: PeriodicOrbit, same_tol: float) -> bool:
    pa = a.points.astype(float)
    xb = b.points[0].astype(float)
    return bool(np.min(np.hypot(pa[:, 0] - xb[0], pa[:, 1] - xb[1])) <= same_tol)


def _dedupe(orbits: list[PeriodicOrbit], flow: Flow, same_tol: float) -> list[PeriodicOrbit]:
    kept: list[PeriodicOrbit] = []
    for po in orbits:
        if po.converged and _lowest_period(po, flow, same_tol) < po.order:
            continue
        if any(_same_orbit(q, po, same_tol) for q in kept):
            continue
        kept.append(po)
    return sorted(kept, key=lambda q: float(q.theta))


def symmetric_orbit(flow: Flow, theta_line: float, h0: int, k: int, *, max_iter: int = 50,
                    ftol: float | None = None, parabolic_tol: float = 1e-9,
                    **extra: Any) -> PeriodicOrbit:
    """The PeriodicOrbit through ``(theta_line, 0)`` at ``s = h0 T/2``: its strobe point at
    ``s = 0`` (half a period back for the T/2 line), polished by the 2-D Newton."""
    x0: Any = (theta_line, 0.0)
    if h0 == 1:
        x0, _, status = flow((theta_line, 0), 1, -1)
        if status != "ok":
            nr = _NewtonResult(flow.fp.array([theta_line, 0.0]), np.zeros((1, 2)),
                               _nan2(flow.fp), [math.inf], 0, False,
                               f"the half period back to s = 0 failed ({status})",
                               "flow-failed")
            return _orbit_from(flow, nr, k, parabolic_tol=parabolic_tol,
                               symmetry=LINES[h0], theta_line=theta_line, **extra)
    nr = _newton(flow, flow.fp.array(x0), k, max_iter=max_iter, ftol=ftol, trust_radius=0.05)
    return _orbit_from(flow, nr, k, parabolic_tol=parabolic_tol, symmetry=LINES[h0],
                       theta_line=theta_line, **extra)


SearchMethod = Literal["symmetric", "grid"]


def find_fixed_points(
    rod: Rod,
    order: int = 1,
    *,
    theta_range: tuple[float, float] = _DEFAULT_THETA_RANGE,
    n_grid: int | None = None,
    method: SearchMethod = "symmetric",
    p_range: tuple[float, float] = (-0.25, 0.25),
    n_p: int = 41,
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    max_iter: int = 50,
    same_tol: float = 1e-9,
    parabolic_tol: float = 1e-9,
    period: int | None = None,
) -> FixedPoints:
    """Every symmetric period-k orbit of the strobe map (or, with ``method="grid"``, the
    periodic orbits Newton's method reaches from a grid of seeds).

    Parameters
    ----------
    rod : Rod
        A rod with a periodic modulus profile; ``method="symmetric"`` needs an even one.
    order : int
        k >= 1 (``period=`` is its deprecated name).
    theta_range : (float, float)
        Where the orbits cross the symmetry lines (``method="symmetric"``) or the theta
        extent of the seed grid (``method="grid"``). Default ``(0.05, pi - 0.05)``.
    n_grid : int, optional
        Grid points in theta: default 1000 for "symmetric", 60 for "grid".
    method : {"symmetric", "grid"}
        "symmetric": the reversible search of the Notes. "grid": damped Newton
        (`fixed_point`) from each local minimum of ``|P^k(x) - x|`` on an ``n_grid x n_p``
        grid over ``theta_range x p_range``; works for any profile but finds only what the
        seeds reach.
    p_range : (float, float)
        P_theta extent of the seed grid (``method="grid"`` only).
    n_p : int
        Grid points in P_theta (``method="grid"`` only).
    tol, fp_type, prec, max_iter, parabolic_tol
        As for `fixed_point` (the grid scan itself always runs in double precision).
    same_tol : float
        Two strobe points closer than this are the same point (duplicates and orbits of a
        lower period are removed with it).

    Returns
    -------
    FixedPoints (a list of PeriodicOrbit)
        Sorted by theta (of the strobe point at ``s = 0``), each orbit once and only orbits
        of least period k. An orbit whose polish did not converge is kept with
        ``converged=False``. Scan points whose integration failed, and refinements that
        failed, are listed in ``.failures`` (and warned about with a RuntimeWarning):
        orbits can be missing there, so an empty list is not "no orbit" unless
        ``.complete``.

    Raises
    ------
    ValueError
        For a profile that is not even with ``method="symmetric"`` (the search relies on
        the reversing symmetry; use ``method="grid"``), a homogeneous rod, an unknown
        method, bad ranges or counts, or invalid ``tol``/``fp_type``/``prec``.

    Notes
    -----
    When ``E(-s) = E(s)`` (hence also ``E(T/2 - s) = E(T/2 + s)``) the equations are
    reversible: if ``(theta(s), P(s))`` is a solution so is ``(theta(2 s* - s), -P(2 s* -
    s))`` for ``s*`` any multiple of ``T/2``. An orbit through ``P = 0`` at two such centres
    ``s1`` and ``s1 + k T/2`` is invariant under both reflections, hence under their
    composition, the shift by ``k T``: it is a symmetric period-k orbit. So the symmetric
    orbits are the zeros of the scalar function::

        G(theta) = P_theta(s1 + k T/2; theta(s1) = theta, P_theta(s1) = 0),  s1 = 0 or T/2,

    found by sign changes on a grid and refined by Newton's method with the exact
    ``dG/dtheta``. For odd k the second centre of every symmetric orbit lies on the other
    line, so the line ``s1 = 0`` alone meets each symmetric orbit, once; for even k both
    lines are searched, and an orbit on the ``s1 = 0`` line is met twice (duplicates are
    removed). A point on the ``s = T/2`` line is carried half a period back to ``s = 0``;
    every point is then polished by the 2-D Newton iteration of `fixed_point`. With the
    half-period Jacobian ``J = [[a, b], [c, d]]`` the full monodromy is ``R J^{-1} R J``,
    ``R = diag(1, -1)``, so ``tr M = 2 + 4 b c``: ``c = dG/dtheta = 0`` (a fold of the
    family) puts ``tr M = 2``, and ``a d = 0`` puts ``tr M = -2``.

    Each interval of the scan where G changes sign, and each pair of cells around a grid
    point where ``|G|`` dips, is refined: where the exact ``dG/dtheta`` changes sign
    across it, the extremum of G is located and the interval split there, so a pair of
    zeros closer than the grid (two orbits about to meet at a fold) is found. Zeros can
    still be missed where G has several extrema per cell: near the poles, where the orbits
    swing through many oscillations per period; refine ``n_grid`` or narrow
    ``theta_range`` there.

    References
    ----------
    .. [1] R. L. Devaney, "Reversible diffeomorphisms and flows", Trans. Amer. Math. Soc.
       218, 89 (1976).
    .. [2] J. A. G. Roberts and G. R. W. Quispel, "Chaos and time-reversal symmetry",
       Phys. Rep. 216, 63 (1992).

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.82)
    >>> pts = find_fixed_points(rod, theta_range=(0.3, 2.4))
    >>> [(round(p.theta, 3), p.stability) for p in pts]
    [(0.604, 'hyperbolic'), (0.721, 'elliptic'), (2.13, 'elliptic')]
    """
    check_rod(rod)
    check_choice("method", method, ("symmetric", "grid"))
    k = check_order(order, period, "find_fixed_points")
    opts = Options(tol=tol, fp_type=fp_type, prec=prec)
    fp, tol_ = opts.fp, opts.tol
    lo, hi = _check_range("theta_range", theta_range, 0.0, math.pi)
    # NOTE: a grid point costs an orbit over k periods (and Newton from every minimum)
    n_grid = check_count("n_grid", n_grid, 2, MAX_GRID) if n_grid is not None else (
        1000 if method == "symmetric" else 60)
    max_iter = check_count("max_iter", max_iter, 1, MAX_NEWTON)
    same_tol = check_positive("same_tol", same_tol)
    parabolic_tol = check_positive("parabolic_tol", parabolic_tol)
    # checked whatever the method (they were ignored by the symmetric search)
    p_lo, p_hi = _check_range("p_range", p_range, -math.inf, math.inf)
    n_p = check_count("n_p", n_p, 2, MAX_GRID)
    flow = Flow(rod, fp, tol_)
    if method == "grid":
        fps = _grid_search(rod, flow, k, (lo, hi, n_grid), (p_lo, p_hi, n_p),
                           max_iter=max_iter, same_tol=same_tol, parabolic_tol=parabolic_tol)
        if k == 1 and fp.name == "double":
            fps._search = (rod, tol, same_tol)
        return fps
    if not rod.is_even:
        raise ValueError(
            f"the profile {rod.modulus.describe() if rod.modulus else ''} is not even in s,"
            " so the strobe map has no reversing symmetry and the symmetric search does not"
            " apply; use method='grid' (Newton from a grid of seeds)")
    thetas = np.linspace(lo, hi, n_grid)
    found: list[PeriodicOrbit] = []
    failures: list[str] = []
    for h0 in (0, 1) if k % 2 == 0 else (0,):
        scan_tol = tol_ if fp.name == "double" else None
        for a0, b0, ga0, gb0 in _scan_line(rod, k, h0, thetas, tol=scan_tol,
                                           failures=failures):
            for a, b, ga, gb in _brackets(flow, h0, k, a0, b0, ga0, gb0):
                t, ok = (a, True) if ga == 0 else _root_on_line(flow, h0, k, a, b, ga, gb)
                if not ok:
                    failures.append(f"the refinement of the sign change between theta ="
                                    f" {a:.6g} and {b:.6g} on the line {LINES[h0]} failed")
                    continue
                found.append(symmetric_orbit(flow, t, h0, k, max_iter=max_iter,
                                             parabolic_tol=parabolic_tol, method="symmetric"))
    fps = _report(FixedPoints(_dedupe(found, flow, same_tol), failures, order=k,
                              theta_range=(lo, hi), method="symmetric"))
    if k == 1 and fp.name == "double":
        fps._search = (rod, tol, same_tol)
    return fps


def _report(fps: FixedPoints) -> FixedPoints:
    if fps.failures:
        warnings.warn("find_fixed_points: " + "; ".join(fps.failures), RuntimeWarning,
                      stacklevel=3)
    return fps


def _grid_search(rod: Rod, flow: Flow, k: int, th: tuple[float, float, int],
                 pr: tuple[float, float, int], *, max_iter: int, same_tol: float,
                 parabolic_tol: float) -> FixedPoints:
    from ..maps.strobe import strobe

    thetas = np.linspace(*th)
    ps = np.linspace(*pr)
    tt, pp = np.meshgrid(thetas, ps, indexing="ij")
    seeds = np.c_[tt.ravel(), pp.ravel()]
    sm = strobe(rod, seeds, k, method="grid", tol=flow.tol if flow.fp.name == "double" else None)
    d = sm.points[:, k].astype(float) - seeds
    r = np.hypot(d[:, 0], d[:, 1])
    r[sm.status != "ok"] = np.inf
    r = r.reshape(tt.shape)
    # local minima of |F| over the 8 neighbours are the seeds worth a Newton run
    padded = np.pad(r, 1, constant_values=np.inf)
    neigh = np.stack([padded[1 + i : 1 + i + r.shape[0], 1 + j : 1 + j + r.shape[1]]
                      for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)])
    minima = np.argwhere(np.isfinite(r) & (r <= neigh.min(0)))
    failures = _scan_failures(seeds[:, 0], sm.status, d[:, 0], "the seed grid")
    found = []
    for i, j in minima:
        nr = _newton(flow, flow.fp.array([tt[i, j], pp[i, j]]), k, max_iter=max_iter,
                     ftol=None, trust_radius=0.25)
        if nr.converged:
            found.append(_orbit_from(flow, nr, k, parabolic_tol=parabolic_tol, method="grid"))
    return _report(FixedPoints(_dedupe(found, flow, same_tol), failures, order=k,
                               theta_range=(float(th[0]), float(th[1])), method="grid"))


# --------------------------------------------------------------------------- from the helix


def with_amplitude(rod: Rod, amplitude: float) -> Rod:
    """``rod`` with its profile's variation scaled: ``E_a = 1 + amplitude (E - 1)``
    (``alpha * amplitude`` for a cosine profile); 0 is the homogeneous rod's E, 1 the rod."""
    from dataclasses import replace

    from ..model.profiles import CosineModulus

    check_rod(rod)
    amplitude = check_finite("amplitude", amplitude)
    m = rod.modulus
    if m is None:
        raise ValueError("a homogeneous rod has no profile amplitude")
    try:
        if isinstance(m, CosineModulus):
            return replace(rod, modulus=replace(m, alpha=m.alpha * amplitude))
        return replace(rod, modulus=m.scaled(amplitude))
    except ValueError as exc:
        raise ValueError(f"amplitude = {amplitude!r} gives no valid profile: {exc}") from None


@dataclass(frozen=True, repr=False)
class HelixBorn(ResultRepr):
    """The period-1 orbit continued from the helix as the profile's amplitude grows.

    Attributes
    ----------
    orbit : PeriodicOrbit or None
        The orbit at amplitude 1 (the rod itself); None when the path did not get there.
    amplitude, theta, p_theta, trace : ndarray, shape (m,)
        The path: the amplitudes reached (from 0, the helix) and the orbit's strobe point
        and monodromy trace at each.
    status : str
        "ok", "fold" (the trace reached 2: the branch turns back in the amplitude, the
        helix-born orbit merges with another and does not reach amplitude 1), or "failed"
        (Newton's method failed with the smallest step).
    message : str
        What happened, with the amplitude where the path stopped.
    """

    orbit: PeriodicOrbit | None
    amplitude: np.ndarray
    theta: np.ndarray
    p_theta: np.ndarray
    trace: np.ndarray
    status: str
    message: str

    @property
    def ok(self) -> bool:
        """The path reached amplitude 1."""
        return self.status == "ok"


def helix_born(rod: Rod, *, tol: float | None = None, first_step: float = 0.05,
               min_step: float = 1e-4) -> HelixBorn:
    """Continue the helix ``(theta0, 0)``, a fixed point of the strobe map of the
    homogeneous rod, in the amplitude ``a`` of the profile (`with_amplitude`) from 0 to 1.

    Natural-parameter continuation: a secant predictor in ``a`` and `fixed_point` as the
    corrector; a step whose corrector fails or lands far from the prediction is halved,
    down to ``min_step``. Any periodic profile (even or not), period 1.

    Raises
    ------
    ValueError
        For a homogeneous rod or steps that are not positive.
    """
    check_rod(rod)
    h = check_positive("first_step", first_step)
    h_min = check_positive("min_step", min_step)
    a_path, x_path, tr_path = [0.0], [np.array([rod.theta0, 0.0])], [math.nan]
    last: PeriodicOrbit | None = None
    status, message = "ok", "reached amplitude 1"
    while a_path[-1] < 1.0:
        a = min(1.0, a_path[-1] + h)
        if len(a_path) > 1:
            slope = (x_path[-1] - x_path[-2]) / (a_path[-1] - a_path[-2])
            guess = x_path[-1] + slope * (a - a_path[-1])
        else:
            guess = x_path[-1]
        po = fixed_point(with_amplitude(rod, a), guess, tol=tol, max_iter=30)
        x = np.array([float(po.theta), float(po.p_theta)])
        far = not np.all(np.isfinite(x)) or np.hypot(*(x - guess)) > max(0.05, 20 * h * (
            np.hypot(*(x_path[-1] - x_path[-2])) / max(a_path[-1] - a_path[-2], 1e-300)
            if len(a_path) > 1 else 1.0))
        if not po.converged or far:
            h /= 2
            if h < h_min:
                near_fold = len(tr_path) > 2 and np.isfinite(tr_path[-1]) and (
                    abs(tr_path[-1] - 2) < 0.1 or (tr_path[-1] - 2) * (tr_path[-2] - 2) < 0)
                status = "fold" if near_fold else "failed"
                message = (f"stopped at amplitude {a_path[-1]:.6g}: "
                           + ("the trace reached 2, a fold: the helix-born orbit turns back"
                              if near_fold else f"Newton's method failed ({po.message})"))
                break
            continue
        a_path.append(a)
        x_path.append(x)
        tr_path.append(float(po.trace))
        last = po
        h = min(2 * h, 0.25)
    xs = np.array(x_path)
    return HelixBorn(last if status == "ok" else None, np.array(a_path), xs[:, 0], xs[:, 1],
                     np.array(tr_path), status, message)
