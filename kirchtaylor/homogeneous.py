"""Closed forms for the homogeneous rod (E = 1), in arbitrary precision.

This stage stands apart: it imports only `kirchtaylor.model.params` and the validators'
error type, and the integrator stages import it for the helix angle, the small-oscillation
frequency and reference solutions.

Everything is computed with mpmath. Each public function takes a keyword ``dps``: with
``dps=None`` it works at a modest internal precision (30 digits plus guard digits) and
returns Python floats; with ``dps=D`` it works at ``D`` digits (plus guard digits) and
returns ``mpmath.mpf`` values rounded to ``D`` digits. The global ``mpmath.mp.dps`` is never
changed, so arithmetic on returned values runs at the caller's precision: wrap it in
``with mpmath.workdps(D):`` to keep the digits.

Notation: ``a = p_psi``, ``b = p_phi``, ``F = force``, ``c = cos(theta)``, ``u = cos(theta)``
when used as a variable, and the potential without the constant twist term,

    V(theta) = (a - b c)^2 / (2 sin^2 theta) + F c.

References
----------
.. [1] A. F. da Fonseca, C. P. Malta and M. A. M. de Aguiar, "Resonant helical
   deformations in nonhomogeneous Kirchhoff filaments", Physica A (2005).
.. [2] M. Nizette and A. Goriely, "Towards a classification of Euler-Kirchhoff
   filaments", J. Math. Phys. 40, 2830 (1999).
.. [3] A. Mielke and P. Holmes, "Spatially complex equilibria of buckled rods",
   Arch. Rational Mech. Anal. 101, 319 (1988).
"""

from __future__ import annotations

import inspect
import math
import numbers
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, TypeAlias

import mpmath
import numpy as np

from ._checks import BadTypeError, check_count, check_digits, check_real_array, short_repr
from .model.params import RodParameters

__all__ = [
    "EllipticOrbit",
    "ExactParameters",
    "Helix",
    "LocalisedOrbit",
    "elliptic_orbit",
    "force_for_theta0",
    "helix",
    "localised_orbit",
    "minima",
    "omega0",
    "omega0_eq5",
    "potential",
    "potential_derivative",
    "potential_taylor",
    "theta0",
]

#: What the closed forms take: doubles (`RodParameters`) or exact values (`ExactParameters`).
Params: TypeAlias = "RodParameters | ExactParameters"

#: A float (``dps=None``) or an ``mpmath.mpf`` (``dps=D``).
Real = Any

_DEFAULT_DPS = 30
_GUARD = 10  # extra digits carried internally, dropped when rounding the result


# --------------------------------------------------------------------------- helpers


def _check_dps(dps: Any) -> int:
    if dps is None:
        return _DEFAULT_DPS
    if isinstance(dps, bool) or not isinstance(dps, numbers.Integral):
        raise BadTypeError(f"dps must be None or a positive integer, but it is"
                           f" {short_repr(dps, 40)} instead")
    # NOTE: capped (MAX_DPS = 10^4 digits): dps=10**6 ran for hours and dps=10**30 raised
    # an OverflowError from inside mpmath (issue 21)
    if dps < 1:
        raise ValueError(f"dps must be None or a positive integer, but it is {dps!r} instead")
    return check_digits("dps", int(dps))


@contextmanager
def _working(dps: Any, extra: int = _GUARD) -> Iterator[int]:
    """Set mpmath's precision to the requested digits plus guard digits, temporarily."""
    d = _check_dps(dps)
    with mpmath.workdps(d + extra):
        yield d


def _out(x: Any, dps: int | None) -> Real:
    """Round an internal mpf to the caller's precision: float, or mpf with ``dps`` digits."""
    if dps is None:
        return float(x)
    with mpmath.workdps(dps):
        return +mpmath.mpf(x)


def _real(name: str, value: Any) -> Any:
    """``value`` as an mpf at the current precision; ValueError naming ``name`` otherwise."""
    if isinstance(value, (str, bytes)) or isinstance(value, bool):
        raise BadTypeError(f"{name} must be a real number, but it is {value!r} instead")
    try:
        v = value if isinstance(value, mpmath.mpf) else mpmath.mpf(float(value))
    except (TypeError, ValueError):
        raise BadTypeError(f"{name} must be a real number, but it is {value!r} instead"
                           ) from None
    if not mpmath.isfinite(v):
        raise ValueError(f"{name} must be finite, but it is {value!r} instead")
    return v


#: The highest Taylor order (or derivative) the series take: the recursion costs ~order^2
#: mpmath operations (500 is the Appendix command's limit too).
MAX_SERIES_ORDER = 500


def _check_order(name: str, order: Any) -> int:
    if isinstance(order, bool) or not isinstance(order, numbers.Integral):
        raise BadTypeError(f"{name} must be an integer >= 0, but it is {short_repr(order, 40)}"
                           " instead")
    if order < 0:
        raise ValueError(f"{name} must be an integer >= 0, but it is {order!r} instead")
    return check_count(name, int(order), 0, MAX_SERIES_ORDER)


def _exact(name: str, value: Any) -> Any:
    """``value`` (a float, an mpf, or a decimal string) as an mpf at the current precision
    (a float and an mpf are exact already; a decimal string is read at the working
    precision, so call this inside ``_working``)."""
    if isinstance(value, str):
        try:
            v = mpmath.mpf(value.strip())
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a real number, but it is {value!r}") from None
        return _real(name, v)
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, mpmath.mpf)):
        raise BadTypeError(f"{name} must be a real number, an mpf or a decimal string, but it is"
                        f" {value!r} instead")
    return _real(name, value)


@dataclass(frozen=True)
class ExactParameters:
    """Rod constants for the mpmath closed forms, kept exact (not rounded to doubles).

    `RodParameters` holds doubles, as the integrators need; a force found at 50 digits
    (`force_for_theta0`) loses all but ~17 of them there, so the helix then lies at
    ``theta0 + 1e-16`` instead of ``theta0``. Pass these to the functions of this module
    instead to keep every digit.

    Parameters
    ----------
    p_psi, p_phi, force : float, mpf or str
        As in `RodParameters`; a decimal string (``"0.086"``) is taken exactly, an mpf as
        it is.
    gamma0 : float
        As in `RodParameters`.

    Attributes
    ----------
    rounded : RodParameters
        The same constants rounded to doubles (validated as `RodParameters` is: a helix
        must exist), for the integrators.

    Examples
    --------
    >>> f = force_for_theta0(("0.086", "0.043"), "2.043", dps=50)
    >>> exact = ExactParameters("0.086", "0.043", f)
    >>> mpmath.nstr(theta0(exact, dps=50), 50)
    '2.043'
    """

    p_psi: Any
    p_phi: Any
    force: Any
    gamma0: float = 1.0
    rounded: RodParameters = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        with mpmath.workdps(40):
            a, b, f = (_exact(n, getattr(self, n)) for n in ("p_psi", "p_phi", "force"))
        for name in ("p_psi", "p_phi", "force"):  # strings stay strings (read when used)
            v = getattr(self, name)
            object.__setattr__(self, name, v.strip() if isinstance(v, str) else
                               v if isinstance(v, mpmath.mpf) else _real(name, v))
        object.__setattr__(self, "rounded", RodParameters(float(a), float(b), float(f),
                                                          self.gamma0))

    def values(self) -> tuple[Any, Any, Any]:
        """``(p_psi, p_phi, force)`` as mpfs at the current working precision."""
        return (_exact("p_psi", self.p_psi), _exact("p_phi", self.p_phi),
                _exact("force", self.force))

    @property
    def degenerate(self) -> bool:
        """As `RodParameters.degenerate` (of the exact values)."""
        with mpmath.workdps(60):
            a, b, _ = self.values()
            return bool(abs(a) == abs(b))

    @property
    def pole(self) -> int:
        """As `RodParameters.pole` (of the exact values)."""
        if not self.degenerate:
            return 0
        with mpmath.workdps(60):
            a, b, _ = self.values()
            return 1 if a == b else -1

    def replace(self, **changes: Any) -> ExactParameters:
        """A copy with some fields changed (validated again)."""
        fields = {k: getattr(self, k) for k in ("p_psi", "p_phi", "force", "gamma0")}
        fields.update(changes)
        return ExactParameters(**fields)


