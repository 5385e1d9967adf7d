"""Floating-point types heyoka integrates in: double (also in SIMD batches), long double,
real128 and multiprecision ``real``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import heyoka as hy
import numpy as np

from .._checks import MAX_PREC, BadTypeError, short_repr

__all__ = ["FLOAT_TYPES", "FloatType", "resolve_fp"]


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
    """Exact decimal text of a number, so that no precision is lost on the way in.

    # NOTE: a binary float ``m / 2^k`` is written exactly as ``m 5^k e-k``. Its shortest
    # repr (``repr(0.12144641358210854)``) read in a wider type is another number: it put
    # the real128 strobe period 2e-15 away from 2 pi / omega for the double omega the rod
    # holds (found by the interval enclosures of kt.certify, which take doubles exactly).
    """
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            return str(float(v))
        num, den = v.as_integer_ratio()
        k = den.bit_length() - 1
        return f"{num * 5**k}e-{k}"
    return str(v)


def resolve_fp(fp_type: Any = float, prec: int | None = None) -> FloatType:
    """Map ``fp_type`` (float, numpy.float64, numpy.longdouble, heyoka.real128, heyoka.real
    with ``prec``) to a `FloatType`.

    Raises
    ------
    TypeError
        For a ``prec`` that is not an integer.
    ValueError
        For an unknown type, for ``heyoka.real`` without a ``prec``, a ``prec`` above
        `kirchtaylor._checks.MAX_PREC` (512 bits), or a ``prec`` given with another type.
    """
    if prec is not None and (isinstance(prec, bool) or not isinstance(prec, (int, np.integer))):
        raise BadTypeError(f"prec must be an integer (bits of mantissa), but it is"
                           f" {short_repr(prec, 40)} instead")
    if fp_type is hy.real:
        if prec is None:
            raise ValueError("fp_type=heyoka.real needs prec= (bits of mantissa)")
        p = int(prec)
        # NOTE: the Taylor order (and heyoka's compile time) grows with the precision: 256
        # bits compile in ~4 s here, 3000 bits ran for minutes (issue 21).
        top = min(MAX_PREC, hy.real_prec_max())
        if not hy.real_prec_min() <= p <= top:
            raise ValueError(f"prec must be between {hy.real_prec_min()} and {top} (bits of"
                             f" mantissa), but it is {short_repr(prec, 40)} instead")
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
    # a type object that is not one of these is a bad value; anything else a wrong type
    err = ValueError if isinstance(fp_type, type) else BadTypeError
    raise err("fp_type must be float, numpy.longdouble, heyoka.real128 or heyoka.real,"
              f" but it is {short_repr(fp_type, 60)} instead")


#: The types by name, for provenance and files.
FLOAT_TYPES: dict[str, Any] = {"double": float, "longdouble": np.longdouble,
                               "real128": hy.real128, "real": hy.real}
