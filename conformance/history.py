"""A history of conformance runs: a compact index in a directory (``interchange history add``).

A store is a directory holding

* ``index.jsonl``: a header line ``{"history_version": "interchange/history/v1"}``, then one
  ``interchange/history-record/v1`` record per run (compact JSON, one line each), ordered by
  time: the run's provenance, its verdict rows (the reason only for failures), its scalar
  results, a fingerprint of each trajectory (last sample and peak of each channel) and its wall
  times: 3 kB for a small run, 104 kB for a full run of five engines, not the archive's 20 MB;
* ``trajectories/RUN.json``: the newest run's trajectories (head speed, lead/lag, droop, twist
  per scenario and engine), at most :data:`TRAJECTORY_POINTS` points each, for the dashboard's
  plots.

An ``add`` writes the new run's trajectories file first, then replaces the index atomically
(the commit), then removes the older trajectories files: interrupted anywhere, the store reads
as it was before or as it is after (a leftover trajectories file is removed by the next
``add``; a killed write may leave a hidden ``.NAME.*.tmp`` file, which nothing reads). A record
may be *accepted* (``--accept``, as CI's rebaseline): the dashboard then takes it as the new
baseline even though it moved from the old one. A record's run id is the first 12 hex digits
of SHA-256(archive SHA-256 + time): the same archive added at two times is two runs (a rerun
of one revision times the engines again), the same archive at the same time is refused as a
duplicate.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import math
import time
from dataclasses import dataclass
from datetime import UTC
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np

from interchange.atomic_io import atomic_write_bytes
from interchange.conformance.record import RunRecord, read_run
from interchange.conformance.timings import file_sha256, read_timings
from interchange.errors import DocumentError, InterchangeError, UsageError
from interchange.wire.jsonio import check_file_size, parse_json
from interchange.wire.validation import schema_for, schema_violations

__all__ = ["HISTORY_VERSION", "RECORD_VERSION", "TRAJECTORY_POINTS", "History", "add_run",
           "read_history", "record_of", "as_run_record", "latest_trajectories",
           "trajectory_summary",
           "parse_time_utc"]

HISTORY_VERSION = "interchange/history/v1"
RECORD_VERSION = "interchange/history-record/v1"
INDEX = "index.jsonl"
TRAJECTORIES = "trajectories"
#: The most points a stored trajectory channel keeps (every k-th sample, and the last).
TRAJECTORY_POINTS = 600
#: Largest index read (bytes): ~5 000 full five-engine runs at 104 kB each.
MAX_INDEX_BYTES = 512 * 1024 * 1024
_PLOTTED = ("head_speed_m_s", "lead_lag_m", "droop_m", "twist_rad")


def _dumps(value: Any) -> str:
    """One record's line: ASCII, so that no character inside a string (U+2028, U+0085, …) can
    be taken for a line break when the index is read back."""
    return json.dumps(value, separators=(",", ":"), sort_keys=True, ensure_ascii=True,
                      allow_nan=False)


def parse_time_utc(text: str | None) -> str:
    """``text`` (ISO 8601, e.g. 2026-12-18T14:00:00Z) as the store's UTC form; None: now."""
    if text is None:
        return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    from datetime import datetime

    try:
        moment = datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise UsageError(f"--time {text!r}: not an ISO 8601 time (e.g. 2026-12-18T14:00:00Z)"
                         ) from None
    if moment.tzinfo is None:
        raise UsageError(f"--time {text!r}: give the time zone (Z for UTC)")
    try:
        moment = moment.astimezone(UTC)
    except (OverflowError, ValueError):
        moment = None
    if moment is None or not 1000 <= moment.year <= 9999:
        raise UsageError(f"--time {text!r}: the year must be between 1000 and 9999 in UTC")
    return moment.strftime("%Y-%m-%dT%H:%M:%SZ")


