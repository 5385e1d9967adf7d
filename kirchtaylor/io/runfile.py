"""The run file: an HDF5 file that a streamed run commits to chunk by chunk.

After each chunk the new data are written, the file is flushed, and only then the root
attribute ``completed`` (periods done) is advanced and flushed again: a reader trusts nothing
beyond ``completed``, so a run killed at any moment (SIGKILL included) keeps every completed
chunk. The per-orbit state a later chunk needs lives in two slots; chunk ``j`` writes slot
``j % 2``, so the slot of the last committed chunk is never overwritten by an unfinished one.
A file is created under a temporary name and renamed.

Integrity (format version 2): every commit appends a row ``(k1, start, stop, slot,
series_crc, state_crc)`` to the dataset ``checksums`` before ``completed`` advances; the
CRC-32s cover the chunk's slab ``[start, stop)`` of every series and the state slot it
wrote, and the root attribute ``static_crc`` covers the static arrays. Resuming and loading
recompute them and refuse a file whose bytes changed. ``run_id`` (random, per creation)
lets a driver notice that its path was replaced by another run, and ``<file>.lock`` keeps
two writers off one path.

File layout (root attributes: ``format``, ``format_version``, ``kind``, ``identity``,
``settings`` and ``provenance`` as JSON plus one flat attribute per number, ``completed``,
``sessions``)::

    initial        (n, 2)           initial conditions, in the run's type
    points         (n, K + 1, 2)    strobe runs: (theta, P_theta) at s = k T
    v0             (n, 2)           indicator runs: initial tangent vectors
    periods        (m,)             indicator runs: recorded periods k
    log_norm, fli, megno   (n, m)   indicator runs: histories at those periods
    grid_theta, grid_p_theta        indicator maps: the grid axes
    state/<name>   (2, n, ...)      the two state slots

This module knows the format only; the drivers that stream runs into it are in
`kirchtaylor.chaos.runs`.
"""

from __future__ import annotations

import json
import os
import socket
import time
import uuid
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from ..engine.fp import FloatType
from ..results import versions

__all__ = ["FORMAT", "FORMAT_VERSION", "RunFile", "canonical", "check_kind", "fp_dtype",
           "acquire_lock", "pack_messages", "release_lock", "slot", "unpack_messages", "verify",
           "read_state", "vlen_str", "writer_lock"]

FORMAT = "kirchtaylor-run"
FORMAT_VERSION = 2  # 2: checksums, static_crc, run_id (1 is read without verification)
STATUS_LEN = 16


def fp_dtype(fp: FloatType) -> Any:
    if fp.name == "double":
        return np.float64
    if fp.name == "longdouble":
        return np.longdouble
    raise ValueError(f"streaming to HDF5 supports fp_type float and numpy.longdouble, not"
                     f" {fp.name} (whose numbers HDF5 cannot store exactly)")


def canonical(d: dict[str, Any]) -> str:
    return json.dumps(d, sort_keys=True, default=jsonable)


