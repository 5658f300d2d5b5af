"""MCAP archives of conformance runs: write incrementally, finish even when interrupted; read back.

One file per run (JSON-encoded messages, ``jsonschema`` schemas from ``schemas/``):

* ``/conformance/<scenario>/<backend>/trajectory`` — the normalised trajectory, one
  ``swing-sim/delivery-trajectory/v1`` document per message;
* ``/conformance/<scenario>/<backend>/result`` — scalar results
(``interchange/conformance-result/v1``);
* ``/conformance/<scenario>/<backend>/tf`` — ``foxglove.FrameTransforms``, one message per
  sample: the head and each shaft segment at that time, for replay in Foxglove;
* ``/conformance/comparisons`` — every diff with its verdict
  (``interchange/conformance-comparison/v1``);
* metadata ``interchange`` (project version, git revision), ``inputs`` (SHA-256 of every input
  document, the budgets file and the scenario files), ``engine/<name>`` (version and settings),
  and ``status`` (complete or not, what finished, what was skipped and why, why it stopped);
* the input documents as attachments.

The file is written to a temporary name and renamed when finished, so a path never holds a
half-written archive; an interrupted run is finished with ``status.complete = "false"``. No wall
clock enters the file: the same run gives the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from interchange import wire
from interchange._version import __version__
from interchange.atomic_io import give_target_mode
from interchange.conformance.runner import RunOutput, Unavailable, Verdict
from interchange.conformance.scenario import Scenario
from interchange.conformance.trajectory import trajectory_json
from interchange.errors import InterchangeError
from interchange.spatial import matrices_to_quats
from interchange.wire import canonical_json
from interchange.wire.jsonio import parse_json
from interchange.wire.validation import schema_for

__all__ = ["ArchiveWriter", "archive_info", "export_trajectory", "git_revision", "read_archive",
           "summarise"]

_SCHEMAS = {"trajectory": "swing-sim/delivery-trajectory/v1",
            "result": "interchange/conformance-result/v1",
            "comparison": "interchange/conformance-comparison/v1",
            "tf": "foxglove.FrameTransforms"}


def git_revision() -> str:
    """The project's git revision when run from a checkout, else 'unknown'."""
    root = Path(__file__).resolve().parent.parent
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"


def _ns(t: float) -> int:
    return int(round(t * 1e9))


def _json_bytes(value: Any) -> bytes:
    """Compact JSON with fixed key order and shortest round-trip floats: deterministic, and
    ~10x faster than the canonical form for the tens of thousands of pose messages."""
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False,
                      allow_nan=False).encode("utf-8")


def _vector(value) -> Any:
    array = np.asarray(value, float)
    return float(array) if array.ndim == 0 else [float(x) for x in array]


