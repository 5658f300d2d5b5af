"""A delivery trajectory as a table: one row per sample, named columns with a unit in every name,
and the rest of the document as metadata (shared by CSV, .sto and C3D).

The columns, in order (values exactly as the wire JSON holds them, so a format that writes each
number's shortest round-trip repr carries them exactly):

* ``time_s``; ``position_world_{x,y,z}_m`` (head CG in W); ``orientation_{w,x,y,z}_unitless``
  (head frame H in W); ``angular_velocity_world_{x,y,z}_rad_s``;
  ``cg_velocity_world_{x,y,z}_m_s``; ``lead_lag_mm``, ``droop_mm``, ``twist_deg``;
* with generalised coordinates (``extensions.interchange.generalised_coordinates``):
  ``q_<name>_rad`` and ``qd_<name>_rad_s`` for each of the tree's coordinates, and
  ``u_<input>_nm`` for each held input — row k is the torque held from sample k to sample k + 1,
  so the last row has none (NaN here; an empty cell in CSV).

The metadata is the document without its samples, and with the coordinate block's three arrays
replaced by the placeholder :data:`IN_COLUMNS` (key order kept, so the canonical bytes come
back). :func:`trajectory_of` rebuilds the wire JSON and validates it like any document.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from interchange import wire
from interchange.atomic_io import atomic_write_bytes
from interchange.convert.formats import Report
from interchange.errors import DocumentError, InterchangeError, Violation
from interchange.wire.jsonio import MAX_DOCUMENT_BYTES, check_file_size
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory

__all__ = ["table_error", "require_metadata", "parse_rows", "read_table_file",
           "write_table_file",
           "TABLE_VERSION", "IN_COLUMNS", "METADATA_KEYS", "Table", "table_of", "trajectory_of",
           "sample_columns", "coordinate_columns", "POSITION_COLUMNS", "read_text",
           "number_text"]

#: The layout's name, written in every table file's header.
TABLE_VERSION = "interchange/trajectory-table/v1"
#: The placeholder of a coordinate array carried as columns.
IN_COLUMNS = "(in the table's columns)"
#: The document's top-level fields carried as metadata, in wire order.
METADATA_KEYS = ("$schema", "wire_version", "engine_metadata", "reference_frames", "extensions")
_BLOCK = ("interchange", "generalised_coordinates")
_ARRAYS = ("positions_rad", "velocities_rad_s", "inputs_held_nm")

# (column, unit, path into the wire sample)
_SAMPLE: list[tuple[str, str, tuple[Any, ...]]] = [("time_s", "s", ("time_seconds",))]
_SAMPLE += [(f"position_world_{a}_m", "m", ("position_world_m", i)) for i, a in enumerate("xyz")]
_SAMPLE += [(f"orientation_{a}_unitless", "1", ("orientation_quaternion_wxyz", i))
            for i, a in enumerate("wxyz")]
_SAMPLE += [(f"angular_velocity_world_{a}_rad_s", "rad/s",
             ("twist_se3", "angular_velocity_rad_s", i)) for i, a in enumerate("xyz")]
_SAMPLE += [(f"cg_velocity_world_{a}_m_s", "m/s", ("twist_se3", "linear_velocity_m_s", i))
            for i, a in enumerate("xyz")]
_SAMPLE += [("lead_lag_mm", "mm", ("shaft_deflection_mm", "lead_lag")),
            ("droop_mm", "mm", ("shaft_deflection_mm", "droop")),
            ("twist_deg", "deg", ("shaft_deflection_mm", "twist_deg"))]
POSITION_COLUMNS = tuple(c for c, _u, _p in _SAMPLE if c.startswith("position_world_"))


def sample_columns() -> list[tuple[str, str]]:
    """(name, unit) of the sample's own columns."""
    return [(c, u) for c, u, _p in _SAMPLE]


def coordinate_columns(names: list[str], input_names: list[str]) -> list[tuple[str, str]]:
    """(name, unit) of the coordinate columns for these coordinates and inputs."""
    return ([(f"q_{n}_rad", "rad") for n in names] + [(f"qd_{n}_rad_s", "rad/s") for n in names]
            + [(f"u_{n}_nm", "N·m") for n in input_names])


@dataclass(frozen=True)
class Table:
    """Columns, their units ('' in a table read back: the names carry them), values (samples ×
    columns, float64) and metadata (plain JSON)."""

    columns: tuple[str, ...]
    units: tuple[str, ...]
    values: np.ndarray
    metadata: dict[str, Any]

    @property
    def rows(self) -> int:
        return int(self.values.shape[0])

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.columns.index(name)]


