"""Validators shared by every stage: messages name the argument and quote the bad value.

This module imports nothing from the rest of the package. A value of the wrong type raises
`BadTypeError`, which is both a TypeError and (for code written against earlier releases,
which raised ValueError) a ValueError.
"""

from __future__ import annotations

import math
import numbers
import os
from typing import Any

import numpy as np

__all__ = ["MAX_DPS", "MAX_ORBIT_ORDER", "MAX_PERIODS", "MAX_POINTS", "MAX_PREC", "MAX_STEPS",
           "BadTypeError", "check_choice",
           "check_count", "check_digits", "check_finite", "check_fits", "check_flag",
           "check_initial", "check_instance", "check_positive", "check_range", "check_real_array",
           "check_reals", "check_parallel", "check_path", "check_callback",
           "check_theta_inside", "short_repr", "KirchtaylorDeprecationWarning", "deprecated"]


class BadTypeError(TypeError, ValueError):
    """An argument of the wrong type (a TypeError; also a ValueError, as before 0.2)."""


class KirchtaylorDeprecationWarning(DeprecationWarning):
    """A deprecated name or form of kirchtaylor's own API (the test suite turns these into
    errors, so that the project's callers keep to the current API)."""


def deprecated(message: str, stacklevel: int = 2) -> None:
    """Warn with `KirchtaylorDeprecationWarning`, attributed ``stacklevel`` frames above
    the caller of this function (as `warnings.warn` counts them from its caller)."""
    import warnings

    warnings.warn(message, KirchtaylorDeprecationWarning, stacklevel=stacklevel + 1)


def short_repr(value: Any, limit: int = 120) -> str:
    """``repr(value)`` cut to ``limit`` characters (a bad 10^5-row array is not quoted
    whole)."""
    text = repr(value)
    if "\n" in text:  # numpy arrays print on many lines: one line, runs of blanks as one
        text = " ".join(text.split())
    return text if len(text) <= limit else f"{text[: limit - 20]}... ({len(text)} characters)"


def check_finite(name: str, value: Any) -> float:
    """``value`` as a finite float; `BadTypeError` for a non-number (strings and booleans
    included), ValueError for NaN or infinity, both naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise BadTypeError(f"{name} must be a real number, but it is {short_repr(value, 60)}"
                           " instead")
    try:
        v = float(value)
    except (OverflowError, TypeError, ValueError):  # an int beyond a double's range
        raise ValueError(f"{name} must be finite, but it is {short_repr(value, 60)}"
                         " instead") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, but it is {value!r} instead")
    return v


#: The largest count any argument may have: it must fit a signed 64-bit integer (HDF5
#: attributes, heyoka's step budgets) with room for sums.
MAX_COUNT = 2**62


# NOTE: caps on the work one argument can ask for. Each bounds a call that would otherwise run
# for hours or exhaust memory before any result (issue 21: certify(steps=10**6), dps=10**6,
# prec=3000 compiled for minutes); they are far above what any computation here needs.
#: Most mpmath digits (``dps``) any function takes: 10^4 digits is the CLI's Appendix limit.
MAX_DPS = 10_000
#: Most bits of mantissa (``prec``) for ``fp_type=heyoka.real``: the Taylor order grows
#: with the precision (~0.35 per bit) and so does the compile time (order 90 at 256 bits).
MAX_PREC = 512
#: Most strobe periods one call integrates (10^9 periods: ~10^12 Taylor steps).
MAX_PERIODS = 10**9
#: Most Taylor steps per orbit a step budget may allow.
MAX_STEPS = 10**12
#: Most points along one branch or locus (each costs Newton iterations over whole orbits).
MAX_POINTS = 10**6
#: The longest period k (in strobe periods) of a periodic orbit: each Newton iteration
#: integrates k periods with the variational equations.
MAX_ORBIT_ORDER = 1000


def _plain(value: Any) -> str:
    """``value`` for a one-line message (a long array is cut)."""
    return short_repr(value, 60)


def check_count(name: str, value: Any, minimum: int, maximum: int = MAX_COUNT) -> int:
    """``value`` as an int in ``[minimum, maximum]`` (`BadTypeError` for a non-integer)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise BadTypeError(f"{name} must be an integer, but it is {_plain(value)} instead")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, but it is {_plain(value)} instead")
    if value > maximum:
        raise ValueError(f"{name} must be <= {maximum:.3g}, but it is {_plain(value)} instead")
    return int(value)


