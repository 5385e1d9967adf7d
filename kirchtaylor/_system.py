"""Hamilton's equations as heyoka expressions, and the per-process cache of integrators.

Every number (momenta, force, strobe frequency, profile coefficients) is a runtime
parameter, so one compiled integrator per (profile structure, regular pole, kind,
floating-point type, tolerance, batch size) serves any sweep. heyoka's own JIT cache makes a
second compilation in the same process cheap too; the dictionary here also skips building
the expressions and the decomposition.

Parameter layout: ``par[0] = p_psi``, ``par[1] = p_phi``, ``par[2] = force``,
``par[3] = strobe angular frequency``, ``par[4:] = profile values``.
"""

from __future__ import annotations

import copy
import math
import platform
import threading
from dataclasses import dataclass
from typing import Any, Literal

import heyoka as hy
import numpy as np

from ._rod import Rod

__all__ = ["FloatType", "Spec", "integrator", "pack_pars", "provenance", "resolve_fp"]

Kind = Literal["map", "shape", "var"]
_N_FIXED_PARS = 4


@dataclass(frozen=True)
class FloatType:
    """A floating-point type heyoka integrates in."""

    name: str  # "double", "longdouble", "real128", "real"
    hy_type: Any  # what heyoka's fp_type= takes
    prec: int  # bits of mantissa
    eps: float

    def array(self, values: Any) -> np.ndarray:
        """``values`` as a 1-D numpy array of this type (floats, strings, mpf or arrays)."""
        flat = list(np.asarray(values, dtype=object).ravel())
        if self.name == "real":
            out = [v if isinstance(v, hy.real) and v.prec == self.prec
                   else hy.real(_text(v), self.prec) for v in flat]
            return np.array(out, dtype=hy.real)
        if self.name == "real128":
            return np.array([v if isinstance(v, hy.real128) else hy.real128(_text(v))
                             for v in flat], dtype=hy.real128)
        if self.name == "longdouble":
            return np.array([np.longdouble(_text(v)) for v in flat], dtype=np.longdouble)
        return np.array([float(v) for v in flat], dtype=np.float64)

    def scalar(self, value: Any) -> Any:
        return self.array([value])[0]

    def pi(self) -> Any:
        """pi rounded to this type."""
        if self.name == "double":
            return math.pi
        import mpmath

        with mpmath.workprec(self.prec + 16):
            return self.scalar(mpmath.nstr(mpmath.pi, int(self.prec * 0.302) + 6))

    def period(self, omega: float) -> Any:
        """``2 pi / omega`` computed in this type (omega exact as given)."""
        return 2 * self.pi() / self.scalar(omega)


def _text(v: Any) -> str:
    """Exact decimal text of a number, so no precision is lost on the way in."""
    if isinstance(v, (float, np.floating)) and not isinstance(v, np.longdouble):
        return repr(float(v))
    if isinstance(v, np.longdouble):
        return np.format_float_positional(v, unique=True) if np.isfinite(v) else str(float(v))
    return str(v)


def resolve_fp(fp_type: Any = float, prec: int | None = None) -> FloatType:
    """Map ``fp_type`` (float, numpy.float64, numpy.longdouble, heyoka.real128, heyoka.real
    with ``prec``) to a `FloatType`.

    Raises
    ------
    ValueError
        For an unknown type, for ``heyoka.real`` without a ``prec``, or a ``prec`` given with
        another type.
    """
    if fp_type is hy.real:
        if prec is None:
            raise ValueError("fp_type=heyoka.real needs prec= (bits of mantissa)")
        p = int(prec)
        if not hy.real_prec_min() <= p <= hy.real_prec_max():
            raise ValueError(f"prec must be between {hy.real_prec_min()} and"
                             f" {hy.real_prec_max()}, but it is {prec!r} instead")
        return FloatType("real", hy.real, p, 2.0 ** (1 - p))
    if prec is not None:
        raise ValueError(f"prec= applies only to fp_type=heyoka.real, not to {fp_type!r}")
    if fp_type in (float, np.float64):
        return FloatType("double", float, 53, float(np.finfo(np.float64).eps))
    if fp_type is np.longdouble:
        fi = np.finfo(np.longdouble)
        return FloatType("longdouble", np.longdouble, int(fi.nmant) + 1, float(fi.eps))
    if fp_type is hy.real128:
        return FloatType("real128", hy.real128, 113, 2.0**-112)
    raise ValueError("fp_type must be float, numpy.longdouble, heyoka.real128 or heyoka.real,"
                     f" but it is {fp_type!r} instead")


