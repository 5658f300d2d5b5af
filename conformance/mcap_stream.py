"""MCAP as a journal: blocks of messages streamed to disk as they are made, readable at any point.

An archive is written twice over (:mod:`interchange.conformance.archive`): first as a *journal*,
``NAME.partial``, that receives each finished piece of work (a *block*: one run's messages, or
one scenario's verdicts) the moment it exists, and then, when the work ends, as the archive
itself, written from the same blocks in their canonical order and moved into place. The journal
is a plain MCAP stream: its header, metadata and attachments first, then each block as its own
chunk(s) followed by a metadata record that marks the block finished (``block``: its kind, its
run and its canonical position) and an ``fsync``. So whatever stops the writer — Ctrl-C, a
crash, ``kill -9``, a power cut — the journal holds every block whose marker reached the disk,
complete; a block cut short has no marker and is ignored.

A journal has no summary section or footer until it is finished. :func:`scan` reads one
record by record, as MCAP's own streaming readers do, stops at the first damaged or missing
byte, and gives what it found through the reader interface the rest of the package uses
(:class:`ScannedArchive`: ``get_header``, ``get_summary``, ``iter_metadata``,
``iter_attachments``, ``iter_messages``). :func:`is_finished` tells a finished MCAP file (one
that ends with the magic after its footer) from a stream that stopped.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

__all__ = ["Block", "BlockMessage", "McapStream", "ScannedArchive", "scan", "is_finished",
           "BLOCK_MARKER", "MAGIC"]

#: MCAP's magic bytes, at the start of every file and the end of a finished one.
MAGIC = b"\x89MCAP0\r\n"

#: The name of the metadata record that follows each block in a journal.
BLOCK_MARKER = "block"


@dataclass(frozen=True)
class BlockMessage:
    """One message of a block: its topic, schema kind and channel metadata, its log time in
    nanoseconds and its encoded bytes."""

    topic: str
    kind: str
    channel_meta: tuple[tuple[str, str], ...]
    log_time_ns: int
    data: bytes


@dataclass
class Block:
    """A unit of finished work: ``kind`` ("run" or "verdicts"), the ``run`` it belongs to
    ("scenario/backend"; the scenario alone for verdicts) and its canonical ``position`` (the
    archive's order: lists of integers compared lexicographically)."""

    kind: str
    run: str
    position: list[int]
    messages: list[BlockMessage] = field(default_factory=list)

    def marker(self) -> dict[str, str]:
        return {"kind": self.kind, "run": self.run, "position": json.dumps(self.position),
                "messages": str(len(self.messages))}


class McapStream:
    """An MCAP writer on an open binary file with the schemas registered up front; messages are
    written by block, each block ending its chunk so that it reaches the file whole."""

    def __init__(self, handle: IO[bytes], schemas: dict[str, tuple[str, bytes]],
                 profile: str, library: str) -> None:
        """``schemas``: kind → (schema name, JSON Schema bytes)."""
        self.handle = handle
        self._writer = Writer(handle, compression=CompressionType.ZSTD)
        self._writer.start(profile=profile, library=library)
        self._schema_ids = {kind: self._writer.register_schema(name=name, encoding="jsonschema",
                                                               data=data)
                            for kind, (name, data) in schemas.items()}
        self._channels: dict[str, int] = {}
        self._sequence = 0

    def add_metadata(self, name: str, values: dict[str, str]) -> None:
        self._writer.add_metadata(name, values)

    def add_attachment(self, name: str, media_type: str, data: bytes) -> None:
        self._writer.add_attachment(create_time=0, log_time=0, name=name,
                                    media_type=media_type, data=data)

    def write(self, messages: Iterable[BlockMessage]) -> None:
        for m in messages:
            channel = self._channels.get(m.topic)
            if channel is None:
                channel = self._channels[m.topic] = self._writer.register_channel(
                    topic=m.topic, message_encoding="json", schema_id=self._schema_ids[m.kind],
                    metadata=dict(m.channel_meta))
            self._sequence += 1
            self._writer.add_message(channel_id=channel, log_time=m.log_time_ns,
                                     publish_time=m.log_time_ns, data=m.data,
                                     sequence=self._sequence)

    def write_block(self, block: Block, durable: bool) -> None:
        """The block's messages, its chunk ended, and its marker (so that a file cut short
        anywhere still gives its whole blocks); ``durable`` (a journal) adds an fsync: once
        this returns, the block survives anything that happens to the process."""
        self.write(block.messages)
        self._writer.flush()
        self._writer.add_metadata(BLOCK_MARKER, block.marker())
        if durable:
            self.handle.flush()
            os.fsync(self.handle.fileno())

    def finish(self) -> None:
        """The summary section and footer; the file flushed to disk (not closed)."""
        self._writer.finish()
        self.handle.flush()
        os.fsync(self.handle.fileno())


def is_finished(path: str | Path) -> bool:
    """Whether the file ends as a finished MCAP file does (its footer and the magic)."""
    path = Path(path)
    size = path.stat().st_size
    if size < 2 * len(MAGIC):
        return False
    with path.open("rb") as handle:
        handle.seek(-len(MAGIC), os.SEEK_END)
        return handle.read(len(MAGIC)) == MAGIC


@dataclass
class ScannedArchive:
    """What a record-by-record read of an MCAP stream found, up to where it stopped.

    ``blocks`` are the journal's finished blocks in file order (their messages as
    (schema, channel, message) triples); ``loose`` the messages after the last marker of a
    stream that reached its footer (all of them, for a finished file without markers); in a
    stream cut short, the messages after the last marker belong to an unfinished block and are
    dropped. ``stopped`` says why the read ended before a
    footer ("" when the stream ended cleanly)."""

    header: Header | None
    metadata: list[Metadata]
    attachments: list[Attachment]
    blocks: list[tuple[dict[str, str], list[tuple[Schema | None, Channel, Message]]]]
    loose: list[tuple[Schema | None, Channel, Message]]
    footer_seen: bool
    stopped: str

    # -- the reader interface of mcap.reader.McapReader that the package uses --------------
    def get_header(self) -> Header:
        if self.header is None:
            raise ValueError("no MCAP header")
        return self.header

    def get_summary(self) -> None:
        return None

    def iter_metadata(self) -> Iterator[Metadata]:
        return iter(self.metadata)

    def iter_attachments(self) -> Iterator[Attachment]:
        return iter(self.attachments)

    def messages(self) -> list[tuple[Schema | None, Channel, Message]]:
        """Every kept message in file order."""
        kept = [m for _marker, block in self.blocks for m in block]
        return kept + self.loose

    def iter_messages(self, topics: Iterable[str] | str | None = None, **_ignored: Any
                      ) -> Iterator[tuple[Schema | None, Channel, Message]]:
        """Messages in log-time order (file order among equal times), as MCAP's readers give
        them; ``topics`` selects."""
        wanted = None if topics is None else ({topics} if isinstance(topics, str)
                                              else set(topics))
        chosen = [m for m in self.messages() if wanted is None or m[1].topic in wanted]
        return iter(sorted(chosen, key=lambda m: m[2].log_time))


def scan(handle: IO[bytes]) -> ScannedArchive:
    """Read an MCAP stream record by record until its footer, its end or its first damaged
    record (module docstring). Raises what MCAP's reader raises when even the magic is wrong."""
    reader = StreamReader(handle, record_size_limit=1 << 31)
    records = reader.records
    header, metadata, attachments = None, [], []
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    blocks: list[tuple[dict[str, str], list]] = []
    pending: list = []
    footer_seen, stopped = False, ""
    first = True
    while True:
        try:
            record = next(records)
        except StopIteration:
            footer_seen = True
            break
        except Exception as exc:  # a stream cut short or damaged: keep what came before
            if first:
                raise
            stopped = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
            break
        first = False
        if isinstance(record, Header):
            header = record
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            channel = channels.get(record.channel_id)
            if channel is not None:
                pending.append((schemas.get(channel.schema_id), channel, record))
        elif isinstance(record, Metadata):
            if record.name == BLOCK_MARKER:
                blocks.append((dict(record.metadata), pending))
                pending = []
            else:
                metadata.append(record)
        elif isinstance(record, Attachment):
            attachments.append(record)
    loose = pending if footer_seen else []  # a stream cut short: its last block is unfinished
    return ScannedArchive(header, metadata, attachments, blocks, loose, footer_seen, stopped)
