"""Parts manifests of clubheads (``interchange/head-manifest/v1``, JSON or TOML) as typed specs.

A manifest lists a head's parts — closed meshes with a material or density, cavities cut from
another part, point ballast — with the mesh unit, the head frame (hand, face-normal and up
directions in mesh axes) and the hosel reference point. The JSON Schema
(``schemas/head-manifest.v1.schema.json``) checks types; :func:`parse_manifest` checks how fields
combine, and every problem is reported with the file and JSON pointer. A bare mesh becomes a
one-part manifest through :func:`single_mesh_manifest`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from interchange.errors import DocumentError, Violation
from interchange.head.materials import MATERIALS
from interchange.wire.jsonio import pointer_join, read_json_file, read_toml_file
from interchange.wire.validation import schema_violations

__all__ = ["MANIFEST_VERSION", "LENGTH_UNITS", "PartSpec", "HeadFrameSpec", "Manifest",
           "load_manifest", "parse_manifest", "single_mesh_manifest", "parse_axis",
           "axes_from_option"]

MANIFEST_VERSION = "interchange/head-manifest/v1"

#: Metres per mesh unit.
LENGTH_UNITS: dict[str, float] = {"m": 1.0, "mm": 1e-3, "in": 0.0254}

#: |face_normal · up| allowed after normalisation (axes given to ~6 digits pass).
PERPENDICULAR_TOLERANCE = 1e-6

PartKind = Literal["mesh", "cavity", "point"]
_AXES = {"+x": (1.0, 0.0, 0.0), "-x": (-1.0, 0.0, 0.0), "+y": (0.0, 1.0, 0.0),
         "-y": (0.0, -1.0, 0.0), "+z": (0.0, 0.0, 1.0), "-z": (0.0, 0.0, -1.0)}


@dataclass(frozen=True, eq=False)
class PartSpec:
    """One part. Mesh parts have a density unless free; cavities take their host's density."""

    name: str
    kind: PartKind
    pointer: str
    mesh_path: Path | None = None
    density_kg_m3: float | None = None
    material: str | None = None
    cavity_of: str | None = None
    point_mass_kg: float | None = None
    position_m: np.ndarray | None = None
    free: bool = False


@dataclass(frozen=True, eq=False)
class HeadFrameSpec:
    """Head frame in mesh axes: unit face-normal and up directions, hand, hosel point (m)."""

    hand: Literal["right", "left"] = "right"
    face_normal: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    up: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    hosel_point_m: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Manifest:
    source: str
    units: str
    parts: tuple[PartSpec, ...]
    frame: HeadFrameSpec
    envelope_path: Path | None = None
    #: Which of hand, face_normal, up and hosel_point the manifest states (others defaulted).
    declared: frozenset[str] = frozenset()

    @property
    def metres_per_unit(self) -> float:
        return LENGTH_UNITS[self.units]


def parse_axis(value: Any, what: str) -> np.ndarray:
    """'+x'-style axis or a 3-vector, as a unit vector; ValueError when it has no direction."""
    if isinstance(value, str):
        if value not in _AXES:
            raise ValueError(f"{what} must be one of {', '.join(_AXES)} or x,y,z (got {value!r})")
        return np.array(_AXES[value])
    vector = np.asarray(value, dtype=float)
    norm = float(np.linalg.norm(vector))
    if vector.shape != (3,) or not math.isfinite(norm) or norm == 0.0:
        raise ValueError(f"{what} must be a non-zero 3-vector (got {value!r})")
    return vector / norm


def _read(path: Path) -> Any:
    if path.suffix.lower() == ".toml":
        return read_toml_file(path, "manifest")
    return read_json_file(path)


def load_manifest(path: str | Path) -> Manifest:
    """Read and check a manifest file (``.json`` or ``.toml``)."""
    path = Path(path)
    return parse_manifest(_read(path), str(path), base_dir=path.parent)


def _frame(data: dict[str, Any], source: str, units: float) -> HeadFrameSpec:
    problems: list[Violation] = []
    axes = {}
    for key, default in (("face_normal", "+x"), ("up", "+z")):
        try:
            axes[key] = parse_axis(data.get(key, default), key)
        except ValueError as exc:
            problems.append(Violation(f"/{key}", str(exc), data.get(key)))
    if not problems and abs(float(axes["face_normal"] @ axes["up"])) > PERPENDICULAR_TOLERANCE:
        problems.append(Violation("/up", f"must be perpendicular to face_normal (|cos| ≤ "
                                         f"{PERPENDICULAR_TOLERANCE:g})", data.get("up")))
    if problems:
        raise DocumentError(source, problems)
    hosel = data.get("hosel_point")
    return HeadFrameSpec(hand=data.get("hand", "right"), face_normal=axes["face_normal"],
                         up=axes["up"],
                         hosel_point_m=None if hosel is None else np.asarray(hosel, float) * units)