@dataclass(frozen=True)
class Spec:
    """What fixes a compiled integrator."""

    structure: tuple[Any, ...]  # the profile's structure, ("none",) when homogeneous
    pole: int  # regularised pole: +1 (theta = 0), -1 (theta = pi), 0 none
    kind: Kind  # "map": (theta, p); "shape": + psi, x, y, z, W; "var": map + Jacobian
    fp: FloatType
    tol: float | None  # None: the type's epsilon
    batch: int = 1  # SIMD lanes (double only)
    strobe_event: bool = False  # non-terminal event at s = 2 pi k / par[3]


def _n_profile_values(structure: tuple[Any, ...]) -> int:
    if structure[0] in ("none", "cosine"):
        return 0 if structure[0] == "none" else 2
    return 1 + 2 * structure[1]


def _profile_expressions(structure: tuple[Any, ...], s: Any) -> tuple[Any, Any]:
    if structure[0] == "none":
        return hy.expression(1.0), hy.expression(0.0)
    from ._profiles import CosineModulus, FourierModulus

    proto: Any = (CosineModulus(alpha=0.0, omega=1.0) if structure[0] == "cosine"
                  else FourierModulus(omega=1.0, cos_coeffs=(0.0,) * structure[1]))
    pars = [hy.par[_N_FIXED_PARS + i] for i in range(_n_profile_values(structure))]
    return proto.expressions(pars, s)


def pole_terms(a: Any, b: Any, c: Any, s_: Any, pole: int) -> tuple[Any, Any, Any]:
    """``(E psi', the wall force E (P_theta' - F s_), the bending term E (H - P^2/2E - F c))``
    with the 0/0 at a regular pole removed; for heyoka expressions and numpy arrays alike.

    ``pole = 0``: ``(a - b c)/s_^2, (a - b c)(b - a c)/s_^3, (a - b c)^2/(2 s_^2)``;
    ``pole = +1`` (a = b): ``a/(1 + c), a^2 s_/(1 + c)^2, a^2 (1 - c)/(2 (1 + c))``;
    ``pole = -1`` (a = -b): ``a/(1 - c), -a^2 s_/(1 - c)^2, a^2 (1 + c)/(2 (1 - c))``.
    """
    if pole == 0:
        q = a - b * c
        return q / s_**2, q * (b - a * c) / s_**3, q**2 / (2 * s_**2)
    if pole == 1:
        return a / (1 + c), a**2 * s_ / (1 + c) ** 2, a**2 * (1 - c) / (2 * (1 + c))
    return a / (1 - c), -(a**2) * s_ / (1 - c) ** 2, a**2 * (1 + c) / (2 * (1 - c))


