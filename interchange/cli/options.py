"""Parsing helpers shared by the command handlers."""

from __future__ import annotations

import math

import numpy as np

from interchange.errors import UsageError

__all__ = ["parse_xyz"]


def parse_xyz(text: str, what: str) -> np.ndarray:
    """Three finite numbers 'X,Y,Z', or :class:`UsageError` naming the option."""
    try:
        values = [float(t) for t in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise UsageError(f"{what} must be three numbers X,Y,Z (got {text!r})")
    return np.array(values)
