"""Parameter sweeps over omega/omega0 x alpha x initial conditions on any
``concurrent.futures.Executor``.

A sweep is cut into cells, one per (omega ratio, alpha). A cell is plain data (a frozen
dataclass of numbers and numpy arrays, no integrator) and is computed by the top-level
function `run_cell`, so it pickles to a process pool, a ``dask.distributed`` client's
executor (``client.get_executor()``) or Ray's, and each worker compiles its integrators
once. The default executor runs the cells one after the other in this process.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import (
    MAX_PERIODS,
    BadTypeError,
    check_choice,
    check_count,
    check_fits,
    check_initial,
    check_instance,
    check_parallel,
    check_reals,
)
from ..engine.fp import FLOAT_TYPES, resolve_fp
from ..engine.options import Options
from ..engine.runner import progress_bar
from ..maps.strobe import BULK_METHOD, METHODS, strobe
from ..model.params import RodParameters
from ..model.rod import READINGS, Rod
from ..results import OrbitStatuses, Provenance, versions
from .indicators import DEFAULT_RENORM, INDICATORS, default_threshold, indicators

__all__ = ["InlineExecutor", "SweepCell", "SweepResult", "fp_type_named", "run_cell", "sweep"]

WHAT = ("strobe", "indicators")


class InlineExecutor(Executor):
    """An executor that runs each task at once, in the calling thread (the default)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        """Run ``fn(*args, **kwargs)`` now; a done future holds its result or exception."""
        fut: Future[Any] = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # handed to the caller through the future
            fut.set_exception(exc)
        return fut


def fp_type_named(name: str, prec: int | None = None) -> Any:
    """The ``fp_type`` for a `FloatType` name (a name pickles where a type may not)."""
    if name not in FLOAT_TYPES:
        raise ValueError(f"fp type name must be one of {tuple(FLOAT_TYPES)}, but it is"
                         f" {name!r}")
    return FLOAT_TYPES[name]


@dataclass(frozen=True)
class SweepCell:
    """One cell of a sweep: everything a worker needs, as plain picklable data.

    Attributes
    ----------
    params : RodParameters
    omega_ratio, alpha : float
        The cell's frequency ratio and amplitude.
    reading : str
        How omega0 is read (see `kirchtaylor.READINGS`).
    initial : ndarray, shape (n, 2)
        The initial conditions, float64.
    n_periods : int
    what : tuple of str
        "strobe" and/or "indicators".
    tol, fp_name, prec, renorm, method, threads
        The integration settings, as for `sweep`.
    index : tuple of int
        The cell's (omega, alpha) position in the sweep.
    """

    params: RodParameters
    omega_ratio: float
    alpha: float
    reading: str
    initial: np.ndarray  # (n, 2) float64
    n_periods: int
    what: tuple[str, ...]
    tol: float | None = None
    fp_name: str = "double"
    prec: int | None = None
    renorm: int = DEFAULT_RENORM
    method: str = BULK_METHOD
    threads: int | None = 1
    index: tuple[int, int] = (0, 0)

    def rod(self) -> Rod:
        """The cell's rod."""
        return Rod.paper(self.omega_ratio, self.alpha, params=self.params,
                         reading=self.reading)  # type: ignore[arg-type]


def run_cell(cell: SweepCell) -> dict[str, Any]:
    """Compute one cell (runs on a worker): a dict of plain numpy arrays."""
    check_instance("cell", cell, SweepCell, "a SweepCell")
    rod = cell.rod()
    fp_type = fp_type_named(cell.fp_name)
    out: dict[str, Any] = {"index": cell.index, "period": rod.period, "versions": versions()}
    common = {"tol": cell.tol, "fp_type": fp_type, "prec": cell.prec, "threads": cell.threads}
    if "strobe" in cell.what:
        sm = strobe(rod, cell.initial, cell.n_periods, method=cell.method,  # type: ignore[arg-type]
                    **common)
        out["points"] = sm.points.astype(float)
        out["strobe_status"] = sm.status.astype(str)
    if "indicators" in cell.what:
        ci = indicators(rod, cell.initial, cell.n_periods, renorm=cell.renorm,
                        every=cell.n_periods, **common)
        out.update(lyapunov=ci.lyapunov, fli=ci.fli, megno=ci.megno,
                   indicator_status=ci.status.astype(str))
    return out


