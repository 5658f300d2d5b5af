"""Measured shots from a launch monitor's CSV export (``interchange shots import``;
docs/fitting.md, "Shots from a CSV").

The header row names the columns; the column map (``data/columns.toml``, extendable by the
user's TOML of the same form) says which header is which shot field. A column's unit comes
from its header (``Club Speed [mph]``, ``Ball Speed (m/s)``), from a units row right under the
header (``[mph]``, ``mph``), or from ``--units`` (imperial: mph and inches; metric: m/s and
mm). Unmapped columns are reported as ignored; a shot missing a required field, a value that
is not a number and a unit that is not known are refused, naming the row and the column.
"""

from __future__ import annotations

import csv
import io
import re
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from interchange.errors import InterchangeError
from interchange.wire.jsonio import check_file_size

__all__ = ["ColumnMap", "column_map", "import_shots", "ImportedShots", "UNITS", "MAX_CSV_BYTES",
           "session_with_shots"]

MAX_CSV_BYTES = 50 * 1024 * 1024
#: Accepted units of each kind and their factor to the session's unit.
UNITS = {
    "speed": {"mph": 0.44704, "m/s": 1.0, "mps": 1.0, "km/h": 1 / 3.6, "kph": 1 / 3.6},
    "angle": {"deg": 1.0, "°": 1.0, "degrees": 1.0},
    "length": {"mm": 1.0, "in": 25.4, "inch": 25.4, "cm": 10.0},
    "spin": {"rpm": 1.0},
}
_DEFAULT_UNIT = {"imperial": {"speed": "mph", "angle": "deg", "length": "in", "spin": "rpm"},
                 "metric": {"speed": "m/s", "angle": "deg", "length": "mm", "spin": "rpm"}}
_UNIT_IN_HEADER = re.compile(r"^(.*?)\s*[\[(]\s*([^\])]+?)\s*[\])]\s*$")


def _key(header: str) -> str:
    return re.sub(r"[\s._\-]+", "", header).lower()


@dataclass(frozen=True)
class Field:
    name: str
    kind: str
    required: bool
    sign: float


@dataclass(frozen=True)
class ColumnMap:
    fields: dict[str, Field]
    headers: dict[str, str]   # normalised header → field name


def _read_map(text: str, source: str, into: dict[str, Any]) -> None:
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InterchangeError(f"{source}: not TOML: {exc}") from None
    fields = table.get("fields")
    if not isinstance(fields, dict):
        raise InterchangeError(f"{source}: /fields: must be a table of shot fields")
    for name, spec in fields.items():
        where = f"{source}: /fields/{name}"
        if not isinstance(spec, dict):
            raise InterchangeError(f"{where}: must be a table")
        entry = into.setdefault(name, {"kind": None, "required": False, "sign": 1.0,
                                       "headers": []})
        for key, value in spec.items():
            if key == "headers":
                if not (isinstance(value, list) and all(isinstance(h, str) for h in value)):
                    raise InterchangeError(f"{where}/headers: must be a list of strings")
                entry["headers"] += value
            elif key == "kind":
                if entry["kind"] is not None and value != entry["kind"]:
                    raise InterchangeError(f"{where}/kind: {name} is a {entry['kind']}")
                if value not in UNITS:
                    raise InterchangeError(f"{where}/kind: must be one of {', '.join(UNITS)}")
                entry["kind"] = value
            elif key == "required" and isinstance(value, bool):
                if entry["required"] and not value:
                    raise InterchangeError(f"{where}/required: the session requires {name}; it "
                                           f"cannot be made optional")
                entry["required"] = value
            elif key == "sign" and value in (1, -1):
                entry["sign"] = float(value)
            else:
                raise InterchangeError(f"{where}/{key}: unknown key or bad value {value!r}")
        if entry["kind"] is None:
            raise InterchangeError(f"{where}/kind: is required for a new field")


def column_map(user_map: str | Path | None = None) -> ColumnMap:
    """The bundled column map, extended by ``user_map``."""
    entries: dict[str, Any] = {}
    bundled = resources.files("interchange.fitting.data").joinpath("columns.toml")
    _read_map(bundled.read_text(encoding="utf-8"), "<bundled columns.toml>", entries)
    if user_map is not None:
        path = Path(user_map)
        if not path.is_file():
            raise InterchangeError(f"{path}: no such file")
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise InterchangeError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})"
                                   ) from None
        _read_map(text, str(path), entries)
    fields = {n: Field(n, e["kind"], e["required"], e["sign"]) for n, e in entries.items()}
    headers = {}
    for name, e in entries.items():
        for h in e["headers"]:
            headers[_key(h)] = name
    return ColumnMap(fields, headers)


@dataclass(frozen=True)
class ImportedShots:
    shots: list[dict[str, Any]]
    columns: dict[str, dict[str, str]]   # header → field, unit
    ignored: list[str]


