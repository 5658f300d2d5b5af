"""The sweep's resume cache: one JSON file per finished row, named by the SHA-256 of the row's
inputs (:func:`interchange.sweep.evaluate.task_key`), written atomically, so a sweep that is
stopped or loses a worker picks up where it was: rerun it and only the rows not in the cache
are computed. A file that does not parse or whose key does not match is ignored (and
recomputed), never trusted."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from interchange.atomic_io import atomic_write_bytes
from interchange.wire import canonical_json

__all__ = ["ResultCache"]


class ResultCache:
    """Rows by input SHA-256 under ``folder`` (None: no cache)."""

    def __init__(self, folder: str | Path | None) -> None:
        self.folder = Path(folder) if folder is not None else None
        self.hits = 0

    def _path(self, key: str) -> Path:
        assert self.folder is not None
        return self.folder / key[:2] / f"{key}.json"

    def get(self, key: str) -> dict[str, Any] | None:
        if self.folder is None:
            return None
        try:
            row = json.loads(self._path(key).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(row, dict) or row.get("input_sha256") != key:
            return None
        self.hits += 1
        return row

    def put(self, key: str, row: dict[str, Any]) -> None:
        if self.folder is not None:
            path = self._path(key)
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_bytes(path, canonical_json.dumps(row).encode("utf-8"))
