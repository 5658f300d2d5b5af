"""The club's part of a multibody tree: the lumped club of :mod:`interchange.club.model` as an
engine-neutral :class:`~interchange.multibody.tree.MultibodyTree`, and the rig's hold on it.

:func:`club_part` lays out the club; how its rigid root is held is the rig's (or the golfer's)
business: on a clamped rig the root *is* the world (it is not a body: ``node_0`` hangs from the
world at the clamp), on the driven rig it is the body ``grip`` on a free joint, and a club held
in a golfer's hands is the ``grip`` welded to the world of its part, which
:meth:`MultibodyTree.graft` then hangs from the hands. :func:`club_tree` is the club on a rig.

Bodies, in order: the ``grip`` (when the root is a body), then ``segment_1`` … ``segment_N`` and
the ``head``, each hung by a ``gimbal_xyz`` joint ``node_i`` at its root node (the club model's
three-axis spring joint i, stiffness and damping per axis). Every body's frame is at its root
node with the butt frame's axes (the head's is the tip frame). Frames: ``butt`` (the butt
point, where a driven grip is loaded), ``grip_point`` (the middle of the grip, where the hands
centre, on whichever body holds that station), ``tip`` (the shaft tip point), ``head_cg`` and
``face_centre`` (both with the head frame H's axes). Gravity is off, as on every rig
(docs/club-model.md); a host tree's gravity applies to a grafted club.
"""

from __future__ import annotations

import numpy as np

from interchange.club.model import ClubModel
from interchange.club.rigs import Rig
from interchange.errors import ModelError
from interchange.multibody.tree import (
    FIXED,
    FREE,
    GIMBAL_XYZ,
    WORLD,
    Body,
    Frame,
    Inertial,
    Joint,
    MultibodyTree,
)
from interchange.spatial import RigidTransform

__all__ = ["club_tree", "club_part", "check_fits", "HEAD", "GRIP", "segment_name"]

HEAD, GRIP = "head", "grip"


def segment_name(index: int) -> str:
    return f"segment_{index + 1}"


def check_fits(model: ClubModel, rig: Rig) -> None:
    """Refuse a club model whose rigid root is not the rig's (built for another rig)."""
    if abs(rig.root_m - model.root_m) > 1e-12:
        raise ModelError(f"the club model's root length ({model.root_m * 1e3:g} mm) must equal "
                         f"the {rig.name} rig's ({rig.root_m * 1e3:g} mm)")


def _offset(z_m: float) -> RigidTransform:
    return RigidTransform(np.eye(3), np.array([0.0, 0.0, float(z_m)]))


def _station_frame(name: str, model: ClubModel, s_m: float, root_joint: str | None) -> Frame:
    """A frame on the undeformed shaft axis at ``s_m`` from the butt (butt-frame axes), on the
    body that holds that station: the root (the grip body, or the world when clamped) up to
    ``root_m``, else the segment whose span contains it."""
    if s_m <= model.root_m:
        return Frame(name, WORLD if root_joint is None else GRIP, _offset(s_m))
    for i, segment in enumerate(model.segments):
        if s_m <= segment.end_m or i == len(model.segments) - 1:
            return Frame(name, segment_name(i), _offset(s_m - segment.start_m))
    raise AssertionError("unreachable: a club has at least one segment")


def club_part(model: ClubModel, root_joint: str | None) -> MultibodyTree:
    """The club of ``model`` with its rigid root held by ``root_joint``: None (the root is the
    world, a clamp), ``"free"`` (a free ``grip`` body) or ``"fixed"`` (a ``grip`` welded to the
    part's world, to be grafted onto the body that holds it)."""
    if root_joint not in (None, FREE, FIXED):
        raise ModelError(f"the club's root is held by no joint, a free or a fixed one "
                         f"(got {root_joint!r})")
    bodies: list[Body] = []
    joints: list[Joint] = []
    parent = WORLD
    if root_joint is not None:
        root = model.root
        if not root.mass_kg > 0.0:
            raise ModelError("a grip body needs a rigid root of positive length (root_m > 0)")
        bodies.append(Body(GRIP, Inertial(root.mass_kg, root.cg_in_butt_m,
                                          root.inertia_cg_in_butt_kg_m2)))
        joints.append(Joint(f"{GRIP}_{root_joint}", root_joint, WORLD, GRIP))
        parent = GRIP
    parts = [(segment_name(i), seg.mass_kg, seg.cg_in_butt_m - [0.0, 0.0, joint.s_m],
              seg.inertia_cg_in_butt_kg_m2, joint)
             for i, (seg, joint) in enumerate(zip(model.segments, model.joints[:-1], strict=True))]
    tip = model.joints[-1]
    parts.append((HEAD, model.head.mass_kg, model.head.cg_from_tip_in_butt_m,
                  model.head.inertia_cg_in_butt_kg_m2, tip))
    previous_s = 0.0
    for name, mass, cg, inertia, joint in parts:
        bodies.append(Body(name, Inertial(mass, cg, inertia)))
        joints.append(Joint(f"node_{joint.index}", GIMBAL_XYZ, parent, name,
                            _offset(joint.s_m - previous_s),
                            stiffness_nm_rad=joint.stiffness_nm_rad,
                            damping_nms_rad=joint.damping_nms_rad))
        parent, previous_s = name, joint.s_m
    head_axes = model.head_rotation_in_tip
    frames = (Frame("butt", WORLD if root_joint is None else GRIP),
              _station_frame("grip_point", model, 0.5 * model.grip_length_m, root_joint),
              Frame("tip", HEAD),
              Frame("head_cg", HEAD, RigidTransform(head_axes, model.head.cg_from_tip_in_butt_m)),
              Frame("face_centre", HEAD, RigidTransform(head_axes,
                                                        model.face_centre_from_tip_in_butt_m)))
    return MultibodyTree(tuple(bodies), tuple(joints), frames, np.zeros(3), name="club")


def club_tree(model: ClubModel, rig: Rig) -> MultibodyTree:
    """The club of ``model`` on ``rig``: the part the club produces, held as the rig says."""
    check_fits(model, rig)
    tree = club_part(model, rig.root_joint)
    return MultibodyTree(tree.bodies, tree.joints, tree.frames, tree.gravity_in_world_m_s2,
                         name=f"club on {rig.name}")
