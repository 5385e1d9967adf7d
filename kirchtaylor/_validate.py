"""Validators shared by the verbs: messages name the argument and quote the bad value."""

from __future__ import annotations

from typing import Any

import heyoka as hy
import numpy as np

from ._params import check_finite
from ._system import FloatType

__all__ = ["check_count", "check_initial", "check_positive", "check_tol", "failure_text",
           "outcome_status"]


def check_initial(initial: Any, fp: FloatType, *, name: str = "initial") -> np.ndarray:
    """``initial`` as an (n, 2) array of ``fp``; raise ValueError for bad shapes or values."""
    try:
        arr = np.asarray(initial, dtype=object)
    except Exception as exc:  # pragma: no cover - numpy raises on ragged input
        raise ValueError(f"{name} must be an array of (theta, p_theta) pairs: {exc}") from None
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] == 0:
        raise ValueError(f"{name} must have shape (n, 2) with n >= 1, but its shape is"
                         f" {np.shape(initial)} instead")
    try:
        out = fp.array(arr).reshape(arr.shape)
        finite = np.isfinite(out.astype(float))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must contain real numbers, but it is {initial!r}") from None
    if not finite.all():
        i = int(np.argwhere(~finite)[0][0])
        raise ValueError(f"{name} must be finite, but row {i} is {arr[i].tolist()!r}")
    return out


def check_count(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, but it is {value!r} instead")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, but it is {value!r} instead")
    return int(value)


def check_positive(name: str, value: Any) -> float:
    """``value`` as a positive finite float; ValueError naming ``name`` otherwise."""
    v = check_finite(name, value)
    if not v > 0:
        raise ValueError(f"{name} must be positive and finite, but it is {value!r} instead")
    return v


def check_tol(tol: Any) -> float | None:
    return None if tol is None else check_positive("tol", tol)


def outcome_status(outcome: Any) -> str:
    if outcome == hy.taylor_outcome.time_limit:
        return "ok"
    if outcome == hy.taylor_outcome.err_nf_state:
        return "non-finite"
    if outcome == hy.taylor_outcome.step_limit:
        return "max-steps"
    return f"stopped ({outcome})"  # pragma: no cover - no terminal events are installed


def failure_text(status: str, s: float, detail: str = "") -> str:
    """One line saying how an orbit ended and where."""
    what = {"non-finite": "the state became non-finite",
            "max-steps": "the step budget (max_steps) ran out",
            "pole": "theta left (0, pi)"}.get(status, status)
    return f"{what}{detail} near s = {s:.10g}"
