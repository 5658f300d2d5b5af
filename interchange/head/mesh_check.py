"""Checks that a triangle mesh bounds a solid before it is integrated.

Exact integration is only meaningful for a closed, consistently wound, outward-facing surface.
:func:`check_mesh` merges bit-identical vertices (STL stores every triangle's corners
separately), then refuses, with counts and a few examples:

* an empty mesh, non-finite vertices, face indices out of range;
* degenerate faces (a repeated vertex, or twice-area ≤ 1e-12 · (bounding-box diagonal)²);
* edges not shared by exactly two faces (not watertight);
* a directed edge used twice (inconsistent winding: neighbouring faces disagree);
* a negative enclosed volume (inward normals), unless ``flip=True``, which reverses every face
  and records a warning.

Self-intersection is not checked (it costs far more than the integration); a self-intersecting
surface still integrates to the signed sum of the volumes it winds around.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from interchange.errors import InterchangeError

__all__ = ["MeshError", "CheckedMesh", "check_mesh", "merge_identical_vertices", "signed_volume",
           "DEGENERATE_AREA_RATIO", "EXAMPLES_SHOWN"]

#: A face is degenerate when twice its area is at most this times the squared bounding-box
#: diagonal: far above float64 round-off (≈1e-16) and far below any face a CAD export makes.
DEGENERATE_AREA_RATIO = 1e-12

#: How many offending faces or edges an error message lists.
EXAMPLES_SHOWN = 3


class MeshError(InterchangeError):
    """A mesh that does not bound a solid; names the source, the defect, counts and examples."""

    def __init__(self, source: str, defect: str, detail: str) -> None:
        self.source, self.defect, self.detail = source, defect, detail
        super().__init__(f"{source}: {defect}: {detail}")


@dataclass(frozen=True, eq=False)
class CheckedMesh:
    """A mesh that passed :func:`check_mesh`: merged vertices, outward faces, and its warnings."""

    vertices: np.ndarray
    faces: np.ndarray
    flipped: bool = False
    warnings: tuple[str, ...] = field(default=())

    @property
    def face_count(self) -> int:
        return len(self.faces)


def _mix(bits: np.ndarray) -> np.ndarray:
    """One 64-bit number per row of three 64-bit patterns (odd multipliers, XOR; wraps)."""
    with np.errstate(over="ignore"):
        return (bits[:, 0] * np.uint64(0x9E3779B97F4A7C15)
                ^ bits[:, 1] * np.uint64(0xC2B2AE3D27D4EB4F)
                ^ bits[:, 2] * np.uint64(0x165667B19E3779F9))


def merge_identical_vertices(vertices: np.ndarray, faces: np.ndarray
                             ) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices whose coordinates are equal (bit-identical, with −0.0 equal to 0.0);
    keeps first-seen order.

    The rows are grouped by one sort of a 64-bit mix of their three coordinates' bit patterns,
    and every group is checked to hold one row (a row-wise ``np.unique`` sorts a structured
    view, ten times slower at 10⁶ rows); should two different rows share a mix, the rows are
    sorted lexicographically instead."""
    n = len(vertices)
    if n == 0:
        return vertices.copy(), faces.copy()
    bits = (np.ascontiguousarray(vertices, dtype=np.float64) + 0.0).view(np.uint64)
    mixed = _mix(bits)
    order = np.argsort(mixed)
    ordered = bits[order]
    same_row = np.all(ordered[1:] == ordered[:-1], axis=1)
    same_mix = mixed[order[1:]] == mixed[order[:-1]]
    if np.any(same_mix & ~same_row):  # two different rows with one mix: sort the rows
        order = np.lexsort((bits[:, 2], bits[:, 1], bits[:, 0]))
        ordered = bits[order]
        same_row = np.all(ordered[1:] == ordered[:-1], axis=1)
    starts = np.concatenate([[True], ~same_row])
    group = np.cumsum(starts) - 1  # group of each sorted row
    first = np.minimum.reduceat(order, np.flatnonzero(starts))  # first-seen row of each group
    rank = np.empty(len(first), dtype=np.intp)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    new_index = np.empty(n, dtype=np.intp)
    new_index[order] = rank[group]
    return vertices[np.sort(first)], new_index[faces]


def _one(item: np.ndarray) -> str:
    if np.ndim(item) == 0:
        return str(int(item))
    return "(" + ", ".join(str(int(i)) for i in item) + ")"


def _examples(items: np.ndarray) -> str:
    shown = ", ".join(_one(x) for x in items[:EXAMPLES_SHOWN])
    more = f" and {len(items) - EXAMPLES_SHOWN} more" if len(items) > EXAMPLES_SHOWN else ""
    return shown + more


