"""MCAP: a one-run archive in the conformance layout (:mod:`interchange.conformance.archive`), so
``interchange archive info`` and ``archive export`` read it and Foxglove replays it.

Writing gives, for the run ``SCENARIO/BACKEND`` (``--run``, else the trajectory's
``extensions.interchange.scenario`` or ``trajectory``, and the first word of its
``source_backend``):

* ``/conformance/SCENARIO/BACKEND/trajectory`` — the trajectory, one JSON message, exactly;
* ``/conformance/SCENARIO/BACKEND/tf`` — ``foxglove.FrameTransforms`` of the head (the samples'
  pose) and, with generalised coordinates, of each shaft segment (forward kinematics) at every
  sample; MCAP times are unsigned, so log times count from the first sample (t − t₀);
* metadata ``interchange`` (the version; no git revision), ``convert`` (the run, the SHA-256
  of the trajectory's canonical bytes) and ``status``.

No wall clock enters the file: the same trajectory (and run name) gives the same bytes, so
MCAP → JSON → MCAP of an archive this module wrote is the identity. Reading takes the archive's
one trajectory (or the ``--run`` named); an archive with several refuses to guess and lists
them. What an archive holds beyond the trajectory (other runs, results, comparisons, poses,
attachments) is reported lost — except in an archive this module wrote, whose poses and
metadata are rebuilt from the trajectory.
"""

from __future__ import annotations

import hashlib
import re
import tempfile
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from interchange import wire
from interchange.atomic_io import atomic_write_bytes
from interchange.conformance.archive import (
    ArchiveWriter,
    export_trajectory,
    read_archive,
    summarise,
)
from interchange.convert.formats import Report
from interchange.errors import InterchangeError, UsageError
from interchange.multibody.kinematics import body_poses
from interchange.spatial import quat_to_matrix
from interchange.trajectories.coordinates import has_coordinates, read_coordinates
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory

__all__ = ["read", "write", "run_name", "CONVERT_METADATA", "UNRECORDED"]

CONVERT_METADATA = "convert"
#: The git revision an archive written here records: none, so that its bytes depend only on
#: the trajectory, the run name and the interchange version.
UNRECORDED = "not recorded (interchange convert)"
_TOPIC = re.compile(r"/conformance/([^/]+)/([^/]+)/trajectory")
_NAME = re.compile(r"[A-Za-z0-9_.-]+")
# metadata describing the archive itself, rebuilt by every writer
_OWN_METADATA = ("interchange", "status", CONVERT_METADATA)


