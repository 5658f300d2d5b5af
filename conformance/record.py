"""One conformance run as the regression tools see it, read back from its MCAP archive.

:func:`read_run` gathers what :mod:`interchange.conformance.regression` compares and what the
history (:mod:`interchange.conformance.history`) keeps: the provenance (project version, git
revision, SHA-256 of every input, engine versions, settings and planted defects), whether the
run finished, every comparison's verdict, every run's scalar results, and (optionally) every
run's trajectory as SI channels on its sample grid. Runs are keyed ``"scenario/backend"``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from interchange.conformance.archive import read_archive
from interchange.errors import DocumentError, InterchangeError
from interchange.wire.jsonio import parse_json
from interchange.wire.validation import schema_violations, validator_for

__all__ = ["RunRecord", "read_run", "trajectory_channels", "CHANNEL_UNITS", "run_key"]

#: The trajectory channels compared between runs, each in SI, with its unit.
CHANNEL_UNITS: dict[str, str] = {
    "time_s": "s", "position_m": "m", "orientation_wxyz": "", "linear_velocity_m_s": "m/s",
    "angular_velocity_rad_s": "rad/s", "head_speed_m_s": "m/s", "lead_lag_m": "m",
    "droop_m": "m", "twist_rad": "rad"}


def run_key(scenario: str, backend: str) -> str:
    return f"{scenario}/{backend}"


@dataclass
class RunRecord:
    """A conformance run's provenance, verdicts, results and (optionally) trajectories."""

    source: str
    version: str
    revision: str
    complete: bool
    reason: str
    inputs: dict[str, str]
    #: engine name → {"version", "settings" (dict), "planted_defect" (when one was planted)}
    engines: dict[str, dict[str, Any]]
    #: the archived comparison messages (interchange/conformance-comparison/v1), in run order
    verdicts: list[dict[str, Any]]
    #: "scenario/backend" → {quantity: number, list, or {"unavailable": reason}}
    values: dict[str, dict[str, Any]]
    #: runs that finished, and runs skipped (a backend without the scenario's capability)
    finished: list[str]
    skipped: list[str]
    #: "scenario/backend" → the numerical settings the run used (its step may be the
    #: scenario's, not the engine's declared one)
    settings: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: "scenario/backend" → channel → array over the samples (CHANNEL_UNITS), when read
    trajectories: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)

    @property
    def runs(self) -> list[str]:
        """Every run this record holds: finished ones and failed ones (a '(run)' verdict)."""
        failed = [run_key(v["scenario"], v["backend"]) for v in self.verdicts
                  if v["quantity"] == "(run)"]
        return list(dict.fromkeys(self.finished + failed))


def trajectory_channels(doc: dict[str, Any]) -> dict[str, np.ndarray]:
    """A delivery-trajectory document's samples as SI channels (the wire's mm and degrees
    converted at this edge)."""
    samples = doc["trajectory_samples"]

    def column(get) -> np.ndarray:
        return np.array([get(s) for s in samples], float)

    linear = column(lambda s: s["twist_se3"]["linear_velocity_m_s"])
    return {"time_s": column(lambda s: s["time_seconds"]),
            "position_m": column(lambda s: s["position_world_m"]),
            "orientation_wxyz": column(lambda s: s["orientation_quaternion_wxyz"]),
            "linear_velocity_m_s": linear,
            "angular_velocity_rad_s": column(lambda s: s["twist_se3"]["angular_velocity_rad_s"]),
            "head_speed_m_s": np.linalg.norm(linear, axis=1) if len(samples) else np.zeros(0),
            "lead_lag_m": column(lambda s: s["shaft_deflection_mm"]["lead_lag"]) * 1e-3,
            "droop_m": column(lambda s: s["shaft_deflection_mm"]["droop"]) * 1e-3,
            "twist_rad": np.radians(column(lambda s: s["shaft_deflection_mm"]["twist_deg"]))}


