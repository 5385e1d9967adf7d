"""Strobe maps spread over a `concurrent.futures.Executor` in blocks of orbits.

heyoka releases the GIL while it steps, but the event method's callback (one Python call per
strobe point) and the runner's bookkeeping hold it, so worker threads of one process
serialise on them. Worker processes do not: `strobe` hands each block of orbits to an
executor's worker (e.g. a ``ProcessPoolExecutor``), which compiles its integrators once
(heyoka's disk cache makes that cheap) and returns the block's `StrobeMap`.

Every orbit is integrated by the same compiled integrator as in one process (the SIMD
choice is made once for the whole run and kept by every block) and a batch's lanes do not
mix, so the merged map equals the one-worker map bit for bit.
"""

from __future__ import annotations

import re
from concurrent.futures import Executor
from dataclasses import replace
from typing import Any

import numpy as np

from ..engine.runner import split_orbits

__all__ = ["split_orbits", "strobe_blocks"]

_ORBIT = re.compile(r"^orbit (\d+):")


def _renumber(msg: str, orbits: np.ndarray) -> str:
    """A block's message with the orbit numbered in the whole run (``orbits``: the block's
    orbit indices)."""
    return _ORBIT.sub(lambda m: f"orbit {int(orbits[int(m.group(1))])}:", msg, count=1)


def strobe_blocks(executor: Executor, rod: Any, x0: np.ndarray, n_periods: int, *,
                  block: int | None, lanes: int, options: dict[str, Any]) -> Any:
    """`strobe` of the orbits ``x0`` (validated, shape (n, 2)) run block by block on
    ``executor`` and merged; ``options`` are strobe's keyword arguments (one thread per
    block, the run's SIMD choice)."""
    from .strobe import StrobeMap, strobe

    opts: dict[str, Any] = {**options, "threads": 1, "batch": lanes > 1, "executor": None}
    blocks = split_orbits(x0.shape[0], block, lanes)
    futures = [executor.submit(strobe, rod, x0[idx], n_periods, **opts) for idx in blocks]
    parts = [f.result() for f in futures]
    first = parts[0]
    # the blocks hold batches dealt out in turn: back to the orbits' order
    back = np.argsort(np.concatenate(blocks), kind="stable")
    messages = [_renumber(m, idx) if m else m
                for idx, p in zip(blocks, parts, strict=True) for m in p.messages]

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(p, name) for p in parts])[back]

    merged: StrobeMap = replace(first, points=cat("points"), status=cat("status"),
                                messages=tuple(messages[i] for i in back), steps=cat("steps"),
                                min_step=cat("min_step"), max_step=cat("max_step"))
    return merged