def _shown(value: Any) -> Any:
    """A verdict's error or budget as the history keeps it: six significant digits (it is shown
    and its ratio drawn; the archive keeps every digit, and the drift is judged on the results,
    kept in full); null for a missing or non-finite number."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) \
            or not math.isfinite(value):
        return None
    return float(f"{value:.6g}")


def _own_settings(run: RunRecord) -> dict[str, dict[str, Any]]:
    """Each run's settings where they differ from its engine's declared ones (a scenario's
    fixed step, typically): the rest is in ``engines``."""
    own = {}
    for key, settings in sorted(run.settings.items()):
        declared = run.engines.get(key.partition("/")[2], {}).get("settings", {})
        own[key] = {k: v for k, v in settings.items() if declared.get(k) != v}
    return own


def _full_settings(record: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {key: {**record["engines"].get(key.partition("/")[2], {}).get("settings", {}),
                  **own} for key, own in record["settings"].items()}


def trajectory_summary(channels: dict[str, np.ndarray]) -> dict[str, list[float]]:
    """A trajectory's fingerprint for the history, which keeps no samples: per channel its
    last sample and its largest magnitude over the run (the sample count and the final time
    for the time axis). Any change of the motion moves one of them; compared between runs as
    ``trajectory/CHANNEL``, like the archive's full channels."""
    summary: dict[str, list[float]] = {}
    for name, values in channels.items():
        values = np.asarray(values, float)
        if not len(values):
            summary[name] = []
        elif name == "time_s":
            summary[name] = [float(len(values)), float(values[-1])]
        else:
            last = np.atleast_1d(values[-1])
            if name == "orientation_wxyz" and last[0] < 0.0:
                last = -last   # q and −q are one rotation: w ≥ 0, so the summary is unique
            summary[name] = [float(x) for x in last] + [float(np.max(np.abs(values)))]
    return summary


def record_of(run: RunRecord, archive_sha256: str, time_utc: str,
              timings: dict[str, Any] | None, accepted: bool = False) -> dict[str, Any]:
    """The history record of a run read from its archive (and its timings, when given)."""
    rows = [[v["scenario"], v["backend"], v["reference"], v["quantity"], v.get("unit", ""),
             _shown(v.get("error")), _shown(v.get("budget")), bool(v["pass"]),
             v.get("budget_entry"), None if v["pass"] else v.get("reason", "")]
            for v in run.verdicts]
    run_id = hashlib.sha256(f"{archive_sha256} {time_utc}".encode()).hexdigest()[:12]
    return {"record_version": RECORD_VERSION, "run_id": run_id, "time_utc": time_utc,
            "archive_sha256": archive_sha256, "archive_name": Path(run.source).name,
            "accepted": accepted,
            "version": run.version, "revision": run.revision, "complete": run.complete,
            "reason": run.reason, "inputs": run.inputs, "engines": run.engines,
            "finished": run.finished, "skipped": run.skipped, "verdicts": rows,
            "values": run.values, "settings": _own_settings(run),
            "trajectory_summary": {key: trajectory_summary(ch)
                                   for key, ch in sorted(run.trajectories.items())},
            "timings": None if timings is None else timings["runs"],
            "host": None if timings is None else timings["host"]}


def as_run_record(record: dict[str, Any]) -> RunRecord:
    """A history record as a :class:`RunRecord` for
    :func:`interchange.conformance.regression.compare_runs`: no trajectories, but their
    summaries (:func:`trajectory_summary`) among the results, as ``trajectory/CHANNEL``."""
    verdicts = []
    for scenario, backend, reference, quantity, unit, error, budget, passed, entry, reason \
            in record["verdicts"]:
        margin = None if error is None or budget is None else budget - error
        verdicts.append({"scenario": scenario, "backend": backend, "reference": reference,
                         "quantity": quantity, "unit": unit, "error": error, "budget": budget,
                         "margin": margin, "pass": passed, "budget_entry": entry,
                         "reason": reason or ""})
    values = {run: dict(v) for run, v in record["values"].items()}
    for run, channels in record["trajectory_summary"].items():
        values.setdefault(run, {}).update({f"trajectory/{name}": summary
                                           for name, summary in channels.items()})
    return RunRecord(f"{record['run_id']} ({record['revision'][:12]}, {record['time_utc']})",
                     record["version"], record["revision"], record["complete"],
                     record["reason"], record["inputs"], record["engines"], verdicts, values,
                     record["finished"], record["skipped"], _full_settings(record))


