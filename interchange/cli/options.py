"""Parsing helpers shared by the command handlers."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from interchange.atomic_io import atomic_write_bytes
from interchange.errors import UsageError

__all__ = ["parse_xyz", "write_output", "check_output_path"]


def check_output_path(output: str | Path, option: str = "output") -> Path:
    """The path a command will write, refused up front (usage error) when its directory does not
    exist or it names a directory."""
    target = Path(output)
    if target.is_dir():
        raise UsageError(f"{target}: {option} names a directory, not a file")
    if not target.resolve().parent.is_dir():
        raise UsageError(f"{target}: output directory {target.parent} does not exist")
    return target


def write_output(data: bytes, output: str | None) -> None:
    """Write ``data`` atomically to ``output``, or to standard output when it is None."""
    if output:
        atomic_write_bytes(check_output_path(output), data)
    else:
        sys.stdout.buffer.write(data)
        sys.stdout.flush()


def parse_xyz(text: str, what: str) -> np.ndarray:
    """Three finite numbers 'X,Y,Z', or :class:`UsageError` naming the option."""
    try:
        values = [float(t) for t in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise UsageError(f"{what} must be three numbers X,Y,Z (got {text!r})")
    return np.array(values)


def add_cache_options(parser) -> None:
    """``--cache DIR`` and ``--no-cache``: where the command's swings are cached."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--cache", metavar="DIR",
                       help="cache swings here (default: $INTERCHANGE_CACHE/swings, else "
                            "~/.cache/interchange/swings); keyed by the SHA-256 of every input, "
                            "the code and the engine's version, so never stale")
    group.add_argument("--no-cache", action="store_true",
                       help="compute every swing (the result is the same, to the byte)")


def swing_cache(args):
    """The command's :class:`~interchange.swing.cache.SwingCache`, or None with --no-cache."""
    from interchange.swing.cache import SwingCache

    if getattr(args, "no_cache", False):
        return None
    return SwingCache(getattr(args, "cache", None))
