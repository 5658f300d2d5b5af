"""The tree as SDFormat 1.9 (loads in Drake through its own parser).

One ``<model>``; each link is posed in the model frame at the tree's reference pose (all
coordinates zero, a free body at its reference pose), so a joint's frame — its ``<pose>`` in the
child link, the identity — is the tree's joint frame J, and ``<axis><xyz>`` is in it. Joints
have one axis: a ``gimbal_xyz`` joint is three revolute joints through two massless links (an
explicit zero inertial: a link without one has 1 kg in SDFormat). Springs and dampers are the
axis' ``<dynamics>``: ``spring_stiffness``, ``spring_reference`` 0 and ``damping`` — Drake makes a
``RevoluteSpring`` and joint damping of them. A joint from the world is ``<parent>world``; a
free joint is no joint (a link without one floats). The file cannot hold gravity or actuators:
a comment states the gravity, and the inputs are listed in another (SDFormat has no actuator
element; Drake's ``drake:`` actuator extensions are not written). A head mesh is a
``<visual>`` of the head link.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from interchange.export.source import ExportSource
from interchange.export.xml_text import AxisJoint, axis_joints, document_bytes, num, rpy, sub, vec
from interchange.multibody.kinematics import body_poses
from interchange.multibody.tree import FIXED, FREE, WORLD, MultibodyTree
from interchange.spatial import RigidTransform

__all__ = ["write_sdf"]


def _pose(parent: ET.Element, pose: RigidTransform, relative_to: str | None = None) -> None:
    text = vec([*pose.translation, *rpy(pose.rotation)])
    if relative_to is None:
        sub(parent, "pose", text)
    else:
        sub(parent, "pose", text, relative_to=relative_to)


def _link_poses(tree: MultibodyTree) -> dict[str, RigidTransform]:
    """Every link's pose in the model (world) frame at the reference pose, massless links
    included (a gimbal's intermediate links sit at its joint frame when its angles are 0)."""
    poses = dict(zip((b.name for b in tree.bodies),
                     body_poses(tree, np.zeros(tree.coordinate_count)), strict=True))
    for joint in tree.joints:
        if joint.coordinate_count > 1:
            for name in joint.coordinate_names()[:-1]:
                poses[f"{name}_link"] = poses[joint.child]
    return poses


def _inertial(link: ET.Element, mass: float, com: np.ndarray, inertia: np.ndarray) -> None:
    element = sub(link, "inertial")
    _pose(element, RigidTransform(np.eye(3), com))
    sub(element, "mass", num(mass))
    values = sub(element, "inertia")
    for tag, (a, b) in (("ixx", (0, 0)), ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyy", (1, 1)),
                        ("iyz", (1, 2)), ("izz", (2, 2))):
        sub(values, tag, num(inertia[a, b]))


def _joint(model: ET.Element, joint: AxisJoint) -> None:
    element = sub(model, "joint", name=joint.name,
                  type="fixed" if joint.kind == FIXED else "revolute")
    sub(element, "parent", joint.parent)
    sub(element, "child", joint.child)
    if joint.kind == FIXED:
        return
    axis = sub(element, "axis")
    sub(axis, "xyz", vec(joint.axis))
    limit = sub(axis, "limit")
    sub(limit, "lower", "-1e16")
    sub(limit, "upper", "1e16")
    if joint.input is None:  # Drake actuates every joint whose effort is not 0
        sub(limit, "effort", "0")
    dynamics = sub(axis, "dynamics")
    sub(dynamics, "damping", num(joint.damping_nms_rad))
    sub(dynamics, "spring_reference", "0")
    sub(dynamics, "spring_stiffness", num(joint.stiffness_nm_rad))


def write_sdf(source: ExportSource) -> bytes:
    """The SDFormat document of ``source``'s tree."""
    tree = source.tree
    root = ET.Element("sdf", version="1.9")
    model = sub(root, "model", name=tree.name.replace(" ", "_"))
    poses = _link_poses(tree)
    joints = axis_joints(tree)
    for joint in joints:
        link = sub(model, "link", name=joint.child)
        _pose(link, poses[joint.child])
        if joint.massless:
            _inertial(link, 0.0, np.zeros(3), np.zeros((3, 3)))
        else:
            body = tree.bodies[tree.body_index(joint.child)]
            _inertial(link, body.inertial.mass_kg, body.inertial.com_in_body_m,
                      body.inertial.inertia_about_com_kg_m2)
            for visual in source.visuals:
                if visual.body == joint.child:
                    element = sub(link, "visual", name=visual.name)
                    mesh = sub(sub(element, "geometry"), "mesh")
                    sub(mesh, "uri", visual.relative_path)
    for joint in joints:
        if joint.kind != FREE:
            _joint(model, joint)
    for frame in tree.frames:
        element = sub(model, "frame", name=frame.name,
                      attached_to="__model__" if frame.body == WORLD else frame.body)
        _pose(element, frame.pose_in_body)
    inputs = [f"{j.input}→{j.name}" for j in joints if j.input is not None]
    model.append(ET.Comment(f" gravity (a model file cannot hold it): "
                            f"{vec(tree.gravity_in_world_m_s2)} m/s^2 in the world frame "))
    if inputs:
        model.append(ET.Comment(" actuated joints (no effort limit: Drake actuates them; the "
                                "passive joints have effort 0): " + ", ".join(inputs) + " "))
    return document_bytes(root, source.comment())
