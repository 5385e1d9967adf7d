"""Stroboscopic maps: (theta, P_theta) sampled at s = k T, T = 2 pi / omega, many orbits at once,
and the k-period map with its Jacobian.

``method="event"`` records the state with a heyoka non-terminal event whose zeros are exactly
the strobe arc lengths; ``method="grid"`` uses heyoka's ``propagate_grid`` and is the
cross-check. Both run on the engine's one chunk runner (SIMD batches for double, threads).
"""

from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._checks import (
    MAX_PERIODS,
    BadTypeError,
    check_choice,
    check_count,
    check_finite,
    check_initial,
    check_parallel,
    check_positive,
    check_theta_inside,
    deprecated,
    short_repr,
)
from ..engine.compiled import checkout, integrator, pack_pars, spec_for
from ..engine.fp import FloatType
from ..engine.options import Options
from ..engine.runner import (
    Ledger,
    Segment,
    choose_batch,
    default_step_budget,
    failure_text,
    outcome_status,
    progress_bar,
    propagate,
    thread_pool,
)
from ..model.rod import Rod
from ..results import OrbitMessages, Provenance, ResultRepr

__all__ = ["BULK_METHOD", "METHODS", "MapJacobian", "StrobeMap", "map_jacobian", "strobe"]

StrobeMethod = Literal["event", "grid"]
METHODS: tuple[StrobeMethod, ...] = ("event", "grid")

#: The method of the bulk workloads (`kirchtaylor.sweep`, ``kirchtaylor reproduce``, the
#: explorer's maps and orbits).
#: NOTE: heyoka's event detection, root finding and one Python callback per strobe point
#: cost the event method 1.4-1.8x the grid method on the same work (benchmarks/
#: event_cost.py, RESULTS.md "Event method cost"), and in SIMD batches the two give the
#: same points bit for bit (tests/test_performance.py): bulk work uses the grid.
BULK_METHOD: StrobeMethod = "grid"

#: Default number of periods integrated between restarts of the integrators.
DEFAULT_RESTART = 100


@dataclass(frozen=True, repr=False)
class StrobeMap(OrbitMessages):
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
        One of `kirchtaylor.ORBIT_STATUSES` per orbit ("ok", "non-finite", "pole",
        "max-steps").
    messages : tuple of str
        Per orbit: empty when ok, otherwise what happened and at which arc length.
    steps, min_step, max_step : ndarray, shape (n,)
        Taylor steps taken and the extreme step sizes.
    method : {"event", "grid"}
        How the points were recorded.
    provenance : Provenance
        Rod, precision, versions, and the run's settings (method, ``restart_every``, ...).
    first_period : int
        The period of the first point (points ``k`` lie at ``s = (first_period + k) T``).
    """

    points: np.ndarray
    period: float
    status: np.ndarray
    messages: tuple[str, ...]
    steps: np.ndarray
    min_step: np.ndarray
    max_step: np.ndarray
    method: str
    provenance: Provenance = field(repr=False)
    first_period: int = 0

    def save(self, path: Any) -> Any:
        """Write the map to ``.csv``, ``.npz`` or ``.h5``/``.hdf5`` by suffix, with its
        attributes and units; returns the path."""
        from ..io.export import save_strobe

        return save_strobe(self, path)

    def plot(self, ax: Any = None, *, marker_size: float = 0.3, fixed_points: Any = (),
             title: str = "") -> Any:
        """Scatter every orbit's strobe points on ``ax`` (a new figure when None): theta
        horizontal, P_theta vertical, one colour per orbit; ``fixed_points`` (objects with
        ``.theta``, ``.p_theta``, ``.stability``, e.g. `kirchtaylor.find_fixed_points`'
        orbits) are marked by stability. Returns the axes."""
        from ..present.figures import figure, plot_strobe

        if ax is not None and not hasattr(ax, "plot"):
            raise BadTypeError(f"ax must be a matplotlib Axes or None, but it is"
                               f" {short_repr(ax, 60)} instead")
        marker_size = check_positive("marker_size", marker_size)
        if not isinstance(title, str):
            raise BadTypeError(f"title must be a str, but it is {short_repr(title, 60)}"
                               " instead")
        if isinstance(fixed_points, (str, bytes)) or not hasattr(fixed_points, "__iter__"):
            raise BadTypeError(f"fixed_points must be a sequence of periodic orbits, but it"
                               f" is {short_repr(fixed_points, 60)} instead")
        if ax is None:
            ax = figure(figsize=(7.5, 5)).add_subplot(111)
        plot_strobe(ax, self.points, title=title, marker_size=marker_size,
                    fixed_points=list(fixed_points))
        return ax

    @property
    def s(self) -> np.ndarray:
        """Arc lengths of the strobe points, shape (n_periods + 1,)."""
        return (self.first_period + np.arange(self.points.shape[1])) * self.period


def strobe_period(rod: Rod, period: float | None) -> float:
    """The strobe period: the profile's, or ``period`` (required for a homogeneous rod)."""
    if period is None:
        if rod.period is None:
            raise ValueError("a homogeneous rod has no period of its own; pass period=")
        return rod.period
    return check_positive("period", period)


