"""Long runs streamed to HDF5 in chunks, with resume.

A run (strobe points, or chaos indicators with their histories) is cut into chunks of
``chunk`` periods. After each chunk the new data are written, the file is flushed, and only
then the root attribute ``completed`` (periods done) is advanced and flushed again: a reader
trusts nothing beyond ``completed``, so a run killed at any moment (SIGKILL included) keeps
every completed chunk. The per-orbit state a later chunk needs (status, step counts, and for
indicator runs the tangent vectors and running sums) lives in two slots; chunk ``j`` writes
slot ``j % 2``, so the slot of the last committed chunk is never overwritten by an
unfinished one.

Every chunk restarts the integrators from the stored state, in an uninterrupted run too, so
a resumed run is bit-identical to one that never stopped. Resuming checks that the file was
written with the same rod, profile, tolerance, precision, settings, initial conditions and
versions, and refuses (ValueError) otherwise.

File layout (root attributes: ``format``, ``format_version``, ``kind``, ``settings`` and
``provenance`` as JSON plus one flat attribute per number, ``completed``, ``sessions``)::

    initial        (n, 2)           initial conditions, in the run's type
    points         (n, K + 1, 2)    strobe runs: (theta, P_theta) at s = k T
    v0             (n, 2)           indicator runs: initial tangent vectors
    periods        (m,)             indicator runs: recorded periods k
    log_norm, fli, megno   (n, m)   indicator runs: histories at those periods
    grid_theta, grid_p_theta        indicator maps: the grid axes
    state/<name>   (2, n, ...)      the two state slots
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

from ._chaos import (
    DEFAULT_RENORM,
    ChaosIndicators,
    Engine,
    IndicatorMap,
    TangentRun,
    advance,
    check_v0,
    make_engine,
    make_pool,
    map_from,
    record_periods,
    result_from,
    run_block,
    split_blocks,
)
from ._params import RodParameters
from ._profiles import CosineModulus, FourierModulus
from ._rod import Rod
from ._strobe import METHODS, StrobeMap, progress_bar, strobe
from ._system import FloatType, provenance, resolve_fp, versions
from ._validate import check_count, check_initial, check_tol

__all__ = [
    "FORMAT",
    "RunSummary",
    "load_indicators",
    "load_map",
    "load_strobe",
    "read_info",
    "resume_run",
    "rod_from_provenance",
    "run_indicators",
    "run_strobe",
]

FORMAT = "kirchtaylor-run"
FORMAT_VERSION = 1
_STATUS_LEN = 16

Callback = Callable[[int, int], None]


@dataclass(frozen=True)
class RunSummary:
    """What a streamed run left in its file.

    Attributes
    ----------
    path : Path
    kind : {"strobe", "indicators"}
    completed : int
        Periods committed to the file.
    n_periods : int
        Periods requested.
    n_orbits : int
    status : dict of str to int
        How many orbits ended in each status.
    resumed_from : int
        ``completed`` when this session started (0 for a fresh run).
    seconds : float
        Wall time of this session.
    """

    path: Path
    kind: str
    completed: int
    n_periods: int
    n_orbits: int
    status: dict[str, int]
    resumed_from: int
    seconds: float

    @property
    def done(self) -> bool:
        return self.completed >= self.n_periods

    @property
    def ok(self) -> bool:
        return self.done and set(self.status) <= {"ok"}


# --------------------------------------------------------------------------------------
# provenance and identity


def _fp_dtype(fp: FloatType) -> Any:
    if fp.name == "double":
        return np.float64
    if fp.name == "longdouble":
        return np.longdouble
    raise ValueError(f"streaming to HDF5 supports fp_type float and numpy.longdouble, not"
                     f" {fp.name} (whose numbers HDF5 cannot store exactly)")


def _identity(kind: str, rod: Rod, fp: FloatType, tol: float | None, **settings: Any
              ) -> dict[str, Any]:
    """Everything that fixes the numbers a run produces; a resume must match it exactly."""
    prov = provenance(rod, fp, 0.0 if tol is None else tol)
    v = versions()
    return {"kind": kind, "p_psi": prov["p_psi"], "p_phi": prov["p_phi"],
            "force": prov["force"], "gamma0": prov["gamma0"], "profile": prov["profile"],
            "tol": tol, "fp_type": fp.name, "prec": fp.prec, "kirchtaylor": v["kirchtaylor"],
            "heyoka": v["heyoka"], **settings}


def _canonical(d: dict[str, Any]) -> str:
    return json.dumps(d, sort_keys=True, default=_jsonable)


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return str(v)


def _flat_attrs(prefix: str, d: dict[str, Any]) -> dict[str, Any]:
    """Scalars of a (nested) dict as HDF5-friendly attributes, for h5dump readers."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat_attrs(f"{name}.", v))
        elif isinstance(v, (bool, int, float, str, np.integer, np.floating)):
            out[name] = v
        elif isinstance(v, (tuple, list)) and all(isinstance(x, (int, float)) for x in v):
            out[name] = np.asarray(v, dtype=float)
    return out