def _abf(params: RodParameters | ExactParameters) -> tuple[Any, Any, Any]:
    if isinstance(params, ExactParameters):
        return params.values()
    if not isinstance(params, RodParameters):
        raise BadTypeError(f"params must be a RodParameters or ExactParameters, but it is"
                        f" {params!r} instead")
    return mpmath.mpf(params.p_psi), mpmath.mpf(params.p_phi), mpmath.mpf(params.force)


def _polyroots(desc: list[Any], maxsteps: int, extraprec: int) -> list[Any]:
    """`mpmath.polyroots` for coefficients in descending powers, on old and new mpmath."""
    if _POLYROOTS_ASC:
        return mpmath.polyroots(desc[::-1], maxsteps=maxsteps, extraprec=extraprec, asc=True)
    return mpmath.polyroots(desc, maxsteps=maxsteps, extraprec=extraprec)


# mpmath 1.4 deprecates descending coefficient order in favour of ``asc=True``.
_POLYROOTS_ASC = "asc" in inspect.signature(mpmath.polyroots).parameters


# ----------------------------------------------------------- truncated power series


def _mul(x: list[Any], y: list[Any]) -> list[Any]:
    n = len(x)
    return [mpmath.fsum(x[j] * y[k - j] for j in range(k + 1)) for k in range(n)]


def _div(x: list[Any], y: list[Any]) -> list[Any]:
    q: list[Any] = []
    for k in range(len(x)):
        q.append((x[k] - mpmath.fsum(y[j] * q[k - j] for j in range(1, k + 1))) / y[0])
    return q


def _sincos_series(phase: Any, scale: Any, order: int) -> tuple[list[Any], list[Any]]:
    """Series in t of ``sin(phase + scale t)`` and ``cos(phase + scale t)``."""
    s0, c0 = mpmath.sin(phase), mpmath.cos(phase)
    cycle_s, cycle_c = (s0, c0, -s0, -c0), (c0, -s0, -c0, s0)
    sin_t, cos_t = [], []
    fac = mpmath.mpf(1)
    for j in range(order + 1):
        if j:
            fac = fac * scale / j
        sin_t.append(cycle_s[j % 4] * fac)
        cos_t.append(cycle_c[j % 4] * fac)
    return sin_t, cos_t


def _series(a: Any, b: Any, f: Any, theta: Any, order: int) -> list[Any]:
    """Taylor coefficients of V about ``theta``, exact to working precision.

    Uses the partial-fraction form (see `potential_taylor`), in which the half-angle
    sines and cosines carry no cancellation and a removable pole is a zero coefficient.
    """
    n = order + 1
    one = [mpmath.mpf(1)] + [mpmath.mpf(0)] * order
    sh, ch = _sincos_series(theta / 2, mpmath.mpf(1) / 2, order)
    _, cos_full = _sincos_series(theta, mpmath.mpf(1), order)
    out = [f * c for c in cos_full]
    out[0] -= b * b / 2
    for coeff, half in (((a - b) ** 2 / 8, sh), ((a + b) ** 2 / 8, ch)):
        if coeff == 0:
            continue  # removable pole: the term vanishes identically
        sq = _mul(half, half)
        if sq[0] == 0:
            raise ValueError(
                f"V is singular at theta = {mpmath.nstr(theta, 17)} for p_psi = "
                f"{mpmath.nstr(a, 17)}, p_phi = {mpmath.nstr(b, 17)}"
            )
        inv = _div(one, sq)
        for k in range(n):
            out[k] += coeff * inv[k]
    return out


def _v(a: Any, b: Any, f: Any, theta: Any) -> Any:
    try:
        return _series(a, b, f, theta, 0)[0]
    except ValueError:
        return mpmath.inf


