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

__all__ = ["BadTypeError", "check_count", "check_finite", "check_initial", "check_positive",
           "check_fits",
           "check_theta_inside", "short_repr"]


class BadTypeError(TypeError, ValueError):
    """An argument of the wrong type (a TypeError; also a ValueError, as before 0.2)."""


def short_repr(value: Any, limit: int = 120) -> str:
    """``repr(value)`` cut to ``limit`` characters (a bad 10^5-row array is not quoted
    whole)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[: limit - 20]}... ({len(text)} characters)"


def check_finite(name: str, value: Any) -> float:
    """``value`` as a finite float; `BadTypeError` for a non-number (strings and booleans
    included), ValueError for NaN or infinity, both naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise BadTypeError(f"{name} must be a real number, but it is {short_repr(value)}"
                           " instead")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, but it is {value!r} instead")
    return v


#: The largest count any argument may have: it must fit a signed 64-bit integer (HDF5
#: attributes, heyoka's step budgets) with room for sums.
MAX_COUNT = 2**62


def check_count(name: str, value: Any, minimum: int, maximum: int = MAX_COUNT) -> int:
    """``value`` as an int in ``[minimum, maximum]`` (`BadTypeError` for a non-integer)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise BadTypeError(f"{name} must be an integer, but it is {short_repr(value)} instead")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, but it is {value!r} instead")
    if value > maximum:
        raise ValueError(f"{name} must be <= {maximum:.3g}, but it is {value!r} instead")
    return int(value)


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
        if isinstance(v, (bool, np.bool_, str, bytes)):
            raise BadTypeError(f"{name} must contain real numbers, but it contains {v!r}")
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
