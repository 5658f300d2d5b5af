"""The sweep's results table: its columns (name, type, unit, what), and writing it as Parquet or
CSV, atomically and byte-for-byte the same for the same rows.

One row per point × engine, sorted by point then by the spec's engine order. Columns come in
groups: the row's identity (point, engine, status, error, input SHA-256, engine version), one
column per parameter, then the groups of the outputs asked for. Numbers are in the units their
names end with (degrees, millimetres, m/s, rpm, metres: the golf units of the wire formats),
converted from SI at this edge only. A failed row has its status ``failed``, its error, and
nulls (empty in CSV) where its results would be. Parquet keeps each column's unit and meaning
in the field's metadata (``unit``, ``description``); CSV has them in its column names.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from interchange.atomic_io import atomic_write_bytes
from interchange.errors import InterchangeError, UsageError

__all__ = ["Column", "OUTPUT_COLUMNS", "IDENTITY_COLUMNS", "columns_for", "write_table",
           "table_json", "TABLE_SUFFIXES"]

TABLE_SUFFIXES = (".parquet", ".csv")


@dataclass(frozen=True)
class Column:
    name: str
    dtype: str  # "int64", "float64" or "string"
    unit: str
    description: str


IDENTITY_COLUMNS = (
    Column("point", "int64", "", "the point's number, from 0 in the spec's order"),
    Column("engine", "string", "", "the engine the point was swung in"),
    Column("status", "string", "", "ok, or failed (see error)"),
    Column("error", "string", "", "why the point failed (empty when ok)"),
    Column("input_sha256", "string", "", "SHA-256 of the row's inputs (the resume cache's key)"),
    Column("engine_version", "string", "", "the engine's version"),
)

#: Each output group's columns: (name, unit, description, SI → unit factor).
_GROUPS: dict[str, tuple[tuple[str, str, str, float], ...]] = {
    "delivery": (
        ("clubhead_speed_m_s", "m/s", "face-centre speed at impact", 1.0),
        ("impact_time_s", "s", "impact time from the top of the backswing", 1.0),
        ("attack_angle_deg", "deg", "attack angle", math.degrees(1.0)),
        ("club_path_deg", "deg", "club path", math.degrees(1.0)),
        ("face_angle_deg", "deg", "face angle", math.degrees(1.0)),
        ("face_to_path_deg", "deg", "face to path", math.degrees(1.0)),
        ("dynamic_loft_deg", "deg", "dynamic loft", math.degrees(1.0)),
        ("dynamic_lie_deg", "deg", "dynamic lie", math.degrees(1.0)),
        ("impact_toe_mm", "mm", "impact point toeward of the face centre", 1e3),
        ("impact_high_mm", "mm", "impact point above the face centre", 1e3),
        ("lead_lag_at_impact_mm", "mm", "shaft lead (+) / lag at impact", 1e3),
        ("droop_at_impact_mm", "mm", "shaft droop at impact", 1e3),
        ("twist_at_impact_deg", "deg", "shaft twist at impact", math.degrees(1.0)),
    ),
    "counterfactual": (
        ("delta_clubhead_speed_m_s", "m/s", "clubhead speed, point − baseline", 1.0),
        ("delta_impact_time_s", "s", "impact time, point − baseline", 1.0),
        ("delta_attack_angle_deg", "deg", "attack angle, point − baseline", math.degrees(1.0)),
        ("delta_club_path_deg", "deg", "club path, point − baseline", math.degrees(1.0)),
        ("delta_face_angle_deg", "deg", "face angle, point − baseline", math.degrees(1.0)),
        ("delta_face_to_path_deg", "deg", "face to path, point − baseline", math.degrees(1.0)),
        ("delta_dynamic_loft_deg", "deg", "dynamic loft, point − baseline", math.degrees(1.0)),
        ("delta_dynamic_lie_deg", "deg", "dynamic lie, point − baseline", math.degrees(1.0)),
        ("delta_twist_at_impact_deg", "deg", "shaft twist at impact, point − baseline",
         math.degrees(1.0)),
    ),
    "launch": (
        ("ball_speed_m_s", "m/s", "ball speed", 1.0),
        ("launch_angle_deg", "deg", "vertical launch angle", math.degrees(1.0)),
        ("launch_direction_deg", "deg", "horizontal launch direction", math.degrees(1.0)),
        ("spin_rpm", "rpm", "total spin", 60.0 / (2.0 * math.pi)),
        ("spin_axis_tilt_deg", "deg", "spin axis tilt", math.degrees(1.0)),
    ),
    "carry": (
        ("carry_m", "m", "nominal carry (still air at the standard atmosphere)", 1.0),
        ("lateral_m", "m", "lateral offline at landing", 1.0),
        ("peak_height_m", "m", "apex height", 1.0),
        ("flight_time_s", "s", "flight time", 1.0),
    ),
}

OUTPUT_COLUMNS: dict[str, tuple[Column, ...]] = {
    group: tuple(Column(name, "float64", unit, text) for name, unit, text, _ in cols)
    for group, cols in _GROUPS.items()}

#: SI → column unit, per result column.
FACTORS: dict[str, float] = {name: f for cols in _GROUPS.values() for name, _, _, f in cols}


def parameter_column(name: str, kind: str) -> Column:
    if kind in ("hosel_setting", "shaft"):
        what = "the hosel setting's id" if kind == "hosel_setting" else "the shaft's document"
        return Column(name, "string", "", what)
    unit = {"head_mass_delta_g": "g", "length_delta_mm": "mm", "ei_scale": ""}[kind]
    what = {"head_mass_delta_g": "grams added at the head's CG",
            "length_delta_mm": "millimetres added to the shaft at the butt",
            "ei_scale": "factor on EI over the parameter's section"}[kind]
    return Column(name, "float64", unit, what)


def columns_for(parameters: Iterable[tuple[str, str]], outputs: Iterable[str]
                ) -> tuple[Column, ...]:
    """The table's columns: identity, ``parameters`` ((name, kind) pairs), ``outputs``' groups
    (in the fixed group order)."""
    chosen = set(outputs)
    return (IDENTITY_COLUMNS + tuple(parameter_column(n, k) for n, k in parameters)
            + tuple(c for group, cols in OUTPUT_COLUMNS.items() if group in chosen
                    for c in cols))


def _cell(value: Any, column: Column) -> Any:
    if value is None:
        return None
    if column.dtype == "float64":
        return float(value)
    if column.dtype == "int64":
        return int(value)
    return str(value)


def _csv_bytes(rows: list[dict[str, Any]], columns: tuple[Column, ...]) -> bytes:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([f"{c.name} [{c.unit}]" if c.unit and not c.name.endswith(
        c.unit.replace("/", "_")) else c.name for c in columns])
    for row in rows:
        cells = []
        for c in columns:
            value = _cell(row.get(c.name), c)
            cells.append("" if value is None else repr(value) if isinstance(value, float)
                         else value)
        writer.writerow(cells)
    return out.getvalue().encode("utf-8")


def _parquet_bytes(rows: list[dict[str, Any]], columns: tuple[Column, ...],
                   metadata: dict[str, str]) -> bytes:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise UsageError('Parquet output needs pyarrow: pip install "interchange-golf[scale]" '
                         "(or write -o results.csv)") from None
    types = {"int64": pa.int64(), "float64": pa.float64(), "string": pa.string()}
    fields = [pa.field(c.name, types[c.dtype], nullable=True,
                       metadata={"unit": c.unit, "description": c.description})
              for c in columns]
    schema = pa.schema(fields, metadata=metadata)
    arrays = [pa.array([_cell(r.get(c.name), c) for r in rows], type=types[c.dtype])
              for c in columns]
    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_arrays(arrays, schema=schema), sink, compression="zstd")
    return sink.getvalue().to_pybytes()


def write_table(path: str | Path, rows: list[dict[str, Any]], columns: tuple[Column, ...],
                metadata: dict[str, str]) -> Path:
    """Write ``rows`` as Parquet or CSV (by the suffix), atomically. ``metadata`` (provenance)
    goes into the Parquet schema's metadata; a CSV holds the rows only."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".parquet":
        data = _parquet_bytes(rows, columns, metadata)
    elif suffix == ".csv":
        data = _csv_bytes(rows, columns)
    else:
        raise InterchangeError(f"{path}: results are written as .parquet or .csv")
    return atomic_write_bytes(path, data)


def table_json(rows: list[dict[str, Any]], columns: tuple[Column, ...]) -> dict[str, Any]:
    """The rows and their columns' units as one JSON-able object (``--format json``)."""
    return {"columns": [{"name": c.name, "type": c.dtype, "unit": c.unit,
                         "description": c.description} for c in columns],
            "rows": [{c.name: _cell(r.get(c.name), c) for c in columns} for r in rows]}
