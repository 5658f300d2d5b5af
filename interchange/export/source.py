"""What an export writes: the tree of a fitting document on a rig, and its provenance.

Rigs (docs/export.md):

* ``cantilever`` — the club clamped over the frequency analysers' 127 mm at the butt (the clamp
  is the world: ``node_0`` hangs from it), gravity off: the rig of ``interchange modal``;
* ``free`` — the club free in space: the grip (the rigid root, the grip's length) on a free
  joint, gravity off: the driven rig;
* ``swing`` — the golfer of a player document holding the club (``interchange swing``'s tree),
  gravity on.

The provenance every file states: the project's version, the source documents' SHA-256 (of the
file's bytes as read), the rig, the segment count and the tree's digest
(:func:`interchange.multibody.kinematics.tree_sha256`).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from interchange._version import __version__
from interchange.club.model import DEFAULT_SEGMENTS, build_club_model
from interchange.club.rigs import FREQUENCY_CLAMP_M, CantileverRig, DrivenRig
from interchange.club.tree import club_tree
from interchange.errors import UsageError
from interchange.multibody.kinematics import tree_sha256
from interchange.multibody.tree import MultibodyTree
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.player import Player

__all__ = ["RIGS", "ExportSource", "export_source"]

RIGS = ("cantilever", "free", "swing")


@dataclass(frozen=True)
class ExportSource:
    """The tree to write and the lines of provenance that go with it."""

    tree: MultibodyTree
    rig: str
    segments: int
    provenance: dict[str, str]
    #: Meshes on bodies (:mod:`interchange.export.head_mesh`), written beside the model file.
    visuals: tuple = field(default=())

    def comment(self) -> str:
        """The provenance as one comment text (every format has comments)."""
        rows = " ".join(f"{k}={v}" for k, v in self.provenance.items())
        return f" written by interchange {__version__}: {rows} "


def _sha256(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def export_source(doc: FittingDocument, doc_path: str | Path, rig: str,
                  segments: int | None = None, player: Player | None = None,
                  player_path: str | Path | None = None, head_mesh: str | Path | None = None,
                  mesh_directory: str = "meshes") -> ExportSource:
    """The tree of ``doc`` on ``rig`` (a player is needed for, and only for, the swing), with
    the head's meshes from the parts manifest ``head_mesh`` (in ``mesh_directory``, relative
    to the model file)."""
    if rig not in RIGS:
        raise UsageError(f"--rig {rig}: must be one of {', '.join(RIGS)}")
    if (rig == "swing") != (player is not None):
        raise UsageError("--rig swing needs --player, and only the swing rig has a golfer")
    if rig == "swing":
        from interchange.swing.api import SWING_SEGMENTS
        from interchange.trajectories.coordinates import model_tree

        segments = SWING_SEGMENTS if segments is None else segments
        tree = model_tree(doc, player, segments)
    else:
        segments = DEFAULT_SEGMENTS if segments is None else segments
        held = CantileverRig() if rig == "cantilever" else DrivenRig(doc.grip.length_m)
        root = FREQUENCY_CLAMP_M if rig == "cantilever" else doc.grip.length_m
        tree = club_tree(build_club_model(doc, segments, root_m=root), held)
    provenance = {"project_version": __version__, "document": Path(doc_path).name,
                  "document_sha256": _sha256(doc_path)}
    if player_path is not None:
        provenance |= {"player": Path(player_path).name, "player_sha256": _sha256(player_path)}
    visuals: tuple = ()
    if head_mesh is not None:
        from interchange.export.head_mesh import head_visuals

        visuals = tuple(head_visuals(head_mesh, tree, doc.metadata.handedness, mesh_directory))
        provenance |= {"head_mesh": Path(head_mesh).name, "head_mesh_sha256": _sha256(head_mesh)}
    provenance |= {"rig": rig, "segments": str(segments), "tree_sha256": tree_sha256(tree)}
    return ExportSource(tree, rig, segments, provenance, visuals)