def jsonable(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return str(v)


def flat_attrs(prefix: str, d: dict[str, Any]) -> dict[str, Any]:
    """Scalars of a (nested) dict as HDF5-friendly attributes, for h5dump readers."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flat_attrs(f"{name}.", v))
        elif isinstance(v, (bool, int, float, str, np.integer, np.floating)):
            out[name] = v
        elif isinstance(v, (tuple, list)) and all(isinstance(x, (int, float)) for x in v):
            out[name] = np.asarray(v, dtype=float)
    return out




#: ``(axes, units)`` of each dataset of a run file, written as its attributes.
_PER_RECORD = "(orbit, record j at s = periods[j] T)"
DATASET_META = {
    "initial": ("(orbit, [theta, p_theta]) at s = 0", "rad, scaled momentum"),
    "v0": ("(orbit, [d theta, d p_theta]): initial tangent vector", "1"),
    "grid_theta": ("(grid column)", "rad"),
    "grid_p_theta": ("(grid row)", "scaled momentum"),
    "points": ("(orbit, strobe point k at s = k T, [theta, p_theta])", "rad, scaled momentum"),
    "periods": ("(record j)", "periods T of the profile"),
    "log_norm": (_PER_RECORD, "log of the tangent vector's norm"),
    "fli": (_PER_RECORD, "fast Lyapunov indicator (max of log_norm so far)"),
    "megno": (_PER_RECORD, "MEGNO (dimensionless)"),
}


class RunFile:
    """An open run file: creation, validation on resume, chunk commits."""

    def __init__(self, f: Any, kind: str) -> None:
        self.f = f
        self.kind = kind

    # creation / opening ----------------------------------------------------------------

    @classmethod
    def create(cls, path: Path, kind: str, identity: dict[str, Any], prov: dict[str, Any],
               run_settings: dict[str, Any], static: dict[str, np.ndarray],
               series: dict[str, tuple[tuple[int, ...], Any]],
               state: dict[str, tuple[tuple[int, ...], Any]]) -> RunFile:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".creating")
        lock = acquire_lock(path)
        # NOTE: the file is built under a temporary name and renamed, so a kill during
        # creation never leaves a half-made file under the real name.
        try:
            cls._build(tmp, kind, identity, prov, run_settings, static, series, state)
            os.replace(tmp, path)
            return cls.open(path, kind, lock=lock)
        except BaseException:
            tmp.unlink(missing_ok=True)  # a failed create leaves nothing behind
            release_lock(lock)
            raise

    @staticmethod
    def _build(tmp: Path, kind: str, identity: dict[str, Any], prov: dict[str, Any],
               run_settings: dict[str, Any], static: dict[str, np.ndarray],
               series: dict[str, tuple[tuple[int, ...], Any]],
               state: dict[str, tuple[tuple[int, ...], Any]]) -> None:
        import h5py

        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["kind"] = kind
            f.attrs["identity"] = canonical(identity)
            f.attrs["settings"] = _fixed(canonical(run_settings))
            f.attrs["provenance"] = canonical(prov)
            for k, v in flat_attrs("", {**prov, **run_settings}).items():
                if k not in f.attrs:
                    f.attrs[k] = v
            f.attrs["completed"] = 0
            f.attrs["sessions"] = _fixed("[]")
            f.attrs["run_id"] = uuid.uuid4().hex
            for name, arr in static.items():
                f.create_dataset(name, data=arr, compression="gzip")
            f.attrs["static_crc"] = json.dumps({k: crc(f[k][()]) for k in sorted(static)})
            f.create_dataset("checksums", shape=(0, 6), maxshape=(None, 6), dtype=np.int64,
                             chunks=(256, 6))
            for name, (shape, dtype) in series.items():
                # growing along axis 1 (axis 0 for 1-D series)
                ax = 1 if len(shape) > 1 else 0
                maxshape = tuple(None if i == ax else s for i, s in enumerate(shape))
                chunks = storage_chunks(shape, ax, np.dtype(dtype).itemsize)
                # NOTE: the growing series are not compressed. A commit rewrites the
                # storage chunks that also hold earlier commits; uncompressed, it writes
                # their bytes back unchanged in place, so a SIGKILL mid-write cannot damage
                # committed data. A gzip chunk is re-encoded and rewritten whole, and
                # validation/fault_injection.py found killed runs whose committed chunks
                # no longer decompressed ("filter returned failure during read") in 2 of 4
                # quick runs. The static arrays, written once, stay compressed.
                f.create_dataset(name, shape=shape, maxshape=maxshape, dtype=dtype,
                                 chunks=chunks)
            for name in (*static, *series):
                f[name].attrs["axes"], f[name].attrs["units"] = DATASET_META.get(name, ("", ""))
            g = f.create_group("state")
            g.attrs["axes"] = ("(slot, ...): the state to resume from, double-buffered: slot"
                               " (completed // chunk) % 2 belongs to the last commit")
            for name, (shape, dtype) in state.items():
                if dtype is TEXT:  # a text per slot, as bytes (see TEXT)
                    g.create_dataset(name, shape=(2, 0), maxshape=(2, None), dtype=np.uint8,
                                     chunks=(1, 4096))
                else:
                    g.create_dataset(name, shape=(2, *shape), dtype=dtype)

    @classmethod
    def open(cls, path: Path, kind: str, *, lock: Path | None = None) -> RunFile:
        """Open ``path`` for writing: hold its lock (``lock``, when the caller holds it
        already), check its kind and version, verify its checksums."""
        import h5py

        lock = acquire_lock(path) if lock is None else lock
        try:
            try:
                f = h5py.File(path, "r+")
            except OSError as exc:
                raise ValueError(f"cannot open {path} for resuming: {exc}") from None
            try:
                check_kind(f, kind, path)
                verify(f, path)
            except Exception:
                f.close()
                raise
        except BaseException:
            release_lock(lock)
            raise
        rf = cls(f, kind)
        rf._inode = _inode(path)
        rf._lock = lock
        return rf

    _inode: tuple[int, int] | None = None
    _lock: Path | None = None

    @property
    def run_id(self) -> str:
        """The random id given at creation ("" in version-1 files)."""
        return str(self.f.attrs.get("run_id", ""))

    def check_still_mine(self) -> None:
        """Raise OSError when the path no longer names this file (another run replaced or
        removed it): what this run writes from now on would be lost, and what the path
        holds is another run's."""
        path = self.f.filename
        if self._inode is not None and _inode(path) != self._inode:
            raise OSError(f"{path} was replaced or removed by another process during this"
                          " run (a concurrent --overwrite?): this run's results are not in it")

    def close(self) -> None:
        """Close the file and release its lock."""
        try:
            self.f.close()
        finally:
            if self._lock is not None:
                release_lock(self._lock)
                self._lock = None

    # validation -------------------------------------------------------------------------

    def check_identity(self, identity: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        stored = json.loads(self.f.attrs["identity"])
        mine = json.loads(canonical(identity))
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
        self.f.attrs["settings"] = _fixed(canonical(settings))
        for k, v in flat_attrs("", settings).items():  # the readable copies too
            if not isinstance(v, str):  # (numbers: no heap object, see TEXT)
                self.f.attrs[k] = v
        self.f.flush()

    def log_session(self, resumed_from: int, n_periods: int) -> None:
        sessions = json.loads(self.f.attrs["sessions"])
        sessions.append({"started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                         "resumed_from": resumed_from, "n_periods": n_periods, **versions()})
        # an HDF5 attribute holds at most 64 kB: keep the first session and the last 99
        if len(sessions) > 100:
            sessions = sessions[:1] + sessions[-99:]
        self.f.attrs["sessions"] = _fixed(json.dumps(sessions))
        self.f.flush()

    def read_state(self, slot: int) -> dict[str, np.ndarray]:
        return read_state(self.f, slot)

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
        self.check_still_mine()
        g = self.f["state"]
        for name, arr in state.items():
            ds = g[name]
            if ds.dtype == np.uint8 and ds.ndim == 2:  # a text (see TEXT)
                raw = np.frombuffer(str(arr).encode(), dtype=np.uint8)
                if raw.size > ds.shape[1]:
                    ds.resize((2, raw.size))
                padded = np.zeros(ds.shape[1], dtype=np.uint8)
                padded[: raw.size] = raw
                ds[slot] = padded
            else:
                ds[slot] = arr
        if "checksums" in self.f:
            ranges = {(s0, s0 + (b.shape[1] if b.ndim > 1 else b.shape[0]))
                      for s0, b in series.values()}
            if len(ranges) != 1:  # pragma: no cover - the drivers append one slab to all
                raise ValueError("internal: a commit must append the same slab to all series")
            (start, stop), = ranges
            rows = self.f["checksums"]
            keep = rows[()]
            keep = keep[keep[:, 0] <= self.completed]  # drop rows of an unfinished commit
            row = [int(k1), start, stop, slot, _series_crc(self.f, start, stop),
                   _state_crc(self.f, slot)]
            rows.resize((keep.shape[0] + 1, 6))
            rows[: keep.shape[0]] = keep
            rows[keep.shape[0]] = row
        self.f.flush()
        # NOTE: the commit point. Everything above is ignored by readers until this
        # attribute says it is complete.
        self.f.attrs["completed"] = int(k1)
        self.f.flush()


def storage_chunks(shape: tuple[int, ...], ax: int, itemsize: int) -> tuple[int, ...]:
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


def slot(completed: int, chunk: int) -> int:
    """State slot written by the chunk that ends at ``completed`` (chunk boundaries are the
    multiples of ``chunk`` and the final period)."""
    return (-(-completed // chunk)) % 2


def pack_messages(messages: list[str]) -> str:
    """The non-empty per-orbit messages as one JSON text (most orbits have none, and one
    string per orbit would dominate the commit time of a large map)."""
    return json.dumps({str(i): m for i, m in enumerate(messages) if m})


def unpack_messages(text: Any, n: int) -> list[str]:
    raw = text.decode() if isinstance(text, bytes) else str(text)
    out = [""] * n
    for i, m in (json.loads(raw) if raw else {}).items():
        out[int(i)] = m
    return out


#: The dtype to declare a state entry that holds one text per slot (the packed messages).
# NOTE: stored as bytes in a uint8 dataset, and the attributes rewritten after creation
# (settings, sessions) as fixed-length strings, so that no commit writes HDF5's global heap:
# variable-length strings live there, a commit that adds to the heap rewrites a collection
# that holds older strings too, and a SIGKILL in that write left files whose attributes
# could not be read back ("bad heap pointer", seen in validation/fli_maps.py's kill trials).
TEXT = object()


def vlen_str() -> Any:
    """The dtype of a text-per-slot state entry (`TEXT`)."""
    return TEXT


def _fixed(text: str) -> Any:
    """A text as a fixed-length string attribute (no heap object, see `TEXT`)."""
    return np.bytes_(text.encode())


def read_state(f: Any, slot: int) -> dict[str, Any]:
    """The state saved in ``slot``; text entries as bytes."""
    out: dict[str, Any] = {}
    for k, v in f["state"].items():
        row = v[slot]
        out[k] = bytes(row).rstrip(b"\0") if v.dtype == np.uint8 and v.ndim == 2 else row
    return out


def check_kind(f: Any, kind: str | None, path: Any) -> None:
    """Refuse a file that is not a run file of a version this code reads, or (``kind``
    given) not of that kind."""
    if f.attrs.get("format") != FORMAT:
        raise ValueError(f"{path} is not a kirchtaylor run file")
    version = f.attrs.get("format_version")
    if not isinstance(version, (int, np.integer)) or not 1 <= version <= FORMAT_VERSION:
        shown = int(version) if isinstance(version, (int, np.integer)) else repr(version)
        raise ValueError(f"{path} has run-file format version {shown}; this kirchtaylor"
                         f" reads versions 1 to {FORMAT_VERSION} (upgrade kirchtaylor)")
    if kind is not None and f.attrs["kind"] != kind:
        raise ValueError(f"{path} holds a {f.attrs['kind']} run, not a {kind} run")


def crc(arr: Any) -> int:
    """CRC-32 of an array's bytes (of a string's UTF-8), as read back from the file."""
    if isinstance(arr, str):
        return zlib.crc32(arr.encode())
    if isinstance(arr, bytes):
        return zlib.crc32(arr)
    a = np.asarray(arr)
    if a.dtype == object:  # variable-length strings
        return zlib.crc32(b"\0".join(x if isinstance(x, bytes) else str(x).encode()
                                       for x in a.ravel()))
    return zlib.crc32(np.ascontiguousarray(a).tobytes())


def _series_names(f: Any) -> list[str]:
    """The datasets that grow with commits (those with an unlimited axis)."""
    return sorted(k for k, v in f.items() if hasattr(v, "maxshape") and None in v.maxshape
                  and k != "checksums")


def _series_crc(f: Any, start: int, stop: int) -> int:
    c = 0
    for name in _series_names(f):
        ds = f[name]
        block = ds[:, start:stop] if ds.ndim > 1 else ds[start:stop]
        c = zlib.crc32(np.ascontiguousarray(block).tobytes(), c)
    return c


def _state_crc(f: Any, slot: int) -> int:
    c = 0
    for name in sorted(f["state"]):
        c = zlib.crc32(crc(f["state"][name][slot]).to_bytes(4, "little"), c)
    return c


def verify(f: Any, path: Any) -> None:
    """Recompute the checksums of everything a reader or a resume trusts (the static
    arrays, every committed chunk, the state slot of the last one) and raise ValueError on
    a mismatch. Version-1 files, which have none, pass unchecked."""
    if "checksums" not in f:
        return
    done = int(f.attrs["completed"])
    for name, want in json.loads(f.attrs["static_crc"]).items():
        if crc(f[name][()]) != want:
            raise ValueError(f"{path} is corrupt: its {name} dataset does not match its"
                             " checksum (the file was modified after it was written)")
    rows = f["checksums"][()]
    rows = rows[rows[:, 0] <= done]
    if done and (rows.shape[0] == 0 or rows[-1, 0] != done):
        raise ValueError(f"{path} is corrupt: no checksum for the commit at period {done}")
    for k1, start, stop, _slot, series_crc, _state in rows.tolist():
        if _series_crc(f, start, stop) != series_crc:
            raise ValueError(f"{path} is corrupt: the data of the chunk ending at period"
                             f" {k1} do not match their checksum")
    if rows.shape[0] and _state_crc(f, int(rows[-1, 3])) != int(rows[-1, 5]):
        raise ValueError(f"{path} is corrupt: the state saved at period {done} does not"
                         " match its checksum")


def _inode(path: Any) -> tuple[int, int] | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_dev, st.st_ino


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - someone else's process
        return True
    return True


@contextmanager
def writer_lock(path: Path) -> Iterator[None]:
    """Hold ``<path>.lock`` (see `acquire_lock`) for the duration of a ``with`` block."""
    lock = acquire_lock(path)
    try:
        yield
    finally:
        release_lock(lock)


def release_lock(lock: Path) -> None:
    """Remove a lock taken by `acquire_lock`."""
    lock.unlink(missing_ok=True)


def acquire_lock(path: Path) -> Path:
    """Take ``<path>.lock`` for a run that writes ``path`` and return its name: a second
    writer (a resume or an ``--overwrite`` of the same file) is refused with
    FileExistsError instead of replacing a file in use. A lock left by a killed process on
    this host is taken over."""
    path = Path(path)
    lock = path.with_name(path.name + ".lock")
    path.parent.mkdir(parents=True, exist_ok=True)
    host = socket.gethostname()
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                other = json.loads(lock.read_text() or "{}")
            except (OSError, ValueError):
                other = {}
            if other.get("host") == host and not _pid_alive(int(other.get("pid", -1))):
                lock.unlink(missing_ok=True)  # stale: its writer was killed
                continue
            raise FileExistsError(f"{path} is being written by process {other.get('pid')}"
                                  f" on {other.get('host')} (lock file {lock}); wait for it,"
                                  " or remove the lock if that process is gone") from None
        with os.fdopen(fd, "w") as fh:
            json.dump({"pid": os.getpid(), "host": host}, fh)
        return lock
    raise FileExistsError(f"cannot take the lock {lock}")  # pragma: no cover - a race
