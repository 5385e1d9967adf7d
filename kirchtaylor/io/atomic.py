"""Files written whole or not at all: each goes to a temporary name beside its target, is
flushed to the disk, and is renamed over it (``os.replace`` is atomic on POSIX), so a
process killed mid-write, or a write that fails (a full disk), leaves the previous file or
the new one, never a truncated mix.

This is the one helper every export and output file goes through (`replacing`,
`write_text`, `write_bytes`, `write_with`, `write_h5`); a failed write raises `OSError`
with one line naming the file, and removes the temporary file.
"""

from __future__ import annotations

import errno
import os
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

__all__ = ["fsync_path", "replacing", "write_bytes", "write_h5", "write_text", "write_with"]


def fsync_path(path: str | os.PathLike[str]) -> None:
    """Flush a written file's data to the disk (a write error that the kernel deferred, on
    NFS or a full disk, surfaces here as OSError)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def replacing(path: str | os.PathLike[str], *, durable: bool = True) -> Iterator[Path]:
    """Yield a temporary path to write; on success it is flushed (``durable``: to the disk,
    with fsync) and replaces ``path``, on any failure (or a KeyboardInterrupt) it is
    removed and ``path`` is untouched.

    Raises
    ------
    OSError
        When writing, flushing or renaming fails (the message names ``path``).
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    # the suffix is kept so that writers which pick the format by extension still do
    tmp = p.with_name(f".{p.stem}.{os.getpid()}.{uuid.uuid4().hex[:8]}.partial{p.suffix}")
    try:
        try:
            yield tmp
            if durable:
                fsync_path(tmp)
            os.replace(tmp, p)
        except OSError as exc:
            # one line that names the file the user asked for, not the temporary one
            reason = exc.strerror or str(exc) or type(exc).__name__
            if exc.errno == errno.ENOSPC or "No space left" in str(exc):
                reason = "no space left on the device"
            err = OSError(f"cannot write {p}: {reason} (the previous file, if any, is"
                          " unchanged)")
            err.errno = exc.errno
            raise err from exc
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | os.PathLike[str], text: str, *, durable: bool = True) -> Path:
    """``Path(path).write_text(text)``, atomically."""
    with replacing(path, durable=durable) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """``Path(path).write_bytes(data)``, atomically."""
    with replacing(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_with(path: str | os.PathLike[str], writer: Callable[[Path], Any]) -> Path:
    """``writer(tmp)`` writes the file at a temporary path, which then replaces ``path``.

    ``writer`` must write to exactly the path it is given (``numpy.savez`` appends
    ``.npz`` to a name without it: the temporary name keeps the target's suffix)."""
    with replacing(path) as tmp:
        writer(tmp)
    return Path(path)


def write_h5(path: str | os.PathLike[str], build: Callable[[Any], None]) -> Path:
    """An HDF5 file built by ``build(h5py_file)`` in memory, then written atomically.

    # NOTE: h5py reports a failed write (a full disk) only when its objects are freed
    # ("Exception ignored in ... dealloc"), and a process whose HDF5 file failed that way
    # crashed at exit (SIGSEGV, "Can't decrement id ref count"). Built in memory with the
    # core driver, the file's bytes are written by plain Python I/O, whose errors are
    # ordinary OSErrors. The exports this serves are small (an orbit, a strobe map).
    """
    import h5py

    name = f"kirchtaylor-{uuid.uuid4().hex}.h5"
    with h5py.File(name, "w", driver="core", backing_store=False) as f:
        build(f)
        f.flush()
        image = f.id.get_file_image()
    return write_bytes(path, image)