def rhs(structure: tuple[Any, ...], pole: int, kind: Kind) -> list[tuple[Any, Any]]:
    """The ODE system as (variable, right-hand side) pairs.

    Notes
    -----
    With ``a = p_psi``, ``b = p_phi``, ``c = cos theta``, ``s_ = sin theta``::

        theta' = p / E,  p' = F s_ - (a - b c)(b - a c)/(E s_^3),  psi' = (a - b c)/(E s_^2)
        x' = (s_ cos psi, s_ sin psi, c),  W' = dH/ds = -(E'/E^2)(p^2/2 + (a - b c)^2/(2 s_^2))

    (the "shape" kind integrates psi and x scaled by a runtime parameter, see below).

    For ``a = b`` (pole = +1) the 0/0 at theta = 0 is removed exactly:
    ``(a - b c)/s_^2 = a/(1 + c)`` and ``(a - b c)(b - a c)/s_^3 = a^2 s_/(1 + c)^2``; for
    ``a = -b`` (pole = -1) likewise with ``1 - c`` and the opposite sign.
    """
    th, p = hy.make_vars("theta", "p_theta")
    a, b, force = hy.par[0], hy.par[1], hy.par[2]
    e, de = _profile_expressions(structure, hy.time)
    c, s_ = hy.cos(th), hy.sin(th)
    psi_rate_e, wall, bend = pole_terms(a, b, c, s_, pole)
    inv_e = 1.0 / e
    sys = [(th, p * inv_e), (p, force * s_ - wall * inv_e)]
    if kind == "shape":
        # NOTE: heyoka's error control is relative to the largest state component, and psi,
        # x, y, z grow like s: unscaled, they would loosen the tolerance on theta and P_theta
        # by the length of the rod. They are integrated as c psi, c x, c y, c z with the
        # runtime parameter c = 1/length (the last parameter), which keeps them O(1).
        scale = hy.par[_N_FIXED_PARS + _n_profile_values(structure)]
        psi_c, x, y, z, w = hy.make_vars("psi_c", "x_c", "y_c", "z_c", "W")
        psi = psi_c / scale
        sys += [
            (psi_c, scale * psi_rate_e * inv_e),
            (x, scale * s_ * hy.cos(psi)),
            (y, scale * s_ * hy.sin(psi)),
            (z, scale * c),
            (w, -de * inv_e**2 * (p**2 / 2 + bend)),
        ]
    return sys


_CACHE: dict[Spec, Any] = {}
_LOCK = threading.Lock()


def _build(spec: Spec) -> Any:
    plain = rhs(spec.structure, spec.pole, "map" if spec.kind == "var" else spec.kind)
    strobe_ev = hy.sin(hy.par[3] * hy.time / 2)
    # heyoka wants exactly as many values as the system reads (a homogeneous rod without a
    # strobe event never reads par[3])
    used = hy.get_params([r for _, r in plain] + ([strobe_ev] if spec.strobe_event else []))
    n_pars = 1 + max(int(str(q)[1:]) for q in used)
    sys: Any = hy.var_ode_sys(plain, hy.var_args.vars, order=1) if spec.kind == "var" else plain
    fp = spec.fp
    dim = 2 if spec.kind != "shape" else 7
    kw: dict[str, Any] = {}
    if spec.tol is not None:
        kw["tol"] = fp.scalar(spec.tol) if spec.batch == 1 else spec.tol
    if spec.batch > 1:
        if fp.name != "double":
            raise ValueError("batch mode is available for double precision only")
        state = np.zeros((dim, spec.batch))
        state[0] = 1.0
        if spec.strobe_event:
            kw["nt_events"] = [hy.nt_event_batch(strobe_ev, _BatchRecorder())]
        return hy.taylor_adaptive_batch(
            sys, state, pars=np.ones((n_pars, spec.batch)), **kw
        )
    if spec.strobe_event:
        kw["nt_events"] = [hy.nt_event(strobe_ev, _Recorder(), fp_type=fp.hy_type)]
    if fp.name == "real":
        kw["prec"] = fp.prec
    state0 = fp.array([1.0] + [0.0] * (dim - 1))
    return hy.taylor_adaptive(sys, state0, pars=fp.array([1.0] * n_pars), fp_type=fp.hy_type,
                              **kw)


_LOCAL = threading.local()


def integrator(spec: Spec, *, fresh: bool = False) -> Any:
    """This thread's integrator for ``spec``, compiled once per process.

    The same object is handed out again to the same thread, so a caller must set time,
    state and parameters before each use (every verb does). ``fresh=True`` returns a
    private copy instead.

    # NOTE: a deep copy costs ~0.7 ms, more than integrating one period, so reusing one
    # integrator per thread is what keeps Newton iterations and chunked runs cheap.
    """
    with _LOCK:
        proto = _CACHE.get(spec)
        if proto is None:
            proto = _CACHE[spec] = _build(spec)
    if fresh:
        return copy.deepcopy(proto)
    mine = _LOCAL.__dict__.setdefault("integrators", {})
    ta = mine.get(spec)
    if ta is None:
        ta = mine[spec] = copy.deepcopy(proto)
    return ta