def number_text(value: float) -> str:
    """The shortest text that reads back as the same float64 (Python's repr)."""
    return repr(float(value))


def read_text(path: Path, what: str) -> str:
    """A UTF-8 text file (at most the documents' size limit); errors name the file."""
    check_file_size(path, MAX_DOCUMENT_BYTES, what)
    try:
        return path.read_bytes().decode("utf-8-sig")
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise InterchangeError(f"{path}: not a {what}: not UTF-8 text (byte {exc.start})"
                               ) from None


def _block(extensions: Any) -> dict[str, Any] | None:
    inner = extensions.get(_BLOCK[0]) if isinstance(extensions, Mapping) else None
    block = inner.get(_BLOCK[1]) if isinstance(inner, Mapping) else None
    return block if isinstance(block, dict) else None


def _get(sample: Mapping[str, Any], path: tuple[Any, ...]) -> float:
    value: Any = sample
    for key in path:
        value = value[key]
    return float(value)


def table_of(trajectory: DeliveryTrajectory) -> Table:
    """The table of ``trajectory`` (module docstring); coordinates are taken as stored (the
    readers check them against their model, :mod:`interchange.convert.formats`)."""
    data = wire.to_json(trajectory)
    samples = data["trajectory_samples"]
    n = len(samples)
    columns = sample_columns()
    blocks = [[[_get(s, p) for _c, _u, p in _SAMPLE] for s in samples]]
    metadata = {k: copy.deepcopy(data[k]) for k in METADATA_KEYS if k in data}
    block = _block(metadata.get("extensions"))
    if block is not None:
        names, inputs = list(block["names"]), list(block["input_names"])
        columns += coordinate_columns(names, inputs)
        held = np.asarray(block["inputs_held_nm"], float).reshape(n - 1, len(inputs))
        blocks += [np.asarray(block["positions_rad"], float).reshape(n, len(names)),
                   np.asarray(block["velocities_rad_s"], float).reshape(n, len(names)),
                   np.vstack([held, np.full((1, len(inputs)), np.nan)])]
        for key in _ARRAYS:
            block[key] = IN_COLUMNS
    values = np.hstack([np.asarray(b, float).reshape(n, -1) for b in blocks])
    return Table(tuple(c for c, _u in columns), tuple(u for _c, u in columns), values, metadata)


def table_error(source: str, where: str, constraint: str, value: Any) -> DocumentError:
    """A refused table file: ``where`` is a line, a line and column, or a header key."""
    return DocumentError(source, [Violation(where, constraint, value)])



_fail = table_error


def require_metadata(metadata: Mapping[str, Any], source: str, where) -> None:
    """Refuse a table file whose header lacks a field every trajectory needs; ``where(key)``
    names the header line it would be on."""
    for key in ("wire_version", "engine_metadata", "reference_frames"):
        if key not in metadata:
            raise _fail(source, where(key), "required", "absent")


def parse_rows(rows: list[list[str]], columns: tuple[str, ...], source: str, header_line: int
               ) -> np.ndarray:
    """The numbers of the data rows under the column names on line ``header_line`` (which must
    be unique; ``rows[r]`` is on line ``header_line + 1 + r``); an empty cell or ``NaN`` is NaN
    (the held inputs' last row). Errors name the line and the column."""
    if len(set(columns)) != len(columns):
        dup = next(c for c in columns if columns.count(c) > 1)
        raise _fail(source, f"line {header_line}/{dup}", "column names must be unique", dup)
    first_line = header_line + 1
    values = np.empty((len(rows), len(columns)))
    for r, cells in enumerate(rows):
        line = first_line + r
        if len(cells) != len(columns):
            raise _fail(source, f"line {line}", f"must have {len(columns)} cells",
                              len(cells))
        for c, cell in enumerate(cells):
            try:
                values[r, c] = float(cell) if cell.strip() else np.nan
            except ValueError:
                raise _fail(source, f"line {line}/{columns[c]}", "must be a number",
                                  cell) from None
    if not len(values):
        raise _fail(source, f"line {first_line}", "must hold at least one sample row",
                          None)
    return values


