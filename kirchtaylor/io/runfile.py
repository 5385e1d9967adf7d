"""The run file: an HDF5 file that a streamed run commits to chunk by chunk.

A commit writes the chunk's data and state, flushes them to the disk and checks that the
writes succeeded; then it appends the chunk's checksum row and flushes; only then does it
advance the root attribute ``completed`` (periods done, with ``completed_check`` = its
bitwise complement beside it) and flush again. A reader trusts nothing beyond
``completed``, so a run killed at any moment (SIGKILL included) keeps every completed
chunk. The per-orbit state a later chunk needs lives in two slots; chunk ``j`` writes slot
``j % 2``, so the slot of the last committed chunk is never overwritten by an unfinished
one. A file is built in memory, written under a temporary name and renamed.

A write that fails (a full disk, an I/O error) ends the run with `RunWriteError` (an
OSError, one line) at the commit that failed: before writing, the free space is checked
against the commit's size; a write error that still happens is caught at the flush, the
file's descriptor is then pointed at ``/dev/null`` so that nothing more of the failed
commit reaches the disk (and HDF5's clean-up cannot crash the process, which it did), and
the file keeps what it held at its last commit.

Integrity (format version 3): every commit appends a row ``(k1, start, stop, slot,
series_crc, state_crc)`` to the dataset ``checksums``; the CRC-32s are computed from the
arrays the run meant to write (not from what reads back) and cover the chunk's slab
``[start, stop)`` of every series and the state slot it wrote. The root attribute
``static_crc`` covers the static arrays and ``meta_crc`` every root attribute but
``completed`` (settings, provenance, identity, sessions, the flat copies). Loading and
resuming recompute them all and refuse a file that fails any check with `CorruptRunFile`
(a ValueError whose message names the file and says "corrupt"): a missing checksum table,
a ``completed`` that disagrees with its check or with the table, more than one row beyond
``completed`` (an interrupted commit leaves at most one) or such a row whose data do not
match it. Version-2 files (kirchtaylor 0.2.0) are read with their data checksums; their
metadata had none. Version-1 files, which had no checksums at all, are refused.

Every text attribute is a fixed-length string: variable-length strings live in HDF5's
global heap, and one flipped bit there made h5py hang for more than 27 minutes reading an
attribute (issue 21); a file without a heap has nothing of the kind to walk.

Watching a run from another process: HDF5 locks a file open for writing, so a writer also
keeps a progress record ``<file>.progress.json`` (written atomically after every commit,
with its own CRC) that `read_progress` reads while the run writes; after the writer ends or
is killed, the file itself is read. ``run_id`` (random, per creation) lets a driver notice
that its path was replaced by another run, and ``<file>.lock`` (holding the writer's pid
and host) keeps two writers off one path.

File layout (root attributes: ``format``, ``format_version``, ``kind``, ``identity``,
``settings`` and ``provenance`` as JSON plus one flat attribute per number, ``completed``,
``completed_check``, ``sessions``, ``run_id``, ``static_crc``, ``meta_crc``)::

    initial        (n, 2)           initial conditions, in the run's type
    points         (n, K + 1, 2)    strobe runs: (theta, P_theta) at s = k T
    v0             (n, 2)           indicator runs: initial tangent vectors
    periods        (m,)             indicator runs: recorded periods k
    log_norm, fli, megno   (n, m)   indicator runs: histories at those periods
    grid_theta, grid_p_theta        indicator maps: the grid axes
    checksums      (c, 6)           one row per commit (see above)
    state/<name>   (2, n, ...)      the two state slots

This module knows the format only; the drivers that stream runs into it are in
`kirchtaylor.chaos.runs`.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import time
import uuid
import zlib
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from ..engine.fp import FloatType
from ..results import versions
from .atomic import fsync_path, write_text

__all__ = ["FORMAT", "FORMAT_VERSION", "CorruptRunFile", "RunFile", "RunWriteError",
           "canonical", "check_kind", "committed_stop", "fp_dtype", "acquire_lock",
           "info_from", "lock_holder",
           "open_run", "pack_messages", "progress_path", "read_progress", "release_lock",
           "slot", "unpack_messages", "verify", "read_state", "vlen_str", "writer_lock"]

FORMAT = "kirchtaylor-run"
FORMAT_VERSION = 3  # 3: metadata checksum, completed_check, no heap; 2: data checksums
STATUS_LEN = 16
#: Root attributes outside ``meta_crc`` (they change at every commit, or are the CRC).
_UNSUMMED = frozenset({"completed", "completed_check", "meta_crc", "meta_crc_next"})


class CorruptRunFile(ValueError):
    """A run file that fails its checks (checksums, structure, HDF5 itself): refused."""


class RunWriteError(OSError):
    """Writing a run file failed (a full disk, an I/O error); the file keeps what it held
    at its last commit."""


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
    """Scalars of a (nested) dict as HDF5-friendly attributes, for h5dump readers (texts
    as fixed-length strings, see `TEXT`)."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flat_attrs(f"{name}.", v))
        elif isinstance(v, str):
            out[name] = _fixed(v)
        elif isinstance(v, (bool, int, float, np.integer, np.floating)):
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
        self.path = Path(f.filename)
        self.broken = False
        self._meta: dict[str, Any] = {}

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
            try:
                cls._build(tmp, kind, identity, prov, run_settings, static, series, state)
            except OSError as exc:
                raise RunWriteError(f"cannot create {path}: {_reason(exc)}") from exc
            born = _inode(tmp)
            os.replace(tmp, path)
            rf = cls.open(path, kind, lock=lock)
            if rf._inode != born:  # the path was replaced between the rename and the open
                rf.f.close()
                raise OSError(f"{path} was replaced by another process as this run created"
                              " it (a concurrent --overwrite?): this run did not start")
            return rf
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

        # NOTE: built in memory (core driver) and written by plain Python I/O: a full disk
        # is then an ordinary OSError, not an HDF5 write that fails inside h5py's clean-up.
        meta: dict[str, Any] = {
            "format": _fixed(FORMAT), "format_version": FORMAT_VERSION,
            "kind": _fixed(kind), "identity": _fixed(canonical(identity)),
            "settings": _fixed(canonical(run_settings)),
            "provenance": _fixed(canonical(prov)), "sessions": _fixed("[]"),
            "run_id": _fixed(uuid.uuid4().hex)}
        for k, v in flat_attrs("", {**prov, **run_settings}).items():
            meta.setdefault(k, v)
        arrays = {k: np.ascontiguousarray(np.asarray(v)) for k, v in static.items()}
        meta["static_crc"] = _fixed(json.dumps({k: crc(arrays[k]) for k in sorted(arrays)}))
        with h5py.File(f"kirchtaylor-{uuid.uuid4().hex}.h5", "w", driver="core",
                       backing_store=False) as f:
            for k, v in meta.items():
                f.attrs[k] = v
            f.attrs["meta_crc"] = f.attrs["meta_crc_next"] = meta_crc(meta)
            f.attrs["completed"], f.attrs["completed_check"] = 0, ~0
            for name, arr in arrays.items():
                f.create_dataset(name, data=arr, compression="gzip")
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
                # (dataset attributes: no reader of the run's numbers reads them)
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
            # the shape, chunks and type of every dataset, under the metadata CRC: checked
            # before anything is read (see `_check_layout`)
            layout = {}

            def record(name: str, obj: Any) -> None:
                if isinstance(obj, h5py.Dataset):
                    shape = [-1 if m is None else int(s) for s, m in
                             zip(obj.shape, obj.maxshape, strict=True)]
                    layout[name] = {"shape": shape, "chunks": list(obj.chunks or []),
                                    "dtype": obj.dtype.str}

            f.visititems(record)
            meta["layout"] = _fixed(json.dumps(layout, sort_keys=True))
            f.attrs["layout"] = meta["layout"]
            f.attrs["meta_crc"] = f.attrs["meta_crc_next"] = meta_crc(meta)
            f.flush()
            image = f.id.get_file_image()
        with open(tmp, "wb") as fh:
            fh.write(image)
            fh.flush()
            os.fsync(fh.fileno())

    @classmethod
    def open(cls, path: Path, kind: str, *, lock: Path | None = None) -> RunFile:
        """Open ``path`` for writing: hold its lock (``lock``, when the caller holds it
        already), check its kind and version, verify its checksums."""
        lock = acquire_lock(path) if lock is None else lock
        try:
            f = None
            try:
                with _corrupt_on_error(path, "cannot open it for resuming"):
                    # no raw-data chunk cache: writes reach the file in their own call
                    # (see `commit`)
                    f = _open_for_writing(path)
                    check_kind(f, kind, path)
                    verify(f, path)
                    meta = {k: v for k, v in f.attrs.items() if k not in _UNSUMMED}
                    version = int(f.attrs["format_version"])
                    done = int(f.attrs["completed"])
                if version < FORMAT_VERSION:
                    raise ValueError(f"refusing to resume {path}: it has run-file format"
                                     f" version {version} (an older kirchtaylor); it can be"
                                     " loaded, not extended: start a new run")
            except BaseException:
                if f is not None:
                    f.close()
                raise
        except BaseException:
            release_lock(lock)
            raise
        rf = cls(f, kind)
        rf._meta = meta
        rf._done = done
        rf._inode = _inode(path)
        rf._lock = lock
        return rf

    _inode: tuple[int, int] | None = None
    _lock: Path | None = None

    @property
    def run_id(self) -> str:
        """The random id given at creation ("" in version-1 files)."""
        return _text(self.f.attrs.get("run_id", ""))

    def check_still_mine(self) -> None:
        """Raise OSError when the path no longer names this file (another run replaced or
        removed it): what this run writes from now on would be lost, and what the path
        holds is another run's."""
        if self._inode is not None and _inode(self.path) != self._inode:
            raise OSError(f"{self.path} was replaced or removed by another process during"
                          " this run (a concurrent --overwrite?): this run's results are not"
                          " in it")

    def close(self) -> None:
        """Close the file, remove the progress record and release the lock."""
        try:
            if not self.broken:
                try:
                    self.f.close()
                except Exception as exc:  # a write error surfacing at close
                    self._detach()
                    raise RunWriteError(f"closing {self.path} failed: {_reason(exc)}"
                                        f"; it keeps the {self._done} periods committed"
                                        " before") from exc
        finally:
            if self._lock is not None:
                progress_path(self.path).unlink(missing_ok=True)
                release_lock(self._lock)
                self._lock = None

    _done = 0

    def _detach(self) -> None:
        """After a failed write: point the file's descriptor at /dev/null and close it, so
        that nothing more reaches the disk and HDF5's clean-up has nothing left to fail on.

        # NOTE: h5py closed a file whose flush had failed with "Can't decrement id ref
        # count", and the process then died of SIGSEGV at exit (measured on a full tmpfs).
        # With the descriptor on /dev/null the close succeeds (HDF5 reads zeros past the
        # end of /dev/null and its writes vanish), and the file on disk stays as the last
        # successful flush left it.
        """
        self.broken = True
        try:
            fd = self.f.id.get_vfd_handle()
            null = os.open(os.devnull, os.O_RDWR)
            try:
                os.dup2(null, fd)
            finally:
                os.close(null)
        except Exception:  # pragma: no cover - the file is gone already
            pass
        try:
            self.f.close()
        except Exception:  # pragma: no cover - nothing left to write
            pass

    @contextmanager
    def _writing(self, what: str) -> Iterator[None]:
        """Turn any failure of the writes in the block into a `RunWriteError` and detach."""
        if self.broken:
            raise RunWriteError(f"{self.path} failed an earlier write; resume it")
        try:
            yield
        except RunWriteError:
            self._detach()
            raise
        except Exception as exc:
            self._detach()
            raise RunWriteError(f"writing {self.path} failed ({what}): {_reason(exc)}; the"
                                f" file keeps the {self._done} periods committed before"
                                " (free space, then resume it)") from exc

    def _flush(self, sync: bool = False) -> None:
        """Flush HDF5's buffers; ``sync``: the kernel's too (a deferred write error, on
        NFS say, surfaces there).

        # NOTE: one fsync per commit, before ``completed`` moves: the three fsyncs first
        # tried cost 92 ms a commit on this machine's disk (64 orbits), and a process
        # killed after a flush loses nothing the kernel holds.
        """
        self.f.flush()
        if sync:
            fsync_path(self.path)

    # validation -------------------------------------------------------------------------

    def check_identity(self, identity: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        stored = json.loads(_text(self.f.attrs["identity"]))
        mine = json.loads(canonical(identity))
        diff = [k for k in sorted(set(stored) | set(mine)) if stored.get(k) != mine.get(k)]
        path = self.path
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
        return dict(json.loads(_text(self.f.attrs["settings"])))

    def _set_meta(self, updates: dict[str, Any], what: str) -> None:
        """Rewrite root attributes with ``meta_crc``.

        # NOTE: ``meta_crc_next`` (the new CRC) is written first, then the attributes, then
        # ``meta_crc``: a kill between any two of these writes leaves attributes that match
        # one of the two, so an interrupted update is not taken for corruption.
        """
        new = {**self._meta, **updates}
        c = meta_crc(new)
        with self._writing(what):
            self.f.attrs["meta_crc_next"] = c
            self._flush()
            for k, v in updates.items():
                self.f.attrs[k] = v
            self.f.attrs["meta_crc"] = c
            self._flush(sync=True)
        self._meta = new

    def set_settings(self, settings: dict[str, Any]) -> None:
        updates: dict[str, Any] = {"settings": _fixed(canonical(settings))}
        for k, v in flat_attrs("", settings).items():  # the readable copies too
            if not isinstance(v, (bytes, np.bytes_)):
                updates[k] = v
        self._set_meta(updates, "its settings")

    def log_session(self, resumed_from: int, n_periods: int) -> None:
        sessions = json.loads(_text(self.f.attrs["sessions"]))
        sessions.append({"started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                         "resumed_from": resumed_from, "n_periods": n_periods, **versions()})
        # an HDF5 attribute holds at most 64 kB: keep the first session and the last 99
        if len(sessions) > 100:
            sessions = sessions[:1] + sessions[-99:]
        self._set_meta({"sessions": _fixed(json.dumps(sessions))}, "its session log")
        self.write_progress({})

    def read_state(self, slot: int) -> dict[str, np.ndarray]:
        return read_state(self.f, slot)

    def commit(self, k1: int, slot: int, series: dict[str, tuple[int, np.ndarray]],
               state: dict[str, Any], progress: dict[str, Any] | None = None) -> None:
        """Write a chunk that ends at period ``k1``: ``series[name] = (start, block)``
        along the growing axis, the state into ``slot``; flush and check; append its
        checksum row; flush; then advance ``completed``; then the progress record
        (``progress``: extra entries for it, e.g. the status counts).

        Raises
        ------
        RunWriteError
            When the disk has no room for the chunk (checked first, nothing written) or a
            write fails (the file keeps the previous commit).
        """
        if set(series) != set(_series_names(self.f)):  # pragma: no cover - the drivers'
            raise ValueError("internal: a commit must append to every series")
        ranges = {(s0, s0 + (b.shape[1] if b.ndim > 1 else b.shape[0]))
                  for s0, b in series.values()}
        if len(ranges) != 1:  # pragma: no cover - the drivers append one slab to all
            raise ValueError("internal: a commit must append the same slab to all series")
        (start, stop), = ranges
        self.check_still_mine()
        self._check_space(k1, series, state)
        # what is meant to be written, in the stored types: its CRCs are the checksums
        blocks = {name: np.ascontiguousarray(np.asarray(b, dtype=self.f[name].dtype))
                  for name, (_, b) in series.items()}
        rows_state: dict[str, Any] = {}
        g = self.f["state"]
        for name, arr in state.items():
            ds = g[name]
            if ds.dtype == np.uint8 and ds.ndim == 2:  # a text (see TEXT)
                rows_state[name] = np.frombuffer(str(arr).encode(), dtype=np.uint8)
            else:
                rows_state[name] = np.ascontiguousarray(np.asarray(arr, dtype=ds.dtype))
        series_c = 0
        for name in sorted(blocks):
            series_c = zlib.crc32(_canonical_bytes(blocks[name]), series_c)
        state_c = 0
        for name in sorted(g):
            v = rows_state[name]
            c = zlib.crc32(v.tobytes()) if v.dtype == np.uint8 and g[name].ndim == 2 \
                else zlib.crc32(_canonical_bytes(v))
            state_c = zlib.crc32(c.to_bytes(4, "little"), state_c)
        # NOTE: the file is open without a chunk cache (see `open`), so every dataset write
        # reaches the file inside its call and a failure raises there. With the cache, a
        # dataset object freed with data still in it wrote them in h5py's __dealloc__,
        # which swallows a failure ("Exception ignored"), and the next flush crashed the
        # process (SIGSEGV, measured on a full tmpfs). Flushing each dataset (H5Dflush)
        # instead wrote its index without the superblock: a file killed or failed between
        # that and the file's flush could not be opened ("addr overflow"). The dataset
        # objects are held until the file's flush all the same.
        held = []
        with self._writing(f"the chunk ending at period {k1}"):
            for name, block in blocks.items():
                ds = self.f[name]
                held.append(ds)
                ax = 1 if ds.ndim > 1 else 0
                if ds.shape[ax] != stop:
                    shape = list(ds.shape)
                    shape[ax] = stop
                    ds.resize(tuple(shape))
                if block.shape[ax]:
                    if ax == 1:
                        ds[:, start:stop] = block
                    else:
                        ds[start:stop] = block
            for name, v in rows_state.items():
                ds = g[name]
                held.append(ds)
                if ds.dtype == np.uint8 and ds.ndim == 2:
                    if v.size > ds.shape[1]:
                        ds.resize((2, v.size))
                    padded = np.zeros(ds.shape[1], dtype=np.uint8)
                    padded[: v.size] = v
                    ds[slot] = padded
                else:
                    ds[slot] = v
            self._flush()  # the data are on the disk before their checksum row
            rows = self.f["checksums"]
            held.append(rows)
            done = self.completed
            keep = int(np.count_nonzero(rows[:, 0] <= done)) if rows.shape[0] else 0
            rows.resize((keep + 1, 6))  # (drops the row of an unfinished commit)
            rows[keep] = [int(k1), start, stop, slot, series_c, state_c]
            self._flush(sync=True)
            # NOTE: the commit point. Everything above is ignored by readers until these
            # attributes say it is complete.
            self.f.attrs["completed"] = int(k1)
            self.f.attrs["completed_check"] = ~int(k1)
            self._flush()
        del held
        self._done = int(k1)
        self.write_progress(progress or {})

    def _check_space(self, k1: int, series: dict[str, tuple[int, np.ndarray]],
                     state: dict[str, Any]) -> None:
        """Refuse a commit the disk has no room for, before anything is written.

        # NOTE: an estimate from above: twice the data, every storage chunk the slab opens
        # (HDF5 allocates a chunk whole), the state slot and 256 kB for metadata.
        """
        need = 256 * 1024
        for name, (start, block) in series.items():
            ds = self.f[name]
            b = np.asarray(block)
            need += 2 * b.size * ds.dtype.itemsize
            if ds.chunks is not None:
                ax = 1 if ds.ndim > 1 else 0
                along = ds.chunks[ax]
                stop = start + b.shape[ax]
                opened = -(-stop // along) - -(-start // along)  # chunks starting in the slab
                rows = -(-ds.shape[0] // ds.chunks[0]) if ds.ndim > 1 else 1
                need += opened * rows * int(np.prod(ds.chunks)) * ds.dtype.itemsize
        for v in state.values():
            need += np.asarray(v).nbytes if not isinstance(v, str) else len(v)
        if os.environ.get("KIRCHTAYLOR_SPACE_CHECK") == "0":  # fault-injection trials
            return
        try:
            st = os.statvfs(self.path.parent)
        except OSError:  # pragma: no cover - no statvfs: the flush check still holds
            return
        free = st.f_bavail * st.f_frsize
        if free < need:
            raise RunWriteError(
                f"no space left on the device for {self.path}: the chunk ending at period"
                f" {k1} needs about {need / 2**20:.2f} MB, {free / 2**20:.2f} MB are free;"
                f" the file keeps the {self._done} periods committed before (free space,"
                " then resume it)")

    def write_progress(self, extra: dict[str, Any]) -> None:
        """Write the progress record that other processes read while this one writes."""
        info = info_from(self.f, self.path, self._done)
        info.update(extra)
        info["writer"] = {"pid": os.getpid(), "host": socket.gethostname()}
        info["source"] = "progress record"
        info["updated"] = time.time()
        text = canonical(info)
        try:
            write_text(progress_path(self.path),
                       json.dumps({"crc": zlib.crc32(text.encode()), "info": text}),
                       durable=False)  # advisory: renamed whole, not synced
        except OSError as exc:
            raise RunWriteError(f"writing the progress record of {self.path} failed:"
                                f" {_reason(exc)}; the file keeps the {self._done} periods"
                                " committed") from exc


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
# NOTE: stored as bytes in a uint8 dataset, and every root attribute text as a fixed-length
# string, so that nothing lives in HDF5's global heap: a commit that adds to the heap
# rewrites a collection that holds older strings too, a SIGKILL in that write left files
# whose attributes could not be read back ("bad heap pointer", seen in
# validation/fli_maps.py's kill trials), and a flipped bit in the heap made reads hang.
TEXT = object()


def vlen_str() -> Any:
    """The dtype of a text-per-slot state entry (`TEXT`)."""
    return TEXT


def _fixed(text: str) -> Any:
    """A text as a fixed-length string attribute (no heap object, see `TEXT`)."""
    return np.bytes_(text.encode() or b"\0")


def _text(v: Any) -> str:
    """An attribute's text, whether stored fixed-length (bytes) or variable-length (str)."""
    if isinstance(v, (bytes, np.bytes_)):
        return bytes(v).rstrip(b"\0").decode()
    return str(v)


def _attr_bytes(v: Any) -> bytes:
    """An attribute's value as bytes for `meta_crc`: the same for the value written and
    the value h5py reads back."""
    if isinstance(v, (bytes, np.bytes_)):
        return b"t" + bytes(v).rstrip(b"\0")
    if isinstance(v, str):
        return b"t" + v.encode()
    a = np.asarray(v)
    return b"n" + a.dtype.str.encode() + repr(a.shape).encode() + _canonical_bytes(a)


def meta_crc(attrs: Mapping[str, Any]) -> int:
    """CRC-32 of the root attributes outside `_UNSUMMED`, by name."""
    c = 0
    for k in sorted(attrs):
        if k not in _UNSUMMED:
            c = zlib.crc32(k.encode() + b"=" + _attr_bytes(attrs[k]) + b";", c)
    return c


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
    if "format" not in f.attrs:
        if "format_version" in f.attrs or "run_id" in f.attrs:  # its name was damaged
            raise CorruptRunFile(f"{path} is corrupt: its format attribute is missing")
        raise ValueError(f"{path} is not a kirchtaylor run file")
    if _text(f.attrs["format"]) != FORMAT:
        raise CorruptRunFile(f"{path} is corrupt or not a kirchtaylor run file: its format"
                             f" attribute reads {_text(f.attrs['format'])[:40]!r}")
    version = f.attrs.get("format_version")
    if not isinstance(version, (int, np.integer)) or not 1 <= version <= FORMAT_VERSION:
        shown = int(version) if isinstance(version, (int, np.integer)) else repr(version)
        # (a flipped bit makes a version number too: the message says both)
        raise CorruptRunFile(f"{path} has run-file format version {shown}: it is corrupt,"
                             " or was written by a newer kirchtaylor (this one reads"
                             f" versions 2 to {FORMAT_VERSION}; upgrade if so)")
    if version == 2 and ("meta_crc" in f.attrs or "completed_check" in f.attrs):
        raise CorruptRunFile(f"{path} is corrupt: its format version reads 2, but it has the"
                             f" checksums of version {FORMAT_VERSION}")
    if version < 2:
        raise CorruptRunFile(f"{path} cannot be verified (run-file format version 1, written"
                             " without checksums): treat it as corrupt and run it again")
    stored = _text(f.attrs.get("kind", ""))
    if kind is not None and stored != kind:
        if stored not in ("strobe", "indicators"):
            raise CorruptRunFile(f"{path} is corrupt: its kind reads {stored[:40]!r}")
        raise ValueError(f"{path} holds a {stored} run, not a {kind} run")


def crc(arr: Any) -> int:
    """CRC-32 of an array's bytes (of a string's UTF-8)."""
    if isinstance(arr, str):
        return zlib.crc32(arr.encode())
    if isinstance(arr, bytes):
        return zlib.crc32(arr)
    a = np.asarray(arr)
    if a.dtype == object:  # variable-length strings
        return zlib.crc32(b"\0".join(x if isinstance(x, bytes) else str(x).encode()
                                       for x in a.ravel()))
    return zlib.crc32(_canonical_bytes(a))


def _canonical_bytes(a: np.ndarray) -> bytes:
    """An array's bytes without the padding of extended floats.

    # NOTE: an x86 long double holds 10 significant bytes in 16; the other 6 are whatever
    # was in memory, and HDF5 does not keep them, so a CRC of the array in memory would
    # not match the file's.
    """
    a = np.ascontiguousarray(a)
    if a.dtype.kind == "f" and a.dtype.itemsize > 8:
        fi = np.finfo(a.dtype)
        used = min(a.dtype.itemsize, -(-(2 + fi.nexp + fi.nmant) // 8))
        if used < a.dtype.itemsize:
            return a.view(np.uint8).reshape(-1, a.dtype.itemsize)[:, :used].tobytes()
    return a.tobytes()


def _series_names(f: Any) -> list[str]:
    """The datasets that grow with commits (those with an unlimited axis)."""
    return sorted(k for k, v in f.items() if hasattr(v, "maxshape") and None in v.maxshape
                  and k != "checksums")


def _series_crc(f: Any, start: int, stop: int, version: int) -> int:
    c = 0
    for name in _series_names(f):
        ds = f[name]
        block = ds[:, start:stop] if ds.ndim > 1 else ds[start:stop]
        raw = _canonical_bytes(block) if version >= 3 else np.ascontiguousarray(block).tobytes()
        c = zlib.crc32(raw, c)
    return c


def _state_crc(f: Any, slot: int, version: int) -> int:
    c = 0
    for name in sorted(f["state"]):
        ds = f["state"][name]
        row = ds[slot]
        if version >= 3:
            v = zlib.crc32(bytes(row).rstrip(b"\0")) if ds.dtype == np.uint8 and ds.ndim == 2 \
                else zlib.crc32(_canonical_bytes(row))
        else:
            v = crc(row)
        c = zlib.crc32(v.to_bytes(4, "little"), c)
    return c


def committed_stop(f: Any) -> int:
    """The end (along the growing axis) of the series' committed part: the last committed
    checksum row's ``stop``."""
    done = int(f.attrs["completed"])
    rows = f["checksums"][()]
    rows = rows[rows[:, 0] <= done]
    return int(rows[-1, 2]) if rows.shape[0] else 0


def _completed(f: Any, path: Any, version: int) -> int:
    done = f.attrs["completed"]
    if version >= 3:
        check = f.attrs.get("completed_check")
        if check is None or int(check) != ~int(done):
            raise CorruptRunFile(f"{path} is corrupt: its completed count ({int(done)})"
                                 " disagrees with its check")
    if int(done) < 0:
        raise CorruptRunFile(f"{path} is corrupt: its completed count is {int(done)}")
    return int(done)


def verify_meta(f: Any, path: Any) -> int:
    """Check the metadata's checksum and ``completed`` (returned); `CorruptRunFile` if
    either fails."""
    version = int(f.attrs["format_version"])
    if version >= 3:
        have = {k: v for k, v in f.attrs.items() if k not in _UNSUMMED}
        c = meta_crc(have)
        if c not in (int(f.attrs.get("meta_crc", -1)), int(f.attrs.get("meta_crc_next", -1))):
            raise CorruptRunFile(f"{path} is corrupt: its metadata (settings, provenance)"
                                 " do not match their checksum")
        _check_layout(f, path)
    return _completed(f, path, version)


def _check_layout(f: Any, path: Any) -> None:
    """Compare every dataset's shape, chunks and type with the layout recorded at creation
    (growing axes bounded by the run's length) before any data are read.

    # NOTE: one flipped bit in a dataset's dimensions made the messages state 134217730
    # bytes wide, and verifying it read 128 MB of fill values (7 s); a higher bit would ask
    # for terabytes. Checked here, such a file is refused in microseconds.
    """
    import h5py

    layout = json.loads(_text(f.attrs["layout"]))
    settings = json.loads(_text(f.attrs["settings"]))
    n_periods = int(settings["n_periods"])
    found: dict[str, Any] = {}
    f.visititems(lambda name, obj: found.__setitem__(name, obj)
                 if isinstance(obj, h5py.Dataset) else None)
    if "checksums" not in found:
        raise CorruptRunFile(f"{path} is corrupt: its checksum table is missing")
    if set(found) != set(layout):
        raise CorruptRunFile(f"{path} is corrupt: its datasets ({', '.join(sorted(found))})"
                             " are not the ones it was created with")
    n = max(1, int(layout["initial"]["shape"][0]))
    for name, want in layout.items():
        ds = found[name]
        shape = list(ds.shape)
        bad = (len(shape) != len(want["shape"]) or ds.dtype.str != want["dtype"]
               or list(ds.chunks or []) != want["chunks"])
        for have, w in zip(shape, want["shape"], strict=False):
            if w >= 0 and have != w:
                bad = True
            elif w < 0:  # a growing axis
                limit = 4096 + 1024 * n if name.startswith("state/") else n_periods + 2
                bad = bad or have > limit
        if bad:
            raise CorruptRunFile(f"{path} is corrupt: its {name} dataset has shape"
                                 f" {tuple(shape)}, chunks {ds.chunks}, type {ds.dtype.str}"
                                 f" (created as {tuple(want['shape'])}, {want['chunks']},"
                                 f" {want['dtype']})")


def verify(f: Any, path: Any) -> None:
    """Recompute the checksums of everything a reader or a resume trusts (the metadata, the
    static arrays, every committed chunk, the state slot of the last one, a row beyond
    ``completed``) and raise `CorruptRunFile` when one does not match or is missing."""
    version = int(f.attrs["format_version"])
    done = verify_meta(f, path)  # (the layout too: nothing large is read before it)
    if "checksums" not in f or "static_crc" not in f.attrs:
        raise CorruptRunFile(f"{path} is corrupt: its checksum table is missing")
    static = json.loads(_text(f.attrs["static_crc"]))
    for name in ("initial", "v0", "grid_theta", "grid_p_theta"):
        if name in f and name not in static:
            raise CorruptRunFile(f"{path} is corrupt: its {name} dataset has no checksum")
    for name, want in static.items():
        if name not in f or (crc(f[name][()]) if version >= 3 else
                             zlib.crc32(np.ascontiguousarray(f[name][()]).tobytes())) != want:
            raise CorruptRunFile(f"{path} is corrupt: its {name} dataset does not match its"
                                 " checksum (the file was modified after it was written)")
    table = f["checksums"]
    if table.ndim != 2 or table.shape[1] != 6:
        raise CorruptRunFile(f"{path} is corrupt: its checksum table has shape {table.shape}")
    rows = table[()]
    committed, beyond = rows[rows[:, 0] <= done], rows[rows[:, 0] > done]
    if done and (committed.shape[0] == 0 or committed[-1, 0] != done):
        raise CorruptRunFile(f"{path} is corrupt: no checksum for the commit at period {done}")
    if version >= 3:
        # an interrupted commit leaves at most one row after the last committed one, whose
        # data were flushed before it was written: more, or one that fails, is damage
        if beyond.shape[0] > 1 or (beyond.shape[0] and rows[-1, 0] <= done):
            raise CorruptRunFile(f"{path} is corrupt: {beyond.shape[0]} checksum rows"
                                 f" beyond its completed count ({done})")
        if np.any(np.diff(rows[:, 0]) <= 0):
            raise CorruptRunFile(f"{path} is corrupt: its checksum rows are out of order")
    if version >= 3 and rows.shape[0]:
        # every series is exactly as long as the last row says (a flipped dimension that
        # added a fill value to ``periods`` was loaded as an extra record at s = 0)
        last_stop = int(rows[-1, 2])
        for name in _series_names(f):
            ds = f[name]
            # (longer: a commit killed after its data, before its row; readers stop at
            # the committed row's end, see `committed_stop`)
            if ds.shape[1 if ds.ndim > 1 else 0] < last_stop:
                raise CorruptRunFile(f"{path} is corrupt: its {name} dataset holds"
                                     f" {ds.shape[1 if ds.ndim > 1 else 0]} records, its"
                                     f" checksum rows {last_stop}")
    checked = np.concatenate([committed, beyond]) if version >= 3 else committed
    for k1, start, stop, _slot, series_crc, _state in checked.tolist():
        if not 0 <= start <= stop:
            raise CorruptRunFile(f"{path} is corrupt: a checksum row has range"
                                 f" [{start}, {stop})")
        if _series_crc(f, start, stop, version) != series_crc:
            raise CorruptRunFile(f"{path} is corrupt: the data of the chunk ending at period"
                                 f" {k1} do not match their checksum")
    for row in ([committed[-1]] if committed.shape[0] else []) + list(
            beyond if version >= 3 else []):
        if int(row[3]) not in (0, 1) or _state_crc(f, int(row[3]), version) != int(row[5]):
            raise CorruptRunFile(f"{path} is corrupt: the state saved at period {int(row[0])}"
                                 " does not match its checksum")


@contextmanager
def _corrupt_on_error(path: Any, what: str = "cannot read it") -> Iterator[None]:
    """Turn whatever HDF5, h5py or JSON raise on a damaged file into `CorruptRunFile`
    (kept: our own refusals, a missing file, a file locked by its writer)."""
    try:
        yield
    except (CorruptRunFile, FileNotFoundError, PermissionError, IsADirectoryError):
        raise
    except ValueError as exc:
        if str(path) in str(exc):  # our own refusals name the file
            raise
        raise CorruptRunFile(f"{path} is corrupt ({what}: {_reason(exc)})") from exc
    except OSError as exc:
        if "unable to lock file" in str(exc).lower():
            raise OSError(f"{path} is open for writing in another process (HDF5 file"
                          " lock): wait for it to finish, or read its progress with"
                          " kirchtaylor.read_info") from exc
        raise CorruptRunFile(f"{path} is corrupt ({what}: {_reason(exc)})") from exc
    except Exception as exc:  # KeyError, RuntimeError, UnicodeDecodeError, ...
        raise CorruptRunFile(f"{path} is corrupt ({what}: {type(exc).__name__}:"
                             f" {_reason(exc)})") from exc


@contextmanager
def open_run(path: Any, kind: str | None, *, check: bool | str = True) -> Iterator[Any]:
    """An h5py file of a run, read-only, checked (``check``: True every checksum, "meta"
    the metadata's, False none); every failure of a damaged file as `CorruptRunFile`,
    naming the file."""
    import h5py

    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{p} does not exist")
    with _corrupt_on_error(p):
        f = h5py.File(p, "r")
    try:
        with _corrupt_on_error(p):
            check_kind(f, kind, p)
            if check == "meta":
                verify_meta(f, p)
            elif check:
                verify(f, p)
        # (errors in the caller's block are the caller's to classify; wrapped too)
        with _corrupt_on_error(p):
            yield f
    finally:
        try:
            f.close()
        except Exception:  # pragma: no cover - a read-only close has nothing to write
            pass


def info_from(f: Any, path: Any, completed: int | None = None) -> dict[str, Any]:
    """The `kirchtaylor.read_info` dictionary of an open run file."""
    version = int(f.attrs["format_version"])
    kind = _text(f.attrs["kind"])
    done = _completed(f, path, version) if completed is None else completed
    settings = json.loads(_text(f.attrs["settings"]))
    n_periods = int(settings["n_periods"])
    n = int(f["initial"].shape[0])
    status: dict[str, int] = {"ok": n}
    if done:
        chunk = int(settings["chunk"])
        st = f["state"]["status"][slot(done, chunk)]
        uniq, counts = np.unique(np.asarray(st).astype(str), return_counts=True)
        status = dict(zip(uniq.tolist(), counts.tolist(), strict=True))
    return {"kind": kind, "completed": done, "n_periods": n_periods,
            "done": done >= n_periods, "n_orbits": n, "status": status,
            "run_id": _text(f.attrs.get("run_id", "")), "format_version": version,
            "settings": settings, "identity": json.loads(_text(f.attrs["identity"])),
            "provenance": json.loads(_text(f.attrs["provenance"])),
            "sessions": json.loads(_text(f.attrs["sessions"])),
            "grid": "grid_theta" in f if kind == "indicators" else False,
            "writer": None, "source": "file"}


def progress_path(path: Any) -> Path:
    """The progress record a writer keeps beside its run file."""
    p = Path(path)
    return p.with_name(p.name + ".progress.json")


def read_progress(path: Any) -> dict[str, Any] | None:
    """The writer's progress record of ``path`` (None when there is none or it does not
    match its CRC)."""
    try:
        raw = json.loads(progress_path(path).read_text())
        text = raw["info"]
        if zlib.crc32(text.encode()) != raw["crc"]:
            return None
        return dict(json.loads(text))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _reason(exc: BaseException) -> str:
    """The first line of an error, with the errno's words for a full disk."""
    if getattr(exc, "errno", None) == errno.ENOSPC or "No space left" in str(exc) \
            or "errno = 28" in str(exc):
        return "no space left on the device"
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return text if len(text) <= 200 else text[:190] + "..."


#: Seconds a writer waits for a reader's HDF5 lock on its file to go (see
#: `_open_for_writing`).
LOCK_WAIT = 10.0


def _open_for_writing(path: Path) -> Any:
    """``h5py.File(path, "r+")`` without a raw-data chunk cache, waiting up to `LOCK_WAIT`
    seconds while another process holds HDF5's lock on it to read it.

    # NOTE: a reader (``kt.read_info`` from a second process) that opened the file in the
    # moment between a new run's rename of its file and its own opening held HDF5's lock,
    # and the run ended at once "open for writing in another process" (1 of 22 `chaos`
    # trials of validation/fault_injection.py's full-disk part). A read takes well under a
    # second (149 ms measured from the file after a kill).
    """
    import h5py

    deadline = time.monotonic() + LOCK_WAIT
    while True:
        try:
            return h5py.File(path, "r+", rdcc_nbytes=0)
        except OSError as exc:
            if "unable to lock file" not in str(exc).lower() or time.monotonic() > deadline:
                raise
            time.sleep(0.05)


def _inode(path: Any) -> tuple[int, int] | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_dev, st.st_ino


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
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


def lock_holder(path: Any) -> dict[str, Any] | None:
    """``{"pid", "host", "alive"}`` of the process whose lock is on ``path`` (None: no
    lock). ``alive`` is None for a process on another host."""
    lock = Path(path).with_name(Path(path).name + ".lock")
    try:
        other = json.loads(lock.read_text())
        pid, host = int(other["pid"]), str(other["host"])
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, TypeError):
        return {"pid": None, "host": None, "alive": None}
    alive = _pid_alive(pid) if host == socket.gethostname() else None
    return {"pid": pid, "host": host, "alive": alive}


def acquire_lock(path: Path) -> Path:
    """Take ``<path>.lock`` for a run that writes ``path`` and return its name: a second
    writer (a resume or an ``--overwrite`` of the same file) is refused with
    FileExistsError, which names the holder's pid and host, instead of replacing a file in
    use. A lock left by a killed process on this host is taken over."""
    path = Path(path)
    lock = path.with_name(path.name + ".lock")
    path.parent.mkdir(parents=True, exist_ok=True)
    host = socket.gethostname()
    # NOTE: the lock is written under another name and hard-linked into place, so it never
    # exists without its holder: created empty and then written, a second writer read it
    # in between and said "process None on None".
    mine = lock.with_name(f"{lock.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}")
    mine.write_text(json.dumps({"pid": os.getpid(), "host": host}))
    try:
        for _ in range(3):
            try:
                os.link(mine, lock)
                return lock
            except FileExistsError:
                other = lock_holder(path)
                if other is None:
                    continue  # released meanwhile
                if other["alive"] is False:
                    lock.unlink(missing_ok=True)  # stale: its writer was killed
                    continue
                who = (f"process {other['pid']} on {other['host']}" if other["pid"]
                       is not None else "another process (its lock file is unreadable)")
                raise FileExistsError(f"{path} is being written by {who} (lock file {lock});"
                                      " wait for it, or remove the lock if that process is"
                                      " gone") from None
        raise FileExistsError(f"cannot take the lock {lock}")  # pragma: no cover - a race
    finally:
        mine.unlink(missing_ok=True)
