"""C3D (read and written with ezc3d): virtual markers, analog channels and a parameter group.

* **Points** (markers, ``POINT:UNITS`` mm, in the world frame W: Z up): ``head_cg`` (the
  samples' own positions) and, from the generalised coordinates by engine-free forward
  kinematics, ``face_centre``, ``grip_point`` and the shaft nodes ``node_0`` … ``node_N`` (the
  origins of the bodies ``segment_1`` … ``segment_N`` and ``head``). Without coordinates only
  ``head_cg`` can be placed; the others are reported lost.
* **Analog channels**, one sample per frame (``ANALOG:RATE`` = ``POINT:RATE``, scale 1, offset
  0), labelled with the table's column names (:mod:`interchange.convert.table`) and their units
  in ``ANALOG:UNITS``: every column except the position (carried by ``head_cg``), so ``time_s``,
  the orientation, the twist, the deflection and the ``q_``/``qd_``/``u_`` coordinates.
* **Parameter group** ``INTERCHANGE``: ``FORMAT``, ``WIRE_VERSION``, ``SCHEMA``,
  ``ENGINE_METADATA``, ``REFERENCE_FRAMES`` and ``EXTENSIONS``, each the JSON of the document's
  field (ASCII) in strings of at most 255 characters, spilled into ``NAME_2``, ``NAME_3`` … past
  100 strings (a parameter's record must stay under 32 KiB).

C3D frames are uniform in time (``POINT:RATE``, from the median sample interval) and start at
frame 1; the samples' own times, negative before impact and with the impact sample off the grid,
are the ``time_s`` channel. C3D stores float32: every number of the samples and coordinates is
rounded to float32 (relative error ≤ 2⁻²⁴ ≈ 6.0e-8; a marker's mm value, then ÷ 1000), which the
conversion reports as lost; the metadata are exact.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any

import ezc3d
import numpy as np

from interchange.atomic_io import atomic_write_bytes
from interchange.convert.formats import Report
from interchange.convert.table import (
    METADATA_KEYS,
    POSITION_COLUMNS,
    TABLE_VERSION,
    Table,
    table_of,
    trajectory_of,
)
from interchange.convert.table import table_error as _fail
from interchange.errors import InterchangeError
from interchange.multibody.kinematics import body_poses, frame_poses
from interchange.trajectories.coordinates import has_coordinates, read_coordinates
from interchange.wire.jsonio import MAX_DOCUMENT_BYTES, check_file_size, parse_json
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory

__all__ = ["read", "write", "marker_positions_m", "GROUP", "HEAD_CG", "FLOAT32_RELATIVE"]

GROUP = "INTERCHANGE"
HEAD_CG = "head_cg"
#: The largest relative rounding of a float32 (half its unit in the last place).
FLOAT32_RELATIVE = 2.0 ** -24
_FRAMES = ("face_centre", "grip_point")
_UNITS_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}
_PARAMS = {k: k.lstrip("$").upper() for k in ("format", *METADATA_KEYS)}
_CHUNK, _PER_PARAMETER = 255, 100
#: C3D's header counts frames in 16 bits; ezc3d writes ANALOG:USED in 8.
MAX_FRAMES, MAX_ANALOG_CHANNELS = 65535, 255
_UNITS_C3D = {"N·m": "N.m"}


def _chunks(text: str) -> list[str]:
    """``text`` in pieces of ≤ 255 characters, none ending in a space (C3D pads strings with
    spaces, and readers strip them)."""
    out, i = [], 0
    while i < len(text):
        piece = text[i:i + _CHUNK]
        cut = len(piece.rstrip(" ")) if i + _CHUNK < len(text) else len(piece)
        if cut == 0:
            raise InterchangeError("C3D: metadata with a run of 255 spaces cannot be stored")
        out.append(piece[:cut])
        i += cut
    return out or [""]


def _put_text(c3d: Any, name: str, text: str) -> None:
    pieces = _chunks(text)
    for k in range(0, len(pieces), _PER_PARAMETER):
        param = name if k == 0 else f"{name}_{k // _PER_PARAMETER + 1}"
        c3d.add_parameter(GROUP, param, pieces[k:k + _PER_PARAMETER])


def _get_text(group: dict[str, Any], name: str, source: str = "<c3d>") -> str | None:
    """A text parameter written by :func:`_put_text` (its strings joined, continued in NAME_2,
    NAME_3, …); a parameter holding anything but strings is refused."""
    if name not in group:
        return None
    parts, k = [], 1
    while (param := name if k == 1 else f"{name}_{k}") in group:
        value = group[param]["value"]
        value = [value] if isinstance(value, str) else list(value)
        if not all(isinstance(v, str) for v in value):
            raise _fail(source, f"{GROUP}:{param}", "must hold text (a C3D written by "
                        "interchange convert)", value[:3])
        parts += value
        k += 1
    return "".join(parts)


def marker_positions_m(trajectory: DeliveryTrajectory, source: str
                       ) -> tuple[list[str], np.ndarray]:
    """Marker labels and positions (samples × markers × 3, m, W): ``head_cg`` from the samples,
    the rest by forward kinematics when the trajectory carries coordinates."""
    head = np.array([s.cg_position_in_world_m for s in trajectory.samples])
    if not has_coordinates(trajectory):
        return [HEAD_CG], head[:, None, :]
    coords = read_coordinates(trajectory, source)
    tree = coords.tree
    bodies = [tree.body_index(f"segment_{j + 1}") for j in range(coords.segments)]
    bodies.append(tree.body_index("head"))
    labels = [HEAD_CG, *_FRAMES, *(f"node_{j}" for j in range(len(bodies)))]
    out = np.empty((len(head), len(labels), 3))
    out[:, 0] = head
    for k, q in enumerate(coords.positions_rad):
        poses = body_poses(tree, q)
        frames = frame_poses(tree, poses, list(_FRAMES))
        out[k, 1:1 + len(_FRAMES)] = [frames[f].translation for f in _FRAMES]
        out[k, 1 + len(_FRAMES):] = [poses[b].translation for b in bodies]
    return labels, out


def _rate_hz(times: np.ndarray) -> tuple[float, int]:
    """The frame rate (from the median interval) and how many samples are off its grid."""
    if len(times) < 2:
        return 1.0, 0
    dt = float(np.median(np.diff(times)))
    grid = times[0] + dt * np.arange(len(times))
    return 1.0 / dt, int(np.sum(np.abs(times - grid) > 1e-9 + 1e-6 * dt))


def write(trajectory: DeliveryTrajectory, path: Path, run: str | None = None) -> Report:
    table = table_of(trajectory)
    labels, markers = marker_positions_m(trajectory, str(path))
    report = Report(lost=["precision: C3D stores float32, so every sample value and coordinate "
                          f"is rounded to float32 (relative ≤ 2^-24 ≈ {FLOAT32_RELATIVE:.1e}; "
                          "markers in mm); the metadata are exact"])
    if labels == [HEAD_CG]:
        report.lost.append("markers face_centre, grip_point and the shaft nodes: the trajectory "
                           "carries no generalised coordinates to place them (only head_cg)")
    times = table.column("time_s")
    if np.any(np.diff(times.astype(np.float32)) <= 0):
        raise InterchangeError(f"{path}: the sample times are not strictly increasing in "
                               "float32, which C3D stores: too close for this format")
    rate, off_grid = _rate_hz(times)
    if off_grid:
        report.notes.append(f"C3D frames are uniform at {rate:.6g} Hz from frame 1; {off_grid} "
                            "sample(s) lie off that grid (a swing's last, at impact) and every "
                            "sample's own time is the analog channel time_s")
    analog = [i for i, c in enumerate(table.columns) if c not in POSITION_COLUMNS]
    if table.rows > MAX_FRAMES or len(analog) > MAX_ANALOG_CHANNELS:
        raise InterchangeError(
            f"{path}: C3D holds at most {MAX_FRAMES} frames and {MAX_ANALOG_CHANNELS} analog "
            f"channels (16- and 8-bit counts); this trajectory needs {table.rows} frames and "
            f"{len(analog)} channels: convert to another format, or sample it more coarsely / "
            "with fewer shaft segments")
    c3d = ezc3d.c3d()
    point = c3d["parameters"]["POINT"]
    point["RATE"]["value"] = [rate]
    point["UNITS"]["value"] = ["mm"]
    point["LABELS"]["value"] = tuple(labels)
    point["DESCRIPTIONS"]["value"] = tuple(
        "head CG (the samples' positions)" if m == HEAD_CG else f"{m} (forward kinematics)"
        for m in labels)
    points = np.ones((4, len(labels), table.rows))
    points[:3] = np.transpose(markers * 1e3, (2, 1, 0))
    c3d["data"]["points"] = points
    ana = c3d["parameters"]["ANALOG"]
    ana["RATE"]["value"] = [rate]
    ana["LABELS"]["value"] = tuple(table.columns[i] for i in analog)
    ana["DESCRIPTIONS"]["value"] = tuple(table.columns[i] for i in analog)
    ana["UNITS"]["value"] = tuple(_UNITS_C3D.get(table.units[i], table.units[i])
                                  for i in analog)
    ana["SCALE"]["value"] = [1.0] * len(analog)
    ana["OFFSET"]["value"] = [0] * len(analog)
    ana["GEN_SCALE"]["value"] = [1.0]
    c3d["data"]["analogs"] = table.values[:, analog].T[None, :, :].copy()
    meta = {"format": TABLE_VERSION, **table.metadata}
    for key, param in _PARAMS.items():
        if key in meta:
            _put_text(c3d, param, json.dumps(meta[key], ensure_ascii=True,
                                             separators=(",", ":"), allow_nan=False))
    with tempfile.TemporaryDirectory(prefix="interchange-c3d-") as tmp:
        scratch = Path(tmp) / "out.c3d"
        try:
            c3d.write(str(scratch))
        except Exception as exc:  # ezc3d raises RuntimeError, ValueError, …
            raise InterchangeError(f"{path}: ezc3d cannot write this trajectory "
                                   f"({type(exc).__name__}: {exc})") from None
        _check_written(scratch, path, table.rows, len(labels), len(analog))
        atomic_write_bytes(path, scratch.read_bytes())
    return report


def _check_written(scratch: Path, path: Path, frames: int, markers: int, channels: int) -> None:
    """Read the written file back with ezc3d before it is moved into place: a file a reader
    would refuse or truncate is never delivered."""
    try:
        back = ezc3d.c3d(str(scratch))
        shape = (back["data"]["points"].shape[1:], back["data"]["analogs"].shape[1:])
    except Exception as exc:  # ezc3d raises RuntimeError, ValueError, …
        raise InterchangeError(f"{path}: ezc3d cannot read back the file it wrote "
                               f"({type(exc).__name__}: {exc})") from None
    if shape != ((markers, frames), (channels, frames)):
        raise InterchangeError(f"{path}: ezc3d reads back {shape} (markers, frames) and "
                               f"(channels, frames), not {((markers, frames), (channels, frames))}")


def _labels(params: dict[str, Any], group: str) -> list[str]:
    value = params.get(group, {}).get("LABELS", {}).get("value", [])
    return [value] if isinstance(value, str) else [str(x).strip() for x in value]


def read(path: Path, run: str | None = None) -> tuple[DeliveryTrajectory, Report]:
    source = str(path)
    check_file_size(path, MAX_DOCUMENT_BYTES, "C3D file")
    try:
        c3d = ezc3d.c3d(source)
    except Exception as exc:  # ezc3d raises OSError, RuntimeError, …
        raise InterchangeError(f"{path}: not a readable C3D file ({type(exc).__name__}: "
                               f"{exc})") from None
    params = c3d["parameters"]
    markers = _labels(params, "POINT")
    if HEAD_CG not in markers:
        raise _fail(source, "POINT:LABELS", f"must include the marker {HEAD_CG!r} (a C3D written "
                    "by interchange convert)", markers)
    group = params.get(GROUP)
    if group is None or _get_text(group, "FORMAT", source) is None:
        raise _fail(source, f"{GROUP}:FORMAT", "required parameter (a C3D written by "
                    "interchange convert)", sorted(k for k in params if not k.startswith("__")))
    metadata = {key: parse_json(text, f"{source}: parameter {GROUP}:{param}")
                for key, param in _PARAMS.items()
                if (text := _get_text(group, param, source)) is not None}
    if metadata.pop("format") != TABLE_VERSION:
        raise _fail(source, f"{GROUP}:FORMAT", f"must be {TABLE_VERSION!r}",
                    _get_text(group, "FORMAT", source))
    unit = params["POINT"].get("UNITS", {}).get("value", ["mm"])
    unit = (unit if isinstance(unit, str) else (list(unit) or ["mm"])[0]).strip()
    if unit not in _UNITS_M:
        raise _fail(source, "POINT:UNITS", f"must be one of {', '.join(_UNITS_M)}", unit)
    points = np.asarray(c3d["data"]["points"], float)
    head = points[:3, markers.index(HEAD_CG), :].T * _UNITS_M[unit]
    channels = _labels(params, "ANALOG")
    analogs = np.asarray(c3d["data"]["analogs"], float)
    frames = head.shape[0]
    if analogs.size and analogs.shape[2] != frames:
        raise _fail(source, "ANALOG:RATE", "must equal POINT:RATE (one analog sample per frame)",
                    f"{analogs.shape[2]} analog samples for {frames} frames")
    values = analogs[0].T if analogs.size else np.empty((frames, 0))
    if "time_s" not in channels:
        raise _fail(source, "ANALOG:LABELS/time_s", "required channel missing (the samples' "
                    "times)", channels)
    order = [channels.index("time_s")] + [i for i, c in enumerate(channels) if c != "time_s"]
    columns = ("time_s",) + POSITION_COLUMNS + tuple(channels[i] for i in order[1:])
    values = values[:, order]
    table = Table(columns, ("",) * len(columns),
                  np.hstack([values[:, :1], head, values[:, 1:]]), metadata)
    trajectory = trajectory_of(table, source, "ANALOG:LABELS")
    derived = [m for m in markers if m != HEAD_CG]
    notes = ([f"markers {', '.join(derived)} not read: forward kinematics of the coordinates "
              "places them"] if derived else [])
    return trajectory, Report(notes=notes)