class ArchiveWriter:
    """Incremental MCAP writer; :meth:`close` always leaves a readable file at ``path``."""

    def __init__(self, path: str | Path, revision: str | None = None) -> None:
        """``revision``: the git revision recorded (default: the checkout's, :func:`git_revision`;
        ``interchange convert`` records none, so its archives depend only on their content)."""
        self.path = Path(path)
        if not self.path.parent.is_dir():
            raise InterchangeError(f"{self.path}: directory {self.path.parent} does not exist")
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp",
                                   dir=self.path.parent)
        self._tmp = Path(tmp)
        self._file = os.fdopen(fd, "wb")
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="interchange", library=f"interchange {__version__}")
        self._schema_ids = {kind: self._writer.register_schema(
            name=name, encoding="jsonschema", data=_json_bytes(schema_for(name)))
            for kind, name in _SCHEMAS.items()}
        self._channels: dict[str, int] = {}
        self._sequence = 0
        self.finished: list[str] = []
        self._writer.add_metadata("interchange", {"version": __version__,
                                                  "git_revision": git_revision()
                                                  if revision is None else revision})

    def _channel(self, topic: str, kind: str, **meta: str) -> int:
        if topic not in self._channels:
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding="json", schema_id=self._schema_ids[kind],
                metadata=dict(meta))
        return self._channels[topic]

    def _message(self, topic: str, kind: str, log_time_s: float, value: Any, **meta: str) -> None:
        channel = self._channel(topic, kind, **meta)
        self._sequence += 1
        t = _ns(log_time_s)
        self._writer.add_message(channel_id=channel, log_time=t, publish_time=t,
                                 data=_json_bytes(value), sequence=self._sequence)

    def add_inputs(self, scenarios: list[Scenario], budgets_path: str) -> None:
        digests: dict[str, str] = {}
        attached: set[str] = set()
        for sc in scenarios:
            digests[f"document:{sc.document_ref}"] = hashlib.sha256(sc.document_bytes).hexdigest()
            digests[f"scenario:{sc.name}"] = hashlib.sha256(
                Path(sc.source).read_bytes()).hexdigest()
            if sc.document_ref not in attached:
                attached.add(sc.document_ref)
                self._writer.add_attachment(create_time=0, log_time=0, name=sc.document_ref,
                                            media_type="application/json",
                                            data=sc.document_bytes)
        digests["budgets"] = hashlib.sha256(Path(budgets_path).read_bytes()).hexdigest()
        self._writer.add_metadata("inputs", dict(sorted(digests.items())))

    def add_engine(self, name: str, version: str, settings: dict[str, Any],
                   planted_defect: str | None = None) -> None:
        """An engine's version and declared settings (and the defect planted in it, if any:
        an archive of a mutation run must not pass for a clean one)."""
        meta = {"version": version, "settings": canonical_json.dumps(settings)}
        if planted_defect is not None:
            meta["planted_defect"] = planted_defect
        self._writer.add_metadata(f"engine/{name}", meta)

    def add_output(self, scenario: Scenario, out: RunOutput, compatible_with: list[str]) -> None:
        base = f"/conformance/{scenario.name}/{out.backend}"
        meta = {"scenario": scenario.name, "backend": out.backend}
        # Scalars and static 3-vectors (and why a quantity could not be measured); time series
        # go into the trajectory and tf topics.
        per_sample = out.recording is not None or out.trajectory is not None
        scalars = {q: {"unavailable": v.reason} if isinstance(v, Unavailable) else _vector(v)
                   for q, v in out.values.items()
                   if isinstance(v, Unavailable) or np.ndim(v) == 0
                   or (np.ndim(v) == 1 and not per_sample)}
        result = {"scenario": scenario.name, "backend": out.backend,
                  "backend_version": out.version, "settings": out.settings.to_json(),
                  "values": scalars}
        if out.defect is not None:
            result["planted_defect"] = out.defect
        self._message(f"{base}/result", "result", 0.0, result, **meta)
        rec = out.recording
        if rec is not None:
            doc = trajectory_json(rec, out.backend, out.version, out.settings.integrator,
                                  out.settings.time_step_s, compatible_with, scenario.name)
            self._message(f"{base}/trajectory", "trajectory", float(rec.time_s[-1]), doc, **meta)
            self._poses(f"{base}/tf", out.backend, rec, meta)
        elif out.trajectory is not None:  # a run that writes its own (the swing: no tf poses)
            self._message(f"{base}/trajectory", "trajectory", 0.0, out.trajectory, **meta)
        self.finished.append(f"{scenario.name}/{out.backend}")

    def _poses(self, topic: str, backend: str, rec, meta: dict[str, str]) -> None:
        """One foxglove.FrameTransforms per sample: the head and each segment at that time.

        One message per sample, not one per frame: the MCAP writer's cost is per message, and
        an archive's ~36 000 single transforms per engine made ``--archive`` cost 1.10× the
        plain run (now 1.06×; docs/conformance.md, "Overhead"). The JSON is formatted here,
        floats as ``repr`` (the shortest round-trip decimal, which is what JSON needs)."""
        names = ["head"] + [f"segment_{j + 1}" for j in range(rec.segment_positions.shape[1])]
        positions = np.concatenate([rec.position[:, None, :], rec.segment_positions],
                                   axis=1).tolist()  # Python floats: repr is the JSON number
        quats = matrices_to_quats(np.concatenate([rec.rotation[:, None], rec.segment_rotations],
                                                 axis=1)).tolist()
        channel = self._channel(topic, "tf", **meta)
        heads = [f'"parent_frame_id":"world","child_frame_id":"{backend}/{name}",'
                 for name in names]
        for i, t in enumerate(rec.time_s.tolist()):
            ns = _ns(t)
            stamp = f'{{"timestamp":{{"sec":{ns // 1_000_000_000},"nsec":{ns % 1_000_000_000}}},'
            frames = ",".join(
                f'{stamp}{head}"translation":{{"x":{x!r},"y":{y!r},"z":{z!r}}},'
                f'"rotation":{{"x":{qx!r},"y":{qy!r},"z":{qz!r},"w":{w!r}}}}}'
                for head, (x, y, z), (w, qx, qy, qz) in zip(heads, positions[i], quats[i],
                                                            strict=True))
            self._sequence += 1
            self._writer.add_message(channel_id=channel, log_time=ns, publish_time=ns,
                                     data=f'{{"transforms":[{frames}]}}'.encode("ascii"),
                                     sequence=self._sequence)

    def add_trajectory(self, scenario: str, backend: str, trajectory: dict[str, Any],
                       recording=None) -> None:
        """One run's trajectory alone (no results), with the head's and segments' poses of
        ``recording`` for Foxglove when given: an archive of a trajectory
        (``interchange convert``)."""
        base, meta = f"/conformance/{scenario}/{backend}", {"scenario": scenario,
                                                             "backend": backend}
        self._message(f"{base}/trajectory", "trajectory", 0.0, trajectory, **meta)
        if recording is not None:
            self._poses(f"{base}/tf", backend, recording, meta)
        self.finished.append(f"{scenario}/{backend}")

    def add_metadata(self, name: str, values: dict[str, str]) -> None:
        self._writer.add_metadata(name, values)

    def add_verdicts(self, verdicts: list[Verdict]) -> None:
        for v in verdicts:
            self._message("/conformance/comparisons", "comparison", 0.0, v.to_json())

    def close(self, complete: bool, reason: str = "", skipped: list[str] | None = None) -> Path:
        """Finish the file (status metadata last: complete or not, the runs finished and those
        ``skipped``, with why) and move it into place."""
        self._writer.add_metadata("status", {"complete": "true" if complete else "false",
                                             "finished": json.dumps(self.finished),
                                             "skipped": json.dumps(list(skipped or [])),
                                             "reason": reason})
        self._writer.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        give_target_mode(self._tmp, self.path)
        os.replace(self._tmp, self.path)
        return self.path