def _is_minimum(coeffs: list[Any]) -> bool:
    """A critical point is a minimum iff its first non-zero coefficient is even and > 0."""
    scale = max(abs(c) for c in coeffs[2:]) or mpmath.mpf(1)
    tol = scale * mpmath.mpf(10) ** (-(mpmath.mp.dps - _GUARD // 2))
    for k in range(2, len(coeffs)):
        if abs(coeffs[k]) > tol:
            return k % 2 == 0 and coeffs[k] > 0
    return False


# ----------------------------------------------------------------------- potential


def potential(params: Params, theta: float, *, dps: int | None = None) -> Real:
    """The potential ``V(theta)`` of the homogeneous rod, without the constant twist term.

    Parameters
    ----------
    params : RodParameters
        Momenta ``a = p_psi``, ``b = p_phi`` and force ``F``.
    theta : float or mpf
        Polar angle of the tangent, finite (any real value; V is even and 2 pi periodic).
    dps : int, optional
        Decimal digits. None: compute at 30 digits and return a float.

    Returns
    -------
    float or mpf
        ``V(theta)``; ``inf`` at a pole where V is genuinely singular. At the regular pole
        of a degenerate rod (theta = 0 for ``a = b``, theta = pi for ``a = -b``) the
        removable singularity is evaluated by its limit.

    Raises
    ------
    ValueError
        If ``theta`` is not a finite real number or ``dps`` is not a positive integer.

    Notes
    -----
    With ``c = cos theta``,

    .. math:: V = \\frac{(a - b c)^2}{2 \\sin^2\\theta} + F c
              = -\\frac{b^2}{2} + \\frac{(a - b)^2}{8 \\sin^2(\\theta/2)}
                + \\frac{(a + b)^2}{8 \\cos^2(\\theta/2)} + F c ,

    and the second (partial-fraction) form is the one evaluated: it has no 0/0 at the
    regular pole and no cancellation in ``1 -+ cos theta``.

    References
    ----------
    .. [1] da Fonseca, Malta and de Aguiar, "Resonant helical deformations in
       nonhomogeneous Kirchhoff filaments", eq. (4).

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> round(potential(RodParameters(), 2.043), 8)
    0.00075665
    """
    with _working(dps):
        a, b, f = _abf(params)
        return _out(_v(a, b, f, _real("theta", theta)), dps)


def potential_derivative(
    params: Params, theta: float, n: int = 1, *, dps: int | None = None
) -> Real:
    """The exact ``n``-th derivative ``d^n V / d theta^n`` at ``theta``.

    Parameters
    ----------
    params : RodParameters
    theta : float or mpf
        Finite; not a singular pole.
    n : int
        Order of the derivative, ``n >= 0`` (0 gives V itself).
    dps : int, optional
        Decimal digits; None returns a float computed at 30 digits.

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 0, ``theta`` is not finite, or V is singular there.

    Notes
    -----
    ``n!`` times the ``n``-th coefficient of the truncated power series of `potential_taylor`
    about ``theta``: exact to working precision, no finite differences.

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> abs(potential_derivative(RodParameters(), theta0(RodParameters()))) < 1e-15
    True
    """
    n = _check_order("n", n)
    with _working(dps):
        a, b, f = _abf(params)
        c = _series(a, b, f, _real("theta", theta), n)
        return _out(c[n] * mpmath.factorial(n), dps)


def potential_taylor(
    params: Params,
    order: int = 6,
    *,
    dps: int | None = None,
    about: float | None = None,
) -> list[Real]:
    """Taylor coefficients ``[c0, c1, ..., c_order]`` of V about the helix angle.

    ``V(theta0 + t) = sum_k c_k t^k + O(t^(order+1))``.

    Parameters
    ----------
    params : RodParameters
    order : int
        Highest power kept, an integer ``>= 0``. Any order works: the coefficients come from
        truncated power-series arithmetic, not from numerical differentiation.
    dps : int, optional
        Decimal digits; None returns floats computed at 30 digits.
    about : float or mpf, optional
        Expansion point; default `theta0` computed at the working precision (so that
        ``c1`` vanishes to that precision).

    Returns
    -------
    list of float or mpf, length ``order + 1``

    Raises
    ------
    ValueError
        If ``order`` is not an integer ``>= 0``, ``about`` is not finite, or V is singular
        at ``about``.

    Notes
    -----
    In ``t = theta - theta0`` the series of ``sin((theta0 + t)/2)``, ``cos((theta0 + t)/2)``
    and ``cos(theta0 + t)`` are known term by term (``d^k sin x / dx^k = sin(x + k pi/2)``).
    V is assembled from them in its partial-fraction form

    .. math:: V = -\\frac{b^2}{2} + \\frac{(a - b)^2}{8 \\sin^2(\\theta/2)}
                + \\frac{(a + b)^2}{8 \\cos^2(\\theta/2)} + F \\cos\\theta

    with truncated series products and the recursive series quotient
    ``q_k = (x_k - sum_{j=1}^k y_j q_{k-j}) / y_0``. Only the expansion point carries
    rounding error; every coefficient is correct to working precision.

    For the paper's parameters the Appendix prints ``c2..c6`` to four decimals; see
    `kirchtaylor.appendix_rows` for the comparison.

    References
    ----------
    .. [1] da Fonseca, Malta and de Aguiar, "Resonant helical deformations in
       nonhomogeneous Kirchhoff filaments", Appendix.

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> [round(c, 4) for c in potential_taylor(RodParameters(), 6)[2:]]
    [0.0205, 0.0227, 0.0235, 0.0257, 0.0275]
    """
    order = _check_order("order", order)
    with _working(dps):
        a, b, f = _abf(params)
        t0 = _theta0(a, b, f) if about is None else _real("about", about)
        try:
            series = _series(a, b, f, t0, order)
        except ValueError as exc:
            if about is None:
                raise
            raise ValueError(f"about = {short_repr(about, 40)}: {exc}") from None
        return [_out(c, dps) for c in series]


# -------------------------------------------------------------------------- minima


def _newton_critical(a: Any, b: Any, f: Any, theta: Any) -> Any:
    """Polish a critical point of V by Newton's method on V'(theta) (series derivatives)."""
    tol = mpmath.mpf(10) ** (-(mpmath.mp.dps - 3))
    for _ in range(100):
        c = _series(a, b, f, theta, 2)
        if c[2] == 0:
            break
        step = c[1] / (2 * c[2])
        theta -= step
        if abs(step) <= tol * max(1, abs(theta)):
            break
    return theta


def _bracketed_roots(desc: list[Any], n: int = 4001) -> list[Any]:
    """Roots in (-1, 1) of the polynomial with descending coefficients ``desc``: sign
    changes on an ``n``-point grid, each bisected to the working precision."""
    def g(u: Any) -> Any:  # Horner (mpmath.polyval warns about descending order)
        acc = mpmath.mpf(0)
        for c in desc:
            acc = acc * u + c
        return acc

    us = [mpmath.mpf(-1) + 2 * mpmath.mpf(i) / (n - 1) for i in range(1, n - 1)]
    gs = [g(u) for u in us]
    out = []
    for i in range(len(us) - 1):
        lo, hi, glo = us[i], us[i + 1], gs[i]
        if glo == 0:
            out.append(lo)
            continue
        if (glo > 0) == (gs[i + 1] > 0):
            continue
        for _ in range(4 * mpmath.mp.prec):
            mid = (lo + hi) / 2
            if mid in (lo, hi):
                break
            if (g(mid) > 0) == (glo > 0):
                lo = mid
            else:
                hi = mid
        out.append((lo + hi) / 2)
    return out


def _interior_critical_u(a: Any, b: Any, f: Any) -> list[Any]:
    """Real roots in (-1, 1) of ``F (1 - u^2)^2 = (a - b u)(b - a u)``."""
    if a == b:
        # (1 - u)^2 [F (1 + u)^2 - a^2] = 0: the double root u = 1 is the regular pole.
        cands = [-1 + abs(a) / mpmath.sqrt(f)] if f > 0 else []
    elif a == -b:
        # (1 + u)^2 [F (1 - u)^2 + a^2] = 0: the double root u = -1 is the regular pole.
        cands = [1 - abs(a) / mpmath.sqrt(-f)] if f < 0 else []
    elif f == 0:
        cands = [r for r in (a / b if b else None, b / a if a else None) if r is not None]
    else:
        coeffs = [f, 0, -2 * f - a * b, a * a + b * b, f - a * b]
        roots = None
        for steps, extra in ((100, 2 * mpmath.mp.dps), (1000, 6 * mpmath.mp.dps)):
            try:
                roots = _polyroots(coeffs, steps, extra)
                break
            except mpmath.libmp.libhyper.NoConvergence:
                continue
        if roots is None:
            # NOTE: polyroots fails on badly scaled quartics (force = 1e-300 against
            # momenta ~0.1: the leading coefficient is 1e-300). Bracket the sign changes of
            # the quartic on (-1, 1) instead and bisect them.
            return _bracketed_roots(coeffs)
        tol = mpmath.mpf(10) ** (-(mpmath.mp.dps // 3))
        cands = [mpmath.re(r) for r in roots if abs(mpmath.im(r)) <= tol]
    return [u for u in cands if -1 < u < 1]


def _minima(a: Any, b: Any, f: Any) -> list[Any]:
    found: list[Any] = []
    for u in _interior_critical_u(a, b, f):
        th = _newton_critical(a, b, f, mpmath.acos(u))
        if 0 < th < mpmath.pi and _is_minimum(_series(a, b, f, th, 8)):
            found.append(th)
    for pole, regular in ((mpmath.mpf(0), a == b), (+mpmath.pi, a == -b)):
        if regular and _is_minimum(_series(a, b, f, pole, 8)):
            found.append(pole)
    found.sort()
    tol = mpmath.mpf(10) ** (-(mpmath.mp.dps // 2))
    unique: list[Any] = []
    for th in found:
        if not unique or th - unique[-1] > tol:
            unique.append(th)
    return unique


def _theta0(a: Any, b: Any, f: Any) -> Any:
    inner = [th for th in _minima(a, b, f) if 0 < th < mpmath.pi]
    if not inner:
        raise ValueError(
            f"V has no minimum inside (0, pi) for p_psi = {mpmath.nstr(a, 17)}, p_phi ="
            f" {mpmath.nstr(b, 17)}, force = {mpmath.nstr(f, 17)}"
        )
    return min(inner, key=lambda th: _v(a, b, f, th))


def minima(params: Params, *, dps: int | None = None) -> list[Real]:
    """Every local minimum of V on ``[0, pi]``, sorted.

    Parameters
    ----------
    params : RodParameters
    dps : int, optional
        Decimal digits; None returns floats computed at 30 digits.

    Returns
    -------
    list of float or mpf
        The helix angles inside ``(0, pi)``, plus the straight rod ``theta = 0``
        (``p_psi = p_phi``) or ``theta = pi`` (``p_psi = -p_phi``) when V is finite there
        and has a minimum.

    Notes
    -----
    With ``u = cos theta``, ``dV/dtheta = -sin(theta) dV/du`` and

    .. math:: \\frac{dV}{du} = F - \\frac{(a - b u)(b - a u)}{(1 - u^2)^2},

    so interior critical points are the real roots in ``(-1, 1)`` of the quartic
    ``F (1 - u^2)^2 = (a - b u)(b - a u)``. They are found with `mpmath.polyroots`,
    polished by Newton's method on ``V'(theta)`` and kept when the first non-vanishing
    Taylor coefficient of V beyond the linear one is of even order and positive.

    For ``a = b = M`` the quartic factors as ``(1 - u)^2 [F (1 + u)^2 - M^2]``: the double
    root ``u = 1`` is the straight rod and the helix is ``u = |M|/sqrt(F) - 1``, which lies
    in ``(-1, 1)`` exactly when ``M^2 < 4F``. The straight rod has
    ``V''(0) = M^2/4 - F``, so it is a minimum only when ``M^2 > 4F`` -- when there is no
    helix. For valid `RodParameters` (which require a helix) the straight rod is therefore
    a local *maximum* of V, the saddle that the `localised_orbit` is homoclinic to. The case
    ``a = -b`` is the mirror image ``theta -> pi - theta``, ``F -> -F``.

    **There is at most one interior critical point, and it is a minimum.** At any interior
    critical point the force is ``F = (a - b c)(b - a c)/sin^4 theta``; substituting it into
    ``V''`` (see `omega0_eq5`) gives

    .. math:: \\sin^4\\theta \\, V'' = (a^2 + b^2)(1 + 3c^2) - 2abc\\,(3 + c^2)
              \\ge (a^2 + b^2)(1 - |c|)^3 > 0

    (using ``2|ab| <= a^2 + b^2``). Every interior critical point is thus a strict minimum,
    and two minima would need a maximum between them, so the helix is unique. This is the
    paper's statement that V has a single minimum for ``|p_psi| != |p_phi|``; the code
    does not rely on it.

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> [round(t, 6) for t in minima(RodParameters())]
    [2.043]
    """
    with _working(dps):
        a, b, f = _abf(params)
        return [_out(th, dps) for th in _minima(a, b, f)]


def theta0(params: Params, *, dps: int | None = None) -> Real:
    """The helix angle: the lowest minimum of V inside ``(0, pi)``.

    Parameters
    ----------
    params : RodParameters
        `RodParameters` guarantees such a minimum exists.
    dps : int, optional
        Decimal digits; None returns a float computed at 30 digits.

    Notes
    -----
    See `minima`. For ``|p_psi| != |p_phi|`` V diverges at both poles; the paper's
    parameters have a single minimum.

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> round(theta0(RodParameters()), 12)
    2.043
    """
    with _working(dps):
        a, b, f = _abf(params)
        return _out(_theta0(a, b, f), dps)


def omega0(params: Params, *, dps: int | None = None) -> Real:
    """Small-oscillation frequency about the helix, ``sqrt(V''(theta0))``.

    Notes
    -----
    The kinetic term of the homogeneous Hamiltonian is ``P_theta^2/2`` (``E = 1``), so the
    linearised equation is ``theta'' = -V''(theta0) (theta - theta0)`` and the arc-length
    period of small oscillations is ``2 pi / omega0``. Compare `omega0_eq5`, the paper's
    expression, which is the *square* of this number.

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> round(omega0(RodParameters()), 6)
    0.202411
    """
    with _working(dps):
        a, b, f = _abf(params)
        c = _series(a, b, f, _theta0(a, b, f), 2)
        return _out(mpmath.sqrt(2 * c[2]), dps)


def omega0_eq5(params: Params, *, dps: int | None = None) -> Real:
    """The paper's eq. (5), ``p_phi^2 + 2 V(theta0) - 6 F cos(theta0)``; equals ``V''(theta0)``.

    The paper calls this ``omega0``; it is identically the curvature of the potential at the
    helix, i.e. the square of the small-oscillation frequency `omega0`.

    Notes
    -----
    Write ``u = cos theta``, ``W(u) = V``, ``N(u) = (a - b u)(a u - b)``. Then

    .. math:: W'(u) = F + \\frac{N}{(1 - u^2)^2}, \\qquad
              W''(u) = \\frac{N'}{(1 - u^2)^2} + \\frac{4 u N}{(1 - u^2)^3},

    with ``N' = a^2 + b^2 - 2 a b u``, and ``V'' = -u W' + (1 - u^2) W''``. At the helix
    ``W' = 0``, i.e. ``N = -F (1 - u^2)^2``, hence

    .. math:: V''(\\theta_0) = \\frac{a^2 + b^2 - 2 a b u}{1 - u^2} - 4 F u .

    On the other hand ``(a - b u)^2 = (a^2 + b^2 - 2 a b u) - b^2 (1 - u^2)`` gives, for
    every theta,

    .. math:: b^2 + 2 V - 6 F u = \\frac{a^2 + b^2 - 2 a b u}{1 - u^2} - 4 F u ,

    so the two agree at ``theta0`` (and only at critical points). The test suite checks it
    to 40 digits.

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> p = RodParameters()
    >>> abs(omega0_eq5(p) - omega0(p) ** 2) < 1e-15
    True
    """
    with _working(dps):
        a, b, f = _abf(params)
        t0 = _theta0(a, b, f)
        return _out(b * b + 2 * _v(a, b, f, t0) - 6 * f * mpmath.cos(t0), dps)


def force_for_theta0(
    params: RodParameters | ExactParameters | tuple[Any, Any], theta0: Any, *,
    dps: int | None = None
) -> Real:
    """The scaled force that makes ``theta0`` a helix (a minimum of V) for the given momenta.

    Parameters
    ----------
    params : RodParameters, ExactParameters or (p_psi, p_phi)
        Its ``p_psi`` and ``p_phi`` are used; a force is not needed (a pair of momenta,
        floats, mpfs or decimal strings taken exactly, is enough).
    theta0 : float, mpf or str
        The wanted helix angle, finite and strictly inside ``(0, pi)`` (a decimal string
        such as ``"2.043"`` is taken exactly).
    dps : int, optional
        Decimal digits; None returns a float computed at 30 digits.

    Returns
    -------
    float or mpf
        ``F = (a - b cos t0)(b - a cos t0) / sin^4 t0``.

    Raises
    ------
    ValueError
        If ``theta0`` is not finite or not inside ``(0, pi)``; if with that force ``theta0``
        is a critical point but not a minimum (``V''(theta0) <= 0``); or if `RodParameters`
        refuses the resulting force.

    Notes
    -----
    ``V'(theta0) = 0`` is linear in F (see `minima`). The minimum test uses the closed form
    ``V''(theta0) = (a^2 + b^2 - 2 a b c0)/sin^2 theta0 - 4 F c0`` derived in `omega0_eq5`;
    as shown in `minima` it is positive unless ``a = b = 0``, which `RodParameters` refuses,
    so in practice only the range and validity checks can fire.
    `kirchtaylor.helix_force` is the plain-float version without checks.

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> p = RodParameters()
    >>> abs(force_for_theta0(p, 2.043) - p.force) < 1e-17
    True
    >>> mpmath.nstr(force_for_theta0(("0.086", "0.043"), "2.043", dps=25), 25)
    '0.01378029143116100099166844'
    """
    if isinstance(params, tuple):
        if len(params) != 2:
            raise ValueError(f"params must be a RodParameters or a pair (p_psi, p_phi), but"
                             f" it is {params!r}")
        pair = params

        def momenta() -> tuple[Any, Any]:
            return _exact("p_psi", pair[0]), _exact("p_phi", pair[1])

        def with_force(f: Any) -> Any:
            return ExactParameters(pair[0], pair[1], f)
    else:
        _abf(params)  # type check
        given = params

        def momenta() -> tuple[Any, Any]:
            return _abf(given)[:2]

        def with_force(f: Any) -> Any:
            return given.replace(force=f if isinstance(given, ExactParameters) else float(f))
    with _working(dps):
        a, b = momenta()
        t0 = _exact("theta0", theta0)
        if not 0 < t0 < mpmath.pi:
            raise ValueError(f"theta0 must lie strictly inside (0, pi), but it is {theta0!r}"
                             " instead")
        c, s2 = mpmath.cos(t0), mpmath.sin(t0) ** 2
        f = (a - b * c) * (b - a * c) / s2**2
        curv = (a * a + b * b - 2 * a * b * c) / s2 - 4 * f * c
        if not curv > 0:
            raise ValueError(
                f"theta0 = {theta0!r} is not a minimum of V for p_psi = {mpmath.nstr(a, 17)},"
                f" p_phi = {mpmath.nstr(b, 17)}: with the force {mpmath.nstr(f, 10)} that makes it"
                f" critical, V'' = {mpmath.nstr(curv, 10)} <= 0"
            )
        try:
            with_force(f)
        except ValueError as err:
            raise ValueError(f"the force {mpmath.nstr(f, 17)} that puts the helix at theta0 ="
                             f" {theta0!r} is not valid: {err}") from None
        return _out(f, dps)


# --------------------------------------------------------------------------- helix


@dataclass(frozen=True)
class Helix:
    """Geometry of the helical equilibrium ``theta = theta0``, ``P_theta = 0``.

    Attributes
    ----------
    theta0 : float
        Angle between the tangent and the force axis e3.
    psi_rate : float
        ``psi' = (a - b cos theta0)/sin^2 theta0``: the tangent turns about e3 at this rate.
    radius, pitch : float
        ``sin(theta0)/|psi'|`` and ``2 pi |cos theta0| / |psi'|`` (axial rise per turn).
    curvature : float
        ``|psi'| sin theta0``.
    torsion : float
        Frenet torsion ``psi' cos theta0``: positive for a right-handed helix.
    handedness : str
        ``"right"`` (torsion > 0), ``"left"`` (torsion < 0) or ``"none"`` (a planar circle
        or a straight line, torsion = 0).
    axial_rate : float
        ``dz/ds = cos theta0``, the advance along e3 per unit arc length.
    """

    theta0: Real
    psi_rate: Real
    radius: Real
    pitch: Real
    curvature: Real
    torsion: Real
    handedness: str
    axial_rate: Real

    def centreline(self, s: Any) -> np.ndarray:
        """``x(s)`` with ``x(0) = 0`` and ``psi(0) = 0``, shape ``s.shape + (3,)``."""
        s = check_real_array("s", s)
        st, ct, w = math.sin(float(self.theta0)), float(self.axial_rate), float(self.psi_rate)
        if w == 0:
            xy = (st * s, np.zeros_like(s))
        else:
            xy = (st * np.sin(w * s) / w, st * (1 - np.cos(w * s)) / w)
        return np.stack([xy[0], xy[1], ct * s], axis=-1)


def helix(params: Params, *, dps: int | None = None) -> Helix:
    """The helix of the homogeneous rod and its geometry.

    Parameters
    ----------
    params : RodParameters
    dps : int, optional
        Decimal digits of the fields; None gives floats.

    Notes
    -----
    The tangent is ``d3 = (sin th cos psi, sin th sin psi, cos th)`` with ``th = theta0`` and
    ``psi = psi' s``. Integrating gives a circular helix about e3 (the force axis). For a
    curve with this unit tangent, ``x' x x'' = psi' sin th (-cos th cos psi, -cos th sin psi,
    sin th)``, of length ``|psi'| sin th`` (the curvature), and
    ``(x' x x'') . x''' = psi'^3 sin^2 th cos th``, so the torsion is
    ``(x' x x'') . x''' / |x' x x''|^2 = psi' cos th``. The sign convention is
    the usual one: positive torsion is a right-handed helix, i.e. the tangent turns
    counter-clockwise about the direction in which the curve advances.

    A zero ``psi'`` (possible only with zero force) is a straight rod: radius and pitch are
    then infinite.

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> h = helix(RodParameters())
    >>> h.handedness, round(h.radius, 4)
    ('left', 6.6913)
    """
    with _working(dps):
        a, b, f = _abf(params)
        t0 = _theta0(a, b, f)
        c, s = mpmath.cos(t0), mpmath.sin(t0)
        eps = mpmath.mpf(10) ** (-(mpmath.mp.dps - _GUARD // 2))
        num = a - b * c
        # With F = 0 and |a| < |b| the helix degenerates to a straight rod at cos = a/b,
        # where a - b c vanishes up to rounding.
        w = num / s**2 if abs(num) > eps * (abs(a) + abs(b)) else mpmath.mpf(0)
        radius = s / abs(w) if w else mpmath.inf
        pitch = 2 * mpmath.pi * abs(c) / abs(w) if w else mpmath.inf
        tau = w * c
        # NOTE: theta0 = pi/2 (a planar circle) is computed only to working precision, so a
        # torsion at rounding level counts as zero.
        flat = abs(tau) <= mpmath.mpf(10) ** (-(mpmath.mp.dps - _GUARD // 2)) * abs(w)
        hand = "none" if flat else "right" if tau > 0 else "left"
        return Helix(
            theta0=_out(t0, dps),
            psi_rate=_out(w, dps),
            radius=_out(radius, dps),
            pitch=_out(pitch, dps),
            curvature=_out(abs(w) * s, dps),
            torsion=_out(tau, dps),
            handedness=hand,
            axial_rate=_out(c, dps),
        )


# -------------------------------------------------------------- Jacobi sn, cn, dn


def _jacobi(u: np.ndarray, m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``sn, cn, dn`` of ``u`` (reduced to ``[-K, K]``) for ``0 <= m < 1``, vectorised.

    Arithmetic-geometric mean with descending Landen transformations (Abramowitz and
    Stegun 16.4); ``dn = sqrt(1 - m sn^2)`` is exact in that form for ``m < 1``.
    """
    if m == 0:
        return np.sin(u), np.cos(u), np.ones_like(u)
    a_s, c_s = [1.0], [math.sqrt(m)]
    b = math.sqrt(1.0 - m)
    while abs(c_s[-1]) > 1e-17 and len(a_s) < 60:
        a_prev = a_s[-1]
        a_s.append((a_prev + b) / 2)
        c_s.append((a_prev - b) / 2)
        b = math.sqrt(a_prev * b)
    n = len(a_s) - 1
    phi = (2.0**n) * a_s[n] * u
    for k in range(n, 0, -1):
        phi = (phi + np.arcsin(np.clip(c_s[k] / a_s[k] * np.sin(phi), -1.0, 1.0))) / 2
    sn, cn = np.sin(phi), np.cos(phi)
    return sn, cn, np.sqrt(np.maximum(0.0, 1.0 - m * sn * sn))


# --------------------------------------------------------------- elliptic orbits


@dataclass(frozen=True)
class EllipticOrbit:
    """Closed-form orbit of the homogeneous rod (the heavy-symmetric-top analogy).

    Built by `elliptic_orbit`; it passes through ``(theta, p_theta)`` at ``s = 0``.

    Attributes
    ----------
    theta, p_theta : float or mpf
        The state at ``s = 0``.
    u1, u2, u3 : float or mpf
        Roots of ``(u')^2 = 2 F (u - u1)(u - u2)(u - u3)``. ``u = cos theta`` oscillates
        between the turning points ``u1 <= u2``; the third root ``u3`` lies beyond the
        sphere (``u3 > 1`` for ``F > 0``, ``u3 < -1`` for ``F < 0``), or on the regular pole
        (``u3 = 1``) for a degenerate rod below the straight rod's level.
    energy : float or mpf
        ``h = p_theta^2/2 + V(theta)``.
    rate, modulus : float or mpf
        ``lambda`` and the parameter ``m`` of ``sn^2(lambda (s - s1) | m)``.
    phase : float or mpf
        ``s1``, the arc length at which ``u`` is at its ``sn = 0`` turning point.
    period : float or mpf
        Arc-length period of ``theta`` (of ``cos theta`` on orbits through the regular pole,
        where theta changes sign each period), ``2 K(m) / lambda``.
    psi_advance : float or mpf
        Increase of ``psi`` over one period of ``theta``.
    z_advance : float or mpf
        Increase of ``z = integral of cos theta`` over one period of ``theta``.
    p_psi, p_phi, force : float
        The rod's constants the orbit was built with.
    """

    theta: Real
    p_theta: Real
    u1: Real
    u2: Real
    u3: Real
    energy: Real
    rate: Real
    modulus: Real
    phase: Real
    period: Real
    psi_advance: Real
    z_advance: Real
    p_psi: float = field(repr=False)
    p_phi: float = field(repr=False)
    force: float = field(repr=False)
    _sign: int = field(repr=False, default=1)
    _dps: int = field(repr=False, default=_DEFAULT_DPS)
    _through_pole: bool = field(repr=False, default=False)

    # Internally the orbit is written in v = sign(F) u, for which the force is positive
    # and the turning point nearest sn = 0 is the lower one: v = v1 + (v2 - v1) sn^2.
    def _v12(self) -> tuple[float, float, float]:
        if self._sign > 0:
            return float(self.u1), float(self.u2), float(self.u3)
        return -float(self.u2), -float(self.u1), -float(self.u3)

    def _reduced(self, s: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        s = check_real_array("s", s)
        lam, m = float(self.rate), float(self.modulus)
        k = float(_ellipk_cached(self.modulus))
        tau = lam * (s - float(self.phase))
        j = np.round(tau / (2 * k))
        sn, cn, dn = _jacobi(tau - 2 * k * j, m)
        flip = np.where(np.mod(j, 2) == 0, 1.0, -1.0)  # sn, cn change sign over 2K
        return s, flip * sn, flip * cn, dn

    def _state(self, s: Any) -> tuple[np.ndarray, np.ndarray]:
        """``(theta(s), P_theta(s))`` as float arrays of the shape of ``s``."""
        _, sn, cn, dn = self._reduced(s)
        v1, v2, _ = self._v12()
        lam = float(self.rate)
        # NOTE: 1 - v = (1 - v2) + (v2 - v1) cn^2 and 1 + v = (1 + v1) + (v2 - v1) sn^2 have
        # no cancellation near the poles.
        rp = np.sqrt(np.maximum((1 + v1) + (v2 - v1) * sn * sn, 0.0))
        if self._through_pole:
            # v2 = 1 is the regular pole: the signed root sqrt(v2 - v1) cn continues theta
            # through it (theta < 0, or > pi when mirrored) and P_theta stays smooth.
            rm = math.sqrt(v2 - v1) * cn
            p = -self._sign * 2 * math.sqrt(v2 - v1) * lam * sn * dn / rp
        else:
            rm = np.sqrt(np.maximum((1 - v2) + (v2 - v1) * cn * cn, 0.0))
            dv = 2 * (v2 - v1) * lam * sn * cn * dn
            with np.errstate(invalid="ignore", divide="ignore"):
                p = np.where(rm * rp > 0, -self._sign * dv / (rm * rp), 0.0)
        # theta/2 = atan2(sqrt(1 - u), sqrt(1 + u)), with u = sign * v.
        half = np.arctan2(rm, rp) if self._sign > 0 else np.arctan2(rp, rm)
        return 2 * half, p

    def theta_at(self, s: Any) -> np.ndarray:
        """``theta(s)``; array in, float array of the same shape out.

        In ``[0, pi]``, except on orbits through the regular pole of a degenerate rod, where
        theta is continued through it (below 0 for ``p_psi = p_phi``, above pi for
        ``p_psi = -p_phi``), as Hamilton's equations do.
        """
        return self._state(s)[0]

    def p_theta_at(self, s: Any) -> np.ndarray:
        """``P_theta(s) = theta'(s) = -u'(s)/sin(theta(s))``; float array."""
        return self._state(s)[1]

    def _integral(self, s: Any, which: str) -> np.ndarray:
        """``psi(s)`` or ``z(s)`` (zero at ``s = 0``) in mpmath, one point at a time."""
        s_arr = check_real_array("s", s)
        # NOTE: the results are floats, so 20 digits leave ample margin for the quasi-periodic
        # reduction tau = 2 K j + r at large s.
        with mpmath.workdps(20):
            a, b = mpmath.mpf(self.p_psi), mpmath.mpf(self.p_phi)
            sg = self._sign
            bm = sg * b
            if sg > 0:
                v1, v2, v3 = (mpmath.mpf(x) for x in (self.u1, self.u2, self.u3))
            else:
                v1, v2, v3 = (-mpmath.mpf(x) for x in (self.u2, self.u1, self.u3))
            lam, m = mpmath.mpf(self.rate), mpmath.mpf(self.modulus)
            k, e = mpmath.ellipk(m), mpmath.ellipe(m)
            terms = []
            for coeff, den, n in ((a - bm, 1 - v1, (v2 - v1) / (1 - v1)),
                                  (a + bm, 1 + v1, -(v2 - v1) / (1 + v1))):
                if coeff != 0:
                    terms.append((coeff / den, n, mpmath.ellippi(n, m) if n != 0 else k))

            def g(tau: Any) -> Any:
                j = mpmath.nint(tau / (2 * k))
                r = tau - 2 * k * j
                # am(r) for r in [-K, K], where cn >= 0 makes atan2 unambiguous
                am = mpmath.atan2(mpmath.ellipfun("sn", r, m), mpmath.ellipfun("cn", r, m))
                if which == "psi":
                    acc = mpmath.mpf(0)
                    for c, n, pi_c in terms:
                        acc += c * (2 * j * pi_c + (mpmath.ellippi(n, am, m) if n != 0 else r))
                    return acc / (2 * lam)
                eps = 2 * j * e + mpmath.ellipe(am, m)  # integral of dn^2 from 0 to tau
                # (v2 - v1) sn^2 = (v3 - v1)(1 - dn^2): the integral of v d(tau)
                return sg * (v1 * tau + (v3 - v1) * (tau - eps)) / lam

            tau0 = -lam * mpmath.mpf(self.phase)
            g0 = g(tau0)
            out = [float(g(tau0 + lam * mpmath.mpf(float(si))) - g0) for si in s_arr.ravel()]
        return np.asarray(out, dtype=float).reshape(s_arr.shape)

    def psi_at(self, s: Any) -> np.ndarray:
        """``psi(s)`` with ``psi(0) = 0``, from incomplete elliptic integrals of the third kind.

        Evaluated point by point in mpmath (a few milliseconds each): for moderate sizes.
        """
        return self._integral(s, "psi")

    def z_at(self, s: Any) -> np.ndarray:
        """Axial coordinate ``z(s) = integral_0^s cos theta``, ``z(0) = 0``; point by point."""
        return self._integral(s, "z")


_K_CACHE: dict[float, float] = {}


def _ellipk_cached(m: Any) -> float:
    key = float(m)
    if key not in _K_CACHE:
        with mpmath.workdps(30):
            _K_CACHE[key] = float(mpmath.ellipk(mpmath.mpf(m)))
    return _K_CACHE[key]


def _cubic_roots(a: Any, bm: Any, fm: Any, h: Any, known: list[Any]) -> list[Any]:
    """Real roots of ``2 (h - fm v)(1 - v^2) - (a - bm v)^2`` (``fm > 0``), sorted.

    Known exact roots (the turning point at ``s = 0`` when ``P_theta = 0``, the regular pole
    when ``a = bm``) are divided out and the rest found in closed form, which removes the
    ill-conditioning of a nearly double root.
    """
    coeffs = [2 * fm, -2 * h - bm * bm, 2 * a * bm - 2 * fm, 2 * h - a * a]
    if not known:
        roots = None
        for steps, extra in ((200, 2 * mpmath.mp.dps), (2000, 6 * mpmath.mp.dps)):
            try:
                roots = _polyroots(coeffs, steps, extra)
                break
            except mpmath.libmp.libhyper.NoConvergence:
                continue
        if roots is None:  # pragma: no cover
            raise RuntimeError("polyroots did not converge on the turning-point cubic")
        # NOTE: for fm > 0 all three roots are real (P(-1), P(1) <= 0 <= P(v(0)),
        # P(+inf) = +inf); tiny imaginary parts are rounding.
        return sorted(mpmath.re(r) for r in roots)
    if len(known) == 2:  # Vieta: the roots sum to -c2/c3
        return sorted([known[0], known[1], -coeffs[1] / coeffs[0] - known[0] - known[1]])
    r = known[0]
    qa = coeffs[0]  # synthetic division by (v - r)
    qb = coeffs[1] + r * qa
    qc = coeffs[2] + r * qb
    disc = max(qb * qb - 4 * qa * qc, 0)  # a double root can round slightly negative
    q = -(qb + mpmath.sign(qb) * mpmath.sqrt(disc)) / 2 if qb else -mpmath.sqrt(disc) / 2
    if q == 0:
        return sorted([r, mpmath.mpf(0), mpmath.mpf(0)])
    return sorted([r, q / qa, qc / q])


def _degenerate_as_value_error(fn: Any) -> Any:
    """A ZeroDivisionError inside the closed form means the cubic's roots coincide at the
    working precision (e.g. theta = 1e-300, where cos theta rounds to 1): a bad argument."""
    import functools

    @functools.wraps(fn)
    def wrapper(params: Any, theta: Any, p_theta: Any = 0.0, **kw: Any) -> Any:
        try:
            return fn(params, theta, p_theta, **kw)
        except ZeroDivisionError:
            raise ValueError(f"theta = {short_repr(theta, 40)}, p_theta ="
                             f" {short_repr(p_theta, 40)} is too close to a pole for the closed"
                             " form at this precision (its roots coincide): raise dps or move"
                             " theta away from 0 and pi") from None

    return wrapper


@_degenerate_as_value_error
def elliptic_orbit(
    params: Params, theta: float, p_theta: float = 0.0, *, dps: int | None = None
) -> EllipticOrbit:
    """The closed-form orbit of the homogeneous rod through ``(theta, p_theta)`` at ``s = 0``.

    Parameters
    ----------
    params : RodParameters
        Momenta and force; ``force`` must be non-zero.
    theta : float or mpf
        Initial angle, strictly inside ``(0, pi)``.
    p_theta : float or mpf
        Initial ``P_theta = theta'``.
    dps : int, optional
        Decimal digits of the scalar fields; None gives floats. The turning points are found
        at twice that precision, so a nearly double root keeps its digits. The array methods
        return floats in any case.

    Returns
    -------
    EllipticOrbit

    Raises
    ------
    ValueError
        If ``theta`` is not inside ``(0, pi)`` or not finite, ``p_theta`` is not finite, the
        force is zero, or the orbit is the separatrix of the straight rod (infinite period;
        see `localised_orbit`).

    Notes
    -----
    With ``u = cos theta``, ``u' = -sin(theta) P_theta`` and ``h = P_theta^2/2 + V``,

    .. math:: (u')^2 = 2 (h - F u)(1 - u^2) - (a - b u)^2 = 2F (u - u_1)(u - u_2)(u - u_3).

    For ``F > 0`` the cubic is non-positive at ``u = +-1``, non-negative at ``u(0)`` and
    grows at ``+inf``, so ``-1 <= u1 <= u(0) <= u2 <= 1 < u3`` and

    .. math:: u(s) = u_1 + (u_2 - u_1)\\,\\mathrm{sn}^2(\\lambda (s - s_1) \\mid m), \\quad
              \\lambda = \\sqrt{F (u_3 - u_1)/2}, \\quad m = \\frac{u_2 - u_1}{u_3 - u_1}.

    The phase ``s1`` is ``-+ F(asin sqrt((u(0) - u1)/(u2 - u1)) | m) / lambda``, the sign
    chosen so that ``u'(0)`` has the sign of ``-P_theta`` (``u`` increasing is ``theta``
    decreasing). ``theta`` has period ``2 K(m)/lambda``. Splitting

    .. math:: \\psi' = \\frac{a - b u}{1 - u^2}
              = \\frac12\\Big[\\frac{a - b}{1 - u} + \\frac{a + b}{1 + u}\\Big]

    and using ``int_0^K d tau / (1 - n sn^2) = Pi(n | m)`` gives

    .. math:: \\Delta\\psi = \\frac{1}{\\lambda}\\Big[\\frac{a - b}{1 - u_1}
              \\Pi\\Big(\\frac{u_2 - u_1}{1 - u_1}\\Big| m\\Big) + \\frac{a + b}{1 + u_1}
              \\Pi\\Big(-\\frac{u_2 - u_1}{1 + u_1}\\Big| m\\Big)\\Big],

    and ``int_0^K sn^2 = (K - E)/m`` gives
    ``Delta z = (2/lambda) [u1 K + (u3 - u1)(K - E)]``. ``F < 0`` is the mirror image
    ``u -> -u``, ``b -> -b``, ``F -> -F`` (``psi'`` is unchanged, ``z`` changes sign); then
    ``u3 < -1`` and ``u`` leaves ``u(s1) = u2`` downwards.

    **The helix limit.** When ``(theta, p_theta)`` is the helix itself, ``u1 = u2`` and
    the formulas stay valid with ``m = 0``: ``theta`` is constant, the period is the limit
    ``pi/lambda = 2 pi/omega0`` of small oscillations, ``psi_advance = psi' * period`` and
    ``z_advance = cos(theta0) * period``.

    For ``a = b`` an orbit above the straight rod's level (``h > F``) passes through the
    regular pole ``theta = 0`` (``u2 = 1``). ``theta_at`` continues theta through it to
    negative values, as Hamilton's equations do, so theta alternates sign from one
    ``period`` to the next while ``cos theta`` (and the tangent, with ``psi`` continuous)
    has the stated period. The mirror case ``a = -b`` continues through ``theta = pi``.

    References
    ----------
    .. [1] M. Nizette and A. Goriely, "Towards a classification of Euler-Kirchhoff
       filaments", J. Math. Phys. 40, 2830 (1999).
    .. [2] P. F. Byrd and M. D. Friedman, Handbook of Elliptic Integrals for Engineers
       and Scientists (Springer, 1971).

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> p = RodParameters()
    >>> o = elliptic_orbit(p, 2.1)
    >>> round(float(o.theta_at(0.0)), 12), round(float(o.theta_at(o.period)), 9)
    (2.1, 2.1)
    """
    a, b, f = _abf(params)
    d = _check_dps(dps)
    if f == 0:
        raise ValueError("elliptic_orbit needs a non-zero force, but force = 0.0")
    with mpmath.workdps(2 * d + _GUARD):
        th = _real("theta", theta)
        p = _real("p_theta", p_theta)
        if not 0 < th < mpmath.pi:
            raise ValueError(f"theta must lie strictly inside (0, pi), but it is {theta!r}"
                             " instead")
        sg = 1 if f > 0 else -1
        bm, fm = sg * b, abs(f)
        u = mpmath.cos(th)
        v0 = sg * u
        h = p * p / 2 + _v(a, b, f, th)
        known = [v0] if p == 0 else []
        if a == bm:
            known.append(mpmath.mpf(1))
        v1, v2, v3 = _cubic_roots(a, bm, fm, h, known)
        if v3 - v2 <= mpmath.mpf(10) ** (-d):
            raise ValueError(
                f"the orbit through theta = {theta!r}, p_theta = {p_theta!r} is the separatrix"
                " of the straight rod (infinite period); use localised_orbit"
            )
        # Which roots bracket v0: for fm > 0 the bounded motion is [v1, v2].
        v0c = min(max(v0, v1), v2)
        lam = mpmath.sqrt(fm * (v3 - v1) / 2)
        m = (v2 - v1) / (v3 - v1)
        k, e = mpmath.ellipk(m), mpmath.ellipe(m)
        if v2 > v1:
            w = (v0c - v1) / (v2 - v1)
            tau0 = mpmath.ellipf(mpmath.asin(mpmath.sqrt(min(max(w, 0), 1))), m)
        else:
            tau0 = mpmath.mpf(0)
        dv0 = -sg * mpmath.sin(th) * p  # v'(0)
        tau_start = tau0 if dv0 >= 0 else -tau0
        period = 2 * k / lam
        psi = mpmath.mpf(0)
        for coeff, den, n in ((a - bm, 1 - v1, (v2 - v1) / (1 - v1)),
                              (a + bm, 1 + v1, -(v2 - v1) / (1 + v1))):
            if coeff != 0:
                psi += coeff / den * (mpmath.ellippi(n, m) if n != 0 else k)
        psi /= lam
        z = sg * 2 * (v1 * k + (v3 - v1) * (k - e)) / lam
        if sg > 0:
            u1, u2, u3 = v1, v2, v3
        else:
            u1, u2, u3 = -v2, -v1, -v3

        def o(x: Any) -> Real:
            return _out(x, dps)

        return EllipticOrbit(
            theta=o(th), p_theta=o(p), u1=o(u1), u2=o(u2), u3=o(u3), energy=o(h),
            rate=o(lam), modulus=o(m), phase=o(-tau_start / lam), period=o(period),
            psi_advance=o(psi), z_advance=o(z),
            p_psi=params.p_psi, p_phi=params.p_phi, force=params.force, _sign=sg, _dps=d,
            _through_pole=bool(a == bm and v2 == 1),
        )


# ------------------------------------------------------------- localised orbit


@dataclass(frozen=True)
class LocalisedOrbit:
    """The homoclinic orbit of the straight rod (``|p_psi| = |p_phi|``), built by
    `localised_orbit`.

    Attributes
    ----------
    p_psi, force : float
        ``M`` and ``F`` of the rod.
    pole : int
        +1: straight rod at ``theta = 0`` (``p_psi = p_phi``); -1: at ``theta = pi``
        (``p_psi = -p_phi``, mirror image).
    u0 : float or mpf
        ``M^2/(2|F|) - 1``; ``cos theta(0) = pole * u0`` (the extreme excursion).
    W : float or mpf
        ``sqrt(4|F| - M^2)``, the exponential rate of approach to the straight rod.
    """

    p_psi: float
    force: float
    pole: int
    u0: Real
    W: Real

    def _t(self, s: Any) -> tuple[np.ndarray, np.ndarray]:
        x = float(self.W) * check_real_array("s", s) / 2
        return np.tanh(x), 1 / np.cosh(x)

    def theta_at(self, s: Any) -> np.ndarray:
        """``theta(s)``; tends to the straight rod as ``|s| -> inf``. Float array."""
        _, sech = self._t(s)
        # 1 - v = (1 - u0) sech^2: theta/2 = asin(sqrt((1 - u0)/2) sech) keeps its relative
        # accuracy as theta -> 0, where acos(v) would lose every digit.
        half = np.arcsin(math.sqrt((1 - float(self.u0)) / 2) * sech)
        return 2 * half if self.pole > 0 else np.pi - 2 * half

    def p_theta_at(self, s: Any) -> np.ndarray:
        """``P_theta(s) = theta'(s)``; float array."""
        tanh, sech = self._t(s)
        u0 = float(self.u0)
        one_plus_v = (1 + u0) + (1 - u0) * tanh * tanh
        dth = -float(self.W) * math.sqrt(1 - u0) * tanh * sech / np.sqrt(one_plus_v)
        return dth * self.pole

    def psi_rate_at(self, s: Any) -> np.ndarray:
        """``psi'(s) = M/(1 + v)`` with ``v = pole * cos theta``; float array."""
        tanh, _ = self._t(s)
        u0 = float(self.u0)
        return self.p_psi / ((1 + u0) + (1 - u0) * tanh * tanh)

    def psi_at(self, s: Any) -> np.ndarray:
        """``psi(s) = M s/2 + sign(M) atan((W/|M|) tanh(W s/2))``, ``psi(0) = 0``."""
        s = check_real_array("s", s)
        m, w = self.p_psi, float(self.W)
        return m * s / 2 + math.copysign(1.0, m) * np.arctan(w / abs(m) * np.tanh(w * s / 2))

    def z_at(self, s: Any) -> np.ndarray:
        """``z(s) = pole * (s - 2 (1 - u0) tanh(W s/2) / W)``, ``z(0) = 0``."""
        s = check_real_array("s", s)
        w = float(self.W)
        return self.pole * (s - 2 * (1 - float(self.u0)) * np.tanh(w * s / 2) / w)


def localised_orbit(params: Params, *, dps: int | None = None) -> LocalisedOrbit:
    """The localised (homoclinic) solution of a rod with ``p_psi = p_phi = M``.

    Parameters
    ----------
    params : RodParameters
        Needs ``|p_psi| = |p_phi|``; `RodParameters` already guarantees ``M^2 < 4 |F|`` with
        the sign of F that makes the regular pole a saddle. ``p_psi = -p_phi`` gives the
        mirror image about ``theta = pi/2``.
    dps : int, optional
        Decimal digits of ``u0`` and ``W``; None gives floats.

    Raises
    ------
    ValueError
        If ``|p_psi| != |p_phi|``.

    Notes
    -----
    For ``a = b = M`` the straight rod ``theta = 0`` has ``V(0) = F`` and
    ``V''(0) = M^2/4 - F < 0``: it is a saddle of the ``(theta, P_theta)`` plane. On its
    level ``h = F`` the cubic of `elliptic_orbit` becomes
    ``(u')^2 = 2F (1 - u)^2 (u - u0)``, ``u0 = M^2/(2F) - 1``, solved by

    .. math:: u(s) = u_0 + (1 - u_0) \\tanh^2(W s / 2), \\quad W = \\sqrt{4F - M^2},

    since ``W^2 = 2F (1 - u0)``. Then ``psi' = (a - b u)/(1 - u^2) = M/(1 + u)``, which
    integrates to ``psi = M s/2 + sign(M) atan((W/|M|) tanh(W s/2))``, and
    ``z = s - 2 (1 - u0) tanh(W s/2)/W``. ``theta(0) = acos(u0)`` is the largest
    excursion; ``theta -> 0`` like ``exp(-W |s|/2)``. This is the orbit whose
    transversal intersections under perturbation give Mielke and Holmes' spatial chaos.

    References
    ----------
    .. [1] A. Mielke and P. Holmes, "Spatially complex equilibria of buckled rods",
       Arch. Rational Mech. Anal. 101, 319 (1988).

    Examples
    --------
    >>> from kirchtaylor import RodParameters
    >>> o = localised_orbit(RodParameters(p_psi=0.1, p_phi=0.1, force=0.01))
    >>> round(o.u0, 12), round(o.W, 12)
    (-0.5, 0.173205080757)
    """
    if not isinstance(params, RodParameters):
        raise BadTypeError(f"params must be a RodParameters, but it is {params!r} instead")
    if not params.degenerate:
        raise ValueError(
            "localised_orbit needs |p_psi| = |p_phi|, but p_psi ="
            f" {params.p_psi!r} and p_phi = {params.p_phi!r}"
        )
    with _working(dps):
        m2, fm = mpmath.mpf(params.p_psi) ** 2, abs(mpmath.mpf(params.force))
        u0 = m2 / (2 * fm) - 1
        w = mpmath.sqrt(4 * fm - m2)
        return LocalisedOrbit(
            p_psi=params.p_psi, force=params.force, pole=params.pole,
            u0=_out(u0, dps), W=_out(w, dps),
        )