def _downsampled(channels: dict[str, np.ndarray]) -> dict[str, list[float]]:
    n = len(channels["time_s"])
    rows = np.unique(np.r_[np.arange(0, n, max(1, math.ceil(n / TRAJECTORY_POINTS))), n - 1]) \
        if n else np.zeros(0, int)
    # six significant digits: plotted, not compared (the archive keeps the full values)
    return {name: [float(f"{x:.6g}") for x in channels[name][rows]]
            for name in ("time_s",) + _PLOTTED}


def latest_trajectories(run: RunRecord, run_id: str) -> dict[str, Any]:
    """The plotted channels of every trajectory of ``run``, downsampled."""
    return {"history_version": HISTORY_VERSION, "run_id": run_id,
            "runs": {key: _downsampled(ch) for key, ch in sorted(run.trajectories.items())}}


@dataclass
class History:
    """A store's records (oldest first) and the newest run's trajectories (None if absent)."""

    store: Path
    records: list[dict[str, Any]]
    trajectories: dict[str, Any] | None
    #: the files and directories it was read from (a site must not be written over them)
    inputs: tuple[Path, ...] = ()


_NUMBER_OR_NULL = (int, float, type(None))
_TEXT_OR_NULL = (str, type(None))


def _rows_valid(rows: Any) -> bool:
    """The verdict rows' shape and types, checked in Python: the schema's per-row
    ``prefixItems`` cost jsonschema ~50 ms for a full run's 745 rows, this ~0.5 ms."""
    if type(rows) is not list:
        return False
    for row in rows:
        if type(row) is not list or len(row) != 10:
            return False
        scenario, backend, reference, quantity, unit, error, budget, passed, entry, reason = row
        if not (type(scenario) is type(backend) is type(reference) is type(quantity)
                is type(unit) is str and type(passed) is bool
                and type(error) in _NUMBER_OR_NULL and type(budget) in _NUMBER_OR_NULL
                and type(entry) in _TEXT_OR_NULL and type(reason) in _TEXT_OR_NULL):
            return False
    return True


@functools.cache
def _reading_validator():
    """The record schema without the per-row and per-summary checks (:func:`_rows_valid` and
    :func:`_summaries_valid` do them); a record that fails any is reported with the full
    schema's violations."""
    schema = copy.deepcopy(schema_for(RECORD_VERSION))
    schema["properties"]["verdicts"] = {"type": "array"}
    schema["properties"]["trajectory_summary"] = {"type": "object"}
    return jsonschema.Draft202012Validator(schema)


def _summaries_valid(summaries: Any) -> bool:
    """{"scenario/backend": {channel: [numbers]}}, checked in Python (as :func:`_rows_valid`)."""
    return isinstance(summaries, dict) and all(
        isinstance(key, str) and "/" in key and isinstance(channels, dict)
        and all(isinstance(v, list) and all(isinstance(x, (int, float))
                                            and not isinstance(x, bool) for x in v)
                for v in channels.values())
        for key, channels in summaries.items())


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"number {text} overflows float64")
    return value


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def _parse_line(line: str, where: str) -> Any:
    """One index line: the strict reader's guarantees (finite numbers, no NaN, bounded
    nesting) at ``json.loads``'s speed, since ``parse_json``'s tree walks cost ~20 ms per full
    run's record and a store holds hundreds."""
    try:
        return json.loads(line, parse_float=_finite_float, parse_constant=_no_constant)
    except RecursionError:
        raise InterchangeError(f"{where}: nested too deeply") from None
    except ValueError as exc:
        raise InterchangeError(f"{where}: not a JSON record ({exc})") from None


def _read_index(path: Path) -> list[dict[str, Any]]:
    check_file_size(path, MAX_INDEX_BYTES, "history index")
    try:
        lines = path.read_text(encoding="utf-8").rstrip("\n").split("\n")
    except (OSError, UnicodeDecodeError) as exc:
        raise InterchangeError(f"{path}: cannot read the history index ({exc})") from None
    if not lines:
        raise InterchangeError(f"{path}: empty; a history index starts with its header line")
    header = parse_json(lines[0], f"{path}:1")
    if not isinstance(header, dict) or header.get("history_version") != HISTORY_VERSION:
        raise InterchangeError(f"{path}:1: /history_version: expected {HISTORY_VERSION!r} "
                               "(is this a history store?)")
    records = []
    validator = _reading_validator()
    for number, line in enumerate(lines[1:], start=2):
        record = _parse_line(line, f"{path}:{number}")
        if not validator.is_valid(record) or not _rows_valid(record["verdicts"]) \
                or not _summaries_valid(record["trajectory_summary"]):
            raise DocumentError(f"{path}:{number}", schema_violations(record, RECORD_VERSION))
        records.append(record)
    return records


