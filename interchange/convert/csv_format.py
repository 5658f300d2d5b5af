"""CSV: one row per sample, a unit in every column name (:mod:`interchange.convert.table`), the
metadata in ``# key: JSON`` comment lines above the header row.

Every number is written as its shortest round-trip repr, so JSON → CSV → JSON gives the same
canonical bytes; the format carries everything. Layout::

    # format: "interchange/trajectory-table/v1"
    # wire_version: "swing-sim/delivery-trajectory/v1"
    # engine_metadata: {...}
    # reference_frames: {...}
    # extensions: {...}
    time_s,position_world_x_m,...
    -0.2670768928152867,-1.4494714290139268,...

The held inputs' last row (``u_*_nm``) is an empty cell. UTF-8, ``\\n`` line ends.
"""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path
from typing import Any

from interchange.convert.formats import Report
from interchange.convert.table import (
    METADATA_KEYS,
    TABLE_VERSION,
    Table,
    number_text,
    parse_rows,
    read_table_file,
    require_metadata,
    write_table_file,
)
from interchange.convert.table import table_error as _fail
from interchange.wire.jsonio import parse_json
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory

__all__ = ["read", "write", "csv_text", "table_of_csv"]

_HEADER = re.compile(r"# ([$A-Za-z_]+): (.*)")


def _json(value: Any) -> str:
    return json.dumps(value, ensure_ascii=False, separators=(",", ":"), allow_nan=False)


def csv_text(table: Table) -> str:
    lines = [f"# format: {_json(TABLE_VERSION)}", f"# rows: {table.rows}"]
    lines += [f"# {k}: {_json(table.metadata[k])}" for k in METADATA_KEYS if k in table.metadata]
    lines.append(",".join(table.columns))
    lines += [",".join("" if v != v else number_text(v) for v in row)
              for row in table.values.tolist()]
    return "\n".join(lines) + "\n"


def table_of_csv(text: str, source: str) -> Table:
    """The table of a CSV text written in this layout; errors name the line and the column."""
    lines = text.split("\n")
    metadata: dict[str, Any] = {}
    i = 0
    while i < len(lines) and lines[i].startswith("#"):
        match = _HEADER.fullmatch(lines[i].rstrip("\r"))
        if match is None or match[1] not in ("format", "rows", *METADATA_KEYS):
            raise _fail(source, f"line {i + 1}", "must be '# KEY: JSON' with KEY one of format, "
                        "rows, " + ", ".join(METADATA_KEYS), lines[i][:60])
        metadata[match[1]] = parse_json(match[2], f"{source}: line {i + 1}")
        i += 1
    if metadata.pop("format", None) != TABLE_VERSION:
        raise _fail(source, "line 1", f"must be '# format: \"{TABLE_VERSION}\"' (a CSV written "
                    "by interchange convert)", lines[0][:60] if lines else "")
    require_metadata(metadata, source, lambda key: f"header line '# {key}: …'")
    rows = list(csv.reader(io.StringIO("\n".join(lines[i:]))))
    while rows and not rows[-1]:
        rows.pop()
    if not rows:
        raise _fail(source, f"line {i + 1}", "must be the header row of column names", None)
    columns = tuple(c.strip() for c in rows[0])
    values = parse_rows(rows[1:], columns, source, i + 1)
    if metadata.pop("rows", None) != len(values):  # a file cut at a line end is refused
        raise _fail(source, "header line '# rows: …'", f"must be the {len(values)} sample rows "
                    "the file holds (a truncated file?)", "absent or other")
    return Table(columns, ("",) * len(columns), values, metadata)


def read(path: Path, run: str | None = None) -> tuple[DeliveryTrajectory, Report]:
    return read_table_file(path, table_of_csv, "CSV file")


def write(trajectory: DeliveryTrajectory, path: Path, run: str | None = None) -> Report:
    return write_table_file(trajectory, path, csv_text, "utf-8")
