"""The head's meshes for an exported model: the parts manifest's outer surface, placed on the
head body and written as OBJ files beside the model file (docs/export.md).

The visual is the manifest's ``envelope`` (the head's outer surface) when it has one, else
every solid part (cavities are inside). Its vertices are moved into the head body's frame (the
shaft tip frame) in metres, so every format references the file with no scale or pose of its
own: with the manifest's hosel point, that point is put at the shaft tip and the mesh turned
into the head frame H of the manifest's face normal and up (``interchange inertia``'s frame);
without one, the mesh's own CG (integrated with the manifest's densities) is put at the
document's CG. The mesh is for looking at: the bodies' mass properties are the document's,
whatever the mesh says (``interchange inertia --update`` puts the mesh's into the document).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from interchange._version import __version__
from interchange.errors import InterchangeError
from interchange.export.xml_text import num
from interchange.head.assembly import evaluate, head_rotation_from_mesh
from interchange.head.manifest import load_manifest
from interchange.head.mesh_io import read_mesh
from interchange.multibody.tree import MultibodyTree

__all__ = ["Visual", "head_visuals", "obj_bytes"]


@dataclass(frozen=True)
class Visual:
    """A mesh on a body: its file name (relative to the model file) and its OBJ bytes, with
    the vertices in the body's frame, metres."""

    body: str
    name: str
    relative_path: str
    data: bytes


def obj_bytes(vertices: np.ndarray, faces: np.ndarray, comment: str) -> bytes:
    """A Wavefront OBJ of a triangle mesh (shortest round-trip numbers: deterministic)."""
    lines = [f"# {comment}"]
    lines += [f"v {num(x)} {num(y)} {num(z)}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return ("\n".join(lines) + "\n").encode("ascii")


def head_visuals(manifest_path: str | Path, tree: MultibodyTree, handedness: str,
                 directory: str) -> list[Visual]:
    """The head's meshes from the parts manifest at ``manifest_path``, for ``tree``'s ``head``
    body, to be written in ``directory`` (relative to the model file)."""
    manifest = load_manifest(manifest_path)
    if manifest.frame.hand != handedness:
        raise InterchangeError(f"{manifest_path}: a {manifest.frame.hand}-handed head cannot go "
                               f"on a {handedness}-handed club")
    result = evaluate(manifest)
    rotation = head_rotation_from_mesh(manifest.frame)  # mesh axes → head frame H
    head_cg = tree.frame("head_cg").pose_in_body     # H in the head body
    metres = manifest.metres_per_unit
    if manifest.frame.hosel_point_m is not None:
        anchor, placed = manifest.frame.hosel_point_m, np.zeros(3)
    else:
        anchor, placed = result.totals.cg_m, head_cg.translation
    turn = head_cg.rotation @ rotation
    if manifest.envelope_path is not None:
        paths = [("envelope", manifest.envelope_path)]
    else:
        paths = [(p.name, p.mesh_path) for p in manifest.parts if p.kind == "mesh"]
    digest = hashlib.sha256(Path(manifest_path).read_bytes()).hexdigest()
    visuals = []
    for name, path in paths:
        vertices, faces = read_mesh(path)
        in_body = (np.asarray(vertices, float) * metres - anchor) @ turn.T + placed
        file_name = f"head_{name}.obj"
        visuals.append(Visual("head", f"head_{name}", f"{directory}/{file_name}",
                              obj_bytes(in_body, np.asarray(faces, int),
                                        f"written by interchange {__version__}: "
                                        f"{Path(path).name} of {Path(manifest_path).name} "
                                        f"(sha256 {digest}), in the head body's frame (the "
                                        "shaft tip), metres")))
    return visuals