def spec_for(rod: Rod, kind: Kind, fp: FloatType, tol: float | None, *, batch: int = 1,
             strobe_event: bool = False) -> Spec:
    structure = ("none",) if rod.modulus is None else rod.modulus.structure
    return Spec(structure, rod.params.pole, kind, fp, tol, batch, strobe_event)


def pack_pars(rod: Rod, strobe_omega: float | None, n: int | None = None) -> list[float]:
    """The runtime parameters of ``rod`` in the layout the compiled systems read (the
    first ``n`` of them: an integrator's ``len(ta.pars)``)."""
    p = rod.params
    w = strobe_omega if strobe_omega is not None else 1.0
    vals = () if rod.modulus is None else rod.modulus.values
    return [p.p_psi, p.p_phi, p.force, w, *vals][:n]


class _Recorder:
    """Non-terminal event callback: records the dense output at s = k T exactly.

    # NOTE: heyoka locates the zero of sin(omega s / 2) to about one ulp of s; the callback
    # snaps to the exact strobe time k T (T in the integrator's own type) and evaluates the
    # dense output there, so the strobe points do not inherit the root-finding error, which
    # grows with s.
    """

    def __init__(self) -> None:
        self.setup(None, 1.0, 0)

    def setup(self, out: Any, period: Any, k0: int) -> None:
        self.out, self.period, self.k0 = out, period, k0
        self._period_f: Any = float(period)

    def __call__(self, ta: Any, t: Any, d_sgn: Any) -> None:
        k = round(float(t) / self._period_f)
        i = k - self.k0
        if self.out is not None and 0 <= i < self.out.shape[0]:
            self.out[i] = ta.update_d_output(k * self.period)[:2]


class _BatchRecorder(_Recorder):
    """The same for a SIMD batch: one call per lane, ``period`` an array over lanes."""

    def setup(self, out: Any, period: Any, k0: int) -> None:
        # plain floats: numpy scalar arithmetic costs more than the rest of the callback
        self.out, self.k0 = out, k0
        self.period = self._period_f = [float(p) for p in np.ravel(period)]
        self._times = np.zeros(len(self._period_f))

    def __call__(self, ta: Any, t: Any, d_sgn: Any, lane: int = 0) -> None:
        k = round(t / self._period_f[lane])
        i = k - self.k0
        if self.out is not None and 0 <= i < self.out.shape[0]:
            # the other lanes' values are evaluated too but not read
            np.copyto(self._times, ta.time)
            self._times[lane] = k * self._period_f[lane]
            self.out[i, lane] = ta.update_d_output(self._times)[:2, lane]


def versions() -> dict[str, str]:
    import mpmath

    from . import __version__

    return {"kirchtaylor": __version__, "heyoka": hy.__version__, "numpy": np.__version__,
            "mpmath": mpmath.__version__, "python": platform.python_version()}


def fp_of(prov: dict[str, Any]) -> tuple[Any, int | None]:
    """``(fp_type, prec)`` of the run a provenance dict describes, for `resolve_fp`."""
    name = prov.get("fp_type", "double")
    types = {"double": float, "longdouble": np.longdouble, "real128": hy.real128,
             "real": hy.real}
    return types[name], (prov.get("prec") if name == "real" else None)


def provenance(rod: Rod, fp: FloatType, tol: Any, **extra: Any) -> dict[str, Any]:
    """What produced a result: the rod, the profile, tolerance, precision and versions."""
    p = rod.params
    prof: dict[str, Any] = {"kind": "homogeneous"}
    if rod.modulus is not None:
        prof = {"kind": rod.modulus.kind,
                **{k: v for k, v in vars(rod.modulus).items() if not k.startswith("_")}}
    return {"p_psi": p.p_psi, "p_phi": p.p_phi, "force": p.force, "gamma0": p.gamma0,
            "profile": prof, "tol": float(tol), "fp_type": fp.name, "prec": fp.prec,
            **versions(), **extra}
