"""Long runs streamed to a run file (`kirchtaylor.io.runfile`) in chunks, with resume.

A run (strobe points, or chaos indicators with their histories) is cut into chunks of
``chunk`` periods, each committed to the file before the next starts. Every chunk restarts
the integrators from the stored state, in an uninterrupted run too, so a resumed run is
bit-identical to one that never stopped. Resuming checks that the file was written with the
same rod, profile, tolerance, precision, settings, initial conditions and versions, and
refuses (ValueError) otherwise. The loaders refuse a damaged file with `CorruptRunFile`; a
failed write ends a run with `RunWriteError` (see `kirchtaylor.io.runfile`).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import (
    MAX_PERIODS,
    check_callback,
    check_choice,
    check_count,
    check_flag,
    check_initial,
    check_parallel,
    check_path,
    check_theta_inside,
)
from ..engine.compiled import integrator, spec_for
from ..engine.fp import FloatType
from ..engine.options import Options
from ..engine.runner import choose_batch, progress_bar
from ..io.runfile import (
    STATUS_LEN,
    CorruptRunFile,
    RunFile,
    RunWriteError,
    _text,
    committed_stop,
    fp_dtype,
    info_from,
    lock_holder,
    open_run,
    pack_messages,
    read_progress,
    read_state,
    slot,
    unpack_messages,
    vlen_str,
)
from ..maps.strobe import DEFAULT_RESTART, METHODS, StrobeMap, check_rod, strobe
from ..model.rod import Rod
from ..results import Provenance, ResultRepr
from .indicators import DEFAULT_RENORM, ChaosIndicators, IndicatorMap, IndicatorStepper, map_from

__all__ = [
    "CorruptRunFile",
    "RunSummary",
    "RunWriteError",
    "load_indicators",
    "load_map",
    "load_strobe",
    "read_info",
    "resume_run",
    "run_indicators",
    "run_strobe",
]

Callback = Callable[[int, int], None]


@dataclass(frozen=True, repr=False)
class RunSummary(ResultRepr):
    """What a streamed run left in its file.

    Attributes
    ----------
    path : Path
        The run file.
    kind : {"strobe", "indicators"}
        What the file holds.
    completed : int
        Periods committed to the file.
    n_periods : int
        Periods requested.
    n_orbits : int
        Orbits in the run.
    status : dict of str to int
        How many orbits ended in each status.
    resumed_from : int
        ``completed`` when this session started (0 for a fresh run).
    seconds : float
        Wall time of this session.
    run_id : str
        The file's random id (`read_info` ``["run_id"]``): a reader can check that the
        file at ``path`` is still this run's.
    """

    path: Path
    kind: str
    completed: int
    n_periods: int
    n_orbits: int
    status: dict[str, int]
    resumed_from: int
    seconds: float
    run_id: str = ""

    @property
    def done(self) -> bool:
        """Every requested period is committed."""
        return self.completed >= self.n_periods

    @property
    def ok(self) -> bool:
        """Done, and every orbit completed."""
        return self.done and set(self.status) <= {"ok"}

    @property
    def message(self) -> str:
        """Periods committed and how the orbits ended."""
        ends = ", ".join(f"{c} {k}" for k, c in sorted(self.status.items()))
        return f"{self.completed} of {self.n_periods} periods committed; orbits: {ends}"


# --------------------------------------------------------------------------------------
# provenance and identity


def _identity(kind: str, rod: Rod, fp: FloatType, tol: float | None, **settings: Any
              ) -> dict[str, Any]:
    """Everything that fixes the numbers a run produces; a resume must match it exactly."""
    prov = Provenance.of(rod, fp, 0.0 if tol is None else tol)
    v = prov.versions
    return {"kind": kind, "p_psi": prov.p_psi, "p_phi": prov.p_phi, "force": prov.force,
            "gamma0": prov.gamma0, "profile": prov.profile, "tol": tol, "fp_type": fp.name,
            "prec": fp.prec, "kirchtaylor": v["kirchtaylor"], "heyoka": v["heyoka"],
            **settings}


def _prepare(path: Any, resume: bool, overwrite: bool) -> Path:
    check_flag("resume", resume)
    check_flag("overwrite", overwrite)
    p = Path(check_path("path", path))
    if resume and not p.exists():
        raise FileNotFoundError(f"nothing to resume: {p} does not exist")
    if not resume and p.exists() and not overwrite:
        raise FileExistsError(f"{p} exists; resume it (resume=True, --resume) or replace"
                              " it (overwrite=True, --overwrite)")
    return p


def _take(verb: str, options: dict[str, Any], **defaults: Any) -> list[Any]:
    """The values of ``defaults``' keys from ``options`` (a verb's ``**options``), in order;
    TypeError for a name the verb does not take, as Python says for a keyword."""
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        raise TypeError(f"{verb}() got an unexpected keyword argument {unknown[0]!r}")
    return [options.get(k, v) for k, v in defaults.items()]


def _resume_n_periods(rf: RunFile, n_periods: int) -> None:
    """Allow a resumed run to ask for more periods only where its chunks line up."""
    settings = rf.settings
    old, done, chunk = settings["n_periods"], rf.completed, settings["chunk"]
    if n_periods == old:
        return
    if n_periods < done:
        raise ValueError(f"n_periods must be at least the {done} periods already in"
                         f" {rf.f.filename}, but it is {n_periods}")
    if done % chunk != 0 and done != old:
        raise ValueError("internal: completed is not on a chunk boundary")  # pragma: no cover
    if old % chunk != 0 and n_periods > old:
        raise ValueError(f"cannot extend {rf.f.filename} from {old} to {n_periods} periods:"
                         f" its last chunk is partial ({old} is not a multiple of chunk ="
                         f" {chunk}), so an uninterrupted run would have cut it differently")
    settings["n_periods"] = n_periods
    rf.set_settings(settings)


# --------------------------------------------------------------------------------------
# strobe runs


def _reopen(p: Path, kind: str, identity: dict[str, Any], statics: dict[str, np.ndarray],
            n_periods: int) -> RunFile:
    """Open ``p`` to resume it: its settings and static arrays must be the ones given."""
    rf = RunFile.open(p, kind)
    try:
        rf.check_identity(identity, statics)
        _resume_n_periods(rf, n_periods)
    except Exception:
        rf.close()
        raise
    return rf


def _summary(p: Path, rf: RunFile, kind: str, n_periods: int, status: np.ndarray,
             done0: int, t_start: float) -> RunSummary:
    """The summary of a run that has written its last chunk, once its path is checked to
    still name its file (see `RunFile.check_still_mine`)."""
    rf.check_still_mine()
    uniq, counts = np.unique(np.asarray(status).astype(str), return_counts=True)
    return RunSummary(p, kind, rf.completed, n_periods, len(status),
                      dict(zip(uniq.tolist(), counts.tolist(), strict=True)), done0,
                      time.perf_counter() - t_start, rf.run_id)


def run_strobe(
    path: str | os.PathLike[str],
    rod: Rod,
    initial: Any,
    n_periods: int,
    *,
    chunk: int = 100,
    resume: bool = False,
    overwrite: bool = False,
    callback: Callback | None = None,
    **options: Any,
) -> RunSummary:
    """Strobe map of many orbits streamed to an HDF5 file, chunk by chunk, resumable.

    Parameters
    ----------
    path : path-like
        The HDF5 file.
    rod : Rod
    initial : array_like, shape (n, 2)
        ``(theta, P_theta)`` at ``s = 0``.
    n_periods : int
        Periods in all. On resume it may grow when the file's last chunk is full.
    chunk : int
        Periods per chunk (default 100): the unit of work that is committed, lost at
        most on a kill, and where the integrators restart.
    resume : bool
        Continue the run in ``path`` (which must have been written with the same rod and
        settings).
    overwrite : bool
        Replace an existing file instead of refusing.
    callback : callable, optional
        ``callback(completed, n_periods)`` after every commit.
    **options
        ``method``, ``tol``, ``fp_type``, ``prec``, ``batch``, ``threads``, ``progress``: as
        for `strobe`. Only float and numpy.longdouble can be stored exactly.

    Returns
    -------
    RunSummary

    Raises
    ------
    ValueError
        For bad arguments (as `strobe`), or on resume when the file was written with other
        settings, initial conditions, or versions.
    FileExistsError, FileNotFoundError
        For a fresh run onto an existing file (or one another process writes: the message
        names its pid and host), or a resume of a missing one.
    CorruptRunFile
        On resume, when the file fails its checksums or structure checks.
    RunWriteError
        When the disk has no room for a commit or a write fails: the file keeps every
        chunk committed before and resumes to the uninterrupted result bit for bit.

    Notes
    -----
    Chunk ``j`` covers periods ``j chunk .. min((j + 1) chunk, N)`` and starts from the
    stored points at ``s = j chunk T`` (`strobe` with ``first_period``), whether or not the
    run was interrupted: so the stored points do not depend on interruptions, only on
    ``chunk``.

    Examples
    --------
    >>> import tempfile, os
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> d = tempfile.mkdtemp()
    >>> s = run_strobe(os.path.join(d, "run.h5"), rod, [[2.1, 0.0]], 6, chunk=3)
    >>> s.completed, load_strobe(os.path.join(d, "run.h5")).points.shape
    (6, (1, 7, 2))
    """
    t_start = time.perf_counter()
    method, tol, fp_type, prec, batch, threads, progress = _take(
        "run_strobe", options, method="event", tol=None, fp_type=float, prec=None, batch=None,
        threads=None, progress=False)
    check_callback("callback", callback)
    check_rod(rod)
    check_choice("method", method, METHODS)
    n_periods = check_count("n_periods", n_periods, 1, MAX_PERIODS)
    chunk = check_count("chunk", chunk, 1)
    opts = Options(tol=tol, fp_type=fp_type, prec=prec, batch=batch, threads=threads)
    fp, tol_ = opts.fp, opts.tol
    dtype = fp_dtype(fp)
    x0 = check_initial(initial, fp)
    check_theta_inside("initial", x0, rod.params.pole)
    if rod.modulus is None:
        raise ValueError("a homogeneous rod has no period to strobe at")
    n = x0.shape[0]
    lanes = choose_batch(fp, n, opts.batch)
    # chunks restart the integrators; longer chunks restart every DEFAULT_RESTART periods
    restart = min(chunk, DEFAULT_RESTART)
    identity = _identity("strobe", rod, fp, tol_, method=method, chunk=chunk, batch=lanes,
                         restart_every=restart)
    p = _prepare(path, resume, overwrite)
    statics = {"initial": x0.astype(dtype)}
    if resume:
        rf = _reopen(p, "strobe", identity, statics, n_periods)
    else:
        tol_used = integrator(spec_for(rod, "map", fp, tol_, batch=lanes,
                                       strobe_event=method == "event")).tol
        prov = Provenance.of(rod, fp, tol_used, tol_, method=method,
                             period=rod.modulus.period).to_dict()
        settings = {"n_periods": n_periods, "chunk": chunk, "method": method,
                    "batch": lanes, "restart_every": restart}
        rf = RunFile.create(
            p, "strobe", identity, prov, settings, statics,
            series={"points": ((n, 1, 2), dtype)},
            state={"status": ((n,), f"S{STATUS_LEN}"), "messages": ((), vlen_str()),
                   "steps": ((n,), np.int64), "min_step": ((n,), np.float64),
                   "max_step": ((n,), np.float64)})
    try:
        done0 = rf.completed
        rf.log_session(done0, n_periods)
        if done0 == 0:
            status = np.array(["ok"] * n, dtype=object)
            messages = [""] * n
            steps = np.zeros(n, np.int64)
            min_h, max_h = np.full(n, np.inf), np.zeros(n)
        else:
            st = rf.read_state(slot(done0, chunk))
            status = np.array([s.decode() for s in st["status"]], dtype=object)
            messages = unpack_messages(st["messages"], n)
            steps, min_h, max_h = st["steps"], st["min_step"], st["max_step"]
        current = x0.astype(dtype) if done0 == 0 else np.asarray(rf.f["points"][:, done0],
                                                                 dtype=dtype)
        bar = progress_bar(progress, n * (n_periods - done0), "strobe")
        k0 = done0
        try:
            while k0 < n_periods:
                k1 = min(n_periods, (k0 // chunk + 1) * chunk)
                alive = np.flatnonzero(status == "ok")
                block = np.full((n, k1 - k0, 2), np.nan, dtype=dtype)
                if alive.size:
                    sm = strobe(rod, current[alive], k1 - k0, method=method,
                                tol=tol_, fp_type=fp_type, prec=prec, first_period=k0,
                                batch=lanes > 1, threads=threads, restart_every=restart)
                    block[alive] = sm.points[:, 1:].astype(dtype)
                    for j, i in enumerate(alive):
                        steps[i] += sm.steps[j]
                        if sm.steps[j]:
                            min_h[i] = min(min_h[i], sm.min_step[j])
                            max_h[i] = max(max_h[i], sm.max_step[j])
                        if sm.status[j] != "ok":
                            status[i] = sm.status[j]
                            # the chunk numbers its orbits from 0
                            messages[i] = f"orbit {i}:" + sm.messages[j].split(":", 1)[1]
                    current[alive] = block[alive, -1]
                # the first chunk also commits the starting column (so its checksum
                # covers it)
                first = (0, np.concatenate([x0.astype(dtype)[:, None], block], axis=1)) \
                    if k0 == 0 else (k0 + 1, block)
                rf.commit(k1, slot(k1, chunk), {"points": first},
                          {"status": np.array([s.encode() for s in status]),
                           "messages": pack_messages(messages),
                           "steps": steps, "min_step": min_h, "max_step": max_h},
                          progress={"n_periods": n_periods})
                bar.update(alive.size * (k1 - k0))
                k0 = k1
                if callback is not None:
                    callback(k1, n_periods)
        finally:
            bar.close()
        return _summary(p, rf, "strobe", n_periods, status, done0, t_start)
    finally:
        rf.close()


def load_strobe(path: str | os.PathLike[str]) -> StrobeMap:
    """The committed part of a streamed strobe run as a `StrobeMap` (points up to
    ``completed``)."""
    check_path("path", path)
    with open_run(path, "strobe") as f:
        done = int(f.attrs["completed"])
        settings = json.loads(_text(f.attrs["settings"]))
        prov = json.loads(_text(f.attrs["provenance"]))
        # (before the first commit the points dataset holds nothing: the initial
        # conditions are the static, checksummed ``initial``)
        pts = f["points"][:, : done + 1] if done else f["initial"][()][:, None, :]
        if done:
            st = read_state(f, slot(done, settings["chunk"]))
            status = np.array([s.decode() for s in st["status"]], dtype=object)
            messages = tuple(unpack_messages(st["messages"], pts.shape[0]))
            steps, min_h, max_h = st["steps"], st["min_step"], st["max_step"]
        else:
            n = pts.shape[0]
            status = np.array(["ok"] * n, dtype=object)
            messages = ("",) * n
            steps, min_h, max_h = np.zeros(n, np.int64), np.full(n, np.inf), np.zeros(n)
        pr = Provenance.from_dict({**prov, **settings, "n_periods": done, "completed": done})
        return StrobeMap(pts, prov["period"], status, messages, steps, min_h, max_h,
                         settings["method"], pr, 0)


# --------------------------------------------------------------------------------------
# indicator runs


_IND_STATE = ("log_norm", "fli", "megno_sum", "megno_mean_sum", "min_step", "max_step")


def run_indicators(
    path: str | os.PathLike[str],
    rod: Rod,
    initial: Any,
    n_periods: int,
    *,
    chunk: int | None = None,
    grid: tuple[Any, Any] | None = None,
    resume: bool = False,
    overwrite: bool = False,
    callback: Callback | None = None,
    **options: Any,
) -> RunSummary:
    """Chaos indicators (`kirchtaylor.indicators`) streamed to an HDF5 file, resumable.

    Parameters
    ----------
    path : path-like
    rod : Rod
    initial : array_like, shape (n, 2)
        Initial conditions; with ``grid`` given, the grid's points (then it may be None).
    n_periods : int
    chunk : int, optional
        Periods per chunk, a multiple of ``renorm`` and of ``every`` (default: the
        multiple of ``renorm`` nearest to N/20, at least ``renorm``).
    grid : (theta, p_theta), optional
        Grid axes for an indicator map (``initial`` is then the grid, see
        `indicator_map`); `load_map` rebuilds the map.
    resume, overwrite, callback
        As for `run_strobe`.
    **options
        ``renorm``, ``v0``, ``tol``, ``fp_type``, ``prec``, ``batch``, ``threads``,
        ``max_steps``, ``executor``, ``block``, ``progress``: as for
        `kirchtaylor.indicators` (the stored result equals ``indicators(...)`` with the
        same ``renorm`` and ``every`` bit for bit; the executor does not change the
        numbers, and the file is written here); ``every``: the history spacing in periods
        (default ``chunk``).

    Returns
    -------
    RunSummary

    Raises
    ------
    ValueError
        For bad arguments (as `indicators`), ``chunk`` not a multiple of ``renorm`` and
        ``every``, or on resume when the file was written with other settings.
    FileExistsError, FileNotFoundError, CorruptRunFile, RunWriteError
        As for `run_strobe`.

    Examples
    --------
    >>> import tempfile, os
    >>> rod = Rod.paper(omega_ratio=0.6)
    >>> f = os.path.join(tempfile.mkdtemp(), "ind.h5")
    >>> s = run_indicators(f, rod, [[2.08, 0.0]], 20, chunk=10, renorm=5)
    >>> load_indicators(f).fli.shape
    (1,)
    """
    t_start = time.perf_counter()
    (renorm, every, v0, tol, fp_type, prec, batch, threads, max_steps, executor, block,
     progress) = _take("run_indicators", options, renorm=DEFAULT_RENORM, every=None, v0=None,
                       tol=None, fp_type=float, prec=None, batch=None, threads=None,
                       max_steps=None, executor=None, block=None, progress=False)
    check_callback("callback", callback)
    check_parallel(executor, block)
    n_periods = check_count("n_periods", n_periods, 1, MAX_PERIODS)
    grid_arrays: dict[str, np.ndarray] = {}
    if grid is not None:
        from .indicators import grid_points

        th, pp, pts = grid_points(*grid)
        if initial is not None:
            raise ValueError("give either initial or grid, not both")
        initial = pts
        grid_arrays = {"grid_theta": th, "grid_p_theta": pp}
    renorm = check_count("renorm", renorm, 1)
    if resume and (chunk is None or every is None):
        # the defaults depend on n_periods, which may grow on resume: take the file's
        info = read_info(_prepare(path, resume, overwrite))
        if info["kind"] != "indicators":
            raise ValueError(f"{path} holds a {info['kind']} run, not an indicators run")
        saved = info["settings"]
        chunk = saved["chunk"] if chunk is None else chunk
        every = saved["every"] if every is None else every
    if chunk is None:
        chunk = max(renorm, renorm * round(n_periods / 20 / renorm))
    chunk = check_count("chunk", chunk, 1)
    every = chunk if every is None else check_count("every", every, 1)
    if chunk % renorm or chunk % every:
        lcm = int(np.lcm(renorm, every))
        raise ValueError(f"chunk must be a multiple of renorm ({renorm}) and of every"
                         f" ({every}), but it is {chunk}: the periods per commit must hold"
                         f" whole renormalisation blocks and history records, e.g."
                         f" chunk={lcm} or {2 * lcm}")
    stepper = IndicatorStepper(rod, initial, n_periods, v0=v0, renorm=renorm, every=every,
                               tol=tol, fp_type=fp_type, prec=prec, batch=batch,
                               threads=threads, max_steps=max_steps, executor=executor,
                               block=block)
    setup, fp, n = stepper.setup, stepper.setup.fp, stepper.x0.shape[0]
    dtype = fp_dtype(fp)
    p = _prepare(path, resume, overwrite)
    identity = _identity("indicators", rod, fp, setup.spec.tol, chunk=chunk, renorm=renorm,
                         every=every, batch=setup.spec.batch, max_steps=max_steps)
    statics = {"initial": stepper.x0.astype(dtype), "v0": stepper.v0.astype(dtype),
               **grid_arrays}
    if resume:
        rf = _reopen(p, "indicators", identity, statics, n_periods)
    else:
        prov = Provenance.of(rod, fp, integrator(setup.spec).tol, setup.tol_requested,
                             period=setup.period).to_dict()
        settings = {"n_periods": n_periods, "chunk": chunk, "renorm": renorm,
                    "every": every, "batch": setup.spec.batch, "max_steps": max_steps}
        rf = RunFile.create(
            p, "indicators", identity, prov, settings, statics,
            series={"periods": ((0,), np.int64), "log_norm": ((n, 0), np.float64),
                    "fli": ((n, 0), np.float64), "megno": ((n, 0), np.float64)},
            state={"x": ((n, 4), dtype), **{k: ((n,), np.float64) for k in _IND_STATE},
                   "steps": ((n,), np.int64), "status": ((n,), f"S{STATUS_LEN}"),
                   "messages": ((), vlen_str())})
    try:
        done0 = rf.completed
        rf.log_session(done0, n_periods)
        run = stepper.run
        if done0:
            run.load(_decode_state(rf.read_state(slot(done0, chunk)), n), done0)
        bar = progress_bar(progress, n * (n_periods - done0), "indicators")
        try:
            while run.k < n_periods:
                k0 = run.k
                k1 = min(n_periods, (k0 // chunk + 1) * chunk)
                rec = stepper.advance(k1, bar.update)
                start = int(np.count_nonzero(stepper.ks <= k0))
                rf.commit(k1, slot(k1, chunk),
                          {"periods": (start, rec.ks), "log_norm": (start, rec.log_norm),
                           "fli": (start, rec.fli), "megno": (start, rec.megno)},
                          _encode_state(run.state()), progress={"n_periods": n_periods})
                if callback is not None:
                    callback(k1, n_periods)
        finally:
            bar.close()
        return _summary(p, rf, "indicators", n_periods, run.status, done0, t_start)
    finally:
        rf.close()


def _encode_state(state: dict[str, Any]) -> dict[str, Any]:
    """A `TangentRun.state` as the run file stores it (statuses as bytes, messages packed)."""
    return {**state, "status": np.array([s.encode() for s in state["status"]]),
            "messages": pack_messages(state["messages"])}


def _decode_state(stored: dict[str, np.ndarray], n: int) -> dict[str, Any]:
    return {**stored, "status": [s.decode() for s in stored["status"]],
            "messages": unpack_messages(stored["messages"], n)}


def load_indicators(path: str | os.PathLike[str]) -> ChaosIndicators:
    """The committed part of a streamed indicator run as `ChaosIndicators` (the values
    after ``completed`` periods, the histories up to there)."""
    check_path("path", path)
    with open_run(path, "indicators") as f:
        done = int(f.attrs["completed"])
        if done == 0:
            raise ValueError(f"{path} has no completed chunk yet")
        prov = Provenance.from_dict(json.loads(_text(f.attrs["provenance"])))
        settings = json.loads(_text(f.attrs["settings"]))
        ident = json.loads(_text(f.attrs["identity"]))
        x0 = f["initial"][()]
        stepper = IndicatorStepper(
            prov.rod(), x0, settings["n_periods"], v0=f["v0"][()], renorm=settings["renorm"],
            every=settings["every"], tol=ident["tol"], fp_type=prov.float_type()[0],
            batch=_lanes(settings["batch"]) > 1, max_steps=settings["max_steps"])
        stored = read_state(f, slot(done, settings["chunk"]))
        stepper.run.load(_decode_state(stored, x0.shape[0]), done)
        ks = f["periods"][()]
        # the records of the committed chunks (by the checksum table, not by value: a
        # fill value beyond them is 0 <= done too)
        m = committed_stop(f) if int(f.attrs["format_version"]) >= 3 else int(
            np.count_nonzero(ks <= done))
        hist = [f[name][:, :m] for name in ("log_norm", "fli", "megno")]
        return stepper.result(ks[:m], *hist, chunk=settings["chunk"], completed=done)


def load_map(path: str | os.PathLike[str]) -> IndicatorMap:
    """The indicator map of a run started with ``grid=``."""
    check_path("path", path)
    with open_run(path, "indicators", check=False) as f:
        if "grid_theta" not in f:
            raise ValueError(f"{path} holds an indicator run without a grid")
    ind = load_indicators(path)  # verifies every checksum
    with open_run(path, "indicators", check=False) as f:
        th, pp = f["grid_theta"][()], f["grid_p_theta"][()]
        rod = Provenance.from_dict(json.loads(_text(f.attrs["provenance"]))).rod()
    return map_from(rod, th, pp, ind)


def read_info(path: str | os.PathLike[str]) -> dict[str, Any]:
    """What a run file holds, readable from another process while its run writes.

    Returns
    -------
    dict
        ``kind`` ("strobe" or "indicators"), ``completed`` (periods committed),
        ``n_periods`` (periods requested), ``done`` (completed >= n_periods),
        ``n_orbits``, ``status`` (orbits per status word at ``completed``), ``run_id``,
        ``format_version``, ``settings`` (chunking and the run's options), ``identity``
        (what a resume must match), ``provenance``, ``sessions`` (one entry per start or
        resume), "grid" (True for an indicator map), ``writer`` (``{"pid", "host"}`` of the
        process writing it now, or None) and ``source``: "file" when read from the file,
        "progress record" when read from ``<file>.progress.json``, which the writer
        rewrites after every commit (HDF5 keeps a file open for writing locked, and
        readers out).

    Raises
    ------
    FileNotFoundError
        No such file.
    CorruptRunFile
        The file (its metadata: the data are checked by the loaders) fails its checks.
    OSError
        A writer holds the file and has no progress record (it is creating it), for more
        than 5 s.

    Notes
    -----
    After a writer is killed (SIGKILL), its lock names a process that no longer exists
    and the file itself is read: it holds every chunk committed before the kill.
    """
    check_path("path", path)
    p = Path(path)
    deadline = time.monotonic() + 5.0
    while True:
        holder = lock_holder(p)
        if holder is not None and holder["alive"] is not False:  # a writer is running
            rec = read_progress(p)
            if rec is not None:
                return rec
        try:
            return _info_from_file(p)
        except FileNotFoundError:
            raise
        except OSError as exc:  # locked by a writer about to write its progress record
            if time.monotonic() > deadline:
                raise OSError(f"{p} is being written by another process and has no"
                              f" progress record ({exc})") from None
            time.sleep(0.1)


def _info_from_file(p: Path) -> dict[str, Any]:
    with open_run(p, None, check="meta") as f:
        return info_from(f, p)


def resume_run(path: str | os.PathLike[str], *, n_periods: int | None = None,
               threads: int | None = None, executor: Executor | None = None,
               block: int | None = None, progress: bool = False,
               callback: Callback | None = None) -> RunSummary:
    """Continue the run in ``path`` with the settings stored in it (the rod, profile,
    tolerance, type, chunking and initial conditions all come from the file).

    Parameters
    ----------
    path : path-like
    n_periods : int, optional
        A new total (only where the chunks line up, see `run_strobe`); default the stored
        one.
    threads, executor, block, progress, callback
        As for `run_indicators` (they do not change the numbers; ``executor`` and
        ``block`` apply to indicator runs).
    """
    check_path("path", path)
    check_parallel(executor, block)
    check_callback("callback", callback)
    info = read_info(path)
    ident, settings = info["identity"], info["settings"]
    prov = Provenance.from_dict(info["provenance"])
    rod = prov.rod()
    fp_type = prov.float_type()[0]
    n = settings["n_periods"] if n_periods is None else n_periods
    with open_run(path, None, check=False) as f:
        x0 = f["initial"][()]
        v0 = f["v0"][()] if "v0" in f else None
    common: dict[str, Any] = {"resume": True, "tol": ident["tol"], "fp_type": fp_type,
                              "threads": threads, "progress": progress, "callback": callback}
    if info["kind"] == "strobe":
        return run_strobe(path, rod, x0, n, chunk=settings["chunk"], method=settings["method"],
                          batch=_lanes(settings["batch"]) > 1, **common)
    return run_indicators(path, rod, x0, n, chunk=settings["chunk"],
                          renorm=settings["renorm"], every=settings["every"], v0=v0,
                          batch=_lanes(settings["batch"]) > 1, max_steps=settings["max_steps"],
                          executor=executor, block=block, **common)


def _lanes(batch: Any) -> int:
    """SIMD lanes from a file's ``batch`` setting (a lane count; a bool in 0.1 files)."""
    if isinstance(batch, bool):
        import heyoka as hy

        return hy.recommended_simd_size() if batch else 1
    return int(batch)

