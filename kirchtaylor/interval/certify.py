"""Computer-assisted proofs for periodic orbits of the strobe map, in arb ball arithmetic.

The strobe map ``P`` (the flow of ``(theta, P_theta)`` over one profile period ``T = 2 pi /
omega``) and its Jacobian are enclosed rigorously by a Taylor method in python-flint's arb
balls; a Krawczyk test on ``F = P^k - id`` (parallel shooting for ``k > 1``) then proves that
a box holds exactly one periodic orbit, and the enclosure of the monodromy over the box gives
an interval for its trace that can prove the orbit elliptic, hyperbolic or flip-unstable.

Nothing here uses heyoka: every number is a ball, every parameter enters as the exact value
of the double the rod holds (or as a ball of a given radius around it), and pi and T are
balls.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .._checks import BadTypeError
from ..model.profiles import CosineModulus, FourierModulus
from ..model.rod import Rod
from ..periodic.fixed_points import PeriodicOrbit

__all__ = ["WRAPPING_METHODS", "Certificate", "StrobeEnclosure", "certify", "enclose_strobe"]

WrappingMethod = Literal["lohner", "mean-value", "direct"]
#: How the set is carried from step to step (wrapping control), see `enclose_strobe`.
WRAPPING_METHODS: tuple[WrappingMethod, ...] = ("lohner", "mean-value", "direct")
"""The wrapping controls of `enclose_strobe` and `certify`: "lohner" (Lohner's QR method),
"mean-value" (the mean-value form, re-centred each step) and "direct" (none)."""
#: Parameters that can be given as balls (``param_radius`` keys).
BALL_PARAMETERS = ("p_psi", "p_phi", "force", "alpha", "omega", "amplitude")

_MAX_INFLATIONS = 12  # tries to find an a-priori enclosure before the step is shrunk
_MAX_HALVINGS = 20  # step shrinks before "step too small"


class _Failure(Exception):
    """A numerical failure of the rigorous integration (reported, never raised to users)."""

    def __init__(self, status: str, message: str) -> None:
        super().__init__(message)
        self.status = status


def _flint() -> Any:
    try:
        import flint
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("certify needs python-flint (the arb ball arithmetic): pip install"
                          " 'kirchtaylor[certify]'") from exc
    return flint


# ------------------------------------------------------------------------ the parameters


@dataclass
class _Balls:
    """The rod's numbers as arb balls, and the strobe period T = 2 pi / omega.

    ``harmonics``: ``(k, c_k, d_k)`` balls of ``E = 1 + sum_k (c_k cos(k omega s) + d_k
    sin(k omega s))`` (the cosine profile: ``(1, alpha, 0)``; a Fourier profile's
    coefficients times its amplitude, multiplied in ball arithmetic).
    """

    a: Any
    b: Any
    force: Any
    alpha: Any
    omega: Any
    period: Any
    harmonics: tuple[tuple[int, Any, Any], ...] = ()

    @classmethod
    def of(cls, rod: Rod, radius: Mapping[str, float]) -> _Balls:
        from flint import arb

        m = rod.modulus
        assert isinstance(m, (CosineModulus, FourierModulus))
        cosine = isinstance(m, CosineModulus)
        for key in ("alpha", "amplitude"):
            if radius.get(key, 0.0) and (key == "alpha") != cosine:
                raise ValueError(f"param_radius[{key!r}] needs a"
                                 f" {'CosineModulus' if key == 'alpha' else 'FourierModulus'}"
                                 f" profile, but the rod's is {m.kind!r}")
        values = {"p_psi": rod.params.p_psi, "p_phi": rod.params.p_phi,
                  "force": rod.params.force, "omega": m.omega,
                  "alpha": m.alpha if isinstance(m, CosineModulus) else 0.0,
                  "amplitude": 1.0 if isinstance(m, CosineModulus) else m.amplitude}
        # NOTE: arb(float) is the double's exact value; a radius widens it into a ball
        balls = {k: arb(v) if radius.get(k, 0.0) == 0 else arb(v, radius[k])
                 for k, v in values.items()}
        w = balls["omega"]
        if isinstance(m, CosineModulus):
            harm: tuple[tuple[int, Any, Any], ...] = ((1, balls["alpha"], None),)
        else:
            amp = balls["amplitude"]
            harm = tuple((k, amp * arb(c) if c else None, amp * arb(d) if d else None)
                         for k, (c, d) in enumerate(zip(m.cos_coeffs, m.sin_coeffs,
                                                        strict=True), 1) if c or d)
        return cls(balls["p_psi"], balls["p_phi"], balls["force"], balls["alpha"], w,
                   2 * arb.pi() / w, harm)

    def modulus(self, phase: Any) -> Any:
        """E at the phase ``omega s`` (an arb or an arb_series)."""
        e = 0 * phase + 1
        for k, c, d in self.harmonics:
            x = k * phase
            if c is not None:
                e = e + c * x.cos()
            if d is not None:
                e = e + d * x.sin()
        return e


def _check_radius(param_radius: Mapping[str, float] | None) -> dict[str, float]:
    if param_radius is None:
        return {}
    if not isinstance(param_radius, Mapping):
        raise BadTypeError(f"param_radius must be a mapping of parameter name to radius, but it"
                           f" is {param_radius!r} instead")
    out = {}
    for k, v in param_radius.items():
        if k not in BALL_PARAMETERS:
            raise ValueError(f"param_radius keys must be among {BALL_PARAMETERS}, but one is"
                             f" {k!r}")
        r = float(v)
        if not (math.isfinite(r) and r >= 0):
            raise ValueError(f"param_radius[{k!r}] must be non-negative and finite, but it is"
                             f" {v!r} instead")
        out[k] = r
    return out


def _unsupported(rod: Rod) -> str | None:
    """Why the rigorous integrator cannot handle this rod (None if it can)."""
    if not isinstance(rod.modulus, (CosineModulus, FourierModulus)):
        return ("a homogeneous rod is not supported: the rigorous integrator needs a"
                " periodic profile")
    if rod.params.degenerate:
        return ("|p_psi| = |p_phi| is not supported: the right-hand side has a removable"
                " 0/0 at a pole that the ball arithmetic does not regularise")
    return None


# ------------------------------------------------------------------- Taylor coefficients


def _series(values: Sequence[Any], n: int) -> Any:
    from flint import arb_series

    return arb_series(list(values)[:n], prec=n)


def _rhs(th: Any, p: Any, v: Sequence[Any] | None, einv: Any, P: _Balls) -> list[Any]:
    """The vector field (and the variational field) for arb scalars or arb series.

    ``theta' = p/E``, ``p' = F sin - N/(E sin^3)`` with ``N = (a - b c)(b - a c)``, and for
    ``V = d(theta, p)/d(theta0, p0)``: ``V_1j' = V_2j/E``, ``V_2j' = J21 V_1j`` with
    ``J21 = F c - ((a^2 + b^2 - 2 a b c)/sin^2 - 3 c N/sin^4)/E``.
    """
    s, c = th.sin_cos()
    si = 1 / s
    si2 = si * si
    a, b = P.a, P.b
    n = (a - b * c) * (b - a * c)
    out = [p * einv, P.force * s - n * einv * si2 * si]
    if v is not None:
        j21 = P.force * c - einv * ((a * a + b * b - 2 * a * b * c) * si2
                                    - 3 * c * n * si2 * si2)
        out += [v[2] * einv, v[3] * einv, j21 * v[0], j21 * v[1]]
    return out


def _einv_series(P: _Balls, s0: Any, n: int) -> Any:
    """1/E(s0 + t) as a series in t (`_Balls.modulus`)."""
    return 1 / P.modulus(_series([P.omega * s0, P.omega], n))


def _coefficients(P: _Balls, x0: Sequence[Any], s0: Any, n: int) -> list[list[Any]]:
    """Taylor coefficients 0..n-1 in t of the solution through ``x0`` at ``s = s0``.

    ``x0`` has 2 entries (the state) or 6 (the state and V, flattened row-wise). Picard
    iteration on truncated series: iteration m makes coefficient m+1 exact, so n-1
    iterations give n coefficients. Every coefficient is an interval evaluation of the exact
    coefficient function over the input balls.
    """
    einv_full = _einv_series(P, s0, n)
    var = len(x0) == 6
    xs = [_series([x], 1) for x in x0]
    for m in range(n - 1):
        length = m + 2
        einv = _series(einv_full.coeffs(), length)
        xs = [_series(x.coeffs() + [0] * (length - x.length()), length) for x in xs]
        f = _rhs(xs[0], xs[1], xs[2:] if var else None, einv, P)
        xs = [_series([x0[i]] + fi.integral().coeffs()[1:length], length)
              for i, fi in enumerate(f)]
    return [[x.coeffs()[j] if j < x.length() else 0 * x0[0] for j in range(n)] for x in xs]


def _horner(coeffs: Sequence[Any], h: Any) -> Any:
    acc = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        acc = acc * h + c
    return acc


def _unit() -> Any:
    from flint import arb

    return arb(0.5, 0.5)  # the interval [0, 1]


def _apriori(P: _Balls, w0: Sequence[Any], s0: Any, h: Any) -> list[Any] | None:
    """A box B with ``w0 + [0, h] f(B, [s0, s0 + h])`` inside B (so the solution stays in
    B over the step), by inflate-and-retry; None if none is found."""
    from flint import arb

    hh = h * _unit()
    einv = 1 / P.modulus(P.omega * (s0 + hh))

    def image(box: Sequence[Any]) -> list[Any]:
        f = _rhs(box[0], box[1], box[2:] if len(box) == 6 else None, einv, P)
        return [w + hh * fi for w, fi in zip(w0, f, strict=True)]

    box = image(w0)
    for _ in range(_MAX_INFLATIONS):
        # NOTE: epsilon-inflation (Rump): B = image(B) widened by 10% plus an absolute
        # slack, needed for components whose image is exact at the start (V_11 = 1); a
        # doubling-and-union rule never converged there, because the coupled components
        # (V_12 feeding V_22) grew at the same rate
        grown = [arb(b.mid(), 1.1 * b.rad() + 1e-15 * (1 + abs(b.mid()))) for b in box]
        try:
            box = image(grown)
        except ZeroDivisionError:
            return None
        if not all(x.is_finite() for x in box):
            return None
        if all(g.contains_interior(x) for g, x in zip(grown, box, strict=True)):
            return box
    return None


# ----------------------------------------------------------------------- one period


@dataclass
class _Path:
    """Where the rigorous integration of one period ended, and what it cost."""

    box: list[Any]  # enclosure of the image of the input set, 2 balls
    jacobian: Any  # arb_mat 2x2 enclosing dP over the input set
    steps: int
    widths: list[float]  # box width (max over coordinates) after each step


def _mat(rows: Any) -> Any:
    from flint import arb_mat

    return arb_mat([[x for x in r] for r in rows])


def _qr(b_mid: np.ndarray, r_rad: np.ndarray) -> np.ndarray:
    """Q of Lohner's QR step: columns ordered by the size of the set along them."""
    cols = np.argsort(-np.linalg.norm(b_mid, axis=0) * r_rad)
    q, _ = np.linalg.qr(b_mid[:, cols])
    return q


def _carry(image: list[Any], bmat: Any, r: list[Any], method: WrappingMethod
           ) -> tuple[Any, Any, Any]:
    """One step of a set ``y + A r`` whose image is ``image + B r`` (``image`` encloses the
    image of y, ``B = [D] A``): the new ``(y, A, r)`` with y the midpoint of ``image``.
    ``"lohner"``: A from a QR factorisation of mid(B); ``"mean-value"``: A = I."""
    from flint import arb, arb_mat

    y = [arb(v.mid()) for v in image]
    z = arb_mat([[image[0] - y[0]], [image[1] - y[1]]])
    if method == "lohner":
        bmid = np.array([[float(bmat[i, j].mid()) for j in range(2)] for i in range(2)])
        q = _qr(bmid, np.array([float(v.rad()) for v in r]))
        amat = arb_mat([[float(q[i, j]) for j in range(2)] for i in range(2)])
    else:
        amat = _mat([[1, 0], [0, 1]])
    ainv = amat.inv()
    rnew = (ainv * bmat) * arb_mat([[r[0]], [r[1]]]) + ainv * z
    return y, amat, [rnew[0, 0], rnew[1, 0]]


def _period(P: _Balls, centre: Any, radius: Any, *, taylor_order: int,
            method: WrappingMethod, steps: int | None, max_steps: int, end: Any = None) -> _Path:
    """Enclose the flow over one period (or up to ``s = end``) of the box ``centre +-
    radius`` and its Jacobian over the box."""
    from flint import arb, arb_mat

    s = arb(0)
    end = P.period if end is None else end
    y = [arb(float(c)) for c in centre]  # the set is y + A r
    amat = _mat([[1, 0], [0, 1]])
    r = [arb(0, float(rr)) if rr > 0 else arb(0) for rr in radius]
    # the Jacobian's columns j, each a set y + A r like the state
    jy = [[arb(1), arb(0)], [arb(0), arb(1)]]
    ja = [_mat([[1, 0], [0, 1]]) for _ in range(2)]
    jr = [[arb(0), arb(0)] for _ in range(2)]
    fixed_h = None if steps is None else (end - s) / steps
    widths: list[float] = []
    n = taylor_order + 1
    rem_tol = max(1e-25, 2.0 ** (20 - _flint().ctx.prec))
    h_rule = math.inf  # a cap on the next step after a remainder that was too large
    k = 0
    while True:
        if k >= max_steps:
            raise _Failure("step_limit", f"more than max_steps={max_steps} steps in one period"
                           f" (stopped at s = {float(s.mid()):.6g})")
        x = [y[i] + amat[i, 0] * r[0] + amat[i, 1] * r[1] for i in range(2)]
        ycoef = _coefficients(P, y, s, n)
        last = False
        if fixed_h is not None:
            h = fixed_h
            last = k == (steps or 0) - 1
        else:
            h_try = min(_step_size(ycoef, taylor_order), h_rule)
            h_rule = math.inf
            remaining = end - s
            if remaining.upper() <= h_try * 1.0001:
                h, last = remaining, True
            else:
                h = arb(h_try)
        for _ in range(_MAX_HALVINGS):
            b = _apriori(P, x + [arb(1), arb(0), arb(0), arb(1)], s, h)
            if b is not None:
                break
            if fixed_h is not None:
                raise _Failure("enclosure_failed", f"no a-priori enclosure for step {k + 1}"
                               f" of {steps} (s = {float(s.mid()):.6g}): use more steps")
            h, last = arb(float(h.mid()) / 2), False
        else:
            raise _Failure("step_too_small", f"no a-priori enclosure even for a step of"
                           f" {float(h.mid()):.3g} at s = {float(s.mid()):.6g}")
        hh = h * _unit()
        # the Lagrange remainder: coefficient order+1 over the enclosure B and [s, s + h]
        rem = [c[-1] * h ** (taylor_order + 1) for c in _coefficients(P, b, s + hh, n + 1)]
        big = max(float(abs(v).upper()) for v in rem[:2])
        # a remainder far below the width of the set itself buys nothing
        floor = max(rem_tol, 1e-4 * max(2 * float(v.rad()) for v in x))
        if fixed_h is None and big > floor and float(h.mid()) > 1e-6:
            # NOTE: over the whole enclosure B the high coefficient is overestimated, so
            # the step rule alone left remainders of 1e-12 at 0.82 omega0; shrinking the
            # step until the remainder is below rem_tol keeps F(c) near 1e-20
            h_rule = min(h_rule, float(h.mid()) * max(0.3, (floor / big) ** (1 / n)) * 0.9)
            continue
        xcoef = _coefficients(P, x + [arb(1), arb(0), arb(0), arb(1)], s, n)
        step_jac = [_horner(xcoef[2 + i], h) + rem[2 + i] for i in range(4)]
        dmat = arb_mat([[step_jac[0], step_jac[1]], [step_jac[2], step_jac[3]]])
        image_y = [_horner(ycoef[i], h) + rem[i] for i in range(2)]
        if method == "direct":
            new = [_horner(xcoef[i], h) + rem[i] for i in range(2)]
            y = [arb(v.mid()) for v in new]
            r = [v - yy for v, yy in zip(new, y, strict=True)]
        else:
            y, amat, r = _carry(image_y, dmat * amat, r, method)
        # NOTE: the columns of the Jacobian are carried like the set (they obey the same
        # linear map D): a plain interval product of the step Jacobians wrapped so much over
        # the 400-950 steps of the orbits near theta = 2.8 that ||I - C DF|| reached 1e3-1e14
        for j in range(2):
            if method == "direct":  # the plain interval product D (y + r)
                col = [dmat[i, 0] * (jy[j][0] + jr[j][0]) + dmat[i, 1] * (jy[j][1] + jr[j][1])
                       for i in range(2)]
                jy[j] = [arb(v.mid()) for v in col]
                jr[j] = [v - m for v, m in zip(col, jy[j], strict=True)]
            else:
                col = [dmat[i, 0] * jy[j][0] + dmat[i, 1] * jy[j][1] for i in range(2)]
                jy[j], ja[j], jr[j] = _carry(col, dmat * ja[j], jr[j], method)
        s = s + h
        k += 1
        box = [y[i] + amat[i, 0] * r[0] + amat[i, 1] * r[1] for i in range(2)]
        if not all(v.is_finite() for v in box):
            raise _Failure("blow_up", f"the enclosure is no longer finite after step {k}")
        widths.append(max(2 * float(v.rad()) for v in box))
        if last:
            cols = [[jy[j][i] + ja[j][i, 0] * jr[j][0] + ja[j][i, 1] * jr[j][1]
                     for i in range(2)] for j in range(2)]
            jac = arb_mat([[cols[0][0], cols[1][0]], [cols[0][1], cols[1][1]]])
            return _Path(box, jac, k, widths)


def _step_size(coef: list[list[Any]], taylor_order: int) -> float:
    """A step from the decay of the last two Taylor coefficients (Jorba and Zou's rule):
    ``h = rho / e^2`` with ``rho = min_n |x_n|^(-1/n)``, n = taylor_order - 1, taylor_order."""
    rho = math.inf
    for comp in coef:
        for n in (taylor_order - 1, taylor_order):
            v = float(abs(comp[n]).upper())
            if v > 0:
                rho = min(rho, v ** (-1.0 / n))
    return min(rho / math.e**2, 10.0)


# ------------------------------------------------------------------------ public results


def _bounds(x: Any) -> tuple[float, float]:
    """Outward float bounds of a ball."""
    return (math.nextafter(float(x.lower()), -math.inf),
            math.nextafter(float(x.upper()), math.inf))


@dataclass(frozen=True)
class StrobeEnclosure:
    """A rigorous enclosure of the strobe map over one period for an input box.

    Attributes
    ----------
    ok : bool
        Whether the integration reached the end of the period.
    status : str
        ``"ok"``, or the failure (``"enclosure_failed"``, ``"step_too_small"``,
        ``"step_limit"``, ``"blow_up"``, ``"unsupported"``).
    message : str
        What happened.
    box : ndarray, shape (2, 2)
        ``[[theta_lo, theta_hi], [p_lo, p_hi]]``: contains ``P(x)`` for every ``x`` in the
        input box (NaN when not ok).
    jacobian : ndarray, shape (2, 2, 2)
        ``jacobian[i, j] = (lo, hi)`` encloses ``dP_i/dx_j`` over the input box.
    steps : int
        Taylor steps taken.
    widths : ndarray, shape (steps,)
        Largest coordinate width of the enclosure after each step.
    elapsed : float
        Seconds.
    provenance : dict
    """

    ok: bool
    status: str
    message: str
    box: np.ndarray
    jacobian: np.ndarray
    steps: int
    widths: np.ndarray
    elapsed: float
    provenance: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def width(self) -> float:
        """Largest coordinate width of the ball enclosure at the end (``box`` is that
        enclosure rounded outwards to doubles, so it is never narrower than a few ulps);
        inf when not ok."""
        return float(self.widths[-1]) if self.ok else math.inf

    def contains(self, theta: Any, p_theta: Any) -> bool:
        """Whether ``(theta, p_theta)`` (floats, or any number whose ``str`` is exact
        enough, e.g. heyoka.real128) lies in ``box``."""
        return self.ok and _inside(self.box, (theta, p_theta))


def _inside(box: np.ndarray, point: Sequence[Any]) -> bool:
    import mpmath

    with mpmath.workprec(160):
        return all(mpmath.mpf(float(lo)) <= mpmath.mpf(str(v)) <= mpmath.mpf(float(hi))
                   for (lo, hi), v in zip(box, point, strict=True))


def _options(taylor_order: Any, prec: Any, steps: Any, method: Any, max_steps: Any) -> None:
    if isinstance(taylor_order, bool) or not isinstance(taylor_order, int | np.integer) \
            or taylor_order < 4:
        raise ValueError(f"taylor_order must be an integer >= 4, but it is {taylor_order!r}"
                         " instead")
    if isinstance(prec, bool) or not isinstance(prec, int | np.integer) or prec < 53:
        raise ValueError(f"prec must be an integer >= 53 (bits), but it is {prec!r} instead")
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int | np.integer)
                              or steps < 1):
        raise ValueError(f"steps must be a positive integer or None, but it is {steps!r}"
                         " instead")
    if method not in WRAPPING_METHODS:
        raise ValueError(f"method must be one of {WRAPPING_METHODS}, but it is {method!r} instead")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) \
            or max_steps < 1:
        raise ValueError(f"max_steps must be a positive integer, but it is {max_steps!r}"
                         " instead")