def check_digits(name: str, value: Any, maximum: int = MAX_DPS) -> int:
    """Decimal digits ``value`` as an int in ``[1, maximum]``."""
    return check_count(name, value, 1, maximum)


def check_choice(name: str, value: Any, choices: Any) -> str:
    """``value`` as one of the strings ``choices`` (`BadTypeError` for a non-string)."""
    if not isinstance(value, str):
        raise BadTypeError(f"{name} must be one of {tuple(choices)}, but it is {_plain(value)}"
                           " instead")
    if value not in choices:
        raise ValueError(f"{name} must be one of {tuple(choices)}, but it is {value!r}"
                         " instead")
    return value


def check_flag(name: str, value: Any) -> bool:
    """``value`` as a bool (True or False only: ``progress=object()`` is an error)."""
    if not isinstance(value, (bool, np.bool_)):
        raise BadTypeError(f"{name} must be True or False, but it is {_plain(value)} instead")
    return bool(value)


def check_instance(name: str, value: Any, types: Any, what: str) -> Any:
    """``value`` unchanged if it is an instance of ``types``; `BadTypeError` naming ``what``
    (e.g. "a Rod") otherwise."""
    if not isinstance(value, types):
        raise BadTypeError(f"{name} must be {what}, but it is {_plain(value)} instead")
    return value


