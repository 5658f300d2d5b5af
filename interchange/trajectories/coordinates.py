"""The model's generalised coordinates in a delivery trajectory: the ``generalised_coordinates``
block of ``extensions.interchange`` (the wire format's one free-form object, preserved verbatim;
docs/trajectories.md).

A swing written by ``interchange swing`` carries, beside the head's samples, everything needed to
play it in another engine without a second forward simulation:

* ``model`` — the rig (``swing``), the shaft's segment count, the fitting document and the player
  document themselves (wire JSON: the trajectory is self-contained), and ``tree_sha256``, the
  digest of the multibody tree they build (:func:`interchange.multibody.kinematics.tree_sha256`);
* ``names`` — the tree's coordinates, in its order (docs/multibody.md);
* ``positions_rad`` and ``velocities_rad_s`` — one row per trajectory sample (the last, at impact,
  interpolated like the head's samples);
* ``input_names`` and ``inputs_held_nm`` — the torques on the actuated axes, one row per interval
  between samples: row k is held from sample k to sample k + 1 (zero-order hold), so there is one
  row fewer than samples.

Reading checks what a writer promises: the shapes, finite numbers, the embedded documents (each
validated as its own format) and that they still build the tree the digest names — a trajectory
for another model, or one this version of the project would build differently, is refused.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from interchange import wire
from interchange.errors import DocumentError, InterchangeError, Violation
from interchange.multibody.kinematics import tree_sha256
from interchange.multibody.tree import MultibodyTree
from interchange.wire.models._mapping import thaw
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.player import Player

__all__ = ["POINTER", "SWING_RIG", "TrajectoryCoordinates", "coordinates_block",
           "read_coordinates", "has_coordinates", "model_tree"]

#: Where the block lives in a delivery trajectory.
POINTER = "/extensions/interchange/generalised_coordinates"
SWING_RIG = "swing"


def model_tree(document: FittingDocument, player: Player, segments: int) -> MultibodyTree:
    """The swing rig's tree of ``document`` held by ``player`` with ``segments`` segments."""
    from interchange.swing.rig import swing_club_model, swing_tree

    return swing_tree(player, swing_club_model(document, segments))


def coordinates_block(positions_rad: np.ndarray, velocities_rad_s: np.ndarray,
                      inputs_held_nm: np.ndarray, input_names: list[str],
                      document: FittingDocument, player: Player, segments: int
                      ) -> dict[str, Any]:
    """The block for a trajectory of ``len(positions_rad)`` samples (module docstring)."""
    tree = model_tree(document, player, segments)
    positions, velocities = np.asarray(positions_rad, float), np.asarray(velocities_rad_s, float)
    held = np.asarray(inputs_held_nm, float)
    n, m = positions.shape
    if velocities.shape != (n, m) or m != tree.coordinate_count:
        raise InterchangeError(f"coordinates: {positions.shape} positions and "
                               f"{velocities.shape} velocities for a tree of "
                               f"{tree.coordinate_count} coordinates")
    if held.shape != (n - 1, len(input_names)):
        raise InterchangeError(f"coordinates: {held.shape} held inputs for {n} samples and "
                               f"{len(input_names)} inputs (one row per interval)")
    return {"model": {"rig": SWING_RIG, "segments": int(segments),
                      "tree_sha256": tree_sha256(tree),
                      "fitting_document": wire.to_json(document),
                      "player": wire.to_json(player)},
            "names": [c.name for c in tree.coordinates()],
            "positions_rad": positions.tolist(), "velocities_rad_s": velocities.tolist(),
            "input_names": list(input_names), "inputs_held_nm": held.tolist()}


@dataclass(frozen=True)
class TrajectoryCoordinates:
    """A trajectory's generalised coordinates, read and checked (SI)."""

    names: tuple[str, ...]
    positions_rad: np.ndarray
    velocities_rad_s: np.ndarray
    input_names: tuple[str, ...]
    inputs_held_nm: np.ndarray
    document: FittingDocument
    player: Player
    segments: int
    tree: MultibodyTree
    tree_sha256: str

    @property
    def sample_count(self) -> int:
        return int(self.positions_rad.shape[0])