def read_archive(path: str | Path, consume):
    """``consume(reader)`` on the archive at ``path``; a missing, unreadable, truncated or
    corrupt file (the mcap reader raises many types: ``InvalidMagic``, ``EndOfFile``,
    ``RecordLengthLimitExceeded``, …) becomes one :class:`InterchangeError` naming the file."""
    path = Path(path)
    if not path.is_file():
        raise InterchangeError(f"{path}: no such archive")
    try:
        with path.open("rb") as stream:
            return consume(make_reader(stream))
    except InterchangeError:
        raise
    except Exception as exc:
        raise InterchangeError(f"{path}: not a readable MCAP archive ({type(exc).__name__}: "
                               f"{exc})") from None


def summarise(reader) -> dict[str, Any]:
    """Status, metadata, topics with message counts and attachments of an open reader."""
    header = reader.get_header()
    metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    attachments = [a.name for a in reader.iter_attachments()]
    counts: dict[str, dict[str, Any]] = {}
    for schema, channel, _message in reader.iter_messages():
        row = counts.setdefault(channel.topic, {"schema": schema.name if schema else None,
                                                "messages": 0})
        row["messages"] += 1
    status = metadata.get("status", {})
    return {"library": header.library, "profile": header.profile,
            "complete": status.get("complete") == "true",
            "finished": json.loads(status.get("finished", "[]")),
            "reason": status.get("reason", ""), "metadata": metadata,
            "topics": dict(sorted(counts.items())), "attachments": attachments}


def archive_info(path: str | Path) -> dict[str, Any]:
    """Summary of an archive: status, metadata, topics with message counts, attachments."""
    return {"file": str(path), **read_archive(path, summarise)}


def export_trajectory(path: str | Path, scenario: str, backend: str) -> bytes:
    """The archived trajectory of (scenario, backend) as canonical delivery-trajectory bytes."""
    topic = f"/conformance/{scenario}/{backend}/trajectory"

    def first(reader) -> Any:
        for _schema, _channel, message in reader.iter_messages(topics=[topic]):
            return parse_json(message.data.decode("utf-8"), f"{path}:{topic}")
        return None

    data = read_archive(path, first)
    if data is not None:
        return wire.dump_bytes(wire.from_json(data, f"{path}:{topic}"))
    available = sorted(t for t in archive_info(path)["topics"] if t.endswith("/trajectory"))
    raise InterchangeError(f"{path}: no trajectory for scenario {scenario!r} on backend "
                           f"{backend!r}; archived: "
                           + (", ".join(t.split("/")[2] + "/" + t.split("/")[3]
                                        for t in available) or "none"))
