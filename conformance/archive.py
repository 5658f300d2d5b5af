"""MCAP archives of conformance runs: streamed as runs finish, finished even when interrupted,
recoverable when killed; read back.

One file per run (JSON-encoded messages, ``jsonschema`` schemas from ``schemas/``):

* ``/conformance/<scenario>/<backend>/trajectory`` — the normalised trajectory, one
  ``swing-sim/delivery-trajectory/v1`` document per message;
* ``/conformance/<scenario>/<backend>/result`` — scalar results
(``interchange/conformance-result/v1``);
* ``/conformance/<scenario>/<backend>/tf`` — ``foxglove.FrameTransforms``, one message per
  sample: the head and each shaft segment at that time, for replay in Foxglove;
* ``/conformance/comparisons`` — every diff with its verdict
  (``interchange/conformance-comparison/v1``), a failed run's ``(run)`` verdict included;
* metadata ``interchange`` (project version, git revision), ``inputs`` (SHA-256 of every input
  document, the budgets file and the scenario files), ``engine/<name>`` (version and settings),
  and ``status`` (complete or not, what finished, what was skipped and why, why it stopped);
* the input documents as attachments.

While the run goes on, every finished run (and every scenario's verdicts) is streamed at once
to a journal beside the target, ``NAME.partial`` (:mod:`interchange.conformance.mcap_stream`),
and made durable. When the run ends, normally or by Ctrl-C, the archive is written from those
blocks in the plan's order, moved into place and the journal removed: the path never holds a
half-written archive, an interrupted run's archive says ``status.complete = "false"`` and lists
what finished, and the bytes do not depend on the order the runs finished in (``--jobs``). A
run that is killed (``kill -9``, a crash, a power cut) leaves the journal: ``archive info`` and
``archive export`` read it as it is (Foxglove opens it too: it is an MCAP stream without its
summary), and :func:`recover_archive` (``interchange archive recover NAME.partial``) writes the
archive of the runs it finished. No wall clock enters the file: the same run gives the same
bytes.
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

from interchange import wire
from interchange._version import __version__
from interchange.atomic_io import give_target_mode
from interchange.conformance.mcap_stream import (
    BLOCK_MARKER,
    Block,
    BlockMessage,
    McapStream,
    ScannedArchive,
    is_finished,
    scan,
)
from interchange.conformance.runner import RunOutput, Unavailable, Verdict
from interchange.conformance.scenario import Scenario
from interchange.conformance.trajectory import trajectory_json
from interchange.errors import InterchangeError
from interchange.spatial import matrices_to_quats
from interchange.wire import canonical_json
from interchange.wire.jsonio import parse_json
from interchange.wire.validation import schema_for

__all__ = ["ArchiveWriter", "archive_info", "export_trajectory", "git_revision", "read_archive",
           "summarise", "journal_path", "recover_archive", "scan_unfinished"]

_PROFILE = "interchange"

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


def journal_path(path: str | Path) -> Path:
    """Where the archive ``path`` is streamed while its run goes on: ``NAME.partial`` beside it."""
    path = Path(path)
    return path.with_name(path.name + ".partial")


def _schemas() -> dict[str, tuple[str, bytes]]:
    return {kind: (name, _json_bytes(schema_for(name))) for kind, name in _SCHEMAS.items()}


def _message(topic: str, kind: str, log_time_s: float, value: Any,
             meta: dict[str, str]) -> BlockMessage:
    return BlockMessage(topic, kind, tuple(sorted(meta.items())), _ns(log_time_s),
                        _json_bytes(value))


class ArchiveWriter:
    """Streams a run's archive as it goes (:mod:`interchange.conformance.mcap_stream`): every
    finished run and every scenario's verdicts reach ``NAME.partial`` at once, durably;
    :meth:`close` writes the archive at ``path`` from them in their canonical order (so its
    bytes do not depend on the order the runs finished in) and removes the journal. A run that
    is killed leaves the journal, which ``archive info`` reads and :func:`recover_archive`
    turns into an archive."""

    def __init__(self, path: str | Path, revision: str | None = None) -> None:
        """``revision``: the git revision recorded (default: the checkout's, :func:`git_revision`;
        ``interchange convert`` records none, so its archives depend only on their content)."""
        self.path = Path(path)
        if not self.path.parent.is_dir():
            raise InterchangeError(f"{self.path}: directory {self.path.parent} does not exist")
        self.journal = journal_path(self.path)
        try:
            handle = open(self.journal, "xb")  # noqa: SIM115 (closed by close())
        except FileExistsError:
            raise InterchangeError(
                f"{self.journal} exists: a run writing {self.path} stopped before it finished "
                f"(or is still running). 'interchange archive recover {self.journal}' makes an "
                "archive of the runs it finished; or delete it") from None
        self._head: list[tuple[str, str, Any]] = []  # ("metadata"|"attachment", name, value)
        self._blocks: list[Block] = []
        self._closed = False
        self._journal = McapStream(handle, _schemas(), _PROFILE, f"interchange {__version__}")
        self.finished: list[str] = []
        self.add_metadata("interchange", {"version": __version__,
                                          "git_revision": git_revision()
                                          if revision is None else revision})

    # ------------------------------------------------------------------ head
    def add_metadata(self, name: str, values: dict[str, str]) -> None:
        self._head.append(("metadata", name, dict(values)))
        self._journal.add_metadata(name, dict(values))

    def _attach(self, name: str, data: bytes) -> None:
        self._head.append(("attachment", name, data))
        self._journal.add_attachment(name, "application/json", data)

    def add_inputs(self, scenarios: list[Scenario], budgets_path: str) -> None:
        digests: dict[str, str] = {}
        attached: set[str] = set()
        for sc in scenarios:
            digests[f"document:{sc.document_ref}"] = hashlib.sha256(sc.document_bytes).hexdigest()
            digests[f"scenario:{sc.name}"] = hashlib.sha256(
                Path(sc.source).read_bytes()).hexdigest()
            if sc.document_ref not in attached:
                attached.add(sc.document_ref)
                self._attach(sc.document_ref, sc.document_bytes)
        digests["budgets"] = hashlib.sha256(Path(budgets_path).read_bytes()).hexdigest()
        self.add_metadata("inputs", dict(sorted(digests.items())))

    def add_engine(self, name: str, version: str, settings: dict[str, Any],
                   planted_defect: str | None = None) -> None:
        """An engine's version and declared settings (and the defect planted in it, if any:
        an archive of a mutation run must not pass for a clean one)."""
        meta = {"version": version, "settings": canonical_json.dumps(settings)}
        if planted_defect is not None:
            meta["planted_defect"] = planted_defect
        self.add_metadata(f"engine/{name}", meta)

    # ------------------------------------------------------------------ blocks
    def _add_block(self, block: Block) -> None:
        self._journal.write_block(block, durable=True)
        self._blocks.append(block)
        if block.kind == "run":
            self.finished.append(block.run)

    def _position(self, position: list[int] | None) -> list[int]:
        return list(position) if position is not None else [len(self._blocks)]

    def add_output(self, scenario: Scenario, out: RunOutput, compatible_with: list[str],
                   position: list[int] | None = None) -> None:
        """One finished run: its results, its trajectory and (for the club rigs) its poses.
        ``position``: where it goes in the archive (default: after what came before)."""
        base = f"/conformance/{scenario.name}/{out.backend}"
        meta = {"scenario": scenario.name, "backend": out.backend}
        block = Block("run", f"{scenario.name}/{out.backend}", self._position(position))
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
        block.messages.append(_message(f"{base}/result", "result", 0.0, result, meta))
        rec = out.recording
        if rec is not None:
            doc = trajectory_json(rec, out.backend, out.version, out.settings.integrator,
                                  out.settings.time_step_s, compatible_with, scenario.name)
            block.messages.append(_message(f"{base}/trajectory", "trajectory",
                                           float(rec.time_s[-1]), doc, meta))
            block.messages.extend(_poses(f"{base}/tf", out.backend, rec, meta))
        elif out.trajectory is not None:  # a run that writes its own (the swing: no tf poses)
            block.messages.append(_message(f"{base}/trajectory", "trajectory", 0.0,
                                           out.trajectory, meta))
        self._add_block(block)

    def add_trajectory(self, scenario: str, backend: str, trajectory: dict[str, Any],
                       recording=None) -> None:
        """One run's trajectory alone (no results), with the head's and segments' poses of
        ``recording`` for Foxglove when given: an archive of a trajectory
        (``interchange convert``)."""
        base, meta = f"/conformance/{scenario}/{backend}", {"scenario": scenario,
                                                             "backend": backend}
        block = Block("run", f"{scenario}/{backend}", self._position(None))
        block.messages.append(_message(f"{base}/trajectory", "trajectory", 0.0, trajectory,
                                       meta))
        if recording is not None:
            block.messages.extend(_poses(f"{base}/tf", backend, recording, meta))
        self._add_block(block)

    def add_message(self, topic: str, kind: str, log_time_s: float, value: Any,
                    **meta: str) -> None:
        """One message of schema ``kind`` ("trajectory", "result", "comparison", "tf") on
        ``topic``, as a block of its own (for tools and tests that build archives by hand)."""
        block = Block("message", topic, self._position(None))
        block.messages.append(_message(topic, kind, log_time_s, value, meta))
        self._add_block(block)

    def add_verdicts(self, verdicts: list[Verdict], position: list[int] | None = None,
                     scenario: str = "") -> None:
        """Comparisons with their verdicts (a scenario's, or a run that failed)."""
        block = Block("verdicts", scenario, self._position(position))
        block.messages.extend(_message("/conformance/comparisons", "comparison", 0.0,
                                       v.to_json(), {}) for v in verdicts)
        self._add_block(block)

    # ------------------------------------------------------------------ the end
    def close(self, complete: bool, reason: str = "", skipped: list[str] | None = None) -> Path:
        """Finish: the status (complete or not, the runs finished and those ``skipped``, with
        why) closes the journal; the archive is written at ``path`` from the head and the
        blocks in their canonical order, and the journal is removed."""
        if self._closed:
            return self.path
        self.finished = [b.run for b in sorted(self._blocks, key=lambda b: b.position)
                         if b.kind == "run"]
        status = {"complete": "true" if complete else "false",
                  "finished": json.dumps(self.finished),
                  "skipped": json.dumps(list(skipped or [])), "reason": reason}
        self._journal.add_metadata("status", status)
        self._journal.finish()
        self._journal.handle.close()
        _write_archive(self.path, self._head, self._blocks, status)
        self.journal.unlink()
        self._closed = True
        return self.path


def _write_archive(path: Path, head: list[tuple[str, str, Any]], blocks: list[Block],
                   status: dict[str, str], library: str | None = None) -> None:
    """An archive at ``path`` (atomically: a temporary file beside it, renamed): the head's
    metadata and attachments in their order, the blocks by position, the status last."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            stream = McapStream(handle, _schemas(), _PROFILE,
                                library or f"interchange {__version__}")
            for what, name, value in head:
                if what == "metadata":
                    stream.add_metadata(name, value)
                else:
                    stream.add_attachment(name, "application/json", value)
            for block in sorted(blocks, key=lambda b: b.position):
                stream.write_block(block, durable=False)
            stream.add_metadata("status", status)
            stream.finish()
        give_target_mode(tmp, path)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _poses(topic: str, backend: str, rec, meta: dict[str, str]) -> list[BlockMessage]:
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
    channel_meta = tuple(sorted(meta.items()))
    heads = [f'"parent_frame_id":"world","child_frame_id":"{backend}/{name}",'
             for name in names]
    out = []
    for i, t in enumerate(rec.time_s.tolist()):
        ns = _ns(t)
        stamp = f'{{"timestamp":{{"sec":{ns // 1_000_000_000},"nsec":{ns % 1_000_000_000}}},'
        frames = ",".join(
            f'{stamp}{head}"translation":{{"x":{x!r},"y":{y!r},"z":{z!r}}},'
            f'"rotation":{{"x":{qx!r},"y":{qy!r},"z":{qz!r},"w":{w!r}}}}}'
            for head, (x, y, z), (w, qx, qy, qz) in zip(heads, positions[i], quats[i],
                                                        strict=True))
        out.append(BlockMessage(topic, "tf", channel_meta, ns,
                                f'{{"transforms":[{frames}]}}'.encode("ascii")))
    return out


def _unfinished_status(scanned: ScannedArchive, path: Path) -> dict[str, str]:
    """The status of a journal whose writer never closed it, from its block markers."""
    runs = [marker.get("run", "") for marker, _ in sorted(
        scanned.blocks, key=lambda b: json.loads(b[0].get("position", "[0]")))
        if marker.get("kind") == "run"]
    why = ("" if not scanned.stopped or scanned.stopped.startswith("EndOfFile")
           else f" (it ends in a damaged record: {scanned.stopped})")
    return {"complete": "false", "finished": json.dumps(runs), "skipped": "[]",
            "reason": f"not finished: the writer stopped before closing the file{why}; "
                      f"'interchange archive recover {path}' writes an archive of the "
                      f"{len(scanned.blocks)} finished block(s) it holds"}


def scan_unfinished(path: Path, stream) -> ScannedArchive:
    """An MCAP stream that never reached its footer, read up to where it stops, with a status
    record saying so (unless the writer got as far as writing its own)."""
    scanned = scan(stream)
    if not any(m.name == "status" for m in scanned.metadata):
        from mcap.records import Metadata

        scanned.metadata.append(Metadata(name="status",
                                         metadata=_unfinished_status(scanned, path)))
    return scanned


def _guarded(path: Path, read):
    """``read(stream)`` on the file at ``path``, every failure of the mcap reader (it raises many
    types: ``InvalidMagic``, ``EndOfFile``, ``RecordLengthLimitExceeded``, …) one
    :class:`InterchangeError` naming the file."""
    if not path.is_file():
        raise InterchangeError(f"{path}: no such archive")
    try:
        with path.open("rb") as stream:
            return read(stream)
    except InterchangeError:
        raise
    except Exception as exc:
        raise InterchangeError(f"{path}: not a readable MCAP archive ({type(exc).__name__}: "
                               f"{exc})") from None


class _FinishedArchive:
    """MCAP's seeking reader without the block markers among the metadata."""

    def __init__(self, reader) -> None:
        self._reader = reader

    def __getattr__(self, name: str):
        return getattr(self._reader, name)

    def iter_metadata(self):
        return (m for m in self._reader.iter_metadata() if m.name != BLOCK_MARKER)


def read_archive(path: str | Path, consume):
    """``consume(reader)`` on the archive at ``path``; a missing, unreadable, truncated or
    corrupt file becomes one :class:`InterchangeError` naming the file. A stream that never
    reached its footer (the journal NAME.partial of a run that was killed) is read record by
    record up to where it stops (:func:`scan_unfinished`): its finished runs, and a status that
    says it is not finished."""
    path = Path(path)
    return _guarded(path, lambda stream: consume(
        _FinishedArchive(make_reader(stream)) if is_finished(path)
        else scan_unfinished(path, stream)))


def recover_archive(journal: str | Path, output: str | Path | None = None) -> dict[str, Any]:
    """Write the archive a killed run would have written from its journal (``NAME.partial``):
    its metadata, attachments and every finished block in their canonical order, with a status
    that says it is not complete; the output defaults to the journal's name without
    ``.partial``. Returns what was recovered (the output, the runs, the blocks, why it stopped).
    The journal is left in place (delete it once the archive is checked)."""
    journal = Path(journal)
    if output is None:
        if journal.suffix != ".partial":
            raise InterchangeError(f"{journal}: give -o OUT.mcap (the name is not NAME.partial)")
        output = journal.with_suffix("")
    output = Path(output)
    if output.resolve() == journal.resolve():
        raise InterchangeError(f"{output}: the recovered archive cannot overwrite its journal")
    kinds = {name: kind for kind, name in _SCHEMAS.items()}

    def consume(stream) -> dict[str, Any]:
        reader = scan_unfinished(journal, stream)
        metadata = {m.name: dict(m.metadata) for m in reader.metadata}
        if "interchange" not in metadata:
            raise InterchangeError(f"{journal}: not a conformance archive's journal (no "
                                   "'interchange' metadata)")
        head: list[tuple[str, str, Any]] = [("metadata", m.name, dict(m.metadata))
                                            for m in reader.metadata if m.name != "status"]
        head += [("attachment", a.name, a.data) for a in reader.attachments]
        blocks = []
        for marker, messages in reader.blocks:
            block = Block(marker.get("kind", "message"), marker.get("run", ""),
                          json.loads(marker.get("position", "[0]")))
            for schema, channel, message in messages:
                block.messages.append(BlockMessage(
                    channel.topic, kinds.get(schema.name if schema else "", "result"),
                    tuple(sorted(channel.metadata.items())), message.log_time, message.data))
            blocks.append(block)
        status = dict(metadata["status"])
        runs = [b.run for b in sorted(blocks, key=lambda b: b.position) if b.kind == "run"]
        if status.get("complete") != "true":
            status = dict(status, complete="false")
            status.update({"finished": json.dumps(runs),
                           "reason": f"recovered from {journal.name}: the run stopped before "
                                     f"it finished ({len(runs)} run(s) finished)"})
        _write_archive(output, head, blocks, status,
                       reader.header.library if reader.header is not None else None)
        return {"journal": str(journal), "archive": str(output), "runs": runs,
                "blocks": len(blocks), "complete": status.get("complete") == "true",
                "stopped": reader.stopped}

    return _guarded(journal, consume)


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
    """Summary of an archive: status, metadata, topics with message counts, attachments, and
    whether the file itself is finished (``file_finished``: false for a journal, or a file cut
    short, even after its run's status)."""
    info = read_archive(path, summarise)
    return {"file": str(path), **info, "file_finished": is_finished(path)}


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
    info = archive_info(path)
    available = sorted(t for t in info["topics"] if t.endswith("/trajectory"))
    raise InterchangeError(f"{path}: no trajectory for scenario {scenario!r} on backend "
                           f"{backend!r}; archived: "
                           + (", ".join(t.split("/")[2] + "/" + t.split("/")[3]
                                        for t in available) or "none")
                           + ("" if info["complete"] else
                              f" (the archive is not complete: {info['reason']})"))