@dataclass(frozen=True, repr=False)
class SweepResult(OrbitStatuses):
    """A sweep over ``omega_ratio x alpha`` with the same initial conditions in each cell.

    Attributes
    ----------
    omega_ratio : ndarray, shape (no,)
    alpha : ndarray, shape (na,)
    initial : ndarray, shape (n, 2)
    n_periods : int
    points : ndarray, shape (no, na, n, n_periods + 1, 2) or None
        Strobe points (float64) when the sweep computed them.
    strobe_status : ndarray of str, shape (no, na, n) or None
    lyapunov, fli, megno : ndarray, shape (no, na, n) or None
        Indicators when the sweep computed them.
    indicator_status : ndarray of str, shape (no, na, n) or None
    period : ndarray, shape (no, na)
        The strobe period of each cell.
    provenance : Provenance
        The rod's constants, the precision, and the sweep's settings (the profile is the
        cosine one, its omega and alpha the axes).
    """

    omega_ratio: np.ndarray
    alpha: np.ndarray
    initial: np.ndarray
    n_periods: int
    period: np.ndarray
    points: np.ndarray | None
    strobe_status: np.ndarray | None
    lyapunov: np.ndarray | None
    fli: np.ndarray | None
    megno: np.ndarray | None
    indicator_status: np.ndarray | None
    provenance: Provenance = field(repr=False)

    @property
    def status(self) -> np.ndarray:
        """Per cell and orbit, "ok" or the first failure of its strobe run or indicator run
        (shape (no, na, n))."""
        parts = [a for a in (self.strobe_status, self.indicator_status) if a is not None]
        out = parts[0].astype(object).copy()
        if len(parts) == 2:
            out = np.where(out == "ok", parts[1], out)
        return out

    def chaotic_fraction(self, *, indicator: str = "megno",
                         threshold: float | None = None) -> np.ndarray:
        """Fraction of each cell's orbits flagged chaotic, shape (no, na) (see
        `kirchtaylor.chaotic_fraction` for the thresholds)."""
        if self.fli is None or self.megno is None or self.lyapunov is None:
            raise ValueError("this sweep computed no indicators (what= did not include"
                             " 'indicators')")
        if indicator not in INDICATORS:
            raise ValueError(f"indicator must be one of {INDICATORS}, but it is"
                             f" {indicator!r} instead")
        vals = np.asarray(getattr(self, indicator), dtype=float)
        if indicator == "lyapunov":
            vals = vals * self.period[..., None]
        thr = default_threshold(indicator, self.n_periods) if threshold is None else float(  # type: ignore[arg-type]
            threshold)
        ok = np.isfinite(vals) & (np.asarray(self.indicator_status) == "ok")
        n_ok = ok.sum(-1)
        frac = np.where(n_ok > 0, (ok & (vals > thr)).sum(-1) / np.maximum(n_ok, 1), math.nan)
        return np.asarray(frac, dtype=float)


def _axis(name: str, values: Any, *, positive: bool, below_one: bool = False) -> np.ndarray:
    a = check_reals(name, values, min_size=1)
    if positive and not (a > 0).all():
        raise ValueError(f"{name} must be positive, but it is {values!r} instead")
    if below_one and not ((a >= 0) & (a < 1)).all():
        raise ValueError(f"{name} must satisfy 0 <= alpha < 1, but it is {values!r} instead")
    return a