def _unit_row(row: list[str]) -> bool:
    """A units row: every non-empty cell bracketed (``[mph]``, ``[%]``, ``[]``), or every
    non-empty cell a known unit."""
    cells = [c.strip() for c in row if c.strip()]
    if cells and all(c.startswith("[") and c.endswith("]") for c in cells):
        return True
    known = {u for kind in UNITS.values() for u in kind}
    return bool(cells) and all(c.strip("()").strip().lower() in known for c in cells)


def import_shots(path: str | Path, units: str | None = None,
                 user_map: str | Path | None = None) -> ImportedShots:
    """The shots of the CSV at ``path`` (module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise InterchangeError(f"{path}: no such file")
    check_file_size(path, MAX_CSV_BYTES, "CSV file")
    mapping = column_map(user_map)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InterchangeError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})"
                               ) from None
    rows = [r for r in csv.reader(io.StringIO(text)) if any(c.strip() for c in r)]
    if not rows:
        raise InterchangeError(f"{path}: no header row")
    header, data, first_line = rows[0], rows[1:], 2
    unit_cells = [""] * len(header)
    if data and _unit_row(data[0]):
        unit_cells, data, first_line = data[0], data[1:], 3
    columns: dict[int, tuple[Field, float, str]] = {}
    report, ignored = {}, []
    for j, raw in enumerate(header):
        match = _UNIT_IN_HEADER.match(raw.strip())
        name, unit = (match.group(1), match.group(2)) if match else (raw.strip(), "")
        if not unit and j < len(unit_cells):
            unit = unit_cells[j].strip().strip("[]()").strip()
        field = mapping.fields.get(mapping.headers.get(_key(name), ""))
        if field is None:
            ignored.append(raw)
            continue
        if any(f is field for f, _, _ in columns.values()):
            raise InterchangeError(f"{path}: column {j + 1} ({raw!r}): a second column for "
                                   f"{field.name}")
        if not unit:
            if units is None:
                raise InterchangeError(f"{path}: column {j + 1} ({raw!r}): no unit in the header "
                                       f"or a units row; give --units imperial|metric")
            unit = _DEFAULT_UNIT[units][field.kind]
        factor = UNITS[field.kind].get(unit.lower())
        if factor is None:
            raise InterchangeError(f"{path}: column {j + 1} ({raw!r}): unit {unit!r} is not a "
                                   f"{field.kind} unit ({', '.join(UNITS[field.kind])})")
        columns[j] = (field, factor * field.sign, raw)
        report[raw] = {"field": field.name, "unit": unit}
    mapped = {f.name for f, _, _ in columns.values()}
    missing = [f.name for f in mapping.fields.values() if f.required and f.name not in mapped]
    if missing:
        raise InterchangeError(f"{path}: no column for {', '.join(missing)} (headers: "
                               f"{', '.join(header)}; extend the map with --columns)")
    if not data:
        raise InterchangeError(f"{path}: no shots under the header")
    shots = []
    for i, row in enumerate(data):
        line = first_line + i
        values: dict[str, float] = {}
        for j, (field, factor, raw) in columns.items():
            cell = row[j].strip() if j < len(row) else ""
            if not cell:
                if field.required:
                    raise InterchangeError(f"{path}: row {i + 1} (line {line}), column {j + 1} "
                                           f"({raw!r}): {field.name} is missing")
                continue
            if "," in cell:
                raise InterchangeError(f"{path}: row {i + 1} (line {line}), column {j + 1} "
                                       f"({raw!r}): {cell!r} has a comma, which is either a "
                                       f"thousands separator or a decimal comma; export the "
                                       f"numbers without separators and with a decimal point")
            try:
                value = float(cell)
            except ValueError:
                raise InterchangeError(f"{path}: row {i + 1} (line {line}), column {j + 1} "
                                       f"({raw!r}): {cell!r} is not a number") from None
            if value != value or value in (float("inf"), float("-inf")):
                raise InterchangeError(f"{path}: row {i + 1} (line {line}), column {j + 1} "
                                       f"({raw!r}): {cell!r} is not a finite number")
            values[field.name] = value * factor
        shot = {k: values[k] for k in ("clubhead_speed_mps", "attack_angle_deg", "club_path_deg",
                                       "face_angle_deg", "dynamic_loft_deg")}
        shot["impact_location_face_mm"] = {"horizontal_toe_heel": values["impact_toe_mm"],
                                           "vertical_high_low": values["impact_high_mm"]}
        for k in ("ball_speed_mps", "launch_angle_deg", "launch_direction_deg", "spin_rate_rpm",
                  "spin_axis_tilt_deg"):
            if k in values:
                shot[k] = values[k]
        shots.append(shot)
    return ImportedShots(shots, report, ignored)


def session_with_shots(session_path: str | Path, shots: list[dict[str, Any]]) -> dict[str, Any]:
    """The session at ``session_path`` with its shots replaced, validated as a session."""
    from interchange import wire
    from interchange.wire.jsonio import read_json_file
    session = read_json_file(Path(session_path))
    if not isinstance(session, dict):
        raise InterchangeError(f"{session_path}: not a JSON object")
    session["shots"] = shots
    wire.from_json(session, f"{session_path} with the imported shots")
    return session