class _Precision:
    """Set arb's working precision and series cap, restore them afterwards."""

    def __init__(self, prec: int, cap: int) -> None:
        self.prec, self.cap = prec, cap

    def __enter__(self) -> None:
        ctx = _flint().ctx
        self.saved = ctx.prec, ctx.cap
        ctx.prec, ctx.cap = self.prec, self.cap

    def __exit__(self, *exc: Any) -> None:
        ctx = _flint().ctx
        ctx.prec, ctx.cap = self.saved


def _provenance(rod: Rod, **extra: Any) -> dict[str, Any]:
    from .._version import __version__

    m = rod.modulus
    prof: dict[str, Any] = {"kind": "homogeneous"} if m is None else {"kind": m.kind}
    if isinstance(m, CosineModulus):
        prof.update(alpha=m.alpha, omega=m.omega)
    elif isinstance(m, FourierModulus):
        prof.update(omega=m.omega, cos_coeffs=list(m.cos_coeffs),
                    sin_coeffs=list(m.sin_coeffs), amplitude=m.amplitude)
    return {"p_psi": rod.params.p_psi, "p_phi": rod.params.p_phi, "force": rod.params.force,
            "profile": prof, "kirchtaylor": __version__,
            "python-flint": _flint().__version__, **extra}


def enclose_strobe(rod: Rod, x: Sequence[float], *, radius: float | Sequence[float] = 0.0,
                   taylor_order: int = 20, prec: int = 128, steps: int | None = None,
                   method: WrappingMethod = "lohner",
                   param_radius: Mapping[str, float] | None = None, max_steps: int = 20_000,
                   period: float | None = None) -> StrobeEnclosure:
    """Rigorous enclosure of the strobe map ``P`` over one period for the box
    ``x +- radius``, and of its Jacobian over that box.

    Parameters
    ----------
    rod : Rod
        With a `CosineModulus` or a `FourierModulus` profile (a homogeneous rod gives
        ``status="unsupported"``).
    x : sequence of 2 floats
        Centre ``(theta, P_theta)`` of the input box at ``s = 0``.
    radius : float or sequence of 2 floats
        Half-widths of the input box (0: the single point x).
    taylor_order : int
        Taylor order (>= 4).
    prec : int
        arb working precision in bits.
    steps : int or None
        None: steps chosen from the decay of the Taylor coefficients; an integer: that many
        equal steps ``T/steps``.
    method : {"lohner", "mean-value", "direct"}
        Wrapping control. ``"direct"``: the Taylor polynomial evaluated on the box (no
        control); ``"mean-value"``: ``phi(X) in phi(y) + [D phi(X)] (X - y)`` with the box
        re-centred each step; ``"lohner"``: the set kept as ``y + A r`` with A from a QR
        factorisation of ``[D phi] A`` (Lohner's method).
    param_radius : mapping or None
        Radii of balls around the rod's parameters (keys among ``"p_psi", "p_phi",
        "force", "alpha", "omega", "amplitude"``; "alpha" for a cosine profile, "amplitude"
        for a Fourier one); by default the exact doubles.
    max_steps : int
        Steps allowed before ``status="step_limit"``.
    period : float or None
        Strobe at this arc length (its exact double value) instead of ``T = 2 pi / omega``
        (a ball), which is where `kirchtaylor.strobe` samples in every type.

    Returns
    -------
    StrobeEnclosure

    Raises
    ------
    TypeError
        If ``rod`` is not a Rod or ``param_radius`` is not a mapping.
    ValueError
        For a bad ``x``, ``radius``, ``taylor_order``, ``prec``, ``steps``, ``method`` or
        ``param_radius``.

    Notes
    -----
    Each step of length h from s: a box B with ``X + [0, h] f(B, [s, s + h])`` inside B
    (inflate and retry, halving h if needed) holds the solution over the step; the Taylor
    polynomial of order n of the flow and of the variational equations ``V' = Df V``
    (coefficients by Picard iteration on arb power series) plus the Lagrange remainder
    ``x^[n+1](B, [s, s + h]) h^(n+1)`` enclose the flow and its Jacobian at ``s + h``.

    Examples
    --------
    >>> import kirchtaylor as kt
    >>> enc = kt.enclose_strobe(kt.Rod.paper(1.6), (2.0, 0.0))
    >>> enc.ok, enc.width < 1e-20
    (True, True)
    """
    if not isinstance(rod, Rod):
        raise BadTypeError(f"rod must be a Rod, but it is {rod!r} instead")
    try:
        centre = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise BadTypeError(f"x must be two numbers (theta, p_theta), but it is {x!r}"
                           " instead") from None
    if centre.shape != (2,) or not np.all(np.isfinite(centre)):
        raise ValueError(f"x must be two finite numbers (theta, p_theta), but it is {x!r}"
                         " instead")
    rad = np.broadcast_to(np.asarray(radius, dtype=float), (2,))
    if not np.all(np.isfinite(rad)) or np.any(rad < 0):
        raise ValueError(f"radius must be non-negative and finite, but it is {radius!r}"
                         " instead")
    _options(taylor_order, prec, steps, method, max_steps)
    pr = _check_radius(param_radius)
    if period is not None and not (math.isfinite(float(period)) and float(period) > 0):
        raise ValueError(f"period must be positive and finite, but it is {period!r} instead")
    prov = _provenance(rod, taylor_order=taylor_order, prec=prec, steps=steps, method=method,
                       param_radius=pr, period=period)
    t0 = time.perf_counter()
    nan = np.full((2, 2), np.nan)

    def failed(status: str, message: str) -> StrobeEnclosure:
        return StrobeEnclosure(False, status, message, nan, np.full((2, 2, 2), np.nan), 0,
                               np.zeros(0), time.perf_counter() - t0, prov)

    _flint()
    why = _unsupported(rod)
    if why is not None:
        return failed("unsupported", why)
    with _Precision(prec, taylor_order + 3):
        try:
            from flint import arb

            path = _period(_Balls.of(rod, pr), centre, rad, taylor_order=taylor_order,
                           method=method, steps=steps, max_steps=max_steps,
                           end=None if period is None else arb(float(period)))
        except _Failure as exc:
            return failed(exc.status, str(exc))
        box = np.array([_bounds(v) for v in path.box])
        jac = np.array([[_bounds(path.jacobian[i, j]) for j in range(2)] for i in range(2)])
    return StrobeEnclosure(True, "ok", f"enclosed in {path.steps} steps", box, jac,
                           path.steps, np.array(path.widths), time.perf_counter() - t0, prov)