def read_history(store: str | Path) -> History:
    """The history at ``store`` (a directory written by :func:`add_run`)."""
    store = Path(store)
    index = store / INDEX
    if not index.is_file():
        raise InterchangeError(f"{store}: not a history store (no {INDEX}; make one with "
                               "interchange history add RUN.mcap --store DIR)")
    records = _read_index(index)
    latest = store / TRAJECTORIES / f"{records[-1]['run_id']}.json" if records else None
    trajectories = _read_trajectories(latest) if latest and latest.is_file() else None
    return History(store, records, trajectories, (store,))


def _read_trajectories(path: Path) -> dict[str, Any]:
    """A stored run's plotted trajectories, checked: {"runs": {"scenario/backend": {channel:
    [numbers]}}} with the channels the dashboard draws, all of one length."""
    check_file_size(path, MAX_INDEX_BYTES, "trajectories")
    try:
        data = parse_json(path.read_text(encoding="utf-8"), str(path))
    except UnicodeDecodeError as exc:
        raise InterchangeError(f"{path}: not UTF-8 text ({exc})") from None
    runs = data.get("runs") if isinstance(data, dict) else None
    problem = None if isinstance(runs, dict) else "/runs: expected an object"
    for key, channels in (runs or {}).items():
        if problem:
            break
        names = ("time_s",) + _PLOTTED
        if "/" not in key or not isinstance(channels, dict) or set(channels) != set(names):
            problem = f"/runs/{key}: expected scenario/backend with the channels {names}"
        elif any(not isinstance(channels[n], list) or len(channels[n]) != len(channels["time_s"])
                 or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                            for x in channels[n]) for n in names):
            problem = f"/runs/{key}: every channel must be a list of numbers of one length"
    if problem:
        raise InterchangeError(f"{path}: {problem}")
    return data


def add_run(store: str | Path, archive: str | Path, timings_path: str | Path | None = None,
            time_utc: str | None = None, accepted: bool = False) -> dict[str, Any]:
    """Add the run archived at ``archive`` (with its ``--timings`` file, when given) to the
    store, creating it when missing; ``accepted``: the run, if complete with every verdict
    passing, is the dashboard's new baseline whatever moved (an intended change). Returns the
    new record."""
    store = Path(store)
    if store.exists() and not store.is_dir():
        raise UsageError(f"{store}: --store names a file, not a directory")
    run = read_run(archive)
    digest = file_sha256(archive)
    timings = read_timings(timings_path, archive) if timings_path else None
    record = record_of(run, digest, parse_time_utc(time_utc), timings, accepted)
    records = _read_index(store / INDEX) if (store / INDEX).is_file() else []
    if any(r["run_id"] == record["run_id"] for r in records):
        raise InterchangeError(f"{archive}: already in {store} at {record['time_utc']} "
                               f"(run {record['run_id']})")
    problems = schema_violations(record, RECORD_VERSION)
    if problems:  # a bug, not the user's: the record is ours
        raise DocumentError(f"{archive} (as a history record)", problems)
    records.append(record)
    records.sort(key=lambda r: (r["time_utc"], r["run_id"]))
    folder = store / TRAJECTORIES
    folder.mkdir(parents=True, exist_ok=True)
    newest = records[-1]["run_id"]
    if newest == record["run_id"]:  # the newest run: its trajectories are the ones shown
        atomic_write_bytes(folder / f"{newest}.json",
                           (_dumps(latest_trajectories(run, newest)) + "\n").encode("utf-8"))
    text = "\n".join([_dumps({"history_version": HISTORY_VERSION})]
                     + [_dumps(r) for r in records]) + "\n"
    atomic_write_bytes(store / INDEX, text.encode("utf-8"))   # the commit
    for old in folder.glob("*.json"):
        if old.stem != newest:
            old.unlink(missing_ok=True)
    return record