def has_coordinates(traj: DeliveryTrajectory) -> bool:
    ext = traj.extensions or {}
    block = ext.get("interchange") if isinstance(ext, Mapping) else None
    return isinstance(block, Mapping) and "generalised_coordinates" in block


def _fail(source: str, pointer: str, constraint: str, value: Any) -> DocumentError:
    return DocumentError(source, [Violation(POINTER + pointer, constraint, value)])


def _matrix(block: Mapping[str, Any], key: str, shape: tuple[int, int], source: str
            ) -> np.ndarray:
    value = block.get(key)
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        array = np.zeros(0)
    if shape[0] == 0 and isinstance(value, list) and not value:
        array = np.zeros(shape)  # a one-sample trajectory has no interval: [] is (0, m)
    if array.shape != shape or not np.isfinite(array).all():
        raise _fail(source, f"/{key}", f"must be {shape[0]} rows of {shape[1]} finite numbers",
                    f"shape {array.shape}" if array.size else value)
    return array


def read_coordinates(traj: DeliveryTrajectory, source: str) -> TrajectoryCoordinates:
    """The checked coordinates of ``traj`` (read from file ``source``, named in errors)."""
    if not has_coordinates(traj):
        raise _fail(source, "", "required: this trajectory carries no generalised coordinates "
                    "(the trajectories `interchange swing -o` writes do)", None)
    block = thaw(traj.extensions["interchange"]["generalised_coordinates"])
    if not isinstance(block, Mapping):
        raise _fail(source, "", "must be an object", block)
    model = block.get("model")
    if not isinstance(model, Mapping) or model.get("rig") != SWING_RIG:
        raise _fail(source, "/model/rig", f"must be {SWING_RIG!r}",
                    model.get("rig") if isinstance(model, Mapping) else model)
    segments = model.get("segments")
    if not isinstance(segments, int) or isinstance(segments, bool) or segments < 1:
        raise _fail(source, "/model/segments", "must be an integer ≥ 1", segments)
    docs = []
    for key, kind in (("fitting_document", FittingDocument), ("player", Player)):
        try:
            doc = wire.from_json(model.get(key), f"{source}:{POINTER}/model/{key}")
        except InterchangeError as exc:
            raise InterchangeError(str(exc)) from None
        if not isinstance(doc, kind):
            raise _fail(source, f"/model/{key}", f"must be a {kind.__name__} document",
                        doc.wire_version)
        docs.append(doc)
    document, player = docs
    tree = model_tree(document, player, segments)
    digest = tree_sha256(tree)
    if model.get("tree_sha256") != digest:
        raise _fail(source, "/model/tree_sha256", "must be the digest of the tree the embedded "
                    f"documents build with this version of interchange ({digest}): the "
                    "trajectory is for another model", model.get("tree_sha256"))
    names = tuple(c.name for c in tree.coordinates())
    if tuple(block.get("names") or ()) != names:
        raise _fail(source, "/names", f"must be the tree's {len(names)} coordinates in order",
                    block.get("names"))
    n = len(traj.samples)
    inputs = tree.inputs()
    input_names = block.get("input_names")
    if (not isinstance(input_names, list) or not input_names
            or any(name not in inputs for name in input_names)
            or len(set(input_names)) != len(input_names)):
        raise _fail(source, "/input_names", "must name inputs of the tree, each once "
                    f"({', '.join(inputs)})", input_names)
    return TrajectoryCoordinates(
        names=names,
        positions_rad=_matrix(block, "positions_rad", (n, len(names)), source),
        velocities_rad_s=_matrix(block, "velocities_rad_s", (n, len(names)), source),
        input_names=tuple(input_names),
        inputs_held_nm=_matrix(block, "inputs_held_nm", (n - 1, len(input_names)), source),
        document=document, player=player, segments=segments, tree=tree, tree_sha256=digest)