# ---------------------------------------------------------------------- the certificate

Stability = Literal["elliptic", "hyperbolic", "flip"]


@dataclass(frozen=True)
class Certificate:
    """The outcome of `certify`: what the ball arithmetic proved about a periodic orbit.

    Attributes
    ----------
    proved : bool
        The Krawczyk test passed: ``boxes`` hold exactly one period-k orbit (one solution
        of the parallel-shooting system).
    ok : bool
        Same as ``proved``.
    status : str
        ``"proved"``; or why not: ``"krawczyk_failed"`` (the box does not pass the test:
        too narrow, too wide, or without a fixed point), ``"not_converged"`` (the
        `PeriodicOrbit` did not converge), ``"unsupported"`` (profile or degenerate
        momenta), or an integration failure (``"enclosure_failed"``, ``"step_too_small"``,
        ``"step_limit"``, ``"blow_up"``).
    message : str
        One sentence: what was proved, or why nothing was.
    box : tuple of 2 (lo, hi) pairs
        The box around the orbit's strobe point ``x_0`` (theta, then P_theta) in which a
        unique orbit is proved (the tested box when not proved).
    boxes : ndarray, shape (k, 2, 2)
        The boxes of all k points ``x_0, ..., x_{k-1}``.
    enclosure : ndarray, shape (k, 2, 2)
        The Krawczyk image intersected with the boxes: a tighter enclosure of the orbit
        (NaN when not proved).
    trace : tuple (lo, hi) or None
        Encloses ``tr dP^k`` at the orbit (over the boxes); None when not computed.
    stability : {"elliptic", "hyperbolic", "flip"} or None
        Proved by the trace interval (inside (-2, 2), above 2, below -2); None when the
        interval meets +-2 or nothing was proved.
    claims : tuple of str
        What was proved, in words.
    elapsed : float
        Seconds taken.
    steps : int
        Taylor steps of the last integration of one period (the box of ``x_0``).
    radius : float
        Half-width of the tested boxes (largest coordinate).
    orbit : PeriodicOrbit
        The orbit that was certified.
    log : tuple of str
        The proof log: the settings, every integration and the Krawczyk numbers.
    provenance : dict
    """

    proved: bool
    status: str
    message: str
    box: tuple[tuple[float, float], tuple[float, float]]
    boxes: np.ndarray
    enclosure: np.ndarray
    trace: tuple[float, float] | None
    stability: Stability | None
    claims: tuple[str, ...]
    elapsed: float
    steps: int
    radius: float
    orbit: PeriodicOrbit = field(repr=False)
    log: tuple[str, ...] = field(default=(), repr=False)
    provenance: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def ok(self) -> bool:
        """The same as `proved`."""
        return self.proved

    @property
    def width(self) -> float:
        """Largest coordinate width of ``boxes``."""
        return float(np.max(self.boxes[..., 1] - self.boxes[..., 0]))

    def contains(self, theta: Any, p_theta: Any) -> bool:
        """Whether ``(theta, p_theta)`` (floats or e.g. heyoka.real128) lies in ``box``."""
        return _inside(np.array(self.box), (theta, p_theta))


