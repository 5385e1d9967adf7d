"""The one chunk runner: many orbits through one compiled integrator, scalar or SIMD batch,
with per-orbit step accounting, the failing-lane redo, thread fan-out and step budgets.

A verb hands `propagate` the orbits' states at the start of a chunk and either an end time
(with the strobe event recording every ``s = k T`` on the way) or a time grid; it gets back,
orbit by orbit, a `Segment` saying how that orbit's integration ended, where, and what it
recorded. The `Ledger` keeps each orbit's status, message and step statistics across chunks.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any

import heyoka as hy
import numpy as np

from .._checks import check_count, check_flag
from .compiled import Spec, checkout
from .fp import FloatType

__all__ = ["STEPS_PER_PERIOD", "Ledger", "Segment", "cancellable", "choose_batch",
           "default_step_budget", "outcome_status", "progress_bar", "propagate",
           "split_orbits", "step_callback", "thread_pool"]

#: Default step budget per period of integration (orbits of the paper's rod take 18 to ~700
#: per period at tol = eps, the most for fast bounces near the poles).
STEPS_PER_PERIOD = 10_000


_STOP: ContextVar[threading.Event | None] = ContextVar("kirchtaylor_stop", default=None)


@contextmanager
def cancellable(stop: threading.Event) -> Iterator[None]:
    """Integrations started in this context (this thread) end soon after ``stop`` is set:
    each orbit then ends with the status "stopped (...cb_stop)".

    "Soon": a propagation runs its first `SLICE_SECONDS` of CPU without a step callback (so
    a short one costs what it costs outside this context), and from then on checks the flag
    at every Taylor step; a propagation started once the flag is set stops at its first.
    For interactive callers (the explorer's stop button): the numbers of an integration that
    is not stopped are unchanged, bit for bit (heyoka's step callback only reads the flag,
    and a propagation done again starts from the same state).
    """
    token = _STOP.set(stop)
    try:
        yield
    finally:
        _STOP.reset(token)


def step_callback() -> dict[str, Any]:
    """``{"callback": ...}`` for heyoka's ``propagate_*`` when the calling context is
    `cancellable`, else ``{}`` (no callback, no cost)."""
    stop = _STOP.get()
    return {} if stop is None else _stop_callback(stop)


def _stop_callback(stop: threading.Event) -> dict[str, Any]:
    # NOTE: checked at every step, and the GIL is taken for it: about 0.3-1 us, against
    # ~1.4 us of CPU for a 4-lane SIMD step of the strobe map (48 orbits x 300 periods: 0.73
    # CPU s bare, 0.85-0.97 with this callback; more wall time still when two worker threads
    # and a server queue for the GIL). `propagate` therefore installs it only after a first
    # attempt without it ran out of `SLICE_SECONDS`.
    return {"callback": lambda ta: not stop.is_set()}


#: CPU seconds a cancellable propagation may run without the per-step stop callback: a
#: propagation expected to take longer (steps x this spec's measured cost per step) is
#: tried first with that many steps and no callback, and, if unfinished, done again from
#: its start with the callback (the same numbers: neither ``max_steps`` nor the callback
#: changes a step). Bounds the time from a stop to the end of the propagation, and what a
#: long propagation pays for being stoppable.
SLICE_SECONDS = 0.08
_STEP_COST: dict[Spec, float] = {}  # CPU seconds per Taylor step, the last measured


def _attempts(spec: Spec, stop: threading.Event | None, ms: int
              ) -> list[tuple[int, dict[str, Any]]]:
    """(max_steps, extra keywords) of the attempts at one propagation of budget ``ms``:
    the last one is final."""
    if stop is None:
        return [(ms, {})]
    # an unmeasured spec: a guess near this system's cost (1.7 us per 8-lane batch step)
    cap = max(1000, int(SLICE_SECONDS / _STEP_COST.get(spec, 2e-6)))
    if stop.is_set() or cap >= ms:
        return [(ms, _stop_callback(stop) if stop.is_set() else {})]
    return [(cap, {}), (ms, _stop_callback(stop))]


def _measured(spec: Spec, cpu: float, steps: int) -> None:
    if steps >= 100:
        _STEP_COST[spec] = cpu / steps


def default_step_budget(n_periods: float) -> int:
    """``STEPS_PER_PERIOD`` per period, and never fewer than that."""
    return int(STEPS_PER_PERIOD * (math.ceil(n_periods) + 1))


def split_orbits(n: int, block: int | None, lanes: int, *, per_core: int = 2
                 ) -> list[np.ndarray]:
    """Blocks of ``n`` orbit indices for an executor: SIMD batches of ``lanes`` neighbouring
    orbits, dealt out in turn (block j gets batches j, j + m, j + 2m, ... of m blocks), at
    most ``block`` orbits each (rounded up to whole batches); by default about ``per_core``
    blocks per core (fewer tasks leave a core idle at the end, more cost a pickled result
    each).

    # NOTE: dealt, not cut into contiguous runs: the cost of an orbit follows its initial
    # condition (18 to 181 Taylor steps per period across the paper's maps), so contiguous
    # blocks of a line of initial conditions differ in cost and the last one keeps a worker
    # busy alone. The batches are the one-thread run's, so the numbers do not change.
    """
    if block is None:
        block = max(1, -(-n // (per_core * (os.cpu_count() or 1))))
    block = check_count("block", block, 1)
    block = -(-block // lanes) * lanes
    batches = [np.arange(i, min(n, i + lanes)) for i in range(0, n, lanes)]
    m = -(-len(batches) // (block // lanes))
    return [np.concatenate(batches[j::m]) for j in range(m)]


def choose_batch(fp: FloatType, n: int, batch: bool | None) -> int:
    """SIMD lanes for ``n`` orbits: heyoka's recommended width when the type is double and
    the orbits fill at least one batch (``batch=None``), or as ``batch`` says."""
    lanes = hy.recommended_simd_size()
    if batch is None:
        batch = fp.name == "double" and n >= lanes and lanes > 1
    if batch and fp.name != "double":
        raise ValueError(f"batch=True needs fp_type=float, not {fp.name}")
    return lanes if batch else 1


def outcome_status(outcome: Any) -> str:
    """heyoka's outcome of a propagation as an orbit status (`results.ORBIT_STATUSES`)."""
    if outcome in (hy.taylor_outcome.time_limit, hy.taylor_outcome.success):
        return "ok"
    if outcome == hy.taylor_outcome.err_nf_state:
        return "non-finite"
    if outcome == hy.taylor_outcome.step_limit:
        return "max-steps"
    return f"stopped ({outcome})"  # pragma: no cover - no terminal events are installed


def failure_text(status: str, s: float, detail: str = "") -> str:
    """One line saying how an orbit ended and where."""
    from ..results import ORBIT_STATUSES

    return f"{ORBIT_STATUSES.get(status, status)}{detail} near s = {s:.10g}"


class Ledger:
    """Per-orbit bookkeeping over a run: status, message, steps, extreme step sizes.

    ``ids`` number the orbits in messages (their place in the whole run).
    """

    def __init__(self, n: int, ids: np.ndarray | None = None) -> None:
        self.status = np.array(["ok"] * n, dtype=object)
        self.messages = [""] * n
        self.steps = np.zeros(n, dtype=np.int64)
        self.min_step = np.full(n, np.inf)
        self.max_step = np.zeros(n)
        self.ids = np.arange(n) if ids is None else ids

    def alive(self) -> np.ndarray:
        return np.flatnonzero(self.status == "ok")

    def record(self, i: int, seg: Segment, s_shift: float = 0.0) -> bool:
        """Account ``seg`` to orbit ``i``; False (and the orbit failed) unless it ended
        well. ``s_shift`` turns the chunk's local arc length into the run's."""
        self.steps[i] += seg.steps
        if seg.steps:
            self.min_step[i] = min(self.min_step[i], abs(seg.min_step))
            self.max_step[i] = max(self.max_step[i], abs(seg.max_step))
        if seg.status != "ok":
            s = seg.time if math.isfinite(seg.time) else seg.t0
            self.fail(i, seg.status, s + s_shift)
            return False
        return True

    def fail(self, i: int | np.integer, status: str, s: float, detail: str = "") -> None:
        self.status[i] = status
        self.messages[int(i)] = f"orbit {self.ids[i]}: {failure_text(status, s, detail)}"

    def remaining(self, idx: np.ndarray, total: int | None, n_periods: int) -> int:
        """Steps the orbits ``idx`` may take in a chunk of ``n_periods``: what is left of
        ``total`` for the busiest of them (lanes of a SIMD batch step together), or the
        default budget of the chunk."""
        if total is None:
            return default_step_budget(n_periods)
        return max(total - int(self.steps[idx].max()), 1)


@dataclass(frozen=True)
class Segment:
    """How one orbit's integration over a chunk ended.

    ``final`` is the state where it stopped (shape (dim,)); ``grid`` the states at the
    grid's times (shape (len(grid), dim), NaN rows past where it stopped) for a grid
    propagation; ``events`` the recorded strobe points (shape (m, 2), NaN where not
    reached) for an event propagation.
    """

    status: str
    t0: float
    time: float
    final: np.ndarray
    steps: int
    min_step: float
    max_step: float
    grid: np.ndarray | None = None
    events: np.ndarray | None = None


#: Worker threads when a call leaves ``threads`` unset; None: one per core. A process whose
#: cores are already kept busy by its siblings (the main job's stage workers) sets 1.
DEFAULT_THREADS: int | None = None


@contextmanager
def thread_pool(threads: int | None, n_items: int) -> Iterator[ThreadPoolExecutor | None]:
    """A pool of ``threads`` workers (default: `DEFAULT_THREADS`, else one per core) for
    ``n_items`` items, or None when one thread will do.

    # NOTE: heyoka releases the GIL while stepping, each worker thread keeps its own
    # integrator copy (a deep copy costs ~0.7 ms: hy.ensemble_propagate_* makes one per item),
    # items write disjoint rows, and results do not depend on the number of threads.
    """
    workers = threads if threads is not None else (DEFAULT_THREADS or os.cpu_count() or 1)
    if workers == 1 or n_items <= 1:
        yield None
        return
    pool = ThreadPoolExecutor(max_workers=min(workers, n_items))
    try:
        yield pool
    finally:
        pool.shutdown()


def progress_bar(enabled: bool, total: int, desc: str | None = None,
                 unit: str = "orbit-period") -> Any:
    """A tqdm bar counted in ``unit`` (a silent one when not ``enabled``, which must be a
    bool: ``progress=object()`` is refused, not read as True)."""
    from tqdm.auto import tqdm

    enabled = check_flag("progress", enabled)
    return tqdm(total=total, desc=desc, unit=unit, disable=not enabled)


@dataclass(frozen=True)
class _Job:
    spec: Spec
    pars: list[Any]
    x: np.ndarray  # (n, dim) start states
    t0: Any
    t1: Any  # end time (event / until propagation), or None
    grid: np.ndarray | None  # time grid (grid propagation), or None
    events: tuple[int, int, Any] | None  # (points to record, k of the first, period T)
    budget: Callable[[np.ndarray], int]
    stop: threading.Event | None = None  # see `cancellable`


def propagate(spec: Spec, pars: list[Any], x: np.ndarray, *, t0: Any,
              on_segment: Callable[[int, Segment], None], budget: Callable[[np.ndarray], int],
              t1: Any = None, grid: np.ndarray | None = None,
              events: tuple[int, int, Any] | None = None,
              pool: ThreadPoolExecutor | None = None) -> None:
    """Integrate the orbits ``x`` (shape (n, dim), the integration's type) from ``t0``.

    Either to ``t1`` (``events=(m, k_first, T)`` then records the strobe points ``k_first
    .. k_first + m - 1`` through the spec's strobe event) or over ``grid``. ``budget(idx)``
    gives the step budget for the orbits ``idx`` (a batch steps its lanes together).
    ``on_segment(j, seg)`` is called once per orbit, from the worker threads, in no
    particular order.

    In a SIMD batch heyoka stops every lane when one fails; the lanes stopped that way are
    integrated again on their own, so an orbit's result never depends on its neighbours.
    """
    # read here, in the calling thread: the context does not reach the pool's threads
    job = _Job(spec, pars, x, t0, t1, grid, events, budget, _STOP.get())
    if spec.batch > 1:
        _batch(job, np.arange(x.shape[0]), on_segment, pool)
    else:
        _scalar(job, np.arange(x.shape[0]), on_segment, pool)


def _fan_out(work: Callable[[int], None], n_items: int, pool: ThreadPoolExecutor | None) -> None:
    if pool is None or n_items == 1:
        for j in range(n_items):
            work(j)
    else:
        list(pool.map(work, range(n_items)))


def _scalar(job: _Job, items: np.ndarray, on_segment: Callable[[int, Segment], None],
            pool: ThreadPoolExecutor | None) -> None:
    spec = job.spec
    pars = spec.fp.array(job.pars)
    dtype = job.x.dtype

    def work(n: int) -> None:
        j = int(items[n])
        ms = job.budget(np.array([j]))
        tries = _attempts(spec, job.stop, ms)
        for cap, extra in tries:
            buf = None
            with checkout(spec, job.t0, job.x[j], pars) as ta:
                if job.events is not None:
                    m, k_first, period = job.events
                    buf = np.full((m, 2), np.nan, dtype=dtype)
                    ta.nt_events[0].callback.setup(buf, period, k_first)
                cpu = time.thread_time()
                if job.grid is None:
                    res = ta.propagate_until(job.t1, max_steps=cap, **extra)
                    out = None
                else:
                    res = ta.propagate_grid(job.grid, max_steps=cap, **extra)
                    got = res[-1]
                    out = np.full((job.grid.shape[0], spec.dim), np.nan, dtype=dtype)
                    if got is not None and got.shape[0]:
                        out[: got.shape[0]] = got[:, : spec.dim]  # no oscillators
                outcome, min_h, max_h, nsteps = res[:4]
                _measured(spec, time.thread_time() - cpu, int(nsteps))
                if cap < ms and outcome == hy.taylor_outcome.step_limit:
                    continue  # unfinished in its slice: again, stoppable
                seg = Segment(outcome_status(outcome), float(job.t0), float(ta.time),
                              np.array(ta.state[: spec.dim]), int(nsteps), float(min_h),
                              float(max_h), out, buf)
            break
        on_segment(j, seg)

    _fan_out(work, items.size, pool)


_DONE = (hy.taylor_outcome.time_limit, hy.taylor_outcome.success)


def _batch(job: _Job, items: np.ndarray, on_segment: Callable[[int, Segment], None],
           pool: ThreadPoolExecutor | None) -> None:
    spec = job.spec
    b = spec.batch
    groups = [items[j : j + b] for j in range(0, items.size, b)]
    par_arr = np.repeat(np.asarray(job.pars, dtype=float)[:, None], b, axis=1)
    grid = None if job.grid is None else np.repeat(job.grid.astype(float), b).reshape(-1, b)
    redo: list[int] = []

    def work(n: int) -> None:
        g = groups[n]
        idx = np.concatenate([g, np.repeat(g[-1:], b - g.size)])  # pad with a repeat
        ms = job.budget(g)
        for cap, extra in _attempts(spec, job.stop, ms):
            buf = None
            with checkout(spec, float(job.t0), job.x[idx].T.astype(float), par_arr) as ta:
                if job.events is not None:
                    m, k_first, period = job.events
                    buf = np.full((m, b, 2), np.nan)
                    ta.nt_events[0].callback.setup(buf, period, k_first)
                cpu = time.thread_time()
                if grid is None:
                    ta.propagate_until(float(job.t1), max_steps=cap, **extra)
                    out = None
                else:
                    out = ta.propagate_grid(grid, max_steps=cap, **extra)[-1]  # (m, dim, b)
                    out = None if out is None else out[:, : spec.dim]  # no oscillators
                lanes = ta.propagate_res
                _measured(spec, time.thread_time() - cpu, max(int(r[3]) for r in lanes))
                if cap < ms and any(r[0] == hy.taylor_outcome.step_limit for r in lanes):
                    continue  # unfinished in its slice: again, stoppable
                times = np.asarray(ta.time, dtype=float)
                final = np.array(ta.state[: spec.dim])
            break
        outcomes = [r[0] for r in lanes[: g.size]]
        failed = [o not in _DONE for o in outcomes]
        for lane, j in enumerate(g):
            outcome, min_h, max_h, nsteps = lanes[lane][:4]
            # NOTE: heyoka stops the whole batch when one lane fails (propagate_until then
            # reports "success" for the others, propagate_grid "time_limit" with no output),
            # and when the step budget runs out every lane unfinished by then reports
            # "step_limit", though only the busiest used the budget: such lanes are redone
            # alone
            stopped_by_sibling = any(failed) and (
                outcome in _DONE
                or (outcome == hy.taylor_outcome.step_limit and int(nsteps) < ms))
            if stopped_by_sibling:
                redo.append(int(j))
                continue
            seg = Segment(outcome_status(outcome), float(job.t0), float(times[lane]),
                          final[:, lane], int(nsteps), float(min_h), float(max_h),
                          None if out is None else out[:, :, lane],
                          None if buf is None else buf[:, lane])
            on_segment(int(j), seg)

    _fan_out(work, len(groups), pool)
    if redo:
        _scalar(_Job(spec.scalar(), job.pars, job.x, job.t0, job.t1, job.grid, job.events,
                     job.budget, job.stop), np.array(sorted(redo)), on_segment, pool)
