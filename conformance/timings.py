"""The wall times of a conformance run, in their own file (``interchange conform --timings``).

The archive holds no wall clock, so that the same run gives the same bytes; how long each run
took is a fact of the machine and the moment, so it is kept beside the archive, in a small
``interchange/conform-timings/v1`` JSON document naming the archive's SHA-256 (so that the
history never pairs timings with the wrong run). Per run (scenario × backend):

* ``wall_time_s``: the whole run (building the plant, settling, stepping, post-processing);
* ``engine_time_s``: the time inside the engine's stepping and settling calls;
* ``simulated_s``: the simulated span of a run with a trajectory (ring-downs, the driven rig,
  the swing to impact); null for static and modal runs, which have no time axis.

``wall_time_s / simulated_s`` is the wall time per simulated second, the speed trend the
dashboard draws; ``engine_time_s`` isolates the engine's own calls.
"""

from __future__ import annotations

import hashlib
import os
import platform
from pathlib import Path
from typing import Any

from interchange.errors import DocumentError, InterchangeError
from interchange.wire import canonical_json
from interchange.wire.jsonio import read_json_file
from interchange.wire.validation import schema_violations

__all__ = ["TIMINGS_VERSION", "timings_json", "timings_bytes", "read_timings", "file_sha256",
           "simulated_span_s"]

TIMINGS_VERSION = "interchange/conform-timings/v1"


def file_sha256(path: str | Path) -> str:
    digest = hashlib.sha256()
    with Path(path).open("rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def simulated_span_s(out) -> float | None:
    """The simulated seconds of a run's output (None: a run without a time axis)."""
    if out.recording is not None and len(out.recording.time_s):
        return float(out.recording.time_s[-1])
    if out.trajectory is not None:
        samples = out.trajectory.get("trajectory_samples") or []
        if len(samples) > 1:
            return float(samples[-1]["time_seconds"] - samples[0]["time_seconds"])
    return None


def timings_json(outputs: list, archive_path: str | Path | None) -> dict[str, Any]:
    """The timings document of a run's outputs (and of its archive, when one was written)."""
    return {"timings_version": TIMINGS_VERSION,
            "archive_sha256": file_sha256(archive_path) if archive_path else None,
            "host": {"machine": platform.machine(), "system": platform.system(),
                     "python": platform.python_version(), "cpu_count": os.cpu_count() or 1},
            "runs": [{"scenario": out.scenario, "backend": out.backend,
                      "wall_time_s": out.wall_time_s, "engine_time_s": out.engine_time_s,
                      "simulated_s": simulated_span_s(out)} for out in outputs]}


def timings_bytes(outputs: list, archive_path: str | Path | None) -> bytes:
    return canonical_json.dumps(timings_json(outputs, archive_path)).encode("utf-8")


def read_timings(path: str | Path, archive_path: str | Path | None = None) -> dict[str, Any]:
    """A timings document, checked against its schema and, when ``archive_path`` is given,
    against the archive it was written with (its SHA-256)."""
    data = read_json_file(path)
    problems = schema_violations(data, TIMINGS_VERSION)
    if problems:
        raise DocumentError(str(path), problems)
    if archive_path is not None:
        digest = file_sha256(archive_path)
        if data["archive_sha256"] != digest:
            raise InterchangeError(f"{path}: /archive_sha256: these timings were written with "
                                   f"another archive ({data['archive_sha256']}), not "
                                   f"{archive_path} ({digest})")
    return data
