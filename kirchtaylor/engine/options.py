"""The integration options every verb shares, validated and documented once."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import MAX_STEPS, BadTypeError, check_count, check_positive, short_repr
from .fp import FloatType, resolve_fp

__all__ = ["MAX_THREADS", "Options"]

#: Most worker threads a call may ask for (each keeps an integrator copy).
MAX_THREADS = 1024


@dataclass(frozen=True)
class Options:
    """How orbits are integrated: precision, step budget, parallelism.

    Parameters
    ----------
    tol : float, optional
        heyoka's relative-and-absolute Taylor tolerance; default the type's epsilon. Must be
        positive and below 1.
    fp_type : type
        ``float`` (default), ``numpy.longdouble``, ``heyoka.real128``, or ``heyoka.real``
        with ``prec``.
    prec : int, optional
        Bits of mantissa, with ``fp_type=heyoka.real`` only.
    max_steps : int, optional
        Budget of Taylor steps per orbit; an orbit over budget ends with status
        "max-steps". Each verb documents its default (10,000 steps per period of
        integration, over ten times what the paper's fastest orbits need).
    batch : bool, optional
        SIMD batch integrators (double only). Default: when the orbits fill a batch.
    threads : int, optional
        Worker threads (heyoka releases the GIL while stepping); 1 runs in this thread.
        Default: one per core when there is more than one work item. Results do not
        depend on it.

    Attributes
    ----------
    fp : FloatType
        The resolved floating-point type (from ``fp_type`` and ``prec``).

    Raises
    ------
    TypeError
        For a ``max_steps``, ``threads`` or ``prec`` that is not an integer, or a ``tol``
        that is not a real number.
    ValueError
        For ``tol`` outside (0, 1) or below a thousandth of the type's epsilon, an
        unknown ``fp_type``, ``prec`` without ``heyoka.real``, a count below 1, or
        ``batch=True`` with a type other than double.
    """

    tol: float | None = None
    fp_type: Any = float
    prec: int | None = None
    max_steps: int | None = None
    batch: bool | None = None
    threads: int | None = None
    fp: FloatType = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "fp", resolve_fp(self.fp_type, self.prec))
        if self.tol is not None:
            object.__setattr__(self, "tol", check_tol(self.tol))
            # NOTE: heyoka's Taylor order grows like -log(tol)/2: tol = 1e-300 in double asks
            # for order ~350 (minutes of compilation, no accuracy beyond epsilon). A thousandth
            # of epsilon is the floor (tol = 1e-16 in double is still taken).
            if self.tol < self.fp.eps * 1e-3:
                raise ValueError(f"tol must be at least a thousandth of the epsilon of"
                                 f" {self.fp.name} ({self.fp.eps * 1e-3:.3g}), but it is"
                                 f" {self.tol!r}: a smaller one buys no accuracy and raises"
                                 " the Taylor order without bound")
        for name, top in (("max_steps", MAX_STEPS), ("threads", MAX_THREADS)):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, check_count(name, v, 1, top))
        if self.batch is not None and not isinstance(self.batch, (bool, np.bool_)):
            raise BadTypeError(f"batch must be True, False or None, but it is"
                               f" {short_repr(self.batch, 40)} instead")
        if self.batch and self.fp.name != "double":
            raise ValueError(f"batch=True needs fp_type=float, not {self.fp.name}")


def check_tol(tol: Any) -> float | None:
    """``tol`` as a float in (0, 1), or None."""
    if tol is None:
        return None
    v = check_positive("tol", tol)
    if not v < 1 or not math.isfinite(v):
        raise ValueError(f"tol must be below 1 (a relative tolerance), but it is {tol!r}"
                         " instead")
    return v
