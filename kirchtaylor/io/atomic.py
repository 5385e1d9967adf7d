"""Files written whole or not at all: each goes to a temporary name beside its target and
is renamed over it (``os.replace`` is atomic on POSIX), so a process killed mid-write leaves
the previous file or the new one, never a truncated mix."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

__all__ = ["replacing", "write_text", "write_with"]


@contextmanager
def replacing(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path``, on any failure
    (or a KeyboardInterrupt) it is removed and ``path`` is untouched."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    # the suffix is kept so that writers which pick the format by extension still do
    tmp = p.with_name(f".{p.stem}.{os.getpid()}.partial{p.suffix}")
    try:
        yield tmp
        os.replace(tmp, p)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """``Path(path).write_text(text)``, atomically."""
    with replacing(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_with(path: str | os.PathLike[str], writer: Callable[[Path], Any]) -> Path:
    """``writer(tmp)`` writes the file at a temporary path, which then replaces ``path``."""
    with replacing(path) as tmp:
        writer(tmp)
    return Path(path)