def rod_from_provenance(prov: dict[str, Any]) -> Rod:
    """Rebuild the rod a run was computed for from its stored provenance."""
    params = RodParameters(p_psi=prov["p_psi"], p_phi=prov["p_phi"], force=prov["force"],
                           gamma0=prov["gamma0"])
    prof = dict(prov["profile"])
    kind = prof.pop("kind")
    if kind == "homogeneous":
        return Rod(params, None)
    if kind == "cosine":
        return Rod(params, CosineModulus(alpha=prof["alpha"], omega=prof["omega"]))
    if kind == "fourier":
        return Rod(params, FourierModulus(omega=prof["omega"],
                                          cos_coeffs=tuple(prof["cos_coeffs"]),
                                          sin_coeffs=tuple(prof["sin_coeffs"])))
    raise ValueError(f"unknown profile kind {kind!r} in the file")


# --------------------------------------------------------------------------------------
# the file


class _RunFile:
    """An open run file: creation, validation on resume, chunk commits."""

    def __init__(self, f: Any, kind: str) -> None:
        self.f = f
        self.kind = kind

    # creation / opening ----------------------------------------------------------------

    @classmethod
    def create(cls, path: Path, kind: str, identity: dict[str, Any], prov: dict[str, Any],
               run_settings: dict[str, Any], static: dict[str, np.ndarray],
               series: dict[str, tuple[tuple[int, ...], Any]],
               state: dict[str, tuple[tuple[int, ...], Any]]) -> _RunFile:
        import h5py

        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".creating")
        # NOTE: the file is built under a temporary name and renamed, so a kill during
        # creation never leaves a half-made file under the real name.
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["kind"] = kind
            f.attrs["identity"] = _canonical(identity)
            f.attrs["settings"] = _canonical(run_settings)
            f.attrs["provenance"] = _canonical(prov)
            for k, v in _flat_attrs("", {**prov, **run_settings}).items():
                if k not in f.attrs:
                    f.attrs[k] = v
            f.attrs["completed"] = 0
            f.attrs["sessions"] = "[]"
            for name, arr in static.items():
                f.create_dataset(name, data=arr)
            for name, (shape, dtype) in series.items():
                # growing along axis 1 (axis 0 for 1-D series)
                ax = 1 if len(shape) > 1 else 0
                maxshape = tuple(None if i == ax else s for i, s in enumerate(shape))
                chunks = _storage_chunks(shape, ax, np.dtype(dtype).itemsize)
                f.create_dataset(name, shape=shape, maxshape=maxshape, dtype=dtype,
                                 chunks=chunks)
            g = f.create_group("state")
            for name, (shape, dtype) in state.items():
                g.create_dataset(name, shape=(2, *shape), dtype=dtype)
        os.replace(tmp, path)
        return cls.open(path, kind)

    @classmethod
    def open(cls, path: Path, kind: str) -> _RunFile:
        import h5py

        try:
            f = h5py.File(path, "r+")
        except OSError as exc:
            raise ValueError(f"cannot open {path} for resuming: {exc}") from None
        if f.attrs.get("format") != FORMAT:
            f.close()
            raise ValueError(f"{path} is not a kirchtaylor run file")
        if f.attrs["kind"] != kind:
            found = f.attrs["kind"]
            f.close()
            raise ValueError(f"{path} holds a {found} run, not a {kind} run")
        return cls(f, kind)

    def close(self) -> None:
        self.f.close()

    # validation -------------------------------------------------------------------------

    def check_identity(self, identity: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        stored = json.loads(self.f.attrs["identity"])
        mine = json.loads(_canonical(identity))
        diff = [k for k in sorted(set(stored) | set(mine)) if stored.get(k) != mine.get(k)]
        path = self.f.filename
        if diff:
            parts = [f"{k} = {stored.get(k)!r} in the file, {mine.get(k)!r} now" for k in diff]
            raise ValueError(f"refusing to resume {path}: it was written with other settings"
                             f" ({'; '.join(parts)})")
        for name, arr in arrays.items():
            have = self.f[name][()]
            if have.shape != arr.shape or not np.array_equal(have, arr):
                raise ValueError(f"refusing to resume {path}: its {name} differs from the"
                                 f" {name} given now")

    # commits ----------------------------------------------------------------------------

    @property
    def completed(self) -> int:
        return int(self.f.attrs["completed"])

    @property
    def settings(self) -> dict[str, Any]:
        return dict(json.loads(self.f.attrs["settings"]))

    def set_settings(self, settings: dict[str, Any]) -> None:
        self.f.attrs["settings"] = _canonical(settings)
        self.f.flush()

    def log_session(self, resumed_from: int, n_periods: int) -> None:
        sessions = json.loads(self.f.attrs["sessions"])
        sessions.append({"started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                         "resumed_from": resumed_from, "n_periods": n_periods, **versions()})
        # an HDF5 attribute holds at most 64 kB: keep the first session and the last 99
        if len(sessions) > 100:
            sessions = sessions[:1] + sessions[-99:]
        self.f.attrs["sessions"] = json.dumps(sessions)
        self.f.flush()

    def read_state(self, slot: int) -> dict[str, np.ndarray]:
        return {k: v[slot] for k, v in self.f["state"].items()}

    def commit(self, k1: int, slot: int, series: dict[str, tuple[int, np.ndarray]],
               state: dict[str, Any]) -> None:
        """Write a chunk that ends at period ``k1``: ``series[name] = (start, block)``
        along the growing axis, the state into ``slot``; flush; then advance
        ``completed``."""
        for name, (start, block) in series.items():
            ds = self.f[name]
            ax = 1 if ds.ndim > 1 else 0
            stop = start + block.shape[ax]
            if ds.shape[ax] != stop:
                shape = list(ds.shape)
                shape[ax] = stop
                ds.resize(tuple(shape))
            if block.shape[ax]:
                if ax == 1:
                    ds[:, start:stop] = block
                else:
                    ds[start:stop] = block
        g = self.f["state"]
        for name, arr in state.items():
            g[name][slot] = arr
        self.f.flush()
        # NOTE: the commit point. Everything above is ignored by readers until this
        # attribute says it is complete.
        self.f.attrs["completed"] = int(k1)
        self.f.flush()


def _storage_chunks(shape: tuple[int, ...], ax: int, itemsize: int) -> tuple[int, ...]:
    """HDF5 chunk shape of a series growing along ``ax``: all orbits (up to 8192) in a
    chunk of ~256 kB.

    # NOTE: a commit appends a thin slab along ``ax``; chunks narrow in the other axes
    # would make HDF5 rewrite hundreds of partly filled chunks per commit (~0.3 s for 40000
    # orbits with 64-row chunks, against ~10 ms with these).
    """
    rows = min(max(shape[0], 1), 8192) if ax != 0 else 1
    inner = int(np.prod([max(s, 1) for i, s in enumerate(shape) if i not in (0, ax)]))
    along = max(1, min(4096, (256 * 1024) // (itemsize * rows * inner)))
    return tuple(rows if i == 0 and ax != 0 else along if i == ax else max(s, 1)
                 for i, s in enumerate(shape))


def _slot(completed: int, chunk: int) -> int:
    """State slot written by the chunk that ends at ``completed`` (chunk boundaries are the
    multiples of ``chunk`` and the final period)."""
    return (-(-completed // chunk)) % 2


def _prepare(path: Any, resume: bool, overwrite: bool) -> Path:
    p = Path(path)
    if resume and not p.exists():
        raise FileNotFoundError(f"nothing to resume: {p} does not exist")
    if not resume and p.exists() and not overwrite:
        raise FileExistsError(f"{p} exists; resume it (resume=True, --resume) or replace"
                              " it (overwrite=True, --overwrite)")
    return p


def _check_chunk(chunk: Any, name: str = "chunk") -> int:
    return check_count(name, chunk, 1)


def _resume_n_periods(rf: _RunFile, n_periods: int) -> None:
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


def run_strobe(
    path: str | os.PathLike[str],
    rod: Rod,
    initial: Any,
    n_periods: int,
    *,
    chunk: int = 100,
    resume: bool = False,
    overwrite: bool = False,
    method: str = "event",
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    batch: bool | None = None,
    threads: int | None = None,
    progress: bool = False,
    callback: Callback | None = None,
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
    method, tol, fp_type, prec, batch, threads, progress
        As for `strobe`. Only float and numpy.longdouble can be stored exactly.
    callback : callable, optional
        ``callback(completed, n_periods)`` after every commit.

    Returns
    -------
    RunSummary

    Raises
    ------
    ValueError
        For bad arguments (as `strobe`), or on resume when the file was written with other
        settings, initial conditions, or versions.
    FileExistsError, FileNotFoundError
        For a fresh run onto an existing file, or a resume of a missing one.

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
    p = _prepare(path, resume, overwrite)
    if not isinstance(rod, Rod):
        raise ValueError(f"rod must be a Rod, but it is {rod!r} instead")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, but it is {method!r} instead")
    n_periods = check_count("n_periods", n_periods, 1)
    chunk = _check_chunk(chunk)
    fp = resolve_fp(fp_type, prec)
    dtype = _fp_dtype(fp)
    x0 = check_initial(initial, fp)
    tol_ = check_tol(tol)
    if rod.modulus is None:
        raise ValueError("a homogeneous rod has no period to strobe at")
    n = x0.shape[0]
    import heyoka as hy

    lanes = hy.recommended_simd_size()
    if batch is None:
        batch = fp.name == "double" and n >= lanes and lanes > 1
    identity = _identity("strobe", rod, fp, tol_, method=method, chunk=chunk,
                         batch=bool(batch))
    statics = {"initial": x0.astype(dtype)}
    if resume:
        rf = _RunFile.open(p, "strobe")
        try:
            rf.check_identity(identity, statics)
            _resume_n_periods(rf, n_periods)
        except Exception:
            rf.close()
            raise
    else:
        prov = provenance(rod, fp, 0.0 if tol_ is None else tol_, method=method,
                          period=rod.modulus.period)
        settings = {"n_periods": n_periods, "chunk": chunk, "method": method,
                    "batch": bool(batch), "tol_requested": tol_}
        rf = _RunFile.create(
            p, "strobe", identity, prov, settings, statics,
            series={"points": ((n, 1, 2), dtype)},
            state={"status": ((n,), f"S{_STATUS_LEN}"), "messages": ((), _vlen_str()),
                   "steps": ((n,), np.int64), "min_step": ((n,), np.float64),
                   "max_step": ((n,), np.float64)})
        rf.f["points"][:, 0] = x0.astype(dtype)
        rf.f.flush()
    try:
        done0 = rf.completed
        rf.log_session(done0, n_periods)
        if done0 == 0:
            status = np.array(["ok"] * n, dtype=object)
            messages = [""] * n
            steps = np.zeros(n, np.int64)
            min_h, max_h = np.full(n, np.inf), np.zeros(n)
        else:
            st = rf.read_state(_slot(done0, chunk))
            status = np.array([s.decode() for s in st["status"]], dtype=object)
            messages = _unpack_messages(st["messages"], n)
            steps, min_h, max_h = st["steps"], st["min_step"], st["max_step"]
        current = np.asarray(rf.f["points"][:, done0], dtype=dtype)
        bar = progress_bar(progress, n * (n_periods - done0), "strobe")
        k0 = done0
        try:
            while k0 < n_periods:
                k1 = min(n_periods, (k0 // chunk + 1) * chunk)
                alive = np.flatnonzero(status == "ok")
                block = np.full((n, k1 - k0, 2), np.nan, dtype=dtype)
                if alive.size:
                    sm = strobe(rod, current[alive], k1 - k0, method=method,  # type: ignore[arg-type]
                                tol=tol_, fp_type=fp_type, prec=prec, first_period=k0,
                                batch=bool(batch), threads=threads)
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
                rf.commit(k1, _slot(k1, chunk), {"points": (k0 + 1, block)},
                          {"status": np.array([s.encode() for s in status]),
                           "messages": _pack_messages(messages),
                           "steps": steps, "min_step": min_h, "max_step": max_h})
                bar.update(alive.size * (k1 - k0))
                k0 = k1
                if callback is not None:
                    callback(k1, n_periods)
        finally:
            bar.close()
        uniq, counts = np.unique(status.astype(str), return_counts=True)
        return RunSummary(p, "strobe", rf.completed, n_periods, n,
                          dict(zip(uniq.tolist(), counts.tolist(), strict=True)), done0,
                          time.perf_counter() - t_start)
    finally:
        rf.close()


def _pack_messages(messages: list[str]) -> str:
    """The non-empty per-orbit messages as one JSON text (most orbits have none, and one
    string per orbit would dominate the commit time of a large map)."""
    return json.dumps({str(i): m for i, m in enumerate(messages) if m})


def _unpack_messages(text: Any, n: int) -> list[str]:
    raw = text.decode() if isinstance(text, bytes) else str(text)
    out = [""] * n
    for i, m in (json.loads(raw) if raw else {}).items():
        out[int(i)] = m
    return out


def _vlen_str() -> Any:
    import h5py

    return h5py.string_dtype()


def load_strobe(path: str | os.PathLike[str]) -> StrobeMap:
    """The committed part of a streamed strobe run as a `StrobeMap` (points up to
    ``completed``)."""
    import h5py

    with h5py.File(path, "r") as f:
        _check_kind(f, "strobe", path)
        done = int(f.attrs["completed"])
        settings = json.loads(f.attrs["settings"])
        prov = json.loads(f.attrs["provenance"])
        pts = f["points"][:, : done + 1]
        if done:
            st = {k: v[_slot(done, settings["chunk"])] for k, v in f["state"].items()}
            status = np.array([s.decode() for s in st["status"]], dtype=object)
            messages = tuple(_unpack_messages(st["messages"], pts.shape[0]))
            steps, min_h, max_h = st["steps"], st["min_step"], st["max_step"]
        else:
            n = pts.shape[0]
            status = np.array(["ok"] * n, dtype=object)
            messages = ("",) * n
            steps, min_h, max_h = np.zeros(n, np.int64), np.full(n, np.inf), np.zeros(n)
    prov = {**prov, "n_periods": done, "completed": done, **settings}
    return StrobeMap(pts, prov["period"], status, messages, steps, min_h, max_h,
                     settings["method"], prov, 0)


def _check_kind(f: Any, kind: str, path: Any) -> None:
    if f.attrs.get("format") != FORMAT:
        raise ValueError(f"{path} is not a kirchtaylor run file")
    if f.attrs["kind"] != kind:
        raise ValueError(f"{path} holds a {f.attrs['kind']} run, not a {kind} run")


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
    renorm: int = DEFAULT_RENORM,
    every: int | None = None,
    v0: Any = None,
    grid: tuple[Any, Any] | None = None,
    resume: bool = False,
    overwrite: bool = False,
    tol: float | None = None,
    fp_type: Any = float,
    prec: int | None = None,
    batch: bool | None = None,
    threads: int | None = None,
    max_steps: int | None = None,
    executor: Executor | None = None,
    block: int | None = None,
    progress: bool = False,
    callback: Callback | None = None,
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
    renorm, v0, tol, fp_type, prec, batch, threads, max_steps
        As for `kirchtaylor.indicators`; the stored result equals ``indicators(...)``
        with the same ``renorm`` and ``every`` bit for bit.
    every : int, optional
        History spacing in periods (default ``chunk``).
    grid : (theta, p_theta), optional
        Grid axes for an indicator map (``initial`` is then the grid, see
        `indicator_map`); `load_map` rebuilds the map.
    executor, block
        Spread each chunk's orbits over an executor in blocks (see
        `kirchtaylor.indicators`); the file is written here, and its numbers do not depend
        on the executor.
    resume, overwrite, progress, callback
        As for `run_strobe`.

    Returns
    -------
    RunSummary

    Raises
    ------
    ValueError
        For bad arguments (as `indicators`), ``chunk`` not a multiple of ``renorm`` and
        ``every``, or on resume when the file was written with other settings.
    FileExistsError, FileNotFoundError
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
    from ._chaos import grid_points

    t_start = time.perf_counter()
    p = _prepare(path, resume, overwrite)
    n_periods = check_count("n_periods", n_periods, 1)
    fp = resolve_fp(fp_type, prec)
    dtype = _fp_dtype(fp)
    grid_arrays: dict[str, np.ndarray] = {}
    if grid is not None:
        th, pp, pts = grid_points(*grid)
        if initial is not None:
            raise ValueError("give either initial or grid, not both")
        initial = pts
        grid_arrays = {"grid_theta": th, "grid_p_theta": pp}
    x0 = check_initial(initial, fp)
    n = x0.shape[0]
    renorm = check_count("renorm", renorm, 1)
    if executor is not None and threads is None:
        threads = 1
    if resume and (chunk is None or every is None):
        # the defaults depend on n_periods, which may grow on resume: take the file's
        saved = read_info(p)["settings"]
        chunk = saved["chunk"] if chunk is None else chunk
        every = saved["every"] if every is None else every
    if chunk is None:
        chunk = max(renorm, renorm * round(n_periods / 20 / renorm))
    chunk = _check_chunk(chunk)
    every = chunk if every is None else check_count("every", every, 1)
    if chunk % renorm or chunk % every:
        raise ValueError(f"chunk must be a multiple of renorm ({renorm}) and of every"
                         f" ({every}), but it is {chunk}")
    eng = make_engine(rod, tol=tol, fp_type=fp_type, prec=prec, renorm=renorm, batch=batch,
                      n=n, max_steps=max_steps, threads=threads)
    vv = check_v0(v0, n, fp)
    identity = _identity("indicators", rod, fp, eng.spec.tol, chunk=chunk, renorm=renorm,
                         every=every, batch=eng.spec.batch, max_steps=max_steps)
    statics = {"initial": x0.astype(dtype), "v0": vv.astype(dtype), **grid_arrays}
    if resume:
        rf = _RunFile.open(p, "indicators")
        try:
            rf.check_identity(identity, statics)
            _resume_n_periods(rf, n_periods)
        except Exception:
            rf.close()
            raise
    else:
        prov = provenance(rod, fp, eng.spec.tol or 0.0, period=eng.period)
        settings = {"n_periods": n_periods, "chunk": chunk, "renorm": renorm,
                    "every": every, "batch": eng.spec.batch, "max_steps": max_steps}
        rf = _RunFile.create(
            p, "indicators", identity, prov, settings, statics,
            series={"periods": ((0,), np.int64), "log_norm": ((n, 0), np.float64),
                    "fli": ((n, 0), np.float64), "megno": ((n, 0), np.float64)},
            state={"x": ((n, 4), dtype), **{k: ((n,), np.float64) for k in _IND_STATE},
                   "steps": ((n,), np.int64), "status": ((n,), f"S{_STATUS_LEN}"),
                   "messages": ((), _vlen_str())})
    try:
        done0 = rf.completed
        rf.log_session(done0, n_periods)
        run = TangentRun.start(x0, vv)
        if done0:
            _load_run(run, rf.read_state(_slot(done0, chunk)), done0)
        ks = record_periods(n_periods, every)
        pool = make_pool(eng, n) if executor is None else None
        blocks = split_blocks(n, block, eng) if executor is not None else []
        bar = progress_bar(progress, n * (n_periods - done0), "indicators")
        try:
            while run.k < n_periods:
                k0 = run.k
                k1 = min(n_periods, (k0 // chunk + 1) * chunk)
                mine = ks[(ks > k0) & (ks <= k1)]
                rec = _ChunkRecorder(n, mine)
                n_alive = int(np.count_nonzero(run.status == "ok"))
                if executor is None:
                    advance(eng, run, k1, rec, pool=pool, on_block=bar.update)
                else:
                    futures = [executor.submit(run_block, eng, run.take(idx), k1, mine)
                               for idx in blocks]
                    for idx, fut in zip(blocks, futures, strict=True):
                        sub, lg, fl, mg = fut.result()
                        run.put(idx, sub)
                        rec.log_norm[idx], rec.fli[idx], rec.megno[idx] = lg, fl, mg
                start = int(np.count_nonzero(ks <= k0))
                rf.commit(k1, _slot(k1, chunk),
                          {"periods": (start, mine), "log_norm": (start, rec.log_norm),
                           "fli": (start, rec.fli), "megno": (start, rec.megno)},
                          _run_state(run))
                if executor is not None:
                    bar.update(n_alive * (k1 - k0))
                if callback is not None:
                    callback(k1, n_periods)
        finally:
            bar.close()
            if pool is not None:
                pool.shutdown()
        uniq, counts = np.unique(run.status.astype(str), return_counts=True)
        return RunSummary(p, "indicators", rf.completed, n_periods, n,
                          dict(zip(uniq.tolist(), counts.tolist(), strict=True)), done0,
                          time.perf_counter() - t_start)
    finally:
        rf.close()


class _ChunkRecorder:
    def __init__(self, n: int, ks: np.ndarray) -> None:
        self.where = {int(k): j for j, k in enumerate(ks)}
        self.log_norm = np.full((n, ks.size), np.nan)
        self.fli = np.full((n, ks.size), np.nan)
        self.megno = np.full((n, ks.size), np.nan)

    def __call__(self, k: int, lvals: np.ndarray, fmax: np.ndarray, megno: np.ndarray,
                 alive: np.ndarray) -> None:
        j = self.where.get(k)
        if j is not None:
            self.log_norm[:, j] = lvals
            self.fli[:, j] = fmax
            self.megno[:, j] = megno


def _run_state(run: TangentRun) -> dict[str, Any]:
    return {"x": run.x, **{k: getattr(run, k) for k in _IND_STATE}, "steps": run.steps,
            "status": np.array([s.encode() for s in run.status]),
            "messages": _pack_messages(run.messages)}


def _load_run(run: TangentRun, st: dict[str, np.ndarray], k: int) -> None:
    run.x[:] = st["x"]
    for name in _IND_STATE:
        getattr(run, name)[:] = st[name]
    run.steps[:] = st["steps"]
    run.status[:] = [s.decode() for s in st["status"]]
    run.messages[:] = _unpack_messages(st["messages"], run.x.shape[0])
    run.k = k


def _engine_from(f: Any) -> tuple[Engine, dict[str, Any]]:
    prov = json.loads(f.attrs["provenance"])
    settings = json.loads(f.attrs["settings"])
    ident = json.loads(f.attrs["identity"])
    fp_type = float if ident["fp_type"] == "double" else np.longdouble
    eng = make_engine(rod_from_provenance(prov), tol=ident["tol"], fp_type=fp_type,
                      renorm=settings["renorm"], batch=settings["batch"] > 1,
                      max_steps=settings["max_steps"])
    return eng, settings


def load_indicators(path: str | os.PathLike[str]) -> ChaosIndicators:
    """The committed part of a streamed indicator run as `ChaosIndicators` (the values
    after ``completed`` periods, the histories up to there)."""
    import h5py

    with h5py.File(path, "r") as f:
        _check_kind(f, "indicators", path)
        done = int(f.attrs["completed"])
        if done == 0:
            raise ValueError(f"{path} has no completed chunk yet")
        eng, settings = _engine_from(f)
        x0 = f["initial"][()]
        run = TangentRun.start(x0, f["v0"][()])
        _load_run(run, {k: v[_slot(done, settings["chunk"])] for k, v in f["state"].items()},
                    done)
        ks = f["periods"][()]
        m = int(np.count_nonzero(ks <= done))
        hist = [f[name][:, :m] for name in ("log_norm", "fli", "megno")]
    return result_from(eng, run, ks[:m], *hist,
                       settings={"renorm": settings["renorm"], "every": settings["every"],
                                 "chunk": settings["chunk"], "completed": done})


def load_map(path: str | os.PathLike[str]) -> IndicatorMap:
    """The indicator map of a run started with ``grid=``."""
    import h5py

    with h5py.File(path, "r") as f:
        _check_kind(f, "indicators", path)
        if "grid_theta" not in f:
            raise ValueError(f"{path} holds an indicator run without a grid")
        th, pp = f["grid_theta"][()], f["grid_p_theta"][()]
        rod = rod_from_provenance(json.loads(f.attrs["provenance"]))
    return map_from(rod, th, pp, load_indicators(path))


def read_info(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Kind, completed periods, settings, provenance and sessions of a run file."""
    import h5py

    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path} is not a kirchtaylor run file")
        return {"kind": str(f.attrs["kind"]), "completed": int(f.attrs["completed"]),
                "settings": json.loads(f.attrs["settings"]),
                "identity": json.loads(f.attrs["identity"]),
                "provenance": json.loads(f.attrs["provenance"]),
                "sessions": json.loads(f.attrs["sessions"]),
                "grid": "grid_theta" in f if f.attrs["kind"] == "indicators" else False}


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
    info = read_info(path)
    ident, settings = info["identity"], info["settings"]
    rod = rod_from_provenance(info["provenance"])
    fp_type = float if ident["fp_type"] == "double" else np.longdouble
    n = settings["n_periods"] if n_periods is None else n_periods
    import h5py

    with h5py.File(path, "r") as f:
        x0 = f["initial"][()]
        v0 = f["v0"][()] if "v0" in f else None
    common: dict[str, Any] = {"resume": True, "tol": ident["tol"], "fp_type": fp_type,
                              "threads": threads, "progress": progress, "callback": callback}
    if info["kind"] == "strobe":
        return run_strobe(path, rod, x0, n, chunk=settings["chunk"], method=settings["method"],
                          batch=settings["batch"], **common)
    return run_indicators(path, rod, x0, n, chunk=settings["chunk"],
                          renorm=settings["renorm"], every=settings["every"], v0=v0,
                          batch=settings["batch"] > 1, max_steps=settings["max_steps"],
                          executor=executor, block=block, **common)