def _stability(lo: Any, hi: Any) -> Stability | None:
    if lo > -2 and hi < 2:
        return "elliptic"
    if lo > 2:
        return "hyperbolic"
    if hi < -2:
        return "flip"
    return None


def _check_boxes(box: Any, k: int) -> np.ndarray:
    arr = np.asarray(box, dtype=float)
    if arr.shape == (2, 2):
        arr = arr[None]
    if arr.shape != (k, 2, 2) or not np.all(np.isfinite(arr)) \
            or np.any(arr[..., 1] <= arr[..., 0]):
        raise ValueError(f"box must be ((theta_lo, theta_hi), (p_lo, p_hi)) with lo < hi"
                         f" (shape (k, 2, 2) for a period-{k} orbit), but it is {box!r}"
                         " instead")
    return arr


def certify(po: PeriodicOrbit, *, radius: float | None = None, box: Any = None,
            taylor_order: int = 20, prec: int = 128, steps: int | None = None,
            method: WrappingMethod = "lohner", param_radius: Mapping[str, float] | None = None,
            max_steps: int = 20_000) -> Certificate:
    """Prove that a periodic orbit of the strobe map exists, is unique in a box, and has a
    given linear stability.

    Parameters
    ----------
    po : PeriodicOrbit
        From `fixed_point` or `find_fixed_points`, of any period k (parallel shooting over
        its k strobe points).
    radius : float or None
        Half-width of the box around each strobe point. None: start at 1e-12, then
        (up to three times) widen the box to a few times the Newton correction the test
        sees, or shrink it when ``||I - C DF||`` is not below 1 on it (near a fold, where
        that norm grows with the box).
    box : array_like, shape (2, 2) or (k, 2, 2), or None
        Test exactly this box (``((theta_lo, theta_hi), (p_lo, p_hi))`` per point) instead;
        its centre is where the map is evaluated.
    taylor_order, prec, steps, method, param_radius, max_steps
        As for `enclose_strobe`. With ``param_radius`` the proof holds for every parameter
        in the balls.

    Returns
    -------
    Certificate
        ``proved`` and the reason; never raises for a numerical failure.

    Raises
    ------
    TypeError
        If ``po`` is not a PeriodicOrbit.
    ValueError
        For a non-positive or non-finite ``radius``, a malformed ``box``, or a bad option.

    Notes
    -----
    With ``z = (x_0, ..., x_{k-1})`` and ``F_i(z) = P(x_i) - x_{i+1 mod k}``, the Krawczyk
    operator on the box ``Z`` with centre ``c`` is

        K(Z) = c - C F(c) + (I - C [DF(Z)]) (Z - c),   C ~ mid([DF(Z)])^-1,

    where ``F(c)`` and ``[DF(Z)]`` are rigorous enclosures (`enclose_strobe` on the points
    and on the boxes). ``K(Z)`` inside the interior of ``Z`` proves a unique zero of F in Z
    (Krawczyk 1969; Neumaier, *Interval methods for systems of equations*, 1990). The
    monodromy ``dP^k = DP(x_{k-1}) ... DP(x_0)`` is enclosed by the product of the
    Jacobians over the boxes, so its trace interval holds the orbit's trace.

    Examples
    --------
    >>> import kirchtaylor as kt
    >>> po = kt.fixed_point(kt.Rod.paper(1.6), (2.02, 0.0))
    >>> cert = kt.certify(po)
    >>> cert.proved, cert.stability
    (True, 'elliptic')
    """
    if not isinstance(po, PeriodicOrbit):
        raise BadTypeError(f"po must be a PeriodicOrbit, but it is {po!r} instead")
    if radius is not None:
        r = float(radius)
        if not (math.isfinite(r) and r > 0):
            raise ValueError(f"radius must be positive and finite, but it is {radius!r}"
                             " instead")
    k = int(po.order)
    tested = None if box is None else _check_boxes(box, k)
    _options(taylor_order, prec, steps, method, max_steps)
    pr = _check_radius(param_radius)
    rod = po.rod
    prov = _provenance(rod, taylor_order=taylor_order, prec=prec, steps=steps, method=method,
                       param_radius=pr, order=k)
    t0 = time.perf_counter()
    log: list[str] = [f"certify period-{k} orbit at theta={float(po.theta)!r},"
                      f" p_theta={float(po.p_theta)!r}; {rod.describe()}",
                      f"taylor_order={taylor_order} prec={prec} method={method} steps={steps}"
                      f" param_radius={pr}"]
    centres = (np.array([[float(v) for v in pt] for pt in po.points]) if tested is None
               else tested.mean(axis=2))
    start_r = (np.full((k, 2), 1e-12 if radius is None else float(radius)) if tested is None
               else (tested[..., 1] - tested[..., 0]) / 2)

    def result(status: str, message: str, radii: np.ndarray, *, proved: bool = False,
               trace: tuple[float, float] | None = None, stab: Stability | None = None,
               encl: np.ndarray | None = None, claims: tuple[str, ...] = (),
               n_steps: int = 0) -> Certificate:
        boxes = np.stack([centres - radii, centres + radii], axis=-1) if tested is None \
            else tested
        log.append(f"{status}: {message}")
        b0 = boxes[0]
        return Certificate(proved, status, message, ((b0[0, 0], b0[0, 1]), (b0[1, 0], b0[1, 1])),
                           boxes, np.full((k, 2, 2), np.nan) if encl is None else encl,
                           trace, stab, claims, time.perf_counter() - t0, n_steps,
                           float(np.max(radii)), po, tuple(log), prov)

    _flint()  # a clear ImportError without python-flint
    if not po.converged:
        return result("not_converged", "the periodic orbit did not converge"
                      f" ({po.message}); nothing to certify", start_r)
    why = _unsupported(rod)
    if why is not None:
        return result("unsupported", why, start_r)
    from flint import arb, arb_mat

    with _Precision(prec, taylor_order + 3):
        balls = _Balls.of(rod, pr)

        def one_period(c: np.ndarray, rr: Any) -> _Path:
            return _period(balls, c, rr, taylor_order=taylor_order, method=method,
                           steps=steps, max_steps=max_steps)

        try:
            images = [one_period(c, (0.0, 0.0)) for c in centres]
        except _Failure as exc:
            return result(exc.status, str(exc), start_r)
        n = 2 * k
        c_vec = [arb(float(v)) for v in centres.reshape(-1)]
        f_c = []
        for i in range(k):
            nxt = centres[(i + 1) % k]
            f_c += [images[i].box[j] - arb(float(nxt[j])) for j in range(2)]
        log.append("F(c) = " + ", ".join(v.str(5, radius=True) for v in f_c)
                   + f" ({images[0].steps} steps per period)")
        radii = start_r.copy()
        tries = 1 if (radius is not None or tested is not None) else 4
        for attempt in range(tries):
            try:
                paths = [one_period(c, rr) for c, rr in zip(centres, radii, strict=True)]
            except _Failure as exc:
                return result(exc.status, str(exc), radii)
            df = arb_mat(n, n)
            for i in range(k):
                j_next = 2 * ((i + 1) % k)
                for a in range(2):
                    for b in range(2):
                        df[2 * i + a, 2 * i + b] = paths[i].jacobian[a, b]
                    df[2 * i + a, j_next + a] -= 1
            mid = np.array([[float(df[i, j].mid()) for j in range(n)] for i in range(n)])
            try:
                c_inv = np.linalg.inv(mid)
            except np.linalg.LinAlgError:
                return result("krawczyk_failed", "DF is singular at the orbit (a fold:"
                              " trace = 2); the Krawczyk test cannot be set up", radii)
            cm = arb_mat([[float(v) for v in row] for row in c_inv])
            z = [arb(0, float(rr)) for rr in radii.reshape(-1)]
            newton = cm * arb_mat([[v] for v in f_c])
            contraction = arb_mat([[int(i == j) for j in range(n)] for i in range(n)]) \
                - cm * df
            kz = contraction * arb_mat([[v] for v in z])
            kx = [c_vec[i] - newton[i, 0] + kz[i, 0] for i in range(n)]
            boxes_arb = [c_vec[i] + z[i] for i in range(n)]
            inside = all(boxes_arb[i].contains_interior(kx[i]) for i in range(n))
            step_size = max(float(abs(newton[i, 0]).upper()) for i in range(n))
            norm = max(sum(float(abs(contraction[i, j]).upper()) for j in range(n))
                       for i in range(n))
            log.append(f"try {attempt + 1}: radius {float(np.max(radii)):.3g}, |C F(c)| <="
                       f" {step_size:.3g}, ||I - C DF(Z)|| <= {norm:.3g},"
                       f" K(Z) inside Z: {inside}")
            if inside:
                break
            # NOTE: near a fold (trace -> 2) C ~ DF^-1 is large and ||I - C DF(Z)|| grows
            # with the box: at 0.6 omega0, theta 2.8904 (trace 1.99976) it was 2.89 on the
            # starting radius 1e-12 and 0.029 on 1e-14. An automatic radius therefore
            # shrinks the box (to norm ~ 1/4, never below 4 Newton steps) instead of giving
            # up; a given radius or box is tested as it is.
            shrunk = radii * (0.25 / norm) if norm >= 1 else radii
            if norm >= 1 and attempt < tries - 1 and float(np.max(shrunk)) > 4 * step_size:
                radii = np.maximum(shrunk, 4 * step_size)
                continue
            if norm >= 1:
                return result("krawczyk_failed", f"the Krawczyk test failed: ||I - C DF||"
                              f" <= {norm:.3g} is not below 1 on a box of radius"
                              f" {float(np.max(radii)):.3g} (box too wide, or parameter"
                              " balls too wide)", radii)
            if attempt < tries - 1:
                radii = np.maximum(radii, 4 * step_size / (1 - norm))
        else:
            return result("krawczyk_failed", "the Krawczyk test failed: K(Z) is not inside"
                          f" Z (|C F(c)| <= {step_size:.3g} against a radius of"
                          f" {float(np.max(radii)):.3g}); the box does not hold a fixed"
                          " point, or is too narrow", radii)
        mono = paths[0].jacobian
        for i in range(1, k):
            mono = paths[i].jacobian * mono
        tr = mono[0, 0] + mono[1, 1]
        encl = np.array([[_bounds(kx[2 * i + j].intersection(boxes_arb[2 * i + j]))
                          for j in range(2)] for i in range(k)])
        trace = _bounds(tr)
        log.append(f"trace in {tr.str(10, radius=True)}; det in"
                   f" {(mono[0, 0] * mono[1, 1] - mono[0, 1] * mono[1, 0]).str(5, radius=True)}")
    stab = _stability(*trace)
    width = 2 * float(np.max(radii))
    claims = [f"exactly one period-{k} orbit in a box of width {width:.2g}"]
    words = f"a unique period-{k} orbit in the box (width {width:.2g})"
    if stab is None:
        words += f"; the trace interval [{trace[0]:.6g}, {trace[1]:.6g}] meets +-2, so the" \
                 " stability is not proved"
    else:
        claims.append(f"{stab}: trace in [{trace[0]:.10g}, {trace[1]:.10g}]")
        words += f", {stab} (trace in [{trace[0]:.12g}, {trace[1]:.12g}])"
    if pr:
        claims.append(f"for every parameter in the balls {pr}")
    return result("proved", words, radii, proved=True, trace=trace, stab=stab, encl=encl,
                  claims=tuple(claims), n_steps=paths[0].steps)


