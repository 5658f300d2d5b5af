"""Atomic file output: write to a temporary file beside the target, fsync, then rename.

A failure at any point leaves either the old file or no file, never a half-written one.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write_bytes", "atomic_write_text", "give_target_mode"]


def give_target_mode(tmp_path: str | os.PathLike[str], target: str | os.PathLike[str]) -> None:
    """Give a temporary file (``mkstemp`` makes it 0600) the mode the target will need: the
    existing file's when replacing one, else what the umask allows (0666 & ~umask), as a file
    created in place would have."""
    target = Path(target)
    if target.exists():
        os.chmod(tmp_path, target.stat().st_mode & 0o7777)
    else:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_path, 0o666 & ~umask)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path. Parent directory must exist."""
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        give_target_mode(tmp_name, target)
        os.replace(tmp_name, target)
    except BaseException:
        try:
            os.unlink(tmp_name)
        except FileNotFoundError:
            pass
        raise
    return target


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))