def sweep(
    omega_ratios: Sequence[float] | np.ndarray,
    alphas: Sequence[float] | np.ndarray,
    initial: Any,
    n_periods: int,
    *,
    what: Sequence[str] = ("indicators",),
    params: RodParameters | None = None,
    reading: str = "frequency",
    executor: Executor | None = None,
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    renorm: int = DEFAULT_RENORM,
    method: str = BULK_METHOD,
    threads: int | None = None,
    progress: bool = False,
) -> SweepResult:
    """Strobe maps and/or chaos indicators for every (omega ratio, alpha) pair.

    Parameters
    ----------
    omega_ratios : sequence of float, shape (no,)
        ``omega / omega0`` values (under ``reading``, see `Rod.paper`).
    alphas : sequence of float, shape (na,)
        Modulus amplitudes, ``0 <= alpha < 1``.
    initial : array_like, shape (n, 2)
        ``(theta, P_theta)`` at ``s = 0``, the same in every cell.
    n_periods : int
    what : sequence of {"strobe", "indicators"}
        What to compute per cell.
    params : RodParameters, optional
        The rod's constants (default the paper's).
    executor : concurrent.futures.Executor, optional
        Where the cells run: e.g. ``ProcessPoolExecutor()``, or ``client.get_executor()``
        of a ``dask.distributed`` client. Default: in this process, one cell after another.
    tol, fp_type, prec, renorm
        As for `strobe` and `kirchtaylor.indicators`.
    method : {"grid", "event"}
        As for `strobe`; default "grid", which costs less than "event" for the same points
        (bit for bit in SIMD batches, see docs/guide.md).
    threads : int, optional
        heyoka threads per cell. Default: 1 with an executor (it supplies the
        parallelism), all cores without.
    progress : bool
        A progress bar over the cells.

    Returns
    -------
    SweepResult
        Equal, bit for bit, whatever the executor: every cell is a deterministic function
        of its data.

    Raises
    ------
    ValueError
        For bad axes, ``initial``, ``n_periods``, ``what``, ``reading``, ``method`` or
        options; errors raised inside a cell are raised here.

    Examples
    --------
    >>> res = sweep([0.6, 1.0], [0.1], [[2.08, 0.0], [0.35, 0.0]], 20)
    >>> res.fli.shape
    (2, 1, 2)
    """
    ratios = _axis("omega_ratios", omega_ratios, positive=True)
    alpha = _axis("alphas", alphas, positive=False, below_one=True)
    init = check_initial(initial, resolve_fp(float)).astype(float)
    check_parallel(executor, None)
    n_periods = check_count("n_periods", n_periods, 1, MAX_PERIODS)
    what_t = tuple(what)
    if not what_t or any(w not in WHAT for w in what_t):
        raise ValueError(f"what must be a non-empty subset of {WHAT}, but it is {what!r}")
    check_choice("reading", reading, READINGS)
    check_choice("method", method, METHODS)
    renorm = check_count("renorm", renorm, 1)
    opts = Options(tol=tol, fp_type=fp_type, prec=prec)
    fp = opts.fp
    p = RodParameters() if params is None else params
    if not isinstance(p, RodParameters):
        raise BadTypeError(f"params must be a RodParameters, but it is {params!r} instead")
    # each cell's result: the points of every orbit over every period, plus ~1 kB of
    # bookkeeping; a 10^6 x 10^6 sweep is refused here, not after building 10^12 cells
    check_fits(f"a sweep of {ratios.size} x {alpha.size} cells",
               ratios.size * alpha.size * (1024.0 + 16.0 * init.shape[0] * (n_periods + 1)))
    ex = InlineExecutor() if executor is None else executor
    if threads is None:
        threads = 1 if executor is not None else None
    cells = [SweepCell(p, float(r), float(a), reading, init, n_periods, what_t, opts.tol,
                       fp.name, prec, renorm, method, threads, (i, j))
             for i, r in enumerate(ratios) for j, a in enumerate(alpha)]
    no, na, n = ratios.size, alpha.size, init.shape[0]
    futures = [ex.submit(run_cell, c) for c in cells]
    bar = progress_bar(progress, len(cells), "sweep")
    outs: list[dict[str, Any]] = []
    try:
        for fut in futures:
            outs.append(fut.result())
            bar.update(1)
    finally:
        bar.close()
    period = np.zeros((no, na))
    arrays: dict[str, np.ndarray | None] = dict.fromkeys(
        ("points", "strobe_status", "lyapunov", "fli", "megno", "indicator_status"))
    if "strobe" in what_t:
        arrays["points"] = np.full((no, na, n, n_periods + 1, 2), np.nan)
        arrays["strobe_status"] = np.empty((no, na, n), dtype=object)
    if "indicators" in what_t:
        for k in ("lyapunov", "fli", "megno"):
            arrays[k] = np.full((no, na, n), np.nan)
        arrays["indicator_status"] = np.empty((no, na, n), dtype=object)
    worker_versions = set()
    for out in outs:
        i, j = out["index"]
        period[i, j] = out["period"]
        worker_versions.add(tuple(sorted(out["versions"].items())))
        for k, arr in arrays.items():
            if arr is not None:
                arr[i, j] = out[k]
    for k in ("strobe_status", "indicator_status"):
        if arrays[k] is not None:
            arrays[k] = np.asarray(arrays[k]).astype(str)
    prov = Provenance(p.p_psi, p.p_phi, p.force, p.gamma0, {"kind": "cosine", "swept": True},
                      float(opts.tol or fp.eps), opts.tol, fp.name, fp.prec, versions(),
                      {"reading": reading, "renorm": renorm, "method": method, "what": what_t,
                       "executor": type(ex).__name__,
                       "worker_versions": [dict(v) for v in sorted(worker_versions)]})
    return SweepResult(ratios, alpha, init, n_periods, period, arrays["points"],
                       arrays["strobe_status"], arrays["lyapunov"], arrays["fli"],
                       arrays["megno"], arrays["indicator_status"], prov)