def _sample(row: list[float]) -> dict[str, Any]:
    """The wire sample of one row of the sample columns (in :data:`_SAMPLE` order)."""
    t, px, py, pz, qw, qx, qy, qz, wx, wy, wz, vx, vy, vz, lead, droop, twist = row
    return {"time_seconds": t, "position_world_m": [px, py, pz],
            "orientation_quaternion_wxyz": [qw, qx, qy, qz],
            "twist_se3": {"angular_velocity_rad_s": [wx, wy, wz],
                          "linear_velocity_m_s": [vx, vy, vz]},
            "shaft_deflection_mm": {"lead_lag": lead, "droop": droop, "twist_deg": twist}}


def trajectory_of(table: Table, source: str, where: str = "columns") -> DeliveryTrajectory:
    """The trajectory a table holds, validated (errors name ``source`` and the column; ``where``
    says where the format keeps its column names)."""
    metadata = copy.deepcopy(table.metadata)
    expected = sample_columns()
    block = _block(metadata.get("extensions"))
    if block is not None:
        names, inputs = block.get("names"), block.get("input_names")
        if not (isinstance(names, list) and isinstance(inputs, list)
                and all(isinstance(x, str) for x in names + inputs)):
            raise _fail(source, "/extensions/interchange/generalised_coordinates/names",
                        "must be lists of coordinate and input names", [names, inputs])
        expected += coordinate_columns(names, inputs)
    if len(set(table.columns)) != len(table.columns):
        dup = next(c for c in table.columns if table.columns.count(c) > 1)
        raise _fail(source, f"{where}/{dup}", "column names must be unique", dup)
    present = set(table.columns)
    missing = [c for c, _u in expected if c not in present]
    if missing:
        raise _fail(source, f"{where}/{missing[0]}", f"required column missing ({len(missing)} "
                    f"missing: {', '.join(missing[:6])}{' …' if len(missing) > 6 else ''})",
                    "absent")
    wanted = {c for c, _u in expected}
    extra = [c for c in table.columns if c not in wanted]
    if extra:
        raise _fail(source, f"{where}/{extra[0]}", "unknown column (a misspelt name would "
                    "otherwise be dropped)", extra[0])
    n = table.rows
    index = {c: i for i, c in enumerate(table.columns)}
    finite = np.isfinite(table.values)
    u_columns = {c for c, _u in expected if c.startswith("u_")}
    for c, _u in expected:
        col = finite[:, index[c]]
        rows = col[:-1] if c in u_columns else col
        if not rows.all():
            row = int(np.argmin(rows))
            raise _fail(source, f"{where}/{c}", f"must be a finite number (row {row + 1} of {n})",
                        float(table.values[row, index[c]]))
        if c in u_columns and n and col[-1]:
            raise _fail(source, f"{where}/{c}", f"must be empty in the last row (row {n}): "
                        "inputs are held between samples", float(table.values[-1, index[c]]))
    own = [index[c] for c, _u, _p in _SAMPLE]
    samples = [_sample(row) for row in table.values[:, own].tolist()]
    if block is not None:
        def cols(prefix: str, suffix: str, items: list[str], rows: int) -> list[list[float]]:
            idx = [index[f"{prefix}{x}{suffix}"] for x in items]
            return table.values[:rows, idx].tolist()
        for key, value in (("positions_rad", cols("q_", "_rad", block["names"], n)),
                           ("velocities_rad_s", cols("qd_", "_rad_s", block["names"], n)),
                           ("inputs_held_nm", cols("u_", "_nm", block["input_names"], n - 1))):
            if block.get(key) != IN_COLUMNS:
                raise _fail(source, f"/extensions/interchange/generalised_coordinates/{key}",
                            f"must be the placeholder {IN_COLUMNS!r} (the values are columns)",
                            block.get(key))
            block[key] = value
    data = {k: metadata[k] for k in METADATA_KEYS[:4] if k in metadata}
    data["trajectory_samples"] = samples
    if "extensions" in metadata:
        data["extensions"] = metadata["extensions"]
    document = wire.from_json(data, source)
    if not isinstance(document, DeliveryTrajectory):
        raise _fail(source, "/wire_version", "must be a delivery trajectory",
                    document.wire_version)
    return document


def read_table_file(path: Path, parse, what: str) -> tuple[DeliveryTrajectory, Report]:
    """The trajectory of a table file: ``parse(text, source)`` gives its :class:`Table`."""
    table = parse(read_text(path, what), str(path))
    return trajectory_of(table, str(path), "columns"), Report()


def write_table_file(trajectory: DeliveryTrajectory, path: Path, render, encoding: str
                     ) -> Report:
    """Write the trajectory's table as ``render(table)`` text, atomically (nothing lost)."""
    atomic_write_bytes(path, render(table_of(trajectory)).encode(encoding))
    return Report()