def _message(data: bytes, where: str, kind: str | None = None) -> Any:
    """A message's JSON object, checked against its schema ``kind`` when given."""
    try:
        value = parse_json(data.decode("utf-8"), where)
    except UnicodeDecodeError as exc:
        raise InterchangeError(f"{where}: a message that is not UTF-8 ({exc})") from None
    if not isinstance(value, dict):
        raise InterchangeError(f"{where}: expected a JSON object")
    if kind is not None and not validator_for(kind).is_valid(value):
        raise DocumentError(where, schema_violations(value, kind))
    return value


def _engine(meta: dict[str, str], where: str) -> dict[str, Any]:
    try:
        engine: dict[str, Any] = {"version": meta["version"],
                                  "settings": json.loads(meta["settings"])}
    except (KeyError, ValueError) as exc:
        raise InterchangeError(f"{where}: engine metadata without a version and JSON settings "
                               f"({exc})") from None
    if "planted_defect" in meta:
        engine["planted_defect"] = meta["planted_defect"]
    return engine


def _status_list(status: dict[str, str], name: str, where: str) -> list[str]:
    try:
        items = json.loads(status.get(name, "[]"))
    except ValueError:
        items = None
    if not isinstance(items, list) or not all(isinstance(i, str) for i in items):
        raise InterchangeError(f"{where}: metadata 'status' field {name!r} is not a JSON list "
                               "of strings")
    return items


def read_run(path: str | Path, trajectories: bool = True) -> RunRecord:
    """The run archived at ``path`` (``trajectories``: also read every trajectory). A file that
    is not a conformance archive is refused with a message naming it."""
    path = Path(path)

    def consume(reader) -> RunRecord:
        try:
            return _consume(reader)
        except (KeyError, TypeError, AttributeError) as exc:
            raise InterchangeError(f"{path}: a conformance message or metadata record lacks a "
                                   f"field ({type(exc).__name__}: {exc})") from None

    def _consume(reader) -> RunRecord:
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        if "interchange" not in metadata or "status" not in metadata:
            raise InterchangeError(f"{path}: not a conformance archive (no 'interchange' and "
                                   "'status' metadata; write one with interchange conform "
                                   "--archive)")
        status = metadata["status"]
        engines = {name[len("engine/"):]: _engine(meta, f"{path}: metadata {name!r}")
                   for name, meta in sorted(metadata.items()) if name.startswith("engine/")}
        verdicts: list[dict[str, Any]] = []
        values: dict[str, dict[str, Any]] = {}
        settings: dict[str, dict[str, Any]] = {}
        series: dict[str, dict[str, np.ndarray]] = {}
        summary = reader.get_summary()
        topics = None  # the verdicts, results and (when asked) trajectories; never the poses
        if summary is not None:
            topics = [c.topic for c in summary.channels.values()
                      if c.topic == "/conformance/comparisons" or c.topic.endswith("/result")
                      or (trajectories and c.topic.endswith("/trajectory"))]
        for _schema, channel, message in reader.iter_messages(topics=topics):
            topic = channel.topic
            where = f"{path}:{topic}"
            if topic == "/conformance/comparisons":
                verdicts.append(_message(message.data, where,
                                         "interchange/conformance-comparison/v1"))
            elif topic.endswith("/result"):
                result = _message(message.data, where, "interchange/conformance-result/v1")
                key = run_key(result["scenario"], result["backend"])
                values[key], settings[key] = result["values"], result["settings"]
            elif topic.endswith("/trajectory") and trajectories:
                parts = topic.split("/")
                try:
                    series[run_key(parts[2], parts[3])] = trajectory_channels(
                        _message(message.data, where))
                except (KeyError, TypeError, ValueError) as exc:
                    raise InterchangeError(f"{where}: not a delivery trajectory "
                                           f"({type(exc).__name__}: {exc})") from None
        info = metadata["interchange"]
        return RunRecord(str(path), info.get("version", "unknown"),
                         info.get("git_revision", "unknown"), status.get("complete") == "true",
                         status.get("reason", ""), dict(metadata.get("inputs", {})), engines,
                         verdicts, values, _status_list(status, "finished", str(path)),
                         _status_list(status, "skipped", str(path)), settings, series)

    return read_archive(path, consume)
