"""Reading triangle meshes (STL ASCII/binary, OBJ, PLY via trimesh) and writing OBJ exactly.

Meshes are read without trimesh's processing (no merging, reordering or repair), so what is
integrated is what the file holds; :mod:`interchange.head.mesh_check` then merges bit-identical
vertices and checks the surface. OBJ output writes each coordinate as the shortest decimal that
reads back as the same float64, so a written mesh integrates to the same bits.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from interchange.atomic_io import atomic_write_bytes
from interchange.errors import InterchangeError
from interchange.wire.jsonio import check_file_size

__all__ = ["MESH_SUFFIXES", "read_mesh", "obj_bytes", "write_obj", "MAX_MESH_BYTES"]

#: File suffixes read by :func:`read_mesh`.
MESH_SUFFIXES = (".stl", ".obj", ".ply")
#: Largest mesh file read (bytes): a clubhead's CAD export has 1e4–1e6 triangles (0.5–50 MB as
#: binary STL); 1 GiB (20 million binary STL triangles) refuses runaway files before reading.
MAX_MESH_BYTES = 1024 ** 3


def _check_binary_stl(path: Path, size: int) -> None:
    """Refuse a binary STL whose header's triangle count disagrees with its size (trimesh would
    then fall back to reading it as text and report something unrelated to the file)."""
    with path.open("rb") as stream:
        head = stream.read(84)
    looks_ascii = head[:5].lower() == b"solid" and b"\0" not in head[:80]
    if len(head) < 84:
        if looks_ascii:
            return
        raise InterchangeError(f"{path}: not an STL file ({size} bytes, shorter than a binary "
                               "STL's 84-byte header and not ASCII STL)")
    count = int(np.frombuffer(head[80:84], dtype="<u4")[0])
    expected = 84 + 50 * count
    if size == expected or looks_ascii:
        return  # binary and consistent, or ASCII (which may also begin with "solid")
    raise InterchangeError(f"{path}: binary STL header says {count} triangle(s), which need "
                           f"{expected} bytes, but the file has {size} bytes (truncated or "
                           "not an STL file)")


def read_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) float64 and triangle faces (m, 3) of a mesh file, unprocessed."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise InterchangeError(f"{path}: unsupported mesh format {suffix or '(no suffix)'!r}; "
                               f"expected one of {', '.join(MESH_SUFFIXES)}")
    if not path.is_file():
        raise InterchangeError(f"{path}: no such mesh file")
    size = check_file_size(path, MAX_MESH_BYTES, "mesh")
    if suffix == ".stl":
        _check_binary_stl(path, size)
    try:
        import trimesh
    except ImportError as exc:  # pragma: no cover - trimesh is a core dependency
        raise InterchangeError("reading meshes needs trimesh (pip install trimesh)") from exc
    try:
        if suffix == ".stl":  # trimesh's STL reader itself: without load()'s scene and copies
            single = _read_stl(path)
            if single is not None:
                return single
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except ImportError:  # trimesh's fallback for text it cannot parse needs optional modules
        raise InterchangeError(f"{path}: cannot read mesh: not a valid {suffix[1:].upper()} "
                               "file") from None
    except Exception as exc:  # trimesh raises many types for malformed files
        raise InterchangeError(f"{path}: cannot read mesh: {exc}") from None
    vertices = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    faces = np.asarray(getattr(loaded, "faces", np.empty((0, 3))))
    return vertices.reshape(-1, 3), faces.reshape(-1, 3).astype(np.intp)


def _read_stl(path: Path) -> tuple[np.ndarray, np.ndarray] | None:
    """An STL's one solid through ``trimesh.exchange.stl.load_stl`` (what ``trimesh.load``
    calls, without the scene it builds, copies and concatenates: a third of the time at 10⁶
    faces); None for a file of several solids, which ``trimesh.load`` joins."""
    from trimesh.exchange.stl import load_stl

    with path.open("rb") as stream:
        loaded = load_stl(stream)
    if "vertices" not in loaded or "faces" not in loaded:
        return None
    return (np.asarray(loaded["vertices"], dtype=np.float64).reshape(-1, 3),
            np.asarray(loaded["faces"]).reshape(-1, 3).astype(np.intp))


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
