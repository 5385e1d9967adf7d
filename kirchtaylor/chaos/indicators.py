"""Chaos indicators of the strobe map: the largest Lyapunov exponent, the fast Lyapunov
indicator (FLI) and MEGNO, for many orbits at once, and maps of them over a
(theta, P_theta) grid.

All three come from one integration of the engine's "tangent" system ``(theta, P_theta,
v_theta, v_P)``: the map system plus its linearisation ``v' = J(s) v`` (the first column of
heyoka's variational equations), compiled once with every number a runtime parameter. The
tangent vector is sampled at every strobe time ``s = k T`` and renormalised every ``renorm``
periods, on the engine's one chunk runner.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import Executor, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np

from .._checks import (
    MAX_PERIODS,
    MAX_POINTS,
    BadTypeError,
    check_choice,
    check_count,
    check_finite,
    check_flag,
    check_initial,
    check_instance,
    check_parallel,
    check_positive,
    check_real_array,
    check_reals,
    check_theta_inside,
    deprecated,
    short_repr,
)
from ..engine.compiled import Spec, integrator, pack_pars, spec_for
from ..engine.fp import FloatType
from ..engine.options import Options
from ..engine.runner import (
    Ledger,
    Segment,
    choose_batch,
    progress_bar,
    propagate,
    split_orbits,
    thread_pool,
)
from ..maps.strobe import check_rod, period_in, strobe_period
from ..model.equations import Kind
from ..model.rod import Rod
from ..results import OrbitMessages, OrbitStatuses, Provenance, ResultRepr

__all__ = [
    "ChaosIndicators",
    "IndicatorMap",
    "chaotic_fraction",
    "default_threshold",
    "fli",
    "indicator_map",
    "indicators",
    "LyapunovEstimate",
    "estimate_exponent",
    "lyapunov",
    "pick_orbits",
    "regular_threshold",
]

Indicator = Literal["fli", "megno", "lyapunov"]
INDICATORS = ("fli", "megno", "lyapunov")

#: Default periods between renormalisations of the tangent vector.
DEFAULT_RENORM = 10

#: Fewest blocks a block length must give to enter the error estimate (`LyapunovEstimate`).
DEFAULT_MIN_BLOCKS = 10


# --------------------------------------------------------------------------------------
# results


@dataclass(frozen=True, repr=False)
class ChaosIndicators(OrbitMessages):
    """Chaos indicators of ``n`` orbits of the strobe map after ``n_periods`` periods.

    Attributes
    ----------
    lyapunov : ndarray, shape (n,)
        Finite-arc-length largest Lyapunov exponent, per unit arc length:
        ``log(|v(N T)| / |v(0)|) / (N T)``.
    fli : ndarray, shape (n,)
        Fast Lyapunov indicator ``max_{1 <= k <= N} log |v(k T)|`` (``|v(0)| = 1``).
    megno : ndarray, shape (n,)
        Mean exponential growth of nearby orbits of the strobe map, ``<Y>_N``.
    s_history : ndarray, shape (m,)
        Arc lengths ``k T`` at which the histories were recorded (the last is ``N T``).
    log_norm : ndarray, shape (n, m)
        ``log |v(k T)|`` at those arc lengths; ``log_norm / s_history`` is the convergence
        history of the exponent (see `history`).
    fli_history, megno_history : ndarray, shape (n, m)
        The FLI and ``<Y>_k`` at the recorded arc lengths.
    final : ndarray, shape (n, 2)
        ``(theta, P_theta)`` at ``s = N T`` in the integration's type.
    period : float
        Strobe period T.
    n_periods : int
        N.
    status : ndarray of str, shape (n,)
        "ok", "non-finite", "pole" or "max-steps". Indicators of an orbit that failed are
        NaN, its histories NaN from the failure on, and ``messages`` says what happened.
    messages : tuple of str
    steps, min_step, max_step : ndarray, shape (n,)
        Taylor steps and extreme step sizes.
    provenance : Provenance
        Rod, profile, tolerance, precision, versions, and this run's settings.
    """

    lyapunov: np.ndarray
    fli: np.ndarray
    megno: np.ndarray
    s_history: np.ndarray
    log_norm: np.ndarray
    fli_history: np.ndarray
    megno_history: np.ndarray
    final: np.ndarray
    period: float
    n_periods: int
    status: np.ndarray
    messages: tuple[str, ...]
    steps: np.ndarray
    min_step: np.ndarray
    max_step: np.ndarray
    provenance: Provenance = field(repr=False)

    @property
    def exponent(self) -> np.ndarray:
        """The finite-arc-length exponent per orbit (same as `lyapunov`)."""
        return self.lyapunov

    @property
    def history(self) -> np.ndarray:
        """Convergence history of the exponent, shape (n, m): ``log_norm / s_history``."""
        return self.log_norm / self.s_history

    @property
    def periods_history(self) -> np.ndarray:
        """The recorded period counts k, shape (m,)."""
        return np.rint(self.s_history / self.period).astype(np.int64)

    def lyapunov_estimate(self, *, min_blocks: int = DEFAULT_MIN_BLOCKS) -> LyapunovEstimate:
        """The exponent of each orbit with an error bar and a convergence diagnostic, from
        the recorded history (see `LyapunovEstimate` for the method and its limits).

        Raises
        ------
        ValueError
            For ``min_blocks < 2``, or a history too coarse for ``2 min_blocks`` blocks
            (record it more often with ``every=``).
        """
        return estimate_exponent(self.s_history, self.log_norm, self.period,
                                 min_blocks=min_blocks, status=self.status)

    def to_xarray(self) -> Any:
        """The indicators as an ``xarray.Dataset``: per-orbit variables on dimension
        ``orbit``, histories on ``(orbit, period)``, the provenance in ``attrs`` (needs the
        optional ``xarray`` extra)."""
        from ..io.export import indicators_dataset

        return indicators_dataset(self)

    def save(self, path: Any) -> Any:
        """Write the indicators and their histories to ``.npz`` or ``.h5``/``.hdf5``
        (``.csv``: the per-orbit table only), with units and provenance, under a temporary
        name renamed into place; returns the path."""
        from ..io.export import save_indicators

        return save_indicators(self, path)

    def plot(self, ax: Any = None, *, min_blocks: int = DEFAULT_MIN_BLOCKS) -> Any:
        """The convergence of each orbit's exponent: the running estimate ``L_k / (k T)``
        against k, its final error bar (`lyapunov_estimate`) and the regular orbit's
        ``log(k) / (k T)`` for reference. Returns the axes (a new figure when None)."""
        from ..present.figures import plot_convergence

        if ax is not None and not hasattr(ax, "plot"):
            raise BadTypeError(f"ax must be a matplotlib Axes or None, but it is"
                               f" {short_repr(ax, 60)} instead")
        min_blocks = check_count("min_blocks", min_blocks, 2, MAX_PERIODS)
        periods = self.periods_history
        try:
            est = self.lyapunov_estimate(min_blocks=min_blocks)
            err: np.ndarray | None = est.error
        except ValueError:  # a history too short for blocks: no error bars
            err = None
        return plot_convergence(ax, periods, self.history, self.lyapunov, err,
                                period=self.period, ylabel=r"$\lambda$ (per unit arc length)")

    def __repr__(self) -> str:
        return (f"ChaosIndicators({self.lyapunov.shape[0]} orbits, {self.n_periods} periods"
                f" of T = {self.period:.6g}; lyapunov {_range_text(self.lyapunov)}, fli"
                f" {_range_text(self.fli)}, megno {_range_text(self.megno)}; {self.message})")


# --------------------------------------------------------------------------------------
# error bars of finite-arc-length exponents

@dataclass(frozen=True, repr=False)
class LyapunovEstimate(ResultRepr):
    """Finite-arc-length Lyapunov exponents with error bars and a convergence diagnostic.

    Attributes
    ----------
    exponent : ndarray, shape (n,)
        ``L_K / (K T)`` with K the last recorded period that is a multiple of the history's
        spacing (the run's own value when N is one).
    error : ndarray, shape (n,)
        One standard error by batch means: the largest over the block lengths tried.
    naive_error : ndarray, shape (n,)
        The standard error from the shortest blocks, as if successive blocks were
        independent (what ``error`` is compared with).
    block_periods : ndarray of int, shape (j,)
        The block lengths tried, in periods: the history's spacing times 1, 2, 4, ...
        while at least ``min_blocks`` blocks fit.
    block_error : ndarray, shape (n, j)
        The standard error at each block length (rising to a plateau when correlations
        are shorter than the blocks).
    drift : ndarray, shape (n,)
        The exponent over the second half of the run minus that over the first half.
    converged : ndarray of bool, shape (n,)
        ``|drift| <= 2 * (2 error)``: the halves agree within two of their combined
        standard deviations (each half's variance is about twice the whole run's).
    periods : ndarray of int, shape (m,)
        Recorded periods k; with `running`, the convergence curve.
    running : ndarray, shape (n, m)
        Running estimates ``L_k / (k T)``.
    period : float
        The strobe period T.
    min_blocks : int

    Notes
    -----
    The growth ``L_k = log |v(k T)|`` is cut into B blocks of b periods; block j's
    exponent is ``lambda_j = (L_{(j+1) b} - L_{j b}) / (b T)``, their mean is the run's
    exponent, and ``std(lambda_j) / sqrt(B)`` its standard error if the blocks are
    independent. Successive blocks of a chaotic orbit are correlated (an orbit sticks to
    an island's edge for a while), so the error is taken at every block length
    ``b = every * 2^i`` and the largest kept (the blocking method of Flyvbjerg and
    Petersen).

    Limits: the error bar is that of the finite-arc-length exponent of this orbit's
    ergodic component; it cannot see correlations longer than ``N / min_blocks`` periods
    (long stickiness), for which `converged` and the spread of independent runs are the
    check. A regular orbit has no stationary block exponent: its ``|v|`` grows at most
    linearly, so the estimate decays like ``log(k) / (k T)`` and ``error`` is not an error
    bar of a positive limit (compare the estimate with that bound instead).

    References
    ----------
    H. Flyvbjerg, H. G. Petersen, "Error estimates on averages of correlated data",
    J. Chem. Phys. 91, 461 (1989).
    """

    exponent: np.ndarray
    error: np.ndarray
    naive_error: np.ndarray
    block_periods: np.ndarray
    block_error: np.ndarray
    drift: np.ndarray
    converged: np.ndarray
    periods: np.ndarray
    running: np.ndarray
    period: float
    min_blocks: int

    def __repr__(self) -> str:
        rows = [f"{v:.6g} +- {e:.2g} (drift {d:+.2g}{'' if c else ', not converged'})"
                for v, e, d, c in zip(self.exponent[:4], self.error[:4], self.drift[:4],
                                      self.converged[:4], strict=True)]
        more = f", ... ({self.exponent.size} orbits)" if self.exponent.size > 4 else ""
        return (f"LyapunovEstimate({'; '.join(rows)}{more}; blocks of"
                f" {int(self.block_periods[0])}..{int(self.block_periods[-1])} periods)")


def estimate_exponent(s_history: np.ndarray, log_sum: np.ndarray, period: float, *,
                      min_blocks: int = DEFAULT_MIN_BLOCKS, status: Any = None
                      ) -> LyapunovEstimate:
    """`LyapunovEstimate` of accumulated log growths ``log_sum`` (shape (n, m)) recorded
    at arc lengths ``s_history`` (shape (m,)), uniformly spaced apart from the last."""
    min_blocks = check_count("min_blocks", min_blocks, 2, MAX_PERIODS)
    period = check_positive("period", period)
    s_hist = check_reals("s_history", s_history, min_size=1)
    lg = check_real_array("log_sum", log_sum)
    if lg.ndim != 2 or lg.shape[1] != s_hist.size:
        raise ValueError(f"log_sum must have shape (n, {s_hist.size}) (one column per"
                         f" s_history record), but its shape is {lg.shape}")
    if not (s_hist > 0).all():
        raise ValueError(f"s_history must be positive arc lengths, but it holds"
                         f" {float(s_hist[~(s_hist > 0)][0])!r}")
    if status is not None and np.shape(status) != (lg.shape[0],):
        raise ValueError(f"status must have shape ({lg.shape[0]},), one per orbit, but its"
                         f" shape is {np.shape(status)}")
    s_history = s_hist
    if float(s_hist.max()) / period > MAX_PERIODS:
        raise ValueError(f"period = {period!r} is too short for s_history, whose last record"
                         f" is {float(s_hist.max()) / period:.3g} periods (at most"
                         f" {MAX_PERIODS:.3g})")
    ks = np.rint(s_hist / period).astype(np.int64)
    step = int(ks[0])
    if step < 1:
        raise ValueError(f"period = {period!r} must be at most the first record of s_history"
                         f" ({float(s_hist[0])!r}): the records are whole periods")
    # the records k = step, 2 step, ... from the start (the last, N, may be off that grid)
    n_rec = int(np.argmin(np.r_[ks == step * np.arange(1, ks.size + 1), False]))
    if n_rec < 2 * min_blocks:
        raise ValueError(f"min_blocks = {min_blocks} needs at least {2 * min_blocks} equally"
                         f" spaced history records (s_history), but there are {n_rec}:"
                         " record the history more often (every=)")
    grid = np.concatenate([np.zeros((lg.shape[0], 1)), lg[:, :n_rec]], axis=1)
    sizes, errors = [], []
    b = 1
    while n_rec // b >= min_blocks:
        n_b = n_rec // b
        ends = grid[:, b * np.arange(n_b + 1)]
        lam = np.diff(ends, axis=1) / (b * step * period)
        errors.append(lam.std(axis=1, ddof=1) / math.sqrt(n_b))
        sizes.append(b * step)
        b *= 2
    block_error = np.stack(errors, axis=1)
    k_last = n_rec * step
    half = n_rec // 2
    first = grid[:, half] / (half * step * period)
    second = (grid[:, 2 * half] - grid[:, half]) / (half * step * period)
    err = block_error.max(axis=1)
    drift = second - first
    conv = np.abs(drift) <= 4.0 * err
    if status is not None:
        conv &= np.asarray(status) == "ok"
    running = lg / np.asarray(s_history, float)
    return LyapunovEstimate(grid[:, n_rec] / (k_last * period), err, block_error[:, 0],
                            np.array(sizes, dtype=np.int64), block_error, drift, conv, ks,
                            running, float(period), min_blocks)


def _range_text(values: np.ndarray) -> str:
    v = np.asarray(values, dtype=float)
    fin = v[np.isfinite(v)]
    if fin.size == 0:
        return "all NaN"
    if fin.size == 1:
        return f"{fin[0]:.4g}"
    return f"{fin.min():.4g} to {fin.max():.4g}"


# --------------------------------------------------------------------------------------
# the run state and its advance by blocks of periods


class TangentRun(Ledger):
    """The complete state of an indicator run at a renormalisation point ``s = k T``: the
    orbits' `Ledger` plus their tangent vectors and running sums.

    Everything a later block depends on is here, so a run continued from a stored copy of
    this state (see `kirchtaylor.chaos.runs`) is bit-identical to one that never stopped.
    """

    _ARRAYS: ClassVar[tuple[str, ...]] = (
        "x", "log_norm", "fli", "megno_sum", "megno_mean_sum", "status", "steps",
        "min_step", "max_step", "ids")

    def __init__(self, x: np.ndarray, ids: np.ndarray | None = None, k: int = 0) -> None:
        n = x.shape[0]
        super().__init__(n, ids)
        self.x = x  # (n, 4) theta, P_theta, unit tangent vector, in the integration's type
        self.log_norm = np.zeros(n)  # log |v| accumulated over the renormalisations
        self.fli = np.full(n, -np.inf)  # running max of log |v(j T)|, j = 1..k
        self.megno_sum = np.zeros(n)  # sum_j j (L_j - L_{j-1})
        self.megno_mean_sum = np.zeros(n)  # sum_j Y_j, Y_j = 2 megno_sum_j / j
        self.k = k

    @classmethod
    def start(cls, x0: np.ndarray, v0: np.ndarray) -> TangentRun:
        x = np.empty((x0.shape[0], 4), dtype=x0.dtype)
        x[:, :2] = x0
        x[:, 2:] = v0
        return cls(x)

    def take(self, idx: np.ndarray) -> TangentRun:
        """The sub-run of orbits ``idx`` (copies), e.g. to ship to a worker."""
        sub = TangentRun(self.x[idx].copy(), k=self.k)
        for name in self._ARRAYS:
            setattr(sub, name, getattr(self, name)[idx].copy())
        sub.messages = [self.messages[i] for i in idx]
        return sub

    def put(self, idx: np.ndarray, sub: TangentRun) -> None:
        """Write back a sub-run advanced elsewhere."""
        for name in self._ARRAYS:
            getattr(self, name)[idx] = getattr(sub, name)
        for j, i in enumerate(idx):
            self.messages[i] = sub.messages[j]
        self.k = sub.k

    def fail(self, i: int | np.integer, status: str, s: float, detail: str = "") -> None:
        super().fail(i, status, s, detail)
        for a in (self.log_norm, self.fli, self.megno_sum, self.megno_mean_sum):
            a[i] = np.nan

    #: The per-orbit arrays a run file keeps to continue a run (with ``messages``).
    STATE: ClassVar[tuple[str, ...]] = (
        "x", "log_norm", "fli", "megno_sum", "megno_mean_sum", "min_step", "max_step",
        "steps", "status")

    def state(self) -> dict[str, Any]:
        """What a later block depends on, as plain arrays and a list of messages."""
        return {**{k: getattr(self, k) for k in self.STATE}, "messages": self.messages}

    def load(self, state: dict[str, Any], k: int) -> None:
        """Continue from a `state` taken at period ``k``."""
        for name in self.STATE:
            getattr(self, name)[:] = state[name]
        self.messages[:] = list(state["messages"])
        self.k = k


@dataclass(frozen=True)
class TangentSetup:
    """Everything fixed for an indicator run: the compiled spec, parameters, period,
    options. Plain data, so it travels to any executor's workers."""

    rod: Rod
    spec: Spec
    pars: tuple[float, ...]
    period: float  # T as a float (diagnostics)
    period_fp: Any  # T in the integration's type
    renorm: int
    max_steps: int | None
    threads: int | None
    tol_requested: float | None = None
    # NOTE: with the profile's own period, E(s + k T) = E(s) lets every block start at
    # s = 0, so the phase omega s does not lose eps * omega * s over long runs (see strobe)
    local_time: bool = False

    @property
    def fp(self) -> FloatType:
        return self.spec.fp

    def origin(self, k0: int) -> int:
        """The period whose arc length a block starting at ``k0`` integrates as s = 0."""
        return k0 if self.local_time else 0

    def pool(self, n: int) -> Any:
        """A thread pool for ``n`` orbits (a context manager; None inside for one thread)."""
        return thread_pool(self.threads, -(-n // self.spec.batch))


def make_setup(rod: Rod, *, tol: float | None = None, fp_type: Any = float,
               prec: int | None = None, period: float | None = None,
               renorm: int = DEFAULT_RENORM, batch: bool | None = None, n: int = 1,
               max_steps: int | None = None, threads: int | None = None,
               kind: Kind = "tangent") -> TangentSetup:
    """Validate the options shared by every indicator verb and compile (or fetch) the
    integrator (``kind``: "tangent", one tangent vector; "var", the 2x2 tangent map)."""
    check_rod(rod)
    opts = Options(tol=tol, fp_type=fp_type, prec=prec, max_steps=max_steps, batch=batch,
                   threads=threads)
    fp = opts.fp
    renorm = check_count("renorm", renorm, 1)
    t_per = strobe_period(rod, period)
    period_fp = period_in(fp, rod, period)
    b = choose_batch(fp, n, opts.batch)
    spec = spec_for(rod, kind, fp, opts.tol, batch=b)
    n_pars = np.shape(integrator(spec).pars)[0]
    pars = tuple(pack_pars(rod, 2 * math.pi / t_per, n_pars))
    if b > 1:
        period_fp = float(period_fp)
    return TangentSetup(rod, spec, pars, t_per, period_fp, renorm, opts.max_steps,
                        opts.threads, opts.tol, local_time=period is None)


def advance(setup: TangentSetup, run: TangentRun, k_end: int,
            record: Callable[[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray], None]
            | None = None, *, pool: ThreadPoolExecutor | None = None,
            on_block: Callable[[int], None] | None = None) -> None:
    """Advance ``run`` in place from ``s = run.k T`` to ``s = k_end T``, block by block.

    Blocks end at the multiples of ``setup.renorm`` (counted from s = 0) and at
    ``k_end``; every block restarts the integrators from the stored state, so the result
    depends on ``renorm`` but not on how a run is cut into calls. ``record(k, L, fli,
    megno, alive)`` is called with the values at each period ``k`` of each block, as
    arrays of shape (n,) (NaN for dead orbits); ``on_block(orbit_periods)`` after each
    block (for progress bars).
    """
    while run.k < k_end:
        k0 = run.k
        k1 = min(k_end, (k0 // setup.renorm + 1) * setup.renorm)
        n_alive = int(np.count_nonzero(run.status == "ok"))
        _block(setup, run, k1, record, pool)
        if on_block is not None:
            on_block(n_alive * (k1 - k0))


def _block(setup: TangentSetup, run: TangentRun, k1: int,
           record: Callable[..., None] | None, pool: ThreadPoolExecutor | None) -> None:
    k0, m = run.k, k1 - run.k
    alive = run.alive()
    n = run.x.shape[0]
    # log |v| at the grid points of this block, relative to the stored unit vector
    lv = np.full((n, m + 1), np.nan)
    ends = np.full((n, 4), np.nan, dtype=run.x.dtype) if alive.size else run.x
    if alive.size:
        _integrate(setup, run, alive, k0, k1, lv, ends, pool)
    # theta must stay in (0, pi) off a regular pole; anything non-finite is a failure
    for i in alive:
        if run.status[i] != "ok":
            continue
        bad = ~np.isfinite(lv[i])
        th = float(ends[i, 0])
        if bad.any() or not np.isfinite(th):
            j = int(np.argmax(bad)) if bad.any() else m
            run.fail(i, "non-finite", (k0 + j) * setup.period)
        elif setup.rod.params.pole == 0 and not 0 < th < math.pi:
            run.fail(i, "pole", k1 * setup.period, f" (theta = {th:.6g})")
    alive = run.alive()
    dead = np.flatnonzero(run.status != "ok")
    lv[dead] = np.nan
    lvals = run.log_norm[:, None] + lv  # L_k for k = k0 .. k1
    dl = np.diff(lvals, axis=1)  # L_k - L_{k-1}, k = k0+1 .. k1
    ks = np.arange(k0 + 1, k1 + 1, dtype=float)
    msum = run.megno_sum[:, None] + np.cumsum(ks * dl, axis=1)
    ys = 2.0 * msum / ks
    mmean = run.megno_mean_sum[:, None] + np.cumsum(ys, axis=1)
    fmax = np.maximum.accumulate(np.maximum(run.fli[:, None], lvals[:, 1:]), axis=1)
    if record is not None:
        for j in range(m):
            record(k0 + 1 + j, lvals[:, j + 1], fmax[:, j], mmean[:, j] / ks[j], alive)
    # renormalise: v -> v / |v|, the factor goes into log_norm
    if alive.size:
        v = ends[alive, 2:]
        norms = np.hypot(v[:, 0].astype(float), v[:, 1].astype(float))
        scale = setup.fp.array(1.0 / norms)
        run.x[alive, :2] = ends[alive, :2]
        run.x[alive, 2] = v[:, 0] * scale
        run.x[alive, 3] = v[:, 1] * scale
        run.log_norm[alive] = run.log_norm[alive] + np.log(norms)
    run.fli[:] = fmax[:, -1]
    run.megno_sum[:] = msum[:, -1]
    run.megno_mean_sum[:] = mmean[:, -1]
    run.fli[dead] = run.megno_sum[dead] = run.megno_mean_sum[dead] = np.nan
    run.log_norm[dead] = np.nan
    run.k = k1


def _integrate(setup: TangentSetup, run: TangentRun, alive: np.ndarray, k0: int, k1: int,
               lv: np.ndarray, ends: np.ndarray, pool: ThreadPoolExecutor | None) -> None:
    """One block of the orbits ``alive`` on the engine's runner, sampled at every period."""
    t = setup.period_fp
    org = setup.origin(k0)
    grid = np.array([(k - org) * t for k in range(k0, k1 + 1)],
                    dtype=run.x.dtype if setup.spec.batch == 1 else float)
    s_shift = org * float(t)

    def on_segment(j: int, seg: Segment) -> None:
        i = alive[j]
        if run.record(i, seg, s_shift) and seg.grid is not None:
            out = seg.grid
            lv[i] = np.log(np.hypot(out[:, 2].astype(float), out[:, 3].astype(float)))
            ends[i] = out[-1]

    propagate(setup.spec, list(setup.pars), run.x[alive], t0=grid[0], grid=grid,
              on_segment=on_segment, pool=pool,
              budget=lambda idx: run.remaining(alive[idx], setup.max_steps, k1 - k0))


# --------------------------------------------------------------------------------------
# the verbs


def check_v0(v0: Any, n: int, fp: FloatType) -> np.ndarray:
    """The initial tangent vectors as an (n, 2) array of unit vectors in ``fp``."""
    if v0 is None:
        arr = np.full((n, 2), 1.0 / math.sqrt(2.0))
    else:
        try:
            arr = np.array(v0, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"v0 must be real numbers, but it is {v0!r} instead") from None
        if arr.shape == (2,):
            arr = np.broadcast_to(arr, (n, 2)).copy()
        if arr.shape != (n, 2):
            raise ValueError(f"v0 must have shape (2,) or ({n}, 2), but its shape is"
                             f" {np.shape(v0)} instead")
        norms = np.hypot(arr[:, 0], arr[:, 1])
        if not (np.isfinite(norms).all() and (norms > 0).all()):
            raise ValueError(f"v0 must be finite and non-zero, but it is {v0!r} instead")
        # normalise only rows that are not unit already, so that a stored v0 passes
        # through unchanged (a resume compares it bit for bit)
        off = np.abs(norms - 1.0) > 4 * np.finfo(float).eps
        arr[off] = arr[off] / norms[off, None]
    return fp.array(arr).reshape(n, 2)


def default_every(n_periods: int) -> int:
    """History spacing: every period up to 1000 periods, then ~1000 records in all."""
    return max(1, -(-n_periods // 1000))


def record_periods(n_periods: int, every: int) -> np.ndarray:
    """The periods k at which histories are recorded: multiples of ``every`` and N."""
    ks = np.arange(every, n_periods + 1, every, dtype=np.int64)
    if ks.size == 0 or ks[-1] != n_periods:
        ks = np.append(ks, n_periods)
    return ks


class Recorder:
    """Collects the histories at the recorded periods while a run advances."""

    def __init__(self, n: int, ks: np.ndarray) -> None:
        self.ks = ks
        self.where = {int(k): j for j, k in enumerate(ks)}
        m = ks.size
        self.log_norm = np.full((n, m), np.nan)
        self.fli = np.full((n, m), np.nan)
        self.megno = np.full((n, m), np.nan)

    def __call__(self, k: int, lvals: np.ndarray, fmax: np.ndarray, megno: np.ndarray,
                 alive: np.ndarray) -> None:
        j = self.where.get(k)
        if j is not None:
            self.log_norm[:, j] = lvals
            self.fli[:, j] = fmax
            self.megno[:, j] = megno


class IndicatorStepper:
    """An indicator computation advanced chunk by chunk: what `indicators` runs in one go and
    `kirchtaylor.run_indicators` streams to a file.

    The constructor validates and compiles; `advance` integrates to a later period and
    returns the histories recorded on the way; `run` holds the state (`TangentRun.state`,
    `TangentRun.load` to continue a stored run); `result` packages it.
    """

    def __init__(self, rod: Rod, initial: Any, n_periods: int, *, v0: Any = None,
                 renorm: int = DEFAULT_RENORM, every: int | None = None,
                 tol: float | None = None, fp_type: Any = float, prec: int | None = None,
                 period: float | None = None, batch: bool | None = None,
                 threads: int | None = None, max_steps: int | None = None,
                 executor: Executor | None = None, block: int | None = None) -> None:
        self.n_periods = check_count("n_periods", n_periods, 1, MAX_PERIODS)
        self.setup = make_setup(
            rod, tol=tol, fp_type=fp_type, prec=prec, period=period, renorm=renorm,
            batch=batch, n=_count_rows(initial), max_steps=max_steps,
            threads=1 if executor is not None and threads is None else threads)
        fp = self.setup.fp
        self.x0 = check_initial(initial, fp)
        check_theta_inside("initial", self.x0, rod.params.pole)
        n = self.x0.shape[0]
        self.every = (default_every(self.n_periods) if every is None
                      else check_count("every", every, 1))
        self.v0 = check_v0(v0, n, fp)
        if block is not None:
            check_count("block", block, 1)
        self.executor, self.block = executor, block
        self.run = TangentRun.start(self.x0, self.v0)
        self.ks = record_periods(self.n_periods, self.every)

    def advance(self, k_end: int, on_block: Callable[[int], None] | None = None) -> Recorder:
        """Integrate from the current period to ``k_end``; the histories at the recorded
        periods crossed (``ks`` in ``(k, k_end]``). ``on_block(orbit_periods)`` after each
        block of work (for progress bars)."""
        k0 = self.run.k
        rec = Recorder(self.x0.shape[0], self.ks[(self.ks > k0) & (self.ks <= k_end)])
        n = self.x0.shape[0]
        with self.setup.pool(n if self.executor is None else 1) as pool:
            advance_on(self.setup, self.run, k_end, rec, executor=self.executor,
                       block=self.block, pool=pool,
                       on_block=on_block if on_block is not None else _ignore)
        return rec

    def result(self, ks: np.ndarray, log_norm: np.ndarray, fli_h: np.ndarray,
               megno_h: np.ndarray, **settings: Any) -> ChaosIndicators:
        """The `ChaosIndicators` of the run so far, with the given histories."""
        return result_from(self.setup, self.run, ks, log_norm, fli_h, megno_h,
                           settings={"renorm": self.setup.renorm, "every": self.every,
                                     "v0": np.asarray(self.v0, float)[0].tolist(),
                                     **settings})


def _ignore(_: int) -> None:
    pass


def indicators(
    rod: Rod,
    initial: Any,
    n_periods: int,
    *,
    v0: Any = None,
    renorm: int = DEFAULT_RENORM,
    every: int | None = None,
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    period: float | None = None,
    batch: bool | None = None,
    threads: int | None = None,
    chunk: int | None = None,
    max_steps: int | None = None,
    executor: Executor | None = None,
    block: int | None = None,
    progress: bool = False,
) -> ChaosIndicators:
    """Lyapunov exponent, FLI and MEGNO of many orbits of the strobe map, in one
    integration of the tangent system.

    Parameters
    ----------
    rod : Rod
        The rod; its profile's period T is the strobe period unless ``period`` is given.
    initial : array_like, shape (n, 2)
        ``(theta, P_theta)`` at ``s = 0`` of each orbit.
    n_periods : int
        N, the number of periods (>= 1); the run covers ``0 <= s <= N T``.
    v0 : array_like, shape (2,) or (n, 2), optional
        Initial tangent vector in the ``(theta, P_theta)`` plane, normalised to 1. Default
        ``(1, 1)/sqrt(2)`` (the FLI depends on it; the exponent does not).
    renorm : int
        Periods between renormalisations of the tangent vector (default 10). Each
        renormalisation restarts the integrators, so results depend on it at the level of
        rounding; it must keep ``|v|`` far from overflow (growth ``exp(lambda renorm T)``).
    every : int, optional
        Record the histories every ``every`` periods (and at N). Default: every period up
        to N = 1000, ~1000 records beyond.
    tol, fp_type, prec, period, batch, threads, progress
        As for `strobe`.
    max_steps : int, optional
        Budget of Taylor steps per orbit (an orbit over budget ends with "max-steps"). In
        SIMD batch mode the lanes of a batch step together, so the budget is checked per
        batch against its busiest orbit. Default: 10 000 steps per period (as `strobe`)
        for each block of periods, which stops runaway orbits instead of hanging.
    chunk : int, optional
        Periods per call of the block driver, rounded up to a multiple of ``renorm`` (it
        does not change the result).
    executor : concurrent.futures.Executor, optional
        Spread blocks of orbits over it (a process pool, a ``dask.distributed`` client's
        executor, ...); default: this process, with ``threads`` heyoka threads.
    block : int, optional
        Orbits per task given to ``executor`` (default: about 4 tasks per ``threads``).

    Returns
    -------
    ChaosIndicators
        The same numbers, bit for bit, whatever ``threads``, ``chunk``, ``executor`` and
        ``block``.

    Raises
    ------
    ValueError
        For a bad ``initial``, ``v0``, ``n_periods``, ``renorm``, ``every``, ``chunk``,
        ``block``, ``tol``, ``fp_type``/``prec``, a homogeneous rod without ``period``, or
        ``batch=True`` with a type other than double.

    Notes
    -----
    With ``x = (theta, P_theta)`` and ``x' = f(x, s)`` (paper eq. 1 with
    ``E(s) = 1 + alpha cos(omega s)``), the tangent vector obeys ``v' = (df/dx) v``,
    ``v(0) = v0``. Writing ``L_k = log |v(k T)|`` (accumulated over renormalisations):

    * the finite-arc-length exponent is ``lambda_N = L_N / (N T)``; for a regular orbit
      ``|v|`` grows at most linearly and ``lambda_N ~ log(N) / (N T) -> 0``, in a chaotic
      zone ``lambda_N`` tends to a positive limit;
    * the FLI is ``max_{1 <= k <= N} L_k`` [1]_: ``~ log N`` on a torus, ``~ lambda N T``
      in chaos, bounded at an elliptic fixed point;
    * MEGNO for maps [2]_: ``Y_N = (2/N) sum_k k (L_k - L_{k-1})``, ``<Y>_N = (1/N)
      sum_k Y_k``, which tends to 0 at an elliptic fixed point, 2 on a torus and grows
      like ``lambda T N / 2`` in chaos. It costs nothing beyond the FLI.

    The batch (SIMD) and scalar integrators round differently, and a chaotic orbit
    amplifies the difference: compare runs made with the same ``batch``.

    The integration runs in ``fp_type``; the log norms and the running sums are kept in
    double, which is ample for indicators (their relative rounding is ~1e-16 per period).

    References
    ----------
    .. [1] C. Froeschle, E. Lega, R. Gonczi, "Fast Lyapunov indicators. Application to
       asteroidal motion", Celest. Mech. Dyn. Astron. 67, 41 (1997).
    .. [2] P. M. Cincotta, C. M. Giordano, C. Simo, "Phase space structure of
       multi-dimensional systems by means of the mean exponential growth factor of nearby
       orbits", Physica D 182, 151 (2003).

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> ci = indicators(rod, [[2.08, 0.0]], 50)
    >>> ci.lyapunov.shape, ci.ok
    ((1,), True)
    """
    block = check_parallel(executor, block)
    if chunk is not None:
        check_count("chunk", chunk, 1)
        deprecated("indicators(chunk=) no longer does anything (progress and results never"
                   " depended on it)", stacklevel=2)
    st = IndicatorStepper(rod, initial, n_periods, v0=v0, renorm=renorm, every=every, tol=tol,
                          fp_type=fp_type, prec=prec, period=period, batch=batch,
                          threads=threads, max_steps=max_steps, executor=executor, block=block)
    bar = progress_bar(progress, st.x0.shape[0] * st.n_periods, "indicators")
    try:
        rec = st.advance(st.n_periods, bar.update)
    finally:
        bar.close()
    return st.result(rec.ks, rec.log_norm, rec.fli, rec.megno)


def advance_on(setup: TangentSetup, run: TangentRun, k_end: int, rec: Recorder, *,
               executor: Executor | None, block: int | None, pool: ThreadPoolExecutor | None,
               on_block: Callable[[int], None]) -> None:
    """`advance` in this process (threads from ``pool``), or spread over ``executor`` in
    blocks of orbits (`run_block` on each worker); the numbers are the same either way."""
    if executor is None:
        advance(setup, run, k_end, rec, pool=pool, on_block=on_block)
        return
    k0 = run.k
    blocks = split_orbits(run.x.shape[0], block, setup.spec.batch, per_core=4)
    futures = [executor.submit(run_block, setup, run.take(idx), k_end, rec.ks)
               for idx in blocks]
    for idx, fut in zip(blocks, futures, strict=True):
        sub, lg, fl, mg = fut.result()
        run.put(idx, sub)
        rec.log_norm[idx], rec.fli[idx], rec.megno[idx] = lg, fl, mg
        on_block(idx.size * (k_end - k0))


def _count_rows(initial: Any) -> int:
    """Rows of ``initial`` for the SIMD-batch choice (validated right after)."""
    shape = np.shape(initial)
    return int(shape[0]) if len(shape) == 2 else 1


def run_block(setup: TangentSetup, run: TangentRun, k_end: int, ks: np.ndarray
              ) -> tuple[TangentRun, np.ndarray, np.ndarray, np.ndarray]:
    """Advance a (sub-)run to ``k_end`` and return it with the histories recorded at the
    periods ``ks`` it crossed. A top-level function of plain data: it runs on any
    executor's worker, which compiles the integrator once."""
    rec = Recorder(run.x.shape[0], ks)
    with setup.pool(run.x.shape[0]) as pool:
        advance(setup, run, k_end, rec, pool=pool)
    return run, rec.log_norm, rec.fli, rec.megno


def result_from(setup: TangentSetup, run: TangentRun, ks: np.ndarray, log_norm: np.ndarray,
                fli_h: np.ndarray, megno_h: np.ndarray, *, settings: dict[str, Any]
                ) -> ChaosIndicators:
    """Package a finished run (also used by `kirchtaylor.chaos.runs` to rebuild a result
    from a file)."""
    n_periods = run.k
    t = setup.period
    lyap = run.log_norm / (n_periods * t)
    megno = run.megno_mean_sum / n_periods
    tol = integrator(setup.spec).tol
    prov = Provenance.of(setup.rod, setup.fp, tol, setup.tol_requested, period=t,
                         n_periods=n_periods, batch=setup.spec.batch, **settings)
    return ChaosIndicators(lyap, run.fli.copy(), megno, ks * t, log_norm, fli_h, megno_h,
                           run.x[:, :2].copy(), t, n_periods, run.status.copy(),
                           tuple(run.messages), run.steps.copy(), run.min_step.copy(),
                           run.max_step.copy(), prov)


def lyapunov(rod: Rod, initial: Any, n_periods: int, **options: Any) -> ChaosIndicators:
    """Finite-arc-length largest Lyapunov exponent (per unit arc length) of each orbit,
    with its convergence history.

    The same integration as `indicators`, which documents every keyword option and the
    mathematics; the exponent is ``.lyapunov`` (alias ``.exponent``), shape (n,), its
    history ``.history``, shape (n, m), at arc lengths ``.s_history``.

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> res = lyapunov(rod, [[2.08, 0.0]], 40)
    >>> res.exponent.shape, res.history.shape
    ((1,), (1, 40))
    """
    return indicators(rod, initial, n_periods, **options)


def fli(rod: Rod, initial: Any, n_periods: int, **options: Any) -> ChaosIndicators:
    """Fast Lyapunov indicator of each orbit, ``max_{1<=k<=N} log |v(k T)|`` with a fixed
    unit initial tangent vector ``v0`` (Froeschle, Lega & Gonczi 1997), with MEGNO and the
    exponent from the same integration.

    See `indicators` for the options and the mathematics; the FLI is ``.fli``, shape (n,),
    its history ``.fli_history``.

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> res = fli(rod, [[2.08, 0.0], [2.3, 0.0]], 40)
    >>> res.fli.shape
    (2,)
    """
    return indicators(rod, initial, n_periods, **options)


# --------------------------------------------------------------------------------------
# maps over a grid


@dataclass(frozen=True, repr=False)
class IndicatorMap(OrbitStatuses):
    """Chaos indicators on a ``(theta, P_theta)`` grid at one rod.

    Attributes
    ----------
    theta : ndarray, shape (nt,)
    p_theta : ndarray, shape (np,)
        The grid axes.
    fli, megno, lyapunov : ndarray, shape (np, nt)
        Indicators per cell (rows: P_theta, columns: theta, as an image), NaN where the
        orbit failed.
    status : ndarray of str, shape (np, nt)
        Per cell, one of `kirchtaylor.ORBIT_STATUSES`.
    n_periods : int
        Periods integrated.
    period : float
        The strobe period T.
    omega_ratio : float or None
        ``omega / omega0`` of the rod.
    provenance : Provenance
    """

    theta: np.ndarray
    p_theta: np.ndarray
    fli: np.ndarray
    megno: np.ndarray
    lyapunov: np.ndarray
    status: np.ndarray
    n_periods: int
    period: float
    omega_ratio: float | None
    provenance: Provenance = field(repr=False)

    def values(self, indicator: Indicator = "fli") -> np.ndarray:
        """The map of one indicator, shape (np, nt): "fli", "megno" or "lyapunov".

        Raises
        ------
        ValueError
            For an unknown indicator.
        """
        check_choice("indicator", indicator, INDICATORS)
        return np.asarray(getattr(self, indicator))

    @property
    def theta_edges(self) -> np.ndarray:
        """Cell edges along theta, shape (nt + 1,): midpoints between the grid values, and
        half a spacing beyond the ends (for ``pcolormesh``)."""
        return _edges(self.theta)

    @property
    def p_theta_edges(self) -> np.ndarray:
        """Cell edges along P_theta, shape (np + 1,)."""
        return _edges(self.p_theta)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(left, right, bottom, top)``: the outer edges of the corner cells, as
        ``imshow(values, extent=..., origin="lower")`` wants them, so every cell is drawn
        centred on its grid point (the grid's end points would shift the cells by up to
        half a spacing). For a non-uniform grid use `theta_edges`, `p_theta_edges` and
        ``pcolormesh``."""
        te, pe = self.theta_edges, self.p_theta_edges
        return float(te[0]), float(te[-1]), float(pe[0]), float(pe[-1])

    def to_xarray(self) -> Any:
        """The map as an ``xarray.Dataset`` on dimensions ``(p_theta, theta)``, with units
        and the provenance in ``attrs`` (needs the optional ``xarray`` extra)."""
        from ..io.export import indicator_map_dataset

        return indicator_map_dataset(self)

    def save(self, path: Any) -> Any:
        """Write the map to ``.csv`` (one row per cell), ``.npz`` or ``.h5``/``.hdf5`` by
        suffix, with units and provenance, under a temporary name renamed into place;
        returns the path."""
        from ..io.export import save_indicator_map

        return save_indicator_map(self, path)

    def plot(self, ax: Any = None, *, indicator: Indicator = "megno",
             vmax: float | None = None, fixed_points: Any = ()) -> Any:
        """Draw the map of ``indicator`` on ``ax`` (a new figure when None) with a colour
        bar on a fixed scale: MEGNO from 0 to 8 with the regular value 2 and the chaos
        threshold 4 marked; FLI from 0 to twice its chaos threshold (`default_threshold`,
        marked); the exponent from 0 to 5 times its threshold. ``fixed_points`` (objects
        with ``.theta``, ``.p_theta``, ``.stability``) are marked. Returns the axes.
        """
        from ..present.figures import plot_indicator_grid

        check_choice("indicator", indicator, INDICATORS)
        if ax is not None and not hasattr(ax, "pcolormesh"):
            raise BadTypeError(f"ax must be a matplotlib Axes or None, but it is"
                               f" {short_repr(ax, 60)} instead")
        if vmax is not None:
            vmax = check_positive("vmax", vmax)
        vals = self.values(indicator)
        marks: dict[str, float] = {}
        if indicator == "megno":
            top = 8.0
            marks = {"regular (2)": 2.0, "chaos threshold (4)": 4.0}
            label = r"MEGNO $\langle Y\rangle_N$"
        elif indicator == "fli":
            thr = default_threshold("fli", self.n_periods)
            top = 2.0 * thr
            marks = {f"chaos threshold ({thr:.3g})": thr}
            label = r"FLI $\max_k \log|v(kT)|$"
        else:
            thr = default_threshold("lyapunov", self.n_periods) / self.period
            top = 5.0 * thr
            marks = {f"chaos threshold ({thr:.3g})": thr}
            label = r"$\lambda_N$ (per unit arc length)"
        ratio = "" if self.omega_ratio is None else rf"$\omega/\omega_0$ = {self.omega_ratio:.4g}, "
        alpha = self.provenance.profile.get("alpha")
        title = ratio + (rf"$\alpha$ = {alpha:g}, " if alpha is not None else "") + (
            f"N = {self.n_periods} periods")
        return plot_indicator_grid(ax, self.theta_edges, self.p_theta_edges, vals,
                                   vmin=0.0, vmax=top if vmax is None else float(vmax),
                                   label=label, marks=marks, fixed_points=fixed_points,
                                   title=title)

    def pick(self, kind: Literal["chaotic", "regular"] = "chaotic", n: int = 1,
             **options: Any) -> np.ndarray:
        """Initial conditions of ``kind`` from this map: see `pick_orbits`."""
        return pick_orbits(self, kind, n, **options)

    def __repr__(self) -> str:
        ratio = "homogeneous" if self.omega_ratio is None else (
            f"omega/omega0 = {self.omega_ratio:.6g}")
        frac = chaotic_fraction(self)
        return (f"IndicatorMap({self.p_theta.size}x{self.theta.size} cells, theta"
                f" {self.theta[0]:.4g}..{self.theta[-1]:.4g}, P_theta {self.p_theta[0]:.4g}.."
                f"{self.p_theta[-1]:.4g}, {ratio}, {self.n_periods} periods; MEGNO > 4 in"
                f" {100 * frac:.1f}% of the cells; {self.message})")


def _edges(axis: np.ndarray) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    if a.size == 1:
        half = max(abs(a[0]) * 1e-3, 1e-3)
        return np.array([a[0] - half, a[0] + half])
    mid = (a[1:] + a[:-1]) / 2
    return np.concatenate([[a[0] - (mid[0] - a[0])], mid, [a[-1] + (a[-1] - mid[-1])]])


def grid_points(theta: Any, p_theta: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validated grid axes and the (np * nt, 2) initial conditions, row-major in P."""
    th = check_reals("theta", theta, min_size=1)
    pp = check_reals("p_theta", p_theta, min_size=1)
    tt, qq = np.meshgrid(th, pp)
    return th, pp, np.c_[tt.ravel(), qq.ravel()]


def indicator_map(rod: Rod, theta: Any, p_theta: Any, n_periods: int,
                  **options: Any) -> IndicatorMap:
    """Indicators of the orbits started on the grid ``theta x p_theta``.

    Parameters
    ----------
    rod : Rod
    theta : array_like, shape (nt,)
        Grid of initial theta.
    p_theta : array_like, shape (np,)
        Grid of initial P_theta.
    n_periods : int
        Periods to integrate.
    **options
        As for `indicators` (``v0``, ``renorm``, ``tol``, ``fp_type``, ``prec``, ``batch``,
        ``threads``, ``max_steps``, ``executor``, ``block``, ``progress``); no histories
        are kept.

    Returns
    -------
    IndicatorMap

    Raises
    ------
    ValueError
        For an empty or non-finite axis, and as `indicators`.

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=1.0)
    >>> m = indicator_map(rod, [1.0, 2.0], [0.0], 20)
    >>> m.fli.shape
    (1, 2)
    """
    th, pp, init = grid_points(theta, p_theta)
    n_periods = check_count("n_periods", n_periods, 1, MAX_PERIODS)
    if "every" in options:
        raise TypeError("indicator_map() got an unexpected keyword argument 'every'")
    ci = indicators(rod, init, n_periods, every=n_periods, **options)
    return map_from(rod, th, pp, ci)


def map_from(rod: Rod, th: np.ndarray, pp: np.ndarray, ci: ChaosIndicators) -> IndicatorMap:
    shape = (pp.size, th.size)
    return IndicatorMap(th, pp, ci.fli.reshape(shape), ci.megno.reshape(shape),
                        ci.lyapunov.reshape(shape), ci.status.astype(str).reshape(shape),
                        ci.n_periods, ci.period, rod.omega_ratio if rod.modulus else None,
                        ci.provenance)


def default_threshold(indicator: Indicator, n_periods: int) -> float:
    """Chaos threshold of an indicator after N periods.

    FLI: ``2 log N + log 10`` (a regular orbit's ``|v|`` grows like a N with a twist
    factor a of order one to ten, so its FLI stays below ``log N + log 10``; a chaotic one
    grows like ``lambda N T``). MEGNO: 4 (regular orbits approach 0 or 2). Lyapunov:
    ``2 (log N + log 10) / (N T)`` is the same as FLI's bound per unit arc length, returned
    here per period (multiply by 1/T), so it needs the period: use FLI or MEGNO instead.
    """
    n = check_count("n_periods", n_periods, 1, MAX_PERIODS)
    if indicator == "fli":
        return 2.0 * math.log(n) + math.log(10.0)
    if indicator == "megno":
        return 4.0
    if indicator == "lyapunov":
        return 2.0 * (math.log(n) + math.log(10.0)) / n
    check_choice("indicator", indicator, INDICATORS)
    raise AssertionError("unreachable")  # pragma: no cover


def chaotic_fraction(imap: IndicatorMap, *, indicator: Indicator = "megno",
                     threshold: float | None = None, mask: Any = None) -> float:
    """Fraction of the grid cells (among those whose orbit completed) flagged chaotic.

    Parameters
    ----------
    imap : IndicatorMap
    indicator : {"megno", "fli", "lyapunov"}
    threshold : float, optional
        A cell is chaotic when its indicator exceeds it; default `default_threshold`
        (for "lyapunov" per period: the exponent times T is compared).
    mask : array_like of bool, shape (np, nt), optional
        Cells to count (e.g. those inside the region the map fills).

    Returns
    -------
    float
        In [0, 1]; NaN only when no cell completed.
    """
    check_instance("imap", imap, IndicatorMap, "an IndicatorMap")
    vals = imap.values(indicator)
    if indicator == "lyapunov":
        vals = vals * imap.period
    thr = default_threshold(indicator, imap.n_periods) if threshold is None else check_finite(
        "threshold", threshold)
    ok = np.isfinite(vals) & (imap.status == "ok")
    if mask is not None:
        m = np.asarray(mask)
        if m.dtype != bool:
            raise BadTypeError(f"mask must be an array of booleans, but its dtype is"
                               f" {m.dtype}")
        if m.shape != vals.shape:
            raise ValueError(f"mask must have shape {vals.shape}, but its shape is {m.shape}")
        ok &= m
    if not ok.any():
        return math.nan
    return float(np.count_nonzero(vals[ok] > thr) / np.count_nonzero(ok))


def regular_threshold(indicator: Indicator, n_periods: int) -> float:
    """Regular side of an indicator after N periods (`pick_orbits`): MEGNO 2.5 (0 at an
    elliptic centre, 2 on a torus, growing like ``lambda N T / 2`` in chaos); FLI
    ``log N + log 10`` (a torus's ``|v|`` grows like a N with a of order one to ten);
    the exponent, per period, ``(log N + log 10) / N`` (multiply by 1/T for arc length).
    """
    check_choice("indicator", indicator, INDICATORS)
    n = check_count("n_periods", n_periods, 1, MAX_PERIODS)
    if indicator == "megno":
        return 2.5
    if indicator == "fli":
        return math.log(n) + math.log(10.0)
    if indicator == "lyapunov":
        return (math.log(n) + math.log(10.0)) / n
    raise ValueError(f"indicator must be one of {INDICATORS}, but it is {indicator!r}"
                     " instead")


def pick_orbits(imap: IndicatorMap, kind: Literal["chaotic", "regular"] = "chaotic",
                n: int = 1, *, indicator: Indicator = "megno", threshold: float | None = None,
                interior: bool = True) -> np.ndarray:
    """Initial conditions of chaotic (or regular) orbits read off an indicator map.

    Parameters
    ----------
    imap : IndicatorMap
    kind : {"chaotic", "regular"}
        Chaotic: the cell's indicator is above ``threshold`` (default `default_threshold`:
        MEGNO 4, FLI ``2 log N + log 10``). Regular: below it (default
        `regular_threshold`: MEGNO 2.5, FLI ``log N + log 10``). Cells between the two
        defaults are picked by neither; for "lyapunov" the exponent times T is compared.
    n : int
        How many to pick (>= 1).
    indicator : {"megno", "fli", "lyapunov"}
    threshold : float, optional
        Replaces the default of ``kind``.
    interior : bool
        Pick only cells whose eight neighbours (those inside the grid) are of the same
        kind and completed, so a pick does not sit on a boundary between a chaotic layer
        and a torus that the grid does not resolve.

    Returns
    -------
    ndarray, shape (k, 2)
        ``(theta, P_theta)`` of the picks, ``k <= n`` (fewer when fewer cells qualify,
        none when none does). The first is the most extreme cell (largest indicator for
        chaotic, smallest for regular); each next one the qualifying cell farthest from
        those already picked, in coordinates scaled by the grid's extent, so the picks
        spread over the region.

    Raises
    ------
    TypeError
        If ``imap`` is not an `IndicatorMap`.
    ValueError
        For a bad ``kind``, ``n``, ``indicator`` or ``threshold``.

    Examples
    --------
    >>> rod = Rod.paper(omega_ratio=1.0, alpha=0.5)
    >>> m = indicator_map(rod, [0.6, 1.0, 1.4], [-0.2, 0.0, 0.2], 50)
    >>> pick_orbits(m, "chaotic", 2, interior=False).shape[1]
    2
    """
    if not isinstance(imap, IndicatorMap):
        raise BadTypeError(f"imap must be an IndicatorMap, but it is {type(imap).__name__}")
    check_choice("kind", kind, ("chaotic", "regular"))
    # capped as a branch's points are (the picks are chosen one by one over all cells)
    n = check_count("n", n, 1, MAX_POINTS)
    check_choice("indicator", indicator, INDICATORS)
    interior = check_flag("interior", interior)
    vals = imap.values(indicator).astype(float)
    if indicator == "lyapunov":
        vals = vals * imap.period
    if threshold is None:
        thr = (default_threshold(indicator, imap.n_periods) if kind == "chaotic"
               else regular_threshold(indicator, imap.n_periods))
    else:
        thr = check_finite("threshold", threshold)
    done = np.isfinite(vals) & (imap.status == "ok")
    good = done & ((vals > thr) if kind == "chaotic" else (vals < thr))
    if interior:
        padded = np.pad(good, 1, constant_values=True)
        inside = np.pad(np.ones_like(good), 1, constant_values=False)
        ok = good.copy()
        rows, cols = good.shape
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                nb = padded[1 + di: 1 + di + rows, 1 + dj: 1 + dj + cols]
                real = inside[1 + di: 1 + di + rows, 1 + dj: 1 + dj + cols]
                ok &= nb | ~real
        good = ok
    cand = np.argwhere(good)
    if cand.size == 0:
        return np.zeros((0, 2))
    pts = np.c_[imap.theta[cand[:, 1]], imap.p_theta[cand[:, 0]]].astype(float)
    span = np.array([np.ptp(imap.theta) or 1.0, np.ptp(imap.p_theta) or 1.0])
    scaled = pts / span
    score = vals[cand[:, 0], cand[:, 1]]
    first = int(np.argmax(score) if kind == "chaotic" else np.argmin(score))
    chosen = [first]
    dist = np.hypot(*(scaled - scaled[first]).T)
    while len(chosen) < min(n, len(pts)):
        nxt = int(np.argmax(dist))
        chosen.append(nxt)
        dist = np.minimum(dist, np.hypot(*(scaled - scaled[nxt]).T))
    return pts[chosen]
