"""The run file: an HDF5 file that a streamed run commits to chunk by chunk.

After each chunk the new data are written, the file is flushed, and only then the root
attribute ``completed`` (periods done) is advanced and flushed again: a reader trusts nothing
beyond ``completed``, so a run killed at any moment (SIGKILL included) keeps every completed
chunk. The per-orbit state a later chunk needs lives in two slots; chunk ``j`` writes slot
``j % 2``, so the slot of the last committed chunk is never overwritten by an unfinished one.
A file is created under a temporary name and renamed.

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
`kirchtaylor._runs`.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..engine.fp import FloatType
from ..results import versions

__all__ = ["FORMAT", "FORMAT_VERSION", "RunFile", "canonical", "check_kind", "fp_dtype",
           "pack_messages", "slot", "unpack_messages", "vlen_str"]

FORMAT = "kirchtaylor-run"
FORMAT_VERSION = 1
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
        import h5py

        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".creating")
        # NOTE: the file is built under a temporary name and renamed, so a kill during
        # creation never leaves a half-made file under the real name.
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["kind"] = kind
            f.attrs["identity"] = canonical(identity)
            f.attrs["settings"] = canonical(run_settings)
            f.attrs["provenance"] = canonical(prov)
            for k, v in flat_attrs("", {**prov, **run_settings}).items():
                if k not in f.attrs:
                    f.attrs[k] = v
            f.attrs["completed"] = 0
            f.attrs["sessions"] = "[]"
            for name, arr in static.items():
                f.create_dataset(name, data=arr, compression="gzip")
            for name, (shape, dtype) in series.items():
                # growing along axis 1 (axis 0 for 1-D series)
                ax = 1 if len(shape) > 1 else 0
                maxshape = tuple(None if i == ax else s for i, s in enumerate(shape))
                chunks = storage_chunks(shape, ax, np.dtype(dtype).itemsize)
                # NOTE: gzip level 1 with shuffle: measured on 40000 orbits x 100 periods
                # per commit (64 MB), 1.8 s a commit against 0.46 s uncompressed, which is
                # under 1% of integrating those periods; higher levels cost more and gain
                # little on doubles
                f.create_dataset(name, shape=shape, maxshape=maxshape, dtype=dtype,
                                 chunks=chunks, compression="gzip", compression_opts=1,
                                 shuffle=True)
            for name in (*static, *series):
                f[name].attrs["axes"], f[name].attrs["units"] = DATASET_META.get(name, ("", ""))
            g = f.create_group("state")
            g.attrs["axes"] = ("(slot, ...): the state to resume from, double-buffered: slot"
                               " (completed // chunk) % 2 belongs to the last commit")
            for name, (shape, dtype) in state.items():
                g.create_dataset(name, shape=(2, *shape), dtype=dtype)
        os.replace(tmp, path)
        return cls.open(path, kind)

    @classmethod
    def open(cls, path: Path, kind: str) -> RunFile:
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
        self.f.attrs["settings"] = canonical(settings)
        for k, v in flat_attrs("", settings).items():  # the readable copies too
            self.f.attrs[k] = v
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


def vlen_str() -> Any:
    import h5py

    return h5py.string_dtype()


def check_kind(f: Any, kind: str, path: Any) -> None:
    if f.attrs.get("format") != FORMAT:
        raise ValueError(f"{path} is not a kirchtaylor run file")
    if f.attrs["kind"] != kind:
        raise ValueError(f"{path} holds a {f.attrs['kind']} run, not a {kind} run")