def _part(item: dict[str, Any], pointer: str, base_dir: Path, units: float,
          problems: list[Violation]) -> PartSpec | None:
    has = {k for k in ("mesh", "material", "density_kg_m3", "cavity_of", "point_mass_g",
                       "position") if k in item}
    free = bool(item.get("free", False))
    name = item["name"]

    def bad(field: str | None, constraint: str) -> None:
        where = pointer if field is None else pointer_join(pointer, field)
        problems.append(Violation(where, constraint, item.get(field) if field else name))

    if "mesh" in has and ({"point_mass_g", "position"} & has):
        bad("position" if "position" in has else "point_mass_g",
            "a part is a mesh or a point mass, not both")
        return None
    if "mesh" in has:
        sources = [k for k in ("material", "density_kg_m3", "cavity_of") if k in has]
        if len(sources) > 1:
            bad(sources[1], f"give one of material, density_kg_m3, cavity_of (also has "
                            f"{sources[0]})")
            return None
        if "cavity_of" in has and free:
            bad("free", "a cavity takes its host's density; mark the host free instead")
            return None
        if not sources and not free:
            bad(None, "a mesh part needs material, density_kg_m3 or cavity_of (or free: true)")
            return None
        if sources and sources[0] != "cavity_of" and free:
            bad("free", f"a free part's density is solved for; remove {sources[0]}")
            return None
        density = None
        if "material" in has:
            if item["material"] not in MATERIALS:
                bad("material", "must be a built-in material: " + ", ".join(sorted(MATERIALS)))
                return None
            density = MATERIALS[item["material"]].density_kg_m3
        elif "density_kg_m3" in has:
            density = float(item["density_kg_m3"])
        return PartSpec(name=name, kind="cavity" if "cavity_of" in has else "mesh",
                        pointer=pointer, mesh_path=base_dir / item["mesh"],
                        density_kg_m3=density, material=item.get("material"),
                        cavity_of=item.get("cavity_of"), free=free)
    if "position" not in has:
        bad(None, "a part needs either mesh or position (a point mass)")
        return None
    extra = sorted(has & {"material", "density_kg_m3", "cavity_of"})
    if extra:
        bad(extra[0], "a point mass has point_mass_g and position only")
        return None
    if ("point_mass_g" in has) == free:
        bad("point_mass_g" if free else None,
            "a point mass needs point_mass_g, unless it is free (then it must not have one)")
        return None
    mass = None if free else float(item["point_mass_g"]) / 1e3
    return PartSpec(name=name, kind="point", pointer=pointer, point_mass_kg=mass,
                    position_m=np.asarray(item["position"], float) * units, free=free)


def parse_manifest(data: Any, source: str, base_dir: Path | None = None) -> Manifest:
    """Check a parsed manifest and build its specs, or raise :class:`DocumentError`."""
    base_dir = Path(".") if base_dir is None else base_dir
    problems = schema_violations(data, MANIFEST_VERSION)
    if problems:
        raise DocumentError(source, problems)
    units = LENGTH_UNITS[data["units"]]
    parts: list[PartSpec] = []
    for index, item in enumerate(data["parts"]):
        spec = _part(item, f"/parts/{index}", base_dir, units, problems)
        if spec is not None:
            parts.append(spec)
    names = [p.name for p in parts]
    for index, p in enumerate(parts):
        if names.count(p.name) > 1 and names.index(p.name) != index:
            problems.append(Violation(pointer_join(p.pointer, "name"), "part names must be "
                                      "unique", p.name))
        if p.kind == "cavity":
            hosts = [q for q in parts if q.name == p.cavity_of]
            if not hosts or hosts[0].kind != "mesh":
                problems.append(Violation(pointer_join(p.pointer, "cavity_of"),
                                          "must name a mesh part of this manifest", p.cavity_of))
    free = [p for p in parts if p.free]
    if len(free) > 1:
        problems.append(Violation(pointer_join(free[1].pointer, "free"),
                                  f"at most one part may be free (also {free[0].name!r})", True))
    if problems:
        raise DocumentError(source, problems)
    frame = _frame(data, source, units)
    envelope = data.get("envelope")
    declared = frozenset(k for k in ("hand", "face_normal", "up", "hosel_point") if k in data)
    return Manifest(source=source, units=data["units"], parts=tuple(parts), frame=frame,
                    envelope_path=None if envelope is None else base_dir / envelope,
                    declared=declared)


def single_mesh_manifest(mesh: str | Path, units: str, density_kg_m3: float | None,
                         frame: HeadFrameSpec) -> Manifest:
    """A one-part manifest for a bare mesh; ``density_kg_m3=None`` makes the density free."""
    part = PartSpec(name=Path(mesh).stem, kind="mesh", pointer="", mesh_path=Path(mesh),
                    density_kg_m3=density_kg_m3, free=density_kg_m3 is None)
    return Manifest(source=str(mesh), units=units, parts=(part,), frame=frame)


def axes_from_option(text: str | Sequence[float], what: str) -> np.ndarray:
    """Parse an axis given on the command line: '+y', '-z', 'x' (= '+x') or 'X,Y,Z'."""
    if isinstance(text, str):
        name = text.strip().lower()
        name = f"+{name}" if name in ("x", "y", "z") else name
        if name in _AXES:
            return parse_axis(_AXES[name], what)
        try:
            text = [float(t) for t in name.split(",")]
        except ValueError:
            raise ValueError(f"{what} must be an axis (+x, -x, +y, -y, +z, -z, or x, y, z) or "
                             f"three numbers X,Y,Z (got {text!r})") from None
    return parse_axis(text, what)