# ------------------------------------------------------------- cached certificates

#: Certificates of the main job's island centres, written by ``python -m
#: validation.certify`` (with their proof logs), read by ``kirchtaylor reproduce``.
CACHE_FILE = Path(__file__).resolve().parent.parent / "certified_centres.json"


def cached_certificates(path: str | Path | None = None) -> list[dict[str, Any]]:
    """The cached certificates (plain dicts as written by validation/certify.py); an empty
    list when there is no cache."""
    p = CACHE_FILE if path is None else Path(path)
    if not p.exists():
        return []
    return list(json.loads(p.read_text())["certificates"])


def match_certificate(entries: Sequence[Mapping[str, Any]], rod: Rod,
                      po: PeriodicOrbit) -> Mapping[str, Any] | None:
    """The cached certificate of ``po``: same rod (constants, alpha, omega/omega0), same
    period, and ``po``'s strobe point inside its box; None if there is none."""
    m = rod.modulus
    if not isinstance(m, CosineModulus) or rod.omega_ratio is None:
        return None
    for e in entries:
        prov = e.get("provenance", {})
        same_rod = (prov.get("p_psi") == rod.params.p_psi and prov.get("p_phi")
                    == rod.params.p_phi and prov.get("force") == rod.params.force
                    and prov.get("profile", {}).get("alpha") == m.alpha
                    and abs(e["omega_ratio"] - rod.omega_ratio) < 1e-9)
        if same_rod and e["order"] == po.order and _inside(np.array(e["box"]),
                                                                (po.theta, po.p_theta)):
            return e
    return None
