"""OpenSim Storage (``.sto``, version 1): the table of :mod:`interchange.convert.table`,
tab-separated, readable by OpenSim's ``TimeSeriesTable`` / ``STOFileAdapter``.

OpenSim names the time column ``time`` (seconds; the table's ``time_s``); every other column
keeps its table name. Numbers are shortest round-trip reprs (OpenSim parses them to the same
doubles), the held inputs' last row is ``NaN``. The metadata are header lines
``interchange.KEY=JSON`` that OpenSim keeps as table metadata: OpenSim splits a header line at
its *last* ``=``, so the JSON is written ASCII-only with every ``=`` escaped as ``\\u003d``
(JSON's own escape; ``=`` occurs only inside strings), which reads back as the same JSON.
Layout::

    delivery-trajectory
    version=1
    nRows=1337
    nColumns=63
    inDegrees=no
    interchange.format="interchange/trajectory-table/v1"
    interchange.wire_version="swing-sim/delivery-trajectory/v1"
    interchange.engine_metadata={...}
    ...
    endheader
    time<TAB>position_world_x_m<TAB>...
"""

from __future__ import annotations

import json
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

__all__ = ["read", "write", "sto_text", "table_of_sto", "TIME_COLUMN", "PREFIX"]

TIME_COLUMN = "time"
PREFIX = "interchange."
_NAME = "delivery-trajectory"
# '$schema' as a key: OpenSim keeps it, but a plain name reads better in its metadata.
_KEYS = {k: k.lstrip("$") for k in ("format", *METADATA_KEYS)}


def _json(value: Any) -> str:
    return json.dumps(value, ensure_ascii=True, separators=(",", ":"),
                      allow_nan=False).replace("=", "\\u003d")


def sto_text(table: Table) -> str:
    meta = {"format": TABLE_VERSION, **table.metadata}
    lines = [_NAME, "version=1", f"nRows={table.rows}", f"nColumns={len(table.columns)}",
             "inDegrees=no"]
    lines += [f"{PREFIX}{_KEYS[k]}={_json(meta[k])}" for k in _KEYS if k in meta]
    lines += ["endheader", "\t".join((TIME_COLUMN,) + table.columns[1:])]
    lines += ["\t".join("NaN" if v != v else number_text(v) for v in row)
              for row in table.values.tolist()]
    return "\n".join(lines) + "\n"


def table_of_sto(text: str, source: str) -> Table:
    """The table of a .sto text in this layout; errors name the line and the column."""
    lines = text.split("\n")
    try:
        end = next(i for i, line in enumerate(lines) if line.strip() == "endheader")
    except StopIteration:
        raise _fail(source, "header", "must end with an 'endheader' line (OpenSim Storage)",
                    lines[0][:60] if lines else "") from None
    header = {}
    for line in lines[1:end]:
        key, sep, value = line.rstrip("\r").partition("=")
        if sep:
            header[key.strip()] = value
    by_name = {v: k for k, v in _KEYS.items()}
    metadata = {by_name[k[len(PREFIX):]]: parse_json(v, f"{source}: header {k}")
                for k, v in header.items() if k.startswith(PREFIX) and k[len(PREFIX):] in by_name}
    if metadata.pop("format", None) != TABLE_VERSION:
        raise _fail(source, f"header {PREFIX}format", f"must be \"{TABLE_VERSION}\" (a .sto "
                    "written by interchange convert)", header.get(PREFIX + "format"))
    require_metadata(metadata, source, lambda key: f"header {PREFIX}{_KEYS[key]}")
    rows = [line.rstrip("\r") for line in lines[end + 1:] if line.strip()]
    if not rows:
        raise _fail(source, f"line {end + 2}", "must be the column labels", None)
    columns = tuple(rows[0].split("\t"))
    if columns[0] != TIME_COLUMN:
        raise _fail(source, f"line {end + 2}", f"the first column must be {TIME_COLUMN!r}",
                    columns[0])
    columns = ("time_s",) + columns[1:]
    values = parse_rows([row.split("\t") for row in rows[1:]], columns, source, end + 2)
    if header.get("nRows", "").strip() not in ("", str(len(values))):
        raise _fail(source, "header nRows", f"must be the {len(values)} rows the file holds",
                    header["nRows"])
    return Table(columns, ("",) * len(columns), values, metadata)


def read(path: Path, run: str | None = None) -> tuple[DeliveryTrajectory, Report]:
    return read_table_file(path, table_of_sto, "OpenSim Storage file")


def write(trajectory: DeliveryTrajectory, path: Path, run: str | None = None) -> Report:
    return write_table_file(trajectory, path, sto_text, "ascii")