def _clean(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "unknown"


def run_name(trajectory: DeliveryTrajectory, run: str | None = None) -> tuple[str, str]:
    """(scenario, backend) of the archive's run: ``run`` = 'SCENARIO/BACKEND' if given, else
    derived from the trajectory (module docstring)."""
    if run is not None:
        parts = run.split("/")
        if len(parts) != 2 or not all(_NAME.fullmatch(p) for p in parts):
            raise UsageError(f"--run {run!r}: must be SCENARIO/BACKEND (letters, digits, _ . -)")
        return parts[0], parts[1]
    ext = trajectory.extensions or {}
    inner = ext.get("interchange") if hasattr(ext, "get") else None
    scenario = inner.get("scenario") if hasattr(inner, "get") else None
    backend = (trajectory.engine_metadata.source_backend.split() or ["unknown"])[0]
    return _clean(scenario if isinstance(scenario, str) else "trajectory"), _clean(backend.lower())


def _recording(trajectory: DeliveryTrajectory, source: str) -> SimpleNamespace:
    """What the archive's pose topic draws: the head's and the segments' poses."""
    times = trajectory.times_s()
    head = np.array([s.cg_position_in_world_m for s in trajectory.samples])
    rotation = np.array([quat_to_matrix(s.orientation_wxyz) for s in trajectory.samples])
    n = len(times)
    positions, rotations = np.zeros((n, 0, 3)), np.zeros((n, 0, 3, 3))
    if has_coordinates(trajectory):
        coords = read_coordinates(trajectory, source)
        bodies = [coords.tree.body_index(f"segment_{j + 1}") for j in range(coords.segments)]
        positions, rotations = np.empty((n, len(bodies), 3)), np.empty((n, len(bodies), 3, 3))
        for k, q in enumerate(coords.positions_rad):
            poses = body_poses(coords.tree, q)
            positions[k] = [poses[b].translation for b in bodies]
            rotations[k] = [poses[b].rotation for b in bodies]
    return SimpleNamespace(time_s=times - times[0], position=head, rotation=rotation,
                           segment_positions=positions, segment_rotations=rotations)


def write(trajectory: DeliveryTrajectory, path: Path, run: str | None = None) -> Report:
    scenario, backend = run_name(trajectory, run)
    canonical = wire.dump_bytes(trajectory)
    recording = _recording(trajectory, str(path))
    with tempfile.TemporaryDirectory(prefix="interchange-mcap-") as tmp:
        # The archive's own pieces (module docstring); written aside, then moved into place.
        writer = ArchiveWriter(Path(tmp) / "run.mcap", revision=UNRECORDED)
        writer.add_trajectory(scenario, backend, wire.to_json(trajectory), recording)
        writer.add_metadata(CONVERT_METADATA, {
            "run": f"{scenario}/{backend}",
            "trajectory_sha256": hashlib.sha256(canonical).hexdigest(),
            "tf": "head from the samples, segments by forward kinematics; log time t - t0"})
        atomic_write_bytes(path, writer.close(complete=True).read_bytes())
    return Report()


def _contents(reader) -> dict[str, Any]:
    """Topics (schema, message count), metadata and attachments, from the summary section when
    the file has one (else by reading every message)."""
    summary = reader.get_summary()
    if summary is None or summary.statistics is None:
        info = summarise(reader)
        return {"topics": info["topics"], "metadata": info["metadata"],
                "attachments": info["attachments"]}
    counts = summary.statistics.channel_message_counts
    topics = {}
    for cid, channel in summary.channels.items():
        schema = summary.schemas.get(channel.schema_id)
        topics[channel.topic] = {"schema": schema.name if schema else None,
                                 "messages": int(counts.get(cid, 0))}
    return {"topics": dict(sorted(topics.items())),
            "metadata": {m.name: dict(m.metadata) for m in reader.iter_metadata()},
            "attachments": [a.name for a in reader.iter_attachments()]}


def read(path: Path, run: str | None = None) -> tuple[DeliveryTrajectory, Report]:
    contents = read_archive(path, _contents)
    runs = [f"{m[1]}/{m[2]}" for t in contents["topics"] if (m := _TOPIC.fullmatch(t))]
    if not runs:
        raise InterchangeError(f"{path}: no trajectory in this archive (no topic "
                               "/conformance/SCENARIO/BACKEND/trajectory)")
    if run is None:
        if len(runs) > 1:
            raise UsageError(f"{path}: {len(runs)} trajectories in this archive; name one with "
                             f"--run SCENARIO/BACKEND: {', '.join(runs)}")
        run = runs[0]
    elif run not in runs:
        raise InterchangeError(f"{path}: no run {run!r} in this archive; archived: "
                               + ", ".join(runs))
    scenario, backend = run.split("/")
    data = export_trajectory(path, scenario, backend)
    trajectory = wire.loads(data.decode("utf-8"), f"{path}:/conformance/{run}/trajectory")
    if not isinstance(trajectory, DeliveryTrajectory):
        raise InterchangeError(f"{path}: the run {run} holds no delivery trajectory")
    mark = contents["metadata"].get(CONVERT_METADATA, {})
    base = f"/conformance/{run}/"
    own = (mark.get("run") == run
           and mark.get("trajectory_sha256") == hashlib.sha256(data).hexdigest()
           and set(contents["topics"]) == {base + "trajectory", base + "tf"}
           and not contents["attachments"])
    if own:
        return trajectory, Report()
    lost = [f"topic {topic} ({row['messages']} {row['schema']} message(s))"
            for topic, row in contents["topics"].items() if topic != base + "trajectory"]
    lost += [f"attachment {name}" for name in contents["attachments"]]
    lost += [f"metadata {name}" for name in contents["metadata"] if name not in _OWN_METADATA]
    return trajectory, Report(lost=lost)
