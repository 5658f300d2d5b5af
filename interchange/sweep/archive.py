"""A sweep archived to MCAP: the spec and every document it names as attachments, the versions
and the inputs' SHA-256 as metadata, and one JSON message per row on ``/sweep/row`` (its schema
generated from the table's columns, with their units), at log time = the row's number in
nanoseconds. Written in memory and then atomically; the same rows give the same bytes.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

from interchange.atomic_io import atomic_write_bytes
from interchange.sweep.spec import SweepSpec
from interchange.sweep.table import Column, table_json

__all__ = ["write_sweep_archive", "row_schema"]

ROW_TOPIC = "/sweep/row"


def row_schema(columns: tuple[Column, ...]) -> dict[str, Any]:
    """The JSON Schema of one row message: each column typed, its unit in its description."""
    types = {"int64": {"type": "integer"}, "float64": {"type": ["number", "null"]},
             "string": {"type": ["string", "null"]}}
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "interchange sweep row", "type": "object", "additionalProperties": False,
            "required": [c.name for c in columns],
            "properties": {c.name: {**types[c.dtype], "description": c.description
                                    + (f" [{c.unit}]" if c.unit else "")} for c in columns}}


def _json(value: Any) -> bytes:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False).encode()


def write_sweep_archive(path: str | Path, spec: SweepSpec, rows: list[dict[str, Any]],
                        columns: tuple[Column, ...], metadata: dict[str, str]) -> Path:
    from mcap.writer import CompressionType, Writer

    buffer = io.BytesIO()
    writer = Writer(buffer, compression=CompressionType.ZSTD)
    writer.start(profile="interchange", library="interchange sweep")
    writer.add_metadata("sweep", dict(sorted(metadata.items())))
    writer.add_metadata("inputs", spec.inputs_sha256())
    writer.add_attachment(create_time=0, log_time=0, name=f"spec:{Path(spec.source).name}",
                          media_type="application/octet-stream", data=spec.raw)
    writer.add_attachment(create_time=0, log_time=0, name="baseline",
                          media_type="application/json", data=spec.baseline_bytes)
    writer.add_attachment(create_time=0, log_time=0, name="player",
                          media_type="application/json", data=spec.player_bytes)
    for name, data in sorted(spec.shaft_bytes.items()):
        writer.add_attachment(create_time=0, log_time=0, name=f"shaft:{name}",
                              media_type="application/json", data=data)
    schema = writer.register_schema(name="interchange/sweep-row", encoding="jsonschema",
                                    data=_json(row_schema(columns)))
    channel = writer.register_channel(topic=ROW_TOPIC, message_encoding="json",
                                      schema_id=schema)
    for i, row in enumerate(table_json(rows, columns)["rows"]):
        writer.add_message(channel_id=channel, log_time=i, publish_time=i, data=_json(row),
                           sequence=i)
    writer.finish()
    return atomic_write_bytes(path, buffer.getvalue())
