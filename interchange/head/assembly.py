"""Mass properties of a multi-part clubhead and the fitting document's ``head`` block from them.

Each mesh part is read, scaled to metres, checked (:mod:`interchange.head.mesh_check`) and
integrated once at unit density (:mod:`interchange.head.mesh_inertia`); its mass properties are then
the density times those integrals, a cavity's with its host's density and a minus sign. The head
is the superposition of the parts (masses add, first moments add, inertias add after the
parallel-axis shift to the common CG), so parts must not overlap except a cavity inside its
host. With a target mass, the one free density or point mass is solved from the linear mass
equation before anything is summed.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from interchange.errors import InterchangeError
from interchange.head.manifest import LENGTH_UNITS, HeadFrameSpec, Manifest, PartSpec
from interchange.head.materials import check_density
from interchange.head.mesh_check import CheckedMesh, check_mesh
from interchange.head.mesh_inertia import MassProperties, inertia_about_point, mesh_mass_properties
from interchange.head.mesh_io import read_mesh
from interchange.spatial import toe_sign

__all__ = ["PartResult", "HeadResult", "evaluate", "superpose", "head_rotation_from_mesh",
           "document_rotation_from_mesh", "PLAUSIBLE_EXTENT_M"]

#: Largest bounding-box dimension of a plausible clubhead, m: a putter or iron head is about
#: 0.06–0.13 m heel to toe, a driver ≤ 0.127 m (5 in, Rules); outside this range the stated
#: unit is probably wrong.
PLAUSIBLE_EXTENT_M = (0.02, 0.30)


@dataclass(frozen=True, eq=False)
class PartResult:
    """One part's contribution, in mesh axes and metres; a cavity's mass is negative."""

    spec: PartSpec
    density_kg_m3: float | None
    properties: MassProperties
    faces: int = 0
    flipped: bool = False


@dataclass(frozen=True, eq=False)
class HeadResult:
    """The whole head: totals (mesh axes), parts, head volume, frame, what was solved, warnings."""

    source: str
    units: str
    totals: MassProperties
    parts: tuple[PartResult, ...]
    displaced_volume_m3: float
    frame: HeadFrameSpec
    solved: dict | None = None
    warnings: tuple[str, ...] = field(default=())


def superpose(items: list[MassProperties]) -> MassProperties:
    """Total mass properties of bodies given in one frame (signed masses allowed)."""
    mass = sum(p.mass_kg for p in items)
    if not mass > 0.0:
        raise InterchangeError(f"the parts' total mass is {mass:.6g} kg; it must be positive "
                               "(is a cavity larger than its host?)")
    cg = sum(p.mass_kg * p.cg_m for p in items) / mass
    inertia = sum(inertia_about_point(p.mass_kg, p.inertia_cg_kg_m2, p.cg_m, cg) for p in items)
    return MassProperties(volume_m3=sum(p.volume_m3 for p in items), mass_kg=mass, cg_m=cg,
                          inertia_cg_kg_m2=0.5 * (inertia + inertia.T))


def head_rotation_from_mesh(frame: HeadFrameSpec) -> np.ndarray:
    """Rows: the head frame's x (face normal), y = z × x, z (up), in mesh axes."""
    x, z = frame.face_normal, frame.up
    z = z - (z @ x) * x  # remove the ≤ 1e-6 non-orthogonality allowed on input
    z = z / np.linalg.norm(z)
    return np.vstack([x, np.cross(z, x), z])


def document_rotation_from_mesh(frame: HeadFrameSpec) -> np.ndarray:
    """Rows: the document's x (face normal), y (toe), z (up) in mesh axes (det −1 for a RH club)."""
    r = head_rotation_from_mesh(frame)
    return np.vstack([r[0], toe_sign(frame.hand) * r[1], r[2]])


def _load_checked(path: Path, metres: float, flip: bool) -> CheckedMesh:
    vertices, faces = read_mesh(path)
    return check_mesh(vertices * metres, faces, str(path), flip=flip)


def _scaled(unit: MassProperties, density: float) -> MassProperties:
    return MassProperties(volume_m3=unit.volume_m3, mass_kg=density * unit.volume_m3,
                          cg_m=unit.cg_m, inertia_cg_kg_m2=density * unit.inertia_cg_kg_m2)


def _extent_warning(boxes: list[np.ndarray], units: str) -> str | None:
    points = np.vstack(boxes)
    extent = float((points.max(axis=0) - points.min(axis=0)).max())
    low, high = PLAUSIBLE_EXTENT_M
    if low <= extent <= high:
        return None
    stated = extent / LENGTH_UNITS[units]
    fits = [u for u, m in LENGTH_UNITS.items() if low <= stated * m <= high and u != units]
    hint = f"; did you mean --units {fits[0]}?" if fits else ""
    return (f"the head is {stated:.6g} {units} ({extent:.4g} m) across, outside the "
            f"{low:g}–{high:g} m of a clubhead{hint}")