def _check_arrays(source: str, v: np.ndarray, f: np.ndarray) -> None:
    if v.ndim != 2 or v.shape[1] != 3:
        raise MeshError(source, "bad vertex array", f"expected (n, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise MeshError(source, "bad face array", f"expected triangles (m, 3), got {f.shape}")
    if len(v) == 0 or len(f) == 0:
        raise MeshError(source, "empty mesh", f"{len(v)} vertices, {len(f)} faces")
    bad = np.flatnonzero(~np.isfinite(v).all(axis=1))
    if len(bad):
        raise MeshError(source, "non-finite vertices",
                        f"{len(bad)} vertex(es) with NaN or infinite coordinates, e.g. vertex "
                        f"{_examples(bad)}")
    out = np.flatnonzero(((f < 0) | (f >= len(v))).any(axis=1))
    if len(out):
        raise MeshError(source, "face index out of range",
                        f"{len(out)} face(s) refer to vertices outside 0..{len(v) - 1}, e.g. "
                        f"face {_examples(out)}")


def _check_degenerate(source: str, v: np.ndarray, f: np.ndarray) -> None:
    repeated = np.flatnonzero((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2]))
    diagonal2 = float(np.sum((v.max(axis=0) - v.min(axis=0)) ** 2))
    twice_area = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    flat = np.flatnonzero(twice_area <= DEGENERATE_AREA_RATIO * diagonal2)
    bad = np.union1d(repeated, flat)
    if len(bad):
        raise MeshError(source, "degenerate faces",
                        f"{len(bad)} face(s) with a repeated vertex or zero area, e.g. face "
                        f"{_examples(bad)} (vertices {_examples(f[bad])})")


def _check_edges(source: str, f: np.ndarray) -> None:
    """Every undirected edge in exactly two faces, traversed once each way.

    Each directed edge (a, b) is one integer, ``2 (min·n + max) + [a > b]``; after one sort of
    those, a watertight and consistently wound mesh has them in pairs ``2k, 2k + 1``. Only when
    that fails are the edges counted row-wise for the message."""
    n = int(f.max()) + 1
    a = np.concatenate([f[:, 0], f[:, 1], f[:, 2]]).astype(np.int64)
    b = np.concatenate([f[:, 1], f[:, 2], f[:, 0]]).astype(np.int64)
    keys = np.sort(2 * (np.minimum(a, b) * n + np.maximum(a, b)) + (a > b))
    # sorted, so pairs (2k, 2k + 1) also rule out an edge in four faces (2k, 2k, 2k+1, 2k+1)
    if np.all(keys[0::2] % 2 == 0) and np.array_equal(keys[1::2], keys[0::2] + 1):
        return
    _report_edges(source, f)


def _report_edges(source: str, f: np.ndarray) -> None:
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    undirected = np.sort(directed, axis=1)
    edges, counts = np.unique(undirected, axis=0, return_counts=True)
    open_edges = edges[counts != 2]
    if len(open_edges):
        boundary = int(np.sum(counts == 1))
        shared = int(np.sum(counts > 2))
        raise MeshError(source, "not watertight",
                        f"{len(open_edges)} of {len(edges)} edges are not shared by exactly two "
                        f"faces ({boundary} open, {shared} shared by three or more), e.g. edge "
                        f"{_examples(open_edges)}")
    same_way, way_counts = np.unique(directed, axis=0, return_counts=True)
    twice = same_way[way_counts > 1]
    if len(twice):
        raise MeshError(source, "inconsistent winding",
                        f"{len(twice)} edge(s) are traversed the same way by both of their "
                        f"faces (neighbouring normals disagree), e.g. edge {_examples(twice)}")
    raise AssertionError("the edge check's fast and full counts disagree")  # pragma: no cover


def signed_volume(v: np.ndarray, f: np.ndarray) -> float:
    """Volume enclosed by a closed mesh, negative when its faces are wound inward."""
    origin = v.mean(axis=0)
    a, b, c = v[f[:, 0]] - origin, v[f[:, 1]] - origin, v[f[:, 2]] - origin
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0


def check_mesh(vertices: ArrayLike, faces: ArrayLike, source: str = "<mesh>",
               flip: bool = False) -> CheckedMesh:
    """Validate a mesh as the boundary of a solid, or raise :class:`MeshError`."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if f.size and not np.issubdtype(f.dtype, np.integer):
        raise MeshError(source, "bad face array", f"face indices must be integers, got {f.dtype}")
    f = f.astype(np.intp, copy=False)
    _check_arrays(source, v, f)
    v, f = merge_identical_vertices(v, f)
    _check_degenerate(source, v, f)
    _check_edges(source, f)
    volume = signed_volume(v, f)
    if volume == 0.0:
        raise MeshError(source, "no enclosed volume", "the closed surface encloses zero volume")
    if volume < 0.0:
        if not flip:
            raise MeshError(source, "inward normals",
                            f"the faces enclose a negative volume ({volume:.6g}): they are "
                            "wound inward; fix the export or pass --flip to reverse every face")
        return CheckedMesh(v, f[:, ::-1].copy(), flipped=True,
                           warnings=(f"{source}: faces were wound inward; reversed all "
                                     f"{len(f)} (--flip)",))
    return CheckedMesh(v, f)