def period_in(fp: FloatType, rod: Rod, period: float | None) -> Any:
    """The strobe period in the integration's type: ``2 pi / omega`` rounded once (not
    ``2 pi / omega`` in double and then widened) for the profile's own period."""
    if period is None and rod.modulus is not None:
        return fp.period(rod.modulus.omega)
    return fp.scalar(strobe_period(rod, period))


def check_rod(rod: Any) -> Rod:
    if not isinstance(rod, Rod):
        raise BadTypeError(f"rod must be a Rod, but it is {rod!r} instead")
    return rod


def _restart(restart_every: int | None, chunk: int | None) -> int:
    if chunk is not None:
        deprecated("strobe(chunk=) is now restart_every=", stacklevel=3)
        check_count("chunk", chunk, 1)
        if restart_every is None:
            restart_every = chunk
    return check_count("restart_every", DEFAULT_RESTART if restart_every is None
                       else restart_every, 1)


def strobe(
    rod: Rod,
    initial: Any,
    n_periods: int,
    *,
    method: StrobeMethod = "event",
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    period: float | None = None,
    first_period: int = 0,
    batch: bool | None = None,
    threads: int | None = None,
    restart_every: int | None = None,
    max_steps: int | None = None,
    progress: bool = False,
    chunk: int | None = None,
    executor: Executor | None = None,
    block: int | None = None,
) -> StrobeMap:
    """Stroboscopic map of the rod: ``(theta, P_theta)`` at ``s = k T`` for many orbits.

    Parameters
    ----------
    rod : Rod
        The rod. Its profile's period is the strobe period unless ``period`` is given.
    initial : array_like, shape (n, 2)
        ``(theta, P_theta)`` at ``s = 0`` for each orbit (one pair for n = 1).
    n_periods : int
        Number of periods, >= 1.
    method : {"event", "grid"}
        "event": heyoka non-terminal event on ``sin(omega s / 2)`` (zeros exactly at
        ``s = k T``), state from the dense output at ``k T``. "grid": ``propagate_grid``.
    tol, fp_type, prec, batch, threads
        See `kirchtaylor.Options`.
    period : float, optional
        Strobe period, required for a homogeneous rod.
    first_period : int
        ``initial`` is the state at ``s = first_period * T`` (to continue a run); points
        ``k`` are at ``s = (first_period + k) T``.
    restart_every : int, optional
        Periods integrated between restarts of the integrators (default 100). Each
        restart begins from the last strobe point at ``s = 0`` (E has period T), which
        keeps the phase ``omega s`` small over long runs; the schedule changes results at
        the level of round-off and is recorded in the provenance, and the same schedule
        reproduces them bit for bit. Failures and the step budget are checked at restarts.
    max_steps : int, optional
        Budget of Taylor steps per orbit; an orbit over budget ends with "max-steps".
        Default ``10,000 (n_periods + 1)``, over ten times what the paper's fastest orbits
        need: it stops runaway orbits (a rod started deep in the potential wall, E nearly
        vanishing) instead of hanging.
    progress : bool
        Show a progress bar (it does not change the numbers).
    chunk : int, optional
        Deprecated name of ``restart_every``.
    executor : concurrent.futures.Executor, optional
        Spread blocks of orbits over it, e.g. a ``ProcessPoolExecutor`` (processes do not
        share a GIL, which serialises the event method's callbacks across threads); each
        block runs with one thread. The points are the same, bit for bit, as in one process.
    block : int, optional
        Orbits per task given to ``executor`` (rounded up to whole SIMD batches; default
        about two tasks per core).

    Returns
    -------
    StrobeMap

    Raises
    ------
    TypeError
        For arguments of the wrong type (a rod that is not a `Rod`, a non-integer count).
    ValueError
        For a bad ``initial`` (shape, NaN, inf, theta on or beyond a singular pole),
        ``n_periods < 1``, an unknown ``method``, a homogeneous rod without ``period``, and
        as `kirchtaylor.Options`.

    Notes
    -----
    An orbit that reaches a non-finite state, leaves ``0 < theta < pi`` (possible only
    through a numerical failure when ``|p_psi| != |p_phi|``; with ``|p_psi| = |p_phi|`` the
    regularised equations carry on through the pole) or exhausts ``max_steps`` is stopped;
    its later points are NaN and ``status``/``messages`` say what happened and where. The
    other orbits, SIMD batch neighbours included, are not affected.

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> sm = strobe(rod, [[2.1, 0.0], [1.9, 0.0]], 10)
    >>> sm.points.shape, sm.ok
    ((2, 11, 2), True)
    """
    check_rod(rod)
    check_choice("method", method, METHODS)
    block = check_parallel(executor, block)
    n_periods = check_count("n_periods", n_periods, 1, MAX_PERIODS)
    first_period = check_count("first_period", first_period, 0)
    opts = Options(tol=tol, fp_type=fp_type, prec=prec, max_steps=max_steps, batch=batch,
                   threads=threads)
    fp = opts.fp
    x0 = check_initial(initial, fp)
    check_theta_inside("initial", x0, rod.params.pole)
    t_per = strobe_period(rod, period)
    restart = _restart(restart_every, chunk)
    n = x0.shape[0]
    total = default_step_budget(n_periods) if opts.max_steps is None else opts.max_steps
    b = choose_batch(fp, n, opts.batch)
    if executor is not None:
        from .spread import strobe_blocks

        return strobe_blocks(executor, rod, x0, n_periods, block=block, lanes=b, options={
            "method": method, "tol": tol, "fp_type": fp_type, "prec": prec, "period": period,
            "first_period": first_period, "restart_every": restart, "max_steps": max_steps})
    spec = spec_for(rod, "map", fp, opts.tol, batch=b, strobe_event=method == "event",
                    profile_period=period is None)
    n_pars = np.shape(integrator(spec).pars)[0]
    pars = pack_pars(rod, 2 * math.pi / t_per, n_pars)
    period_fp = period_in(fp, rod, period)
    if b > 1:
        period_fp = float(period_fp)
    # NOTE: E has period T, so when the strobe period is the profile's, every chunk between
    # restarts is integrated from s = 0: the phase omega s stays small instead of losing
    # eps * omega * s. Measured against real128 over 3000 periods in the main island at
    # 0.6 omega0: error 4.7e-12 in one piece, 6.7e-13 restarting every 1000 periods,
    # 3.1e-14 every 100 (the default).
    local_time = period is None and rod.modulus is not None

    pts = np.full((n, n_periods + 1, 2), np.nan, dtype=x0.dtype)
    pts[:, 0] = x0
    ledger = Ledger(n)
    bar = progress_bar(progress, n * n_periods, "strobe")
    with thread_pool(opts.threads, -(-n // b)) as pool:
        try:
            k0 = 0
            while k0 < n_periods:
                k1 = min(n_periods, k0 + restart)
                alive = ledger.alive()
                if alive.size == 0:
                    break
                org = k0 if local_time else -first_period
                _chunk(spec, pars, pts, alive, k0, k1, org, period_fp, method, ledger, total,
                       (first_period + org) * t_per, pool)
                _check_points(rod, pts, alive, k0, k1, first_period, t_per, ledger)
                bar.update(alive.size * (k1 - k0))
                k0 = k1
        finally:
            bar.close()
    prov = Provenance.of(rod, fp, integrator(spec).tol, opts.tol, method=method,
                         n_periods=n_periods, period=t_per, batch=b, first_period=first_period,
                         restart_every=restart)
    return StrobeMap(pts, t_per, ledger.status, tuple(ledger.messages), ledger.steps,
                     ledger.min_step, ledger.max_step, method, prov, first_period)


def _chunk(spec: Any, pars: list[float], pts: np.ndarray, alive: np.ndarray, k0: int, k1: int,
           org: int, period: Any, method: str, ledger: Ledger, total: int, s_shift: float,
           pool: Any) -> None:
    """Points ``k0 -> k1`` of the orbits ``alive``; point ``k`` is integrated at ``s = (k -
    org) T``, and ``s_shift`` is the run's arc length of the chunk's ``s = 0``."""
    t0, t1 = (k0 - org) * period, (k1 - org) * period
    grid = events = None
    if method == "grid":
        grid = np.array([(k - org) * period for k in range(k0, k1 + 1)],
                        dtype=pts.dtype if spec.batch == 1 else float)
    else:
        events = (max(k1 - k0 - 1, 0), k0 + 1 - org, period)

    def on_segment(j: int, seg: Segment) -> None:
        i = alive[j]
        if seg.grid is not None:
            pts[i, k0 + 1 : k1 + 1] = seg.grid[1:, :2]
        elif seg.events is not None:
            pts[i, k0 + 1 : k1] = seg.events
            if seg.status == "ok":
                pts[i, k1] = seg.final[:2]
            else:
                _blank_after(pts, i, seg.time, period, org, k0, k1)
        ledger.record(i, seg, s_shift)

    propagate(spec, pars, pts[alive, k0], t0=t0, t1=t1, grid=grid, events=events,
              on_segment=on_segment, budget=lambda idx: ledger.remaining(alive[idx], total, 0),
              pool=pool)


def _blank_after(pts: np.ndarray, i: int, s: Any, period: Any, origin: int, k0: int,
                 k1: int) -> None:
    """NaN the strobe points an interrupted orbit did not reach."""
    if not math.isfinite(float(s)):  # the step itself became NaN: trust nothing past k0
        pts[i, k0 + 1 : k1 + 1] = np.nan
        return
    k_last = int(math.floor(float(s) / float(period) + 1e-9)) + origin
    pts[i, max(k_last + 1, k0 + 1) : k1 + 1] = np.nan


def _check_points(rod: Rod, pts: np.ndarray, alive: np.ndarray, k0: int, k1: int,
                  offset: int, period: float, ledger: Ledger) -> None:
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
        if ledger.status[i] == "ok":
            st = "pole" if finite[j, first] else "non-finite"
            ledger.fail(i, st, (offset + k0 + 1 + first) * period,
                        f" (theta = {th[j, first]:.6g})" if st == "pole" else "")
        pts[i, k0 + 1 + first :] = np.nan


@dataclass(frozen=True, repr=False)
class MapJacobian(ResultRepr):
    """The k-period map at one point and its Jacobian.

    Attributes
    ----------
    x : ndarray, shape (2,)
        ``(theta, P_theta)`` after ``n_periods`` periods, in the integration's type.
    jacobian : ndarray, shape (2, 2)
        ``d x / d x0`` (the monodromy for whole periods) from heyoka's variational
        equations.
    status : str
        One of `kirchtaylor.ORBIT_STATUSES`; ``message`` says where a failure happened.
    message : str
        What happened, in words.
    s : float
        Arc length reached.
    steps, min_step, max_step : int, float, float
        Taylor-step statistics.
    provenance : Provenance
    """

    x: np.ndarray
    jacobian: np.ndarray
    status: str
    message: str
    s: float
    steps: int
    min_step: float
    max_step: float
    provenance: Provenance = field(repr=False)

    @property
    def ok(self) -> bool:
        """The integration completed."""
        return self.status == "ok"

    def _as_tuple(self) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
        deprecated("map_jacobian's result as a tuple is deprecated: use .x, .jacobian and"
                   " .status", stacklevel=3)
        info = {"status": self.status, "steps": self.steps, "min_step": self.min_step,
                "max_step": self.max_step, "s": self.s}
        return self.x, self.jacobian, info

    def __iter__(self) -> Any:
        """``x1, jac, info = map_jacobian(...)`` as in 0.1 (deprecated)."""
        return iter(self._as_tuple())

    def __getitem__(self, i: int) -> Any:
        """``map_jacobian(...)[1]`` as in 0.1 (deprecated)."""
        return self._as_tuple()[i]


def map_jacobian(rod: Rod, x0: Any, n_periods: float, *, tol: float | None = None,
                 fp_type: Any = float, prec: int | None = None, s0: float = 0.0,
                 max_steps: int | None = None) -> MapJacobian:
    """The map over ``n_periods`` profile periods and its Jacobian (the monodromy over whole
    periods) from heyoka's variational equations.

    Parameters
    ----------
    rod : Rod
        A rod with a periodic profile.
    x0 : array_like, shape (2,)
        ``(theta, P_theta)`` at ``s = s0``.
    n_periods : float
        Periods of the profile to integrate (> 0); a fraction (e.g. 0.5, the half map of
        the symmetric-orbit search) stops in between.
    tol, fp_type, prec, max_steps
        See `kirchtaylor.Options`; default budget ``10,000 (n_periods + 1)`` steps.
    s0 : float
        Arc length of ``x0``.

    Returns
    -------
    MapJacobian

    Raises
    ------
    TypeError, ValueError
        For a rod that is not a `Rod`, a homogeneous rod, a bad ``x0``, ``n_periods <= 0``,
        and as `kirchtaylor.Options`.
    """
    check_rod(rod)
    opts = Options(tol=tol, fp_type=fp_type, prec=prec, max_steps=max_steps)
    fp = opts.fp
    x = check_initial(x0, fp, name="x0", pairs=False)
    check_theta_inside("x0", x, rod.params.pole)
    x = x[0]
    n = check_positive("n_periods", n_periods)
    if n > MAX_PERIODS:
        raise ValueError(f"n_periods must be <= {MAX_PERIODS:.3g}, but it is {n_periods!r}")
    s0 = check_finite("s0", s0)
    t_per = strobe_period(rod, None)
    spec = spec_for(rod, "var", fp, opts.tol)
    pars = fp.array(pack_pars(rod, 2 * math.pi / t_per, len(integrator(spec).pars)))
    period_fp = period_in(fp, rod, None)
    t_end = fp.scalar(s0) + fp.scalar(n_periods) * period_fp
    budget = default_step_budget(n) if opts.max_steps is None else opts.max_steps
    with checkout(spec, fp.scalar(s0), fp.array([x[0], x[1], 1, 0, 0, 1]), pars) as ta:
        outcome, min_h, max_h, nsteps = ta.propagate_until(t_end, max_steps=budget)[:4]
        st = np.array(ta.state)
        s_end = float(ta.time)
    status = outcome_status(outcome)
    if status == "ok" and not np.isfinite(st.astype(float)).all():
        status = "non-finite"
    elif status == "ok" and rod.params.pole == 0 and not 0 < float(st[0]) < math.pi:
        status = "pole"
    msg = "completed" if status == "ok" else failure_text(status, s_end)
    prov = Provenance.of(rod, fp, integrator(spec).tol, opts.tol, n_periods=float(n_periods),
                         s0=s0)
    return MapJacobian(st[:2], st[2:6].reshape(2, 2), status, msg, s_end, int(nsteps),
                       float(min_h), float(max_h), prov)