def check_range(name: str, value: Any, *, lo: float | None = None, hi: float | None = None,
                ) -> tuple[float, float]:
    """``value`` as a pair ``(a, b)`` of finite floats with ``a < b`` (within ``[lo, hi]``
    when given)."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise BadTypeError(f"{name} must be a pair (min, max), but it is {_plain(value)}"
                           " instead")
    if len(value) != 2:
        raise ValueError(f"{name} must be a pair (min, max), but it has {len(value)}"
                         f" items: {_plain(value)}")
    a, b = (check_finite(name, v) for v in value)
    if not a < b:
        raise ValueError(f"{name} must have min < max, but it is {_plain(value)}")
    if (lo is not None and a < lo) or (hi is not None and b > hi):
        raise ValueError(f"{name} must lie within [{lo}, {hi}], but it is {_plain(value)}")
    return a, b


def _holds_bool(value: Any) -> bool:
    """Whether a nested list holds a boolean (numpy reads [True, 0.5] as [1.0, 0.5])."""
    return any(isinstance(v, (bool, np.bool_)) for v in np.asarray(value, dtype=object).ravel())


def check_real_array(name: str, value: Any) -> np.ndarray:
    """``value`` (a number or an array of any shape) as a float array of finite numbers;
    `BadTypeError` for strings, bytes, booleans, complex numbers or objects."""
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise BadTypeError(f"{name} must be real numbers, but it is {_plain(value)} instead")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers, but it is"
                         f" {_plain(value)}") from None
    if arr.dtype.kind not in "iuf" or (arr.size <= 10_000 and isinstance(value, (list, tuple))
                                        and _holds_bool(value)):
        raise BadTypeError(f"{name} must be real numbers, but it is {_plain(value)} instead")
    out = arr.astype(float)
    if not np.isfinite(out).all():
        raise ValueError(f"{name} must be finite, but it holds {out[~np.isfinite(out)][0]!r}")
    return out


def check_parallel(executor: Any, block: Any) -> int | None:
    """An ``executor`` (anything with ``submit``, or None) and a ``block`` size (orbits per
    task, None or an int >= 1); ``block`` is checked even without an executor."""
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise BadTypeError(f"executor must be a concurrent.futures.Executor (with .submit) or"
                           f" None, but it is {_plain(executor)} instead")
    return None if block is None else check_count("block", block, 1)


def check_path(name: str, value: Any) -> Any:
    """A file path: a str or an os.PathLike (`BadTypeError` otherwise)."""
    if not isinstance(value, (str, os.PathLike)):
        raise BadTypeError(f"{name} must be a file path (str or os.PathLike), but it is"
                           f" {_plain(value)} instead")
    return value


def check_callback(name: str, value: Any) -> Any:
    """None or a callable."""
    if value is not None and not callable(value):
        raise BadTypeError(f"{name} must be callable or None, but it is {_plain(value)}"
                           " instead")
    return value


def check_reals(name: str, value: Any, *, min_size: int = 0) -> np.ndarray:
    """``value`` as a 1-D float array of finite numbers (`BadTypeError` for strings, bytes,
    booleans, complex numbers or objects)."""
    if isinstance(value, (str, bytes)):
        raise BadTypeError(f"{name} must be a sequence of real numbers, but it is"
                           f" {_plain(value)} instead")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of real numbers, but it is"
                         f" {_plain(value)}") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.dtype.kind not in "iuf":
        raise BadTypeError(f"{name} must be a sequence of real numbers, but it is"
                           f" {_plain(value)} instead")
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, but its shape is {arr.shape}")
    if arr.size < min_size:
        what = "a non-empty sequence" if min_size == 1 else f"at least {min_size} values"
        raise ValueError(f"{name} must be {what} of real numbers, but it has {arr.size}")
    out = arr.astype(float)
    if not np.isfinite(out).all():
        i = int(np.argmin(np.isfinite(out)))
        raise ValueError(f"{name} must be finite, but item {i} is {out[i]!r}")
    return out


def check_positive(name: str, value: Any) -> float:
    """``value`` as a positive finite float; ValueError naming ``name`` otherwise."""
    v = check_finite(name, value)
    if not v > 0:
        raise ValueError(f"{name} must be positive and finite, but it is {value!r} instead")
    return v


def check_initial(initial: Any, fp: Any, *, name: str = "initial", pairs: bool = True
                  ) -> np.ndarray:
    """``initial`` as an (n, 2) array of the type ``fp`` (a `FloatType`).

    One pair ``(theta, p_theta)`` is taken as n = 1. With ``pairs=False`` exactly one pair
    is expected (and the message says so).
    """
    if isinstance(initial, (str, bytes)):
        raise BadTypeError(f"{name} must be an array of (theta, p_theta) pairs, but it is"
                           f" {short_repr(initial, 60)}")
    try:
        arr = np.asarray(initial, dtype=object)
    except (TypeError, ValueError) as exc:  # ragged input
        raise ValueError(f"{name} must be an array of (theta, p_theta) pairs: {exc}") from None
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    want = ("shape (n, 2) with n >= 1" if pairs else
            "shape (2,), one (theta, p_theta) pair (not shape (n, 2) of many)")
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] == 0 or (
            not pairs and arr.shape[0] != 1):
        raise ValueError(f"{name} must have {want}, but its shape is {np.shape(initial)}"
                         " instead")
    for v in arr.ravel():
        if isinstance(v, (bool, np.bool_, str, bytes, complex)):
            raise BadTypeError(f"{name} must contain real numbers, but it contains"
                               f" {short_repr(v, 40)}")
    try:
        out = fp.array(arr).reshape(arr.shape)
        finite = np.isfinite(out.astype(float))
    except (TypeError, ValueError):
        raise BadTypeError(f"{name} must contain real numbers, but it is"
                           f" {short_repr(initial)}") from None
    if not finite.all():
        i = int(np.argwhere(~finite)[0][0])
        raise ValueError(f"{name} must be finite, but row {i} is {arr[i].tolist()!r}")
    return out


def check_theta_inside(name: str, x: np.ndarray, pole: int) -> None:
    """Refuse starts on or beyond a singular pole.

    With ``|p_psi| != |p_phi|`` (``pole = 0``) both poles are walls, so theta must lie in
    (0, pi); with ``p_psi = p_phi`` (``pole = +1``) theta = 0 is regular and only theta =
    +-pi is refused, with ``p_psi = -p_phi`` (``pole = -1``) theta = pi is regular and only
    theta = 0 or 2 pi is.
    """
    th = x[:, 0].astype(float)
    lo, hi = {0: (0.0, math.pi), 1: (-math.pi, math.pi), -1: (0.0, 2 * math.pi)}[pole]
    bad = ~((th > lo) & (th < hi))
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"{name} must have {lo:.6g} < theta < {hi:.6g} (theta is singular"
                         f" there for these momenta), but row {i} has theta = {th[i]!r}")


def memory_bytes() -> int:
    """Physical memory of this machine in bytes (a large number when it cannot be read)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return 1 << 50


def check_fits(what: str, nbytes: float) -> None:
    """Refuse up front a request whose arrays need more than half the physical memory.

    ``what`` names the request (e.g. ``"n_samples = 1000000000"``); ``nbytes`` is its
    estimated size. Without this a numpy MemoryError (or an hour of swapping) comes later,
    after the work has started.
    """
    have = memory_bytes()
    if nbytes > have / 2:
        raise ValueError(f"{what} needs about {nbytes / 2**30:.3g} GiB of memory, more than"
                         f" half of this machine's {have / 2**30:.3g} GiB: ask for less")
