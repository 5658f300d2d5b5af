"""An engine-free kinematics oracle for multibody trees: forward kinematics written
independently of interchange.multibody.kinematics (4 × 4 homogeneous matrices and scipy's
rotations) and the mass matrix it implies, M = Σ m J_vᵀ J_v + J_ωᵀ I J_ω with the Jacobians by
central differences. tests/test_multibody_tree.py and tests/test_swing_double_pendulum.py check
the library and every engine against it."""

from __future__ import annotations

import numpy as np

from interchange.multibody.tree import GIMBAL_XYZ, REVOLUTE, WORLD, MultibodyTree
from interchange.spatial import RigidTransform, rotation_vector

__all__ = ["forward_kinematics", "oracle_mass_matrix"]


def forward_kinematics(tree: MultibodyTree, q: np.ndarray) -> list[RigidTransform]:
    """Each body's world pose at coordinates ``q`` (a free body at its reference pose), written
    independently of interchange.multibody.kinematics — 4 × 4 homogeneous matrices and scipy's
    rotations — so that it is an oracle for the library and the engines alike."""
    from scipy.spatial.transform import Rotation

    def homogeneous(t: RigidTransform) -> np.ndarray:
        out = np.eye(4)
        out[:3, :3], out[:3, 3] = t.rotation, t.translation
        return out

    world: list[np.ndarray] = []
    k = 0
    for i, joint in enumerate(tree.joints):
        parent = np.eye(4) if joint.parent == WORLD else world[tree.parent_index(i)]
        turn = np.eye(4)
        if joint.kind == REVOLUTE:
            turn[:3, :3] = Rotation.from_rotvec(joint.axis * q[k]).as_matrix()
        elif joint.kind == GIMBAL_XYZ:  # intrinsic x, then y, then z: scipy's "XYZ"
            turn[:3, :3] = Rotation.from_euler("XYZ", q[k:k + 3]).as_matrix()
        k += joint.coordinate_count
        world.append(parent @ homogeneous(joint.origin_in_parent) @ turn)
    return [RigidTransform(m[:3, :3], m[:3, 3]) for m in world]


def oracle_mass_matrix(tree: MultibodyTree, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    n = tree.coordinate_count
    jacobians = []
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = eps
        plus, minus = forward_kinematics(tree, q + dq), forward_kinematics(tree, q - dq)
        jacobians.append([((p.apply_point(b.inertial.com_in_body_m)
                            - m.apply_point(b.inertial.com_in_body_m)) / (2 * eps),
                           rotation_vector(p.rotation @ m.rotation.T) / (2 * eps))
                          for p, m, b in zip(plus, minus, tree.bodies, strict=True)])
    poses = forward_kinematics(tree, q)
    matrix = np.zeros((n, n))
    for k, (pose, body) in enumerate(zip(poses, tree.bodies, strict=True)):
        inertia = pose.rotation @ body.inertial.inertia_about_com_kg_m2 @ pose.rotation.T
        jv = np.array([jacobians[j][k][0] for j in range(n)]).T
        jw = np.array([jacobians[j][k][1] for j in range(n)]).T
        matrix += body.inertial.mass_kg * jv.T @ jv + jw.T @ inertia @ jw
    return matrix