def _solve_free(manifest: Manifest, unit: dict[str, MassProperties],
                fixed_mass: float, target_kg: float) -> tuple[PartSpec, float, dict]:
    free = [p for p in manifest.parts if p.free]
    if not free:
        raise InterchangeError(f"{manifest.source}: --target-mass-g needs one part marked "
                               "free: true (its density or point mass is solved for)")
    part = free[0]
    remaining = target_kg - fixed_mass
    if part.kind == "point":
        if remaining <= 0.0:
            raise InterchangeError(f"{manifest.source}: the fixed parts weigh "
                                   f"{fixed_mass * 1e3:.6g} g, already at or above the target "
                                   f"{target_kg * 1e3:.6g} g; no positive ballast fits")
        return part, remaining, {"part": part.name, "quantity": "point_mass_g",
                                 "value": remaining * 1e3}
    volume = unit[part.name].volume_m3 - sum(unit[c.name].volume_m3 for c in manifest.parts
                                            if c.kind == "cavity" and c.cavity_of == part.name)
    density = remaining / volume
    if not density > 0.0:
        raise InterchangeError(f"{manifest.source}: the fixed parts weigh "
                               f"{fixed_mass * 1e3:.6g} g, already at or above the target "
                               f"{target_kg * 1e3:.6g} g; part {part.name!r} would need a "
                               f"density of {density:.6g} kg/m³")
    problem = check_density(density, f"the solved density of part {part.name!r}")
    if problem:
        raise InterchangeError(f"{manifest.source}: for a {target_kg * 1e3:.6g} g head, "
                               f"{problem}")
    return part, density, {"part": part.name, "quantity": "density_kg_m3", "value": density}


def evaluate(manifest: Manifest, target_mass_kg: float | None = None,
             flip: bool = False) -> HeadResult:
    """Read, check and integrate every part; solve the free part; superpose."""
    metres = manifest.metres_per_unit
    unit: dict[str, MassProperties] = {}
    meshes: dict[str, CheckedMesh] = {}
    warnings: list[str] = []
    boxes: list[np.ndarray] = []
    for part in manifest.parts:
        if part.kind == "point":
            boxes.append(part.position_m[None, :])
            continue
        checked = _load_checked(part.mesh_path, metres, flip)
        meshes[part.name] = checked
        warnings.extend(checked.warnings)
        boxes.append(checked.vertices)
        unit[part.name] = mesh_mass_properties(checked.vertices, checked.faces, 1.0)
    envelope_volume = None
    if manifest.envelope_path is not None:
        env = _load_checked(manifest.envelope_path, metres, flip)
        warnings.extend(env.warnings)
        boxes.append(env.vertices)
        envelope_volume = mesh_mass_properties(env.vertices, env.faces, 1.0).volume_m3
    extent = _extent_warning(boxes, manifest.units)
    if extent:
        warnings.append(f"{manifest.source}: {extent}")

    density = {p.name: p.density_kg_m3 for p in manifest.parts if p.kind == "mesh"}
    point_mass = {p.name: p.point_mass_kg for p in manifest.parts if p.kind == "point"}
    solved = None
    free = [p for p in manifest.parts if p.free]
    if target_mass_kg is None and free:
        raise InterchangeError(f"{manifest.source}: part {free[0].name!r} is free; give "
                               "--target-mass-g to solve for it, or give it a density or mass")
    if target_mass_kg is not None:
        def fixed(p: PartSpec) -> float:
            if p.kind == "point":
                return 0.0 if p.free else p.point_mass_kg
            host = p.cavity_of if p.kind == "cavity" else p.name
            rho = density[host]
            if rho is None:
                return 0.0
            return rho * unit[p.name].volume_m3 * (-1.0 if p.kind == "cavity" else 1.0)
        fixed_mass = sum(fixed(p) for p in manifest.parts)
        part, value, solved = _solve_free(manifest, unit, fixed_mass, target_mass_kg)
        if part.kind == "point":
            point_mass[part.name] = value
        else:
            density[part.name] = value

    results: list[PartResult] = []
    for part in manifest.parts:
        if part.kind == "point":
            m = point_mass[part.name]
            props = MassProperties(0.0, m, part.position_m.copy(), np.zeros((3, 3)))
            results.append(PartResult(part, None, props))
            continue
        rho = density[part.cavity_of] if part.kind == "cavity" else density[part.name]
        props = _scaled(unit[part.name], -rho if part.kind == "cavity" else rho)
        if part.kind == "cavity":
            props = replace(props, volume_m3=-props.volume_m3)
        mesh = meshes[part.name]
        results.append(PartResult(part, rho, props, faces=mesh.face_count, flipped=mesh.flipped))
    totals = superpose([r.properties for r in results])
    if np.linalg.eigvalsh(totals.inertia_cg_kg_m2).min() <= 0.0:
        raise InterchangeError(f"{manifest.source}: the total inertia tensor is not positive "
                               "definite (overlapping parts or a cavity outside its host?)")
    if envelope_volume is None:
        envelope_volume = sum(unit[p.name].volume_m3 for p in manifest.parts if p.kind == "mesh")
    return HeadResult(source=manifest.source, units=manifest.units, totals=totals,
                      parts=tuple(results), displaced_volume_m3=envelope_volume,
                      frame=manifest.frame, solved=solved, warnings=tuple(warnings))
