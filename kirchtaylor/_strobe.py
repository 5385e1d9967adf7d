"""Stroboscopic maps: (theta, P_theta) sampled at s = k T, T = 2 pi / omega, many orbits at once.

``method="event"`` records the state with a heyoka non-terminal event whose zeros are exactly
the strobe arc lengths; ``method="grid"`` uses heyoka's ``propagate_grid`` and is the
cross-check. Many orbits run as a heyoka ensemble (threads) of SIMD batch integrators when
the type is double, of scalar integrators otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import heyoka as hy
import numpy as np

from ._rod import Rod
from ._system import FloatType, Spec, integrator, pack_pars, provenance, resolve_fp, spec_for
from ._validate import (
    check_count,
    check_initial,
    check_positive,
    check_tol,
    failure_text,
    outcome_status,
)

__all__ = ["StrobeMap", "map_jacobian", "strobe"]

Method = Literal["event", "grid"]
METHODS = ("event", "grid")

#: Status codes of one orbit.
STATUSES = ("ok", "non-finite", "pole", "max-steps")

#: Default number of periods integrated between restarts of the integrators.
DEFAULT_CHUNK = 100

#: Default step budget per period of integration (orbits of the paper's rod take 18 to ~700
#: per period at tol = eps, the most for fast bounces near the poles).
STEPS_PER_PERIOD = 10_000


def default_step_budget(n_periods: float) -> int:
    """``STEPS_PER_PERIOD`` per period, and never fewer than that."""
    return int(STEPS_PER_PERIOD * (math.ceil(n_periods) + 1))


@dataclass(frozen=True)
class StrobeMap:
    """Strobe points of ``n`` orbits.

    Attributes
    ----------
    points : ndarray, shape (n, n_periods + 1, 2)
        ``(theta, P_theta)`` at ``s = k T``, ``k = 0 .. n_periods``, in the integration's
        floating-point type (``.astype(float)`` for plotting). Rows of an orbit that failed
        are NaN after the failure, and ``status`` says why.
    period : float
        The strobe period T.
    status : ndarray of str, shape (n,)
        One of "ok", "non-finite", "pole", "max-steps" per orbit.
    messages : tuple of str
        Per orbit: empty when ok, otherwise what happened and at which arc length.
    steps, min_step, max_step : ndarray, shape (n,)
        Taylor steps taken and the extreme step sizes.
    """

    points: np.ndarray
    period: float
    status: np.ndarray
    messages: tuple[str, ...]
    steps: np.ndarray
    min_step: np.ndarray
    max_step: np.ndarray
    method: str
    provenance: dict[str, Any] = field(repr=False)
    first_period: int = 0

    @property
    def ok(self) -> bool:
        return bool(np.all(self.status == "ok"))

    @property
    def s(self) -> np.ndarray:
        """Arc lengths of the strobe points, shape (n_periods + 1,)."""
        return (self.first_period + np.arange(self.points.shape[1])) * self.period

    @property
    def message(self) -> str:
        bad = [m for m in self.messages if m]
        return "all orbits completed" if not bad else "; ".join(bad)


def _strobe_period(rod: Rod, period: float | None) -> float:
    if period is None:
        if rod.period is None:
            raise ValueError("a homogeneous rod has no period of its own; pass period=")
        return rod.period
    return check_positive("period", period)


def strobe(
    rod: Rod,
    initial: Any,
    n_periods: int,
    *,
    method: Method = "event",
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    period: float | None = None,
    first_period: int = 0,
    batch: bool | None = None,
    threads: int | None = None,
    chunk: int | None = None,
    max_steps: int | None = None,
    progress: bool = False,
) -> StrobeMap:
    """Stroboscopic map of the rod: ``(theta, P_theta)`` at ``s = k T`` for many orbits.

    Parameters
    ----------
    rod : Rod
        The rod. Its profile's period is the strobe period unless ``period`` is given.
    initial : array_like, shape (n, 2)
        ``(theta, P_theta)`` at ``s = 0`` for each orbit.
    n_periods : int
        Number of periods, >= 1.
    method : {"event", "grid"}
        "event": heyoka non-terminal event on ``sin(omega s / 2)`` (zeros exactly at
        ``s = k T``), state from the dense output at ``k T``. "grid": ``propagate_grid``.
    tol : float, optional
        Taylor tolerance; default the type's epsilon.
    fp_type : type
        float (default), numpy.longdouble, heyoka.real128, or heyoka.real with ``prec``.
    period : float, optional
        Strobe period, required for a homogeneous rod.
    first_period : int
        ``initial`` is the state at ``s = first_period * T`` (to continue a run); points
        ``k`` are at ``s = (first_period + k) T``.
    batch : bool, optional
        Use SIMD batch integrators (double only). Default: when ``n`` fills a batch.
    threads : int, optional
        Worker threads for the heyoka ensemble; 1 runs in this thread. Default: all cores
        when there is more than one work item.
    chunk : int, optional
        Periods integrated between checks (progress, failures, step budget); default at most
        `DEFAULT_CHUNK`. Each chunk
        restarts the integrators from its first point, so the chunking changes results at
        the level of round-off (the same chunking reproduces them bit for bit).
    max_steps : int, optional
        Budget of Taylor steps per orbit; an orbit over budget ends with "max-steps".
        Default `default_step_budget` (``STEPS_PER_PERIOD`` per period), over ten times what
        the paper's fastest orbits need: it stops runaway orbits (a rod started deep in the
        potential wall, E nearly vanishing) instead of hanging.
    progress : bool
        Show a progress bar.

    Returns
    -------
    StrobeMap

    Raises
    ------
    ValueError
        For a bad ``initial`` (shape, NaN, inf), ``n_periods < 1``, an unknown ``method``, a
        homogeneous rod without ``period``, a bad ``tol``/``fp_type``/``prec``, or
        ``batch=True`` with a type other than double.

    Notes
    -----
    An orbit that reaches a non-finite state, leaves ``0 < theta < pi`` (possible only
    through a numerical failure when ``|p_psi| != |p_phi|``; with ``|p_psi| = |p_phi|`` the
    regularised equations carry on through the pole) or exhausts ``max_steps`` is stopped;
    its later points are NaN and ``status``/``messages`` say what happened and where.

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> sm = strobe(rod, [[2.1, 0.0], [1.9, 0.0]], 10)
    >>> sm.points.shape, sm.ok
    ((2, 11, 2), True)
    """
    if not isinstance(rod, Rod):
        raise ValueError(f"rod must be a Rod, but it is {rod!r} instead")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, but it is {method!r} instead")
    n_periods = check_count("n_periods", n_periods, 1)
    first_period = check_count("first_period", first_period, 0)
    fp = resolve_fp(fp_type, prec)
    x0 = check_initial(initial, fp)
    t_per = _strobe_period(rod, period)
    tol_ = check_tol(tol)
    n = x0.shape[0]
    lanes = hy.recommended_simd_size()
    if batch is None:
        batch = fp.name == "double" and n >= lanes and lanes > 1
    if batch and fp.name != "double":
        raise ValueError(f"batch=True needs fp_type=float, not {fp.name}")
    max_steps = (default_step_budget(n_periods) if max_steps is None
                 else check_count("max_steps", max_steps, 1))
    if threads is not None:
        threads = check_count("threads", threads, 1)
    if chunk is None:  # progress needs updates; long runs restart at s = 0 (see below)
        chunk = min(n_periods, DEFAULT_CHUNK, max(1, n_periods // 50) if progress else n_periods)
    chunk = check_count("chunk", chunk, 1)

    b = lanes if batch else 1
    spec = spec_for(rod, "map", fp, tol_, batch=b, strobe_event=method == "event")
    pars = pack_pars(rod, 2 * math.pi / t_per, np.shape(integrator(spec).pars)[0])
    # the period in the integrator's type: 2 pi / omega rounded once, not 2 pi / omega in
    # double and then widened
    omega_exact = rod.modulus.omega if period is None and rod.modulus is not None else None
    period_fp = fp.period(omega_exact) if omega_exact is not None else fp.scalar(t_per)
    if b > 1:
        period_fp = float(period_fp)

    pts = np.full((n, n_periods + 1, 2), np.nan, dtype=x0.dtype)
    pts[:, 0] = x0
    run = _Run(n)
    n_items = -(-n // b)
    workers = 1 if threads == 1 or n_items == 1 else threads
    pool = ThreadPoolExecutor(max_workers=workers) if workers != 1 else None
    chunk_fn = _chunk_batch if b > 1 else _chunk_scalar
    bar = progress_bar(progress, n * n_periods, "strobe")
    k0 = 0
    try:
        while k0 < n_periods:
            k1 = min(n_periods, k0 + chunk)
            alive = np.flatnonzero(run.status == "ok")
            if alive.size == 0:
                break
            budget = max_steps - run.steps
            # NOTE: E has period T, so when the strobe period is the profile's, every chunk
            # is integrated from s = 0: the phase omega s stays small instead of losing
            # eps * omega * s. Measured against real128 over 3000 periods in the main island
            # at 0.6 omega0: error 4.7e-12 in one chunk, 6.7e-13 with chunks of 1000 periods,
            # 3.1e-14 with chunks of 100 (DEFAULT_CHUNK).
            origin = k0 if omega_exact is not None else -first_period
            job = _Chunk(spec, fp, alive, pts, k0, k1, origin, (first_period + origin) * t_per,
                         period_fp, pars, method, budget, run)
            chunk_fn(job, pool)
            if job.redo:
                _chunk_scalar(replace(job, spec=replace(spec, batch=1),
                                      alive=np.array(sorted(job.redo)), redo=[]), pool)
            _check_points(rod, pts, alive, k0, k1, first_period, t_per, run)
            bar.update(alive.size * (k1 - k0))
            k0 = k1
    finally:
        bar.close()
        if pool is not None:
            pool.shutdown()
    prov = provenance(rod, fp, integrator(spec).tol, method=method, n_periods=n_periods,
                      period=t_per, batch=b, first_period=first_period)
    return StrobeMap(pts, t_per, run.status, tuple(run.messages), run.steps, run.min_h,
                     run.max_h, method, prov, first_period)


@dataclass
class _Chunk:
    """One chunk, points ``k0 -> k1``, for the orbits still alive; point ``k`` is
    integrated at ``s = (k - origin) T``."""

    spec: Spec
    fp: FloatType
    alive: np.ndarray
    pts: np.ndarray
    k0: int
    k1: int
    origin: int
    s_shift: float  # arc length of the chunk's s = 0, for messages
    period: Any
    pars: list[float]
    method: str
    budget: np.ndarray
    run: _Run
    redo: list[int] = field(default_factory=list)  # batch lanes to integrate alone


class _Run:
    """Per-orbit bookkeeping of a strobe run."""

    def __init__(self, n: int) -> None:
        self.status = np.array(["ok"] * n, dtype=object)
        self.messages = [""] * n
        self.steps = np.zeros(n, dtype=np.int64)
        self.min_h = np.full(n, np.inf)
        self.max_h = np.zeros(n)

    def record(self, i: int, outcome: Any, min_h: Any, max_h: Any, nsteps: int,
               s_reached: float, s_start: float) -> None:
        if not math.isfinite(s_reached):
            s_reached = s_start  # the failed step left a NaN time behind
        self.steps[i] += int(nsteps)
        if nsteps:
            self.min_h[i] = min(self.min_h[i], abs(float(min_h)))
            self.max_h[i] = max(self.max_h[i], abs(float(max_h)))
        st = outcome_status(outcome)
        if st != "ok":
            self.fail(i, st, s_reached)

    def fail(self, i: int, status: str, s: float, detail: str = "") -> None:
        self.status[i] = status
        self.messages[i] = f"orbit {i}: {failure_text(status, s, detail)}"


def _chunk_scalar(job: _Chunk, pool: ThreadPoolExecutor | None) -> None:
    fp, pts, k0, k1, period = job.fp, job.pts, job.k0, job.k1, job.period
    alive, budget, org = job.alive, job.budget, job.origin
    t0, t1 = (k0 - org) * period, (k1 - org) * period
    grid = np.array([(k - org) * period for k in range(k0, k1 + 1)], dtype=pts.dtype)
    pars = fp.array(job.pars)

    def prepare(ta: Any, j: int) -> Any:
        i = alive[j]
        ta.time = t0
        ta.state[:] = pts[i, k0]
        ta.pars[:] = pars
        if job.method == "event":
            ta.nt_events[0].callback.setup(pts[i, k0 + 1 : k1], period, k0 + 1 - org)
        return ta

    def propagate(ta: Any, j: int) -> tuple[Any, ...]:
        ms = int(budget[alive[j]])
        if job.method == "event":
            return ta.propagate_until(t1, max_steps=ms)
        return ta.propagate_grid(grid, max_steps=ms)

    def collect(ta: Any, j: int, res: tuple[Any, ...]) -> None:
        i = alive[j]
        outcome, min_h, max_h, nsteps = res[:4]
        if job.method == "event":
            ta.nt_events[0].callback.setup(None, period, 0)
            if outcome == hy.taylor_outcome.time_limit:
                pts[i, k1] = ta.state[:2]
            else:
                _blank_after(pts, i, ta.time, period, org, k0, k1)
        else:
            out = res[-1]
            m = out.shape[0] if out is not None else 0
            if m > 1:
                pts[i, k0 + 1 : k0 + m] = out[1:, :2]
        job.run.record(i, outcome, min_h, max_h, nsteps, float(ta.time) + job.s_shift,
                       float(t0) + job.s_shift)

    _ensemble(job.spec, alive.size, prepare, propagate, collect, pool)


def _chunk_batch(job: _Chunk, pool: ThreadPoolExecutor | None) -> None:
    pts, k0, k1, period, alive, budget = job.pts, job.k0, job.k1, job.period, job.alive, job.budget
    b, org = job.spec.batch, job.origin
    groups = [alive[j : j + b] for j in range(0, alive.size, b)]
    t0, t1 = (k0 - org) * period, (k1 - org) * period
    grid = np.repeat((np.arange(k0, k1 + 1) - org) * period, b).reshape(-1, b)
    par_arr = np.repeat(np.asarray(job.pars, dtype=float)[:, None], b, axis=1)

    def prepare(ta: Any, j: int) -> Any:
        g = groups[j]
        idx = np.concatenate([g, np.repeat(g[-1:], b - g.size)])  # pad with a repeat
        ta.set_time(np.full(b, t0))
        ta.state[:] = pts[idx, k0].T.astype(float)
        ta.pars[:] = par_arr
        if job.method == "event":
            buf = np.full((max(k1 - k0 - 1, 0), b, 2), np.nan)
            ta.nt_events[0].callback.setup(buf, np.full(b, period), k0 + 1 - org)
        return ta

    def propagate(ta: Any, j: int) -> tuple[Any, ...]:
        ms = int(budget[groups[j]].min())
        if job.method == "event":
            return (ta.propagate_until(t1, max_steps=ms),)
        return (ta.propagate_grid(grid, max_steps=ms),)

    def collect(ta: Any, j: int, res: tuple[Any, ...]) -> None:
        g = groups[j]
        if job.method == "event":
            buf = ta.nt_events[0].callback.out
            pts[g, k0 + 1 : k1] = np.transpose(buf[:, : g.size], (1, 0, 2))
            ta.nt_events[0].callback.setup(None, np.full(b, period), 0)
        else:
            out = res[0][-1]
            pts[g, k0 + 1 : k1 + 1] = np.transpose(out[1:, :2, : g.size], (2, 0, 1))
        final = np.asarray(ta.state[:2]).T
        res_lanes = ta.propagate_res
        done = (hy.taylor_outcome.time_limit, hy.taylor_outcome.success)
        sibling_failed = any(r[0] not in done for r in res_lanes[: g.size])
        for lane, i in enumerate(g):
            outcome, min_h, max_h, nsteps = res_lanes[lane][:4]
            if sibling_failed and outcome in done:
                # a sibling lane failed and heyoka stopped the whole batch (propagate_until
                # reports "success", propagate_grid "time_limit" with no output): this
                # orbit is redone on its own
                job.redo.append(i)
                continue
            if outcome == hy.taylor_outcome.time_limit:
                pts[i, k1] = final[lane]
            else:
                _blank_after(pts, i, ta.time[lane], period, org, k0, k1)
            job.run.record(i, outcome, min_h, max_h, nsteps,
                           float(ta.time[lane]) + job.s_shift, float(t0) + job.s_shift)

    _ensemble(job.spec, len(groups), prepare, propagate, collect, pool)


def _blank_after(pts: np.ndarray, i: int, s: Any, period: Any, origin: int, k0: int,
                 k1: int) -> None:
    """NaN the strobe points an interrupted orbit did not reach."""
    if not math.isfinite(float(s)):  # the step itself became NaN: trust nothing past k0
        pts[i, k0 + 1 : k1 + 1] = np.nan
        return
    k_last = int(math.floor(float(s) / float(period) + 1e-9)) + origin
    pts[i, max(k_last + 1, k0 + 1) : k1 + 1] = np.nan


def _ensemble(spec: Spec, n_items: int, prepare: Callable[[Any, int], Any],
              propagate: Callable[[Any, int], tuple[Any, ...]],
              collect: Callable[[Any, int, tuple[Any, ...]], None],
              pool: ThreadPoolExecutor | None) -> None:
    """Run ``n_items`` propagations, each on its thread's integrator for ``spec``.

    # NOTE: this is heyoka's thread ensemble (a pool of integrator copies that release the
    # GIL while stepping) with one change: hy.ensemble_propagate_* deep-copies the
    # integrator for every item (~0.7 ms), here each worker thread keeps one copy for the
    # whole run, which matters for chunked runs. ``collect`` runs in the worker, before the
    # integrator is reused; items write disjoint rows.
    """

    def work(j: int) -> None:
        ta = prepare(integrator(spec), j)
        collect(ta, j, propagate(ta, j))

    if pool is None or n_items == 1:
        for j in range(n_items):
            work(j)
    else:
        list(pool.map(work, range(n_items)))


def _check_points(rod: Rod, pts: np.ndarray, alive: np.ndarray, k0: int, k1: int,
                  offset: int, period: float, run: _Run) -> None:
    """Stop orbits whose recorded points are non-finite or, off the regular pole, left
    ``0 < theta < pi``."""
    seg = pts[alive, k0 + 1 : k1 + 1].astype(float)
    th = seg[..., 0]
    finite = np.isfinite(seg).all(-1)
    inside = (th > 0) & (th < math.pi) if rod.params.pole == 0 else np.ones_like(finite)
    bad = ~(finite & inside)
    for j in np.flatnonzero(bad.any(1)):
        i = alive[j]
        first = int(np.argmax(bad[j]))
        if run.status[i] == "ok":
            st = "pole" if finite[j, first] else "non-finite"
            run.fail(i, st, (offset + k0 + 1 + first) * period, f" (theta = {th[j, first]:.6g})"
                     if st == "pole" else "")
        pts[i, k0 + 1 + first :] = np.nan


def progress_bar(enabled: bool, total: int, desc: str) -> Any:
    """A tqdm bar counted in orbit-periods (a silent one when not ``enabled``)."""
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="orbit-period", disable=not enabled)


def map_jacobian(rod: Rod, x0: Any, n_periods: float, *, tol: float | None = None,
                 fp_type: Any = float, prec: int | None = None, s0: float = 0.0) -> tuple[
                     np.ndarray, np.ndarray, dict[str, Any]]:
    """The k-period map and its Jacobian (monodromy) from heyoka's variational equations.

    Parameters
    ----------
    rod : Rod
        A rod with a periodic profile.
    x0 : array_like, shape (2,)
        ``(theta, P_theta)`` at ``s = s0``.
    n_periods : float
        Periods of the profile to integrate; a fraction (e.g. 0.5, the half map of the
        symmetric-orbit search) stops in between.
    tol, fp_type, prec
        As for `strobe`.
    s0 : float
        Arc length of ``x0``.

    Returns
    -------
    x1 : ndarray, shape (2,)
        The state after ``n_periods`` periods (in the integration's type).
    jac : ndarray, shape (2, 2)
        ``d x1 / d x0``.
    info : dict
        outcome status ("ok" or the failure), steps, min/max step.
    """
    fp = resolve_fp(fp_type, prec)
    x = check_initial(x0, fp, name="x0")[0]
    t_per = _strobe_period(rod, None)
    ta = integrator(spec_for(rod, "var", fp, check_tol(tol)))
    pars = pack_pars(rod, 2 * math.pi / t_per, len(ta.pars))
    period_fp = fp.period(rod.modulus.omega) if rod.modulus is not None else fp.scalar(t_per)
    ta.time = fp.scalar(s0)
    ta.state[:] = fp.array([x[0], x[1], 1, 0, 0, 1])
    ta.pars[:] = fp.array(pars)
    t_end = fp.scalar(s0) + fp.scalar(n_periods) * period_fp
    outcome, min_h, max_h, nsteps = ta.propagate_until(t_end)[:4]
    st = ta.state
    info = {"status": outcome_status(outcome), "steps": int(nsteps),
            "min_step": float(min_h), "max_step": float(max_h), "s": float(ta.time)}
    return np.array(st[:2]), np.array(st[2:6]).reshape(2, 2), info
