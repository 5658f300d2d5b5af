"""Loads the lint thresholds (``thresholds.toml``, shipped with the package)."""

from __future__ import annotations

import functools
import tomllib
from importlib import resources
from typing import Any

__all__ = ["thresholds"]


@functools.cache
def thresholds() -> dict[str, Any]:
    """The thresholds table; every section has a ``reason``."""
    text = resources.files("interchange.wire.lint").joinpath("thresholds.toml").read_text("utf-8")
    table = tomllib.loads(text)
    missing = [name for name, section in table.items() if "reason" not in section]
    if missing:
        raise RuntimeError(f"thresholds.toml sections without a reason: {missing}")
    return table
