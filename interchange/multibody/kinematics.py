"""Forward kinematics and a content digest of a multibody tree, without an engine.

:func:`body_poses` composes each joint's origin with its rotation (docs/multibody.md: revolute
child = J · R(axis, q), gimbal child = J · Rx(q₀) Ry(q₁) Rz(q₂)); a free body sits at its
reference pose unless ``free_pose`` is given. :func:`tree_sha256` is the SHA-256 of the tree's
canonical JSON description (:func:`tree_json`): every number that shapes the dynamics, so two
trees with the same digest build the same plant in every engine.
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

from interchange.multibody.tree import WORLD, Joint, MultibodyTree
from interchange.spatial import RigidTransform, rotation_about_axis
from interchange.wire import canonical_json

__all__ = ["joint_rotation", "body_poses", "frame_poses", "tree_json", "tree_sha256"]


def joint_rotation(joint: Joint, q: np.ndarray) -> np.ndarray:
    """The rotation of ``joint``'s child frame in its joint frame J at its coordinates ``q``."""
    r = np.eye(3)
    for axis, angle in zip(joint.axes_in_joint(), q, strict=True):
        r = r @ rotation_about_axis(axis, float(angle))
    return r


def body_poses(tree: MultibodyTree, q: np.ndarray,
               free_pose: RigidTransform | None = None) -> list[RigidTransform]:
    """Each body's frame in the world at coordinates ``q`` (the tree's coordinate order)."""
    q = np.asarray(q, float)
    if q.shape != (tree.coordinate_count,):
        raise ValueError(f"{tree.name}: {tree.coordinate_count} coordinates, got {q.shape}")
    poses: list[RigidTransform] = []
    for i, (joint, offset) in enumerate(zip(tree.joints, tree.coordinate_offsets(), strict=True)):
        parent = (RigidTransform.identity() if joint.parent == WORLD
                  else poses[tree.parent_index(i)])
        if joint.kind == "free" and free_pose is not None:
            poses.append(free_pose)
            continue
        local = joint_rotation(joint, q[offset:offset + joint.coordinate_count])
        poses.append(parent @ joint.origin_in_parent @ RigidTransform(local, np.zeros(3)))
    return poses


def frame_poses(tree: MultibodyTree, poses: list[RigidTransform],
                names: list[str] | None = None) -> dict[str, RigidTransform]:
    """The world pose of each named frame (all by default) from the bodies' ``poses``."""
    out = {}
    for name in names if names is not None else [f.name for f in tree.frames]:
        frame = tree.frame(name)
        body = (RigidTransform.identity() if frame.body == WORLD
                else poses[tree.body_index(frame.body)])
        out[name] = body @ frame.pose_in_body
    return out


def _transform(t: RigidTransform) -> dict[str, Any]:
    return {"rotation": t.rotation.tolist(), "translation": t.translation.tolist()}


def tree_json(tree: MultibodyTree) -> dict[str, Any]:
    """Everything that shapes the tree's dynamics, as plain JSON (SI)."""
    return {
        "bodies": [{"name": b.name, "mass_kg": float(b.inertial.mass_kg),
                    "com_in_body_m": b.inertial.com_in_body_m.tolist(),
                    "inertia_about_com_kg_m2": b.inertial.inertia_about_com_kg_m2.tolist()}
                   for b in tree.bodies],
        "joints": [{"name": j.name, "kind": j.kind, "parent": j.parent, "child": j.child,
                    "origin_in_parent": _transform(j.origin_in_parent),
                    "axis": None if j.axis is None else j.axis.tolist(),
                    "stiffness_nm_rad": j.stiffness_nm_rad.tolist(),
                    "damping_nms_rad": j.damping_nms_rad.tolist(), "inputs": list(j.inputs)}
                   for j in tree.joints],
        "frames": [{"name": f.name, "body": f.body, "pose_in_body": _transform(f.pose_in_body)}
                   for f in tree.frames],
        "gravity_in_world_m_s2": tree.gravity_in_world_m_s2.tolist(),
    }


def tree_sha256(tree: MultibodyTree) -> str:
    """SHA-256 of the canonical JSON of :func:`tree_json` (the tree's name is not part of it)."""
    return hashlib.sha256(canonical_json.dump_bytes(tree_json(tree))).hexdigest()
