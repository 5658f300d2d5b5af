"""Reading triangle meshes (STL ASCII/binary, OBJ, PLY via trimesh) and writing OBJ exactly.

Meshes are read without trimesh's processing (no merging, reordering or repair), so what is
integrated is what the file holds; :mod:`interchange.mesh_check` then merges bit-identical
vertices and checks the surface. OBJ output writes each coordinate as the shortest decimal that
reads back as the same float64, so a written mesh integrates to the same bits.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from interchange.atomic_io import atomic_write_bytes
from interchange.errors import InterchangeError

__all__ = ["MESH_SUFFIXES", "read_mesh", "obj_bytes", "write_obj"]

#: File suffixes read by :func:`read_mesh`.
MESH_SUFFIXES = (".stl", ".obj", ".ply")


def read_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) float64 and triangle faces (m, 3) of a mesh file, unprocessed."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise InterchangeError(f"{path}: unsupported mesh format {suffix or '(no suffix)'!r}; "
                               f"expected one of {', '.join(MESH_SUFFIXES)}")
    if not path.is_file():
        raise InterchangeError(f"{path}: no such mesh file")
    try:
        import trimesh
    except ImportError as exc:  # pragma: no cover - trimesh is a core dependency
        raise InterchangeError("reading meshes needs trimesh (pip install trimesh)") from exc
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for malformed files
        raise InterchangeError(f"{path}: cannot read mesh: {exc}") from exc
    vertices = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    faces = np.asarray(getattr(loaded, "faces", np.empty((0, 3))))
    return vertices.reshape(-1, 3), faces.reshape(-1, 3).astype(np.intp)


def obj_bytes(vertices: np.ndarray, faces: np.ndarray, comment: str = "") -> bytes:
    """Wavefront OBJ text: ``v`` lines with round-trip decimals, 1-based ``f`` lines."""
    out = io.StringIO()
    for line in comment.splitlines():
        out.write(f"# {line}\n")
    for x, y, z in np.asarray(vertices, dtype=np.float64):
        out.write(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n")
    for a, b, c in np.asarray(faces, dtype=np.int64) + 1:
        out.write(f"f {a} {b} {c}\n")
    return out.getvalue().encode("ascii")


def write_obj(path: str | Path, vertices: np.ndarray, faces: np.ndarray,
              comment: str = "") -> Path:
    """Write an OBJ file atomically (see :func:`obj_bytes`)."""
    return atomic_write_bytes(path, obj_bytes(vertices, faces, comment))
