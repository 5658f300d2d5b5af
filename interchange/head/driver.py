"""A parametric 460 cc driver head as watertight multi-part meshes (no external files needed).

The outer surface is a *piecewise ellipsoid*: each of the eight octants around the origin is an
ellipsoid octant with its own semi-axes (front/back along x, heel/toe along y, up/down along z),
which keeps the surface convex and C¹. The inner (cavity) surface is the same shape with each
semi-axis reduced by the wall thickness there (face, skirt, crown, sole). A horizontal plane at
the crown line splits the wall into a titanium body below and a carbon-composite crown above;
a tungsten cylinder sits inside the cavity, low and rearward. Each part is one closed lathe: a
meridian polyline from its outer pole across the cut annulus to its inner pole, swept in
azimuth, so every edge is shared by exactly two consistently wound faces.

Mesh axes are the head frame H of ``docs/conventions.md`` for the chosen hand: x the face
normal, z up, y = z × x (toward the heel of a right-handed head), millimetres, origin at the
centre of the ellipsoid octants. The hosel reference point (shaft axis at the shaft tip) is a
parameter. :func:`write_driver_head` writes the parts as OBJ plus a manifest for
``interchange inertia``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from interchange.atomic_io import atomic_write_bytes
from interchange.errors import ModelError
from interchange.head.mesh_check import signed_volume
from interchange.head.mesh_io import obj_bytes
from interchange.wire import canonical_json

__all__ = ["DriverHeadParams", "DriverHeadMeshes", "driver_head_meshes", "write_driver_head",
           "piecewise_ellipsoid_level"]


@dataclass(frozen=True)
class DriverHeadParams:
    """Dimensions in mm. Defaults give a 459 cc, 197 g driver with MOI_z ≈ 4.5e3 g·cm²."""

    front_mm: float = 25.0
    back_mm: float = 91.0
    heel_mm: float = 60.0
    toe_mm: float = 62.0
    up_mm: float = 34.0
    down_mm: float = 28.0
    face_thickness_mm: float = 3.3
    skirt_thickness_mm: float = 1.5
    sole_thickness_mm: float = 1.9
    crown_thickness_mm: float = 0.8
    crown_line_mm: float = 8.0
    weight_radius_mm: float = 7.0
    weight_height_mm: float = 10.0
    weight_back_mm: float = 74.0
    #: Shaft tip on the shaft axis, 40 mm down a hosel bore inclined at 58° (the lie).
    hosel_point_mm: tuple[float, float, float] = (8.0, 25.0, 8.0)
    hand: str = "right"
    azimuth_steps: int = 128
    polar_steps: int = 32

    def outer_semi_axes(self) -> np.ndarray:
        return np.array([self.front_mm, self.back_mm, self.heel_mm, self.toe_mm,
                         self.up_mm, self.down_mm])

    def inner_semi_axes(self) -> np.ndarray:
        t = self.skirt_thickness_mm
        return self.outer_semi_axes() - np.array([self.face_thickness_mm, t, t, t,
                                                  self.crown_thickness_mm,
                                                  self.sole_thickness_mm])


@dataclass(frozen=True, eq=False)
class DriverHeadMeshes:
    """Each part as (vertices in mm, faces), outward wound; plus the outer envelope."""

    params: DriverHeadParams
    body: tuple[np.ndarray, np.ndarray]
    crown: tuple[np.ndarray, np.ndarray]
    weight: tuple[np.ndarray, np.ndarray]
    envelope: tuple[np.ndarray, np.ndarray]


def _point(semi: np.ndarray, theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Points of the piecewise ellipsoid at polar angle theta (from +z) and azimuth phi."""
    front, back, heel, toe, up, down = semi
    cx, sy, cz = np.cos(phi), np.sin(phi), np.cos(theta)
    st = np.sin(theta)
    x = np.where(cx >= 0, front, back) * st * cx
    y = np.where(sy >= 0, heel, toe) * st * sy
    z = np.where(cz >= 0, up, down) * cz
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def piecewise_ellipsoid_level(semi: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Implicit value Σ (coordinate / semi-axis)² (< 1 inside) of the piecewise ellipsoid."""
    front, back, heel, toe, up, down = semi
    x, y, z = np.asarray(points, float).T
    return ((x / np.where(x >= 0, front, back)) ** 2 + (y / np.where(y >= 0, heel, toe)) ** 2
            + (z / np.where(z >= 0, up, down)) ** 2)


def _lathe(rings: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Close a sequence of rings (n, 3) into a sphere-like mesh; first and last are poles (1, 3)."""
    n = max(len(r) for r in rings)
    vertices = np.vstack(rings)
    starts = np.cumsum([0] + [len(r) for r in rings])
    j = np.arange(n)
    faces = []
    for k in range(len(rings) - 1):
        a0, b0 = starts[k], starts[k + 1]
        if len(rings[k]) == 1:  # fan from a pole
            faces.append(np.stack([np.full(n, a0), b0 + (j + 1) % n, b0 + j], axis=1))
        elif len(rings[k + 1]) == 1:  # fan into a pole
            faces.append(np.stack([a0 + j, a0 + (j + 1) % n, np.full(n, b0)], axis=1))
        else:
            p, q = a0 + j, a0 + (j + 1) % n
            r, s = b0 + (j + 1) % n, b0 + j
            faces.append(np.stack([p, q, r], axis=1))
            faces.append(np.stack([p, r, s], axis=1))
    f = np.vstack(faces)
    if signed_volume(vertices, f) < 0:
        f = f[:, ::-1]
    return vertices, np.ascontiguousarray(f)


def _wall_part(params: DriverHeadParams, upper: bool) -> tuple[np.ndarray, np.ndarray]:
    outer, inner = params.outer_semi_axes(), params.inner_semi_axes()
    phi = np.linspace(0.0, 2 * np.pi, params.azimuth_steps, endpoint=False)
    z_cut = params.crown_line_mm
    cut_outer = np.arccos(z_cut / (outer[4] if z_cut >= 0 else outer[5]))
    cut_inner = np.arccos(z_cut / (inner[4] if z_cut >= 0 else inner[5]))
    pole = 0.0 if upper else np.pi
    steps = params.polar_steps
    thetas_outer = np.linspace(pole, cut_outer, steps + 1)
    thetas_inner = np.linspace(cut_inner, pole, steps + 1)
    rings = [_point(outer, np.array([pole]), np.array([0.0]))]
    rings += [_point(outer, t, phi) for t in thetas_outer[1:]]
    rings += [_point(inner, t, phi) for t in thetas_inner[:-1]]
    rings.append(_point(inner, np.array([pole]), np.array([0.0])))
    for r in rings:  # exact crown-line height on both cut rings (no round-off gap)
        if len(r) > 1 and np.allclose(r[:, 2], z_cut, atol=1e-9):
            r[:, 2] = z_cut
    return _lathe(rings)


def _weight(params: DriverHeadParams) -> tuple[np.ndarray, np.ndarray]:
    inner = params.inner_semi_axes()
    radius, height = params.weight_radius_mm, params.weight_height_mm
    phi = np.linspace(0.0, 2 * np.pi, params.azimuth_steps, endpoint=False)
    # Lowest height at which the rim's rearmost, outermost point is still inside the cavity.
    reach = 1.0 - ((params.weight_back_mm + radius) / inner[1]) ** 2 - (radius / inner[3]) ** 2
    floor = -inner[5] * np.sqrt(max(0.0, reach)) + 0.5
    centre = np.array([-params.weight_back_mm, 0.0, floor])
    rim = np.stack([radius * np.cos(phi), radius * np.sin(phi), np.zeros_like(phi)], axis=1)
    rings = [centre[None, :], centre + rim, centre + rim + [0, 0, height],
             (centre + [0, 0, height])[None, :]]
    v, f = _lathe(rings)
    if (piecewise_ellipsoid_level(inner, v) >= 1.0).any():
        raise ModelError("the tungsten weight does not fit inside the cavity; reduce "
                         "weight_radius_mm/weight_height_mm or weight_back_mm")
    return v, f


def _mirror(mesh: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    v, f = mesh
    return v * [1.0, -1.0, 1.0], np.ascontiguousarray(f[:, ::-1])


def driver_head_meshes(params: DriverHeadParams = DriverHeadParams()) -> DriverHeadMeshes:
    """Generate the parts; a left-handed head is the right-handed one mirrored through x–z."""
    outer, inner = params.outer_semi_axes(), params.inner_semi_axes()
    if (inner <= 0).any():
        raise ModelError("wall thicknesses must be smaller than the semi-axes")
    if not -inner[5] < params.crown_line_mm < inner[4]:
        raise ModelError("crown_line_mm must lie strictly inside the cavity's height")
    if params.hand not in ("right", "left"):
        raise ModelError("hand must be 'right' or 'left'")
    phi = np.linspace(0.0, 2 * np.pi, params.azimuth_steps, endpoint=False)
    thetas = np.linspace(0.0, np.pi, 2 * params.polar_steps + 1)[1:-1]
    envelope = _lathe([_point(outer, np.array([0.0]), np.array([0.0]))]
                      + [_point(outer, t, phi) for t in thetas]
                      + [_point(outer, np.array([np.pi]), np.array([0.0]))])
    parts = [_wall_part(params, upper=False), _wall_part(params, upper=True), _weight(params),
             envelope]
    if params.hand == "left":
        parts = [_mirror(p) for p in parts]
    return DriverHeadMeshes(params, *parts)


def write_driver_head(directory: str | Path,
                      params: DriverHeadParams = DriverHeadParams()) -> Path:
    """Write body.obj, crown.obj, weight.obj, envelope.obj and manifest.json; returns the
    manifest's path."""
    meshes = driver_head_meshes(params)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    header = "interchange parametric driver head; units mm; axes: x face normal, z up"
    for name in ("body", "crown", "weight", "envelope"):
        v, f = getattr(meshes, name)
        atomic_write_bytes(directory / f"{name}.obj", obj_bytes(v, f, f"{header}\npart {name}"))
    hosel = list(params.hosel_point_mm)
    if params.hand == "left":
        hosel[1] = -hosel[1]
    manifest = {
        "manifest_version": "interchange/head-manifest/v1",
        "description": "Parametric 460 cc driver head generated by interchange; parameters: "
                       + json.dumps(asdict(params), sort_keys=True),
        "units": "mm", "hand": params.hand, "face_normal": "+x", "up": "+z",
        "hosel_point": hosel, "envelope": "envelope.obj",
        "parts": [{"name": "body", "mesh": "body.obj", "material": "titanium"},
                  {"name": "crown", "mesh": "crown.obj", "material": "carbon_composite"},
                  {"name": "weight", "mesh": "weight.obj", "material": "tungsten"}],
    }
    path = directory / "manifest.json"
    atomic_write_bytes(path, canonical_json.dumps(manifest).encode("utf-8"))
    return path
