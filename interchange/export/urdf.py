"""The tree as URDF (loads in PyBullet, Drake and DART through their own parsers).

URDF joints have one axis: a ``gimbal_xyz`` joint is three revolute joints (``node_i_x``,
``_y``, ``_z``) through two massless links (:func:`~interchange.export.xml_text.axis_joints`).
A link's frame is its joint's (``<origin>`` in the parent link, rpy fixed-axis angles); the
inertial is at the CoM with the body's axes. A clamped root (a joint from the world) hangs from
a link named ``world`` — Drake's world body, and the fixed base of PyBullet's and DART's loaders —
and a free joint is a floating root link (URDF has no free joint: the loaders float the root).
Joint damping is ``<dynamics damping>``; URDF has no joint stiffness, so the springs (and the
damping again) go into a sidecar JSON beside the file, ``NAME.springs.json`` (docs/export.md),
which the user's loader applies as τ = −k q − c q̇. Every input is a ``<transmission>``
(``SimpleTransmission``, reduction 1), which Drake reads as an actuator. A head mesh is a
``<visual>`` of the head link.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from interchange.export.source import ExportSource
from interchange.export.xml_text import AxisJoint, axis_joints, document_bytes, num, rpy, sub, vec
from interchange.multibody.tree import FIXED, FREE, WORLD, MultibodyTree
from interchange.spatial import RigidTransform

__all__ = ["write_urdf", "springs_sidecar", "SIDECAR_FORMAT"]

#: The sidecar's format name.
SIDECAR_FORMAT = "interchange/joint-springs/v1"


def _origin(parent: ET.Element, pose: RigidTransform) -> None:
    sub(parent, "origin", xyz=vec(pose.translation), rpy=vec(rpy(pose.rotation)))


def _link(robot: ET.Element, name: str, tree: MultibodyTree | None,
          visuals: tuple = ()) -> None:
    """A link; ``tree`` None: the world (no inertial) or a gimbal's intermediate link (an
    explicit zero inertial: PyBullet gives a link without one 1 kg)."""
    link = sub(robot, "link", name=name)
    if name == WORLD:
        return
    inertial = sub(link, "inertial")
    if tree is None:
        mass, com, i = 0.0, np.zeros(3), np.zeros((3, 3))
    else:
        body = tree.bodies[tree.body_index(name)]
        mass, com = body.inertial.mass_kg, body.inertial.com_in_body_m
        i = body.inertial.inertia_about_com_kg_m2
    _origin(inertial, RigidTransform(np.eye(3), com))
    sub(inertial, "mass", value=num(mass))
    sub(inertial, "inertia", ixx=num(i[0, 0]), ixy=num(i[0, 1]), ixz=num(i[0, 2]),
        iyy=num(i[1, 1]), iyz=num(i[1, 2]), izz=num(i[2, 2]))
    for visual in visuals:
        if visual.body == name:
            element = sub(link, "visual", name=visual.name)
            sub(sub(element, "geometry"), "mesh", filename=visual.relative_path)


def _joint(robot: ET.Element, joint: AxisJoint) -> None:
    element = sub(robot, "joint", name=joint.name,
                  type="fixed" if joint.kind == FIXED else "continuous")
    _origin(element, joint.origin_in_parent)
    sub(element, "parent", link=joint.parent)
    sub(element, "child", link=joint.child)
    if joint.kind != FIXED:
        sub(element, "axis", xyz=vec(joint.axis))
        sub(element, "dynamics", damping=num(joint.damping_nms_rad), friction="0")


def write_urdf(source: ExportSource) -> bytes:
    """The URDF document of ``source``'s tree (its springs: :func:`springs_sidecar`)."""
    tree = source.tree
    robot = ET.Element("robot", name=tree.name.replace(" ", "_"))
    joints = axis_joints(tree)
    if any(j.parent == WORLD and j.kind != FREE for j in joints):
        _link(robot, WORLD, None)
    transmissions = []
    for joint in joints:
        _link(robot, joint.child, None if joint.massless else tree, source.visuals)
        if joint.kind != FREE:
            _joint(robot, joint)
        if joint.input is not None:
            transmissions.append(joint)
    for joint in transmissions:
        element = sub(robot, "transmission", name=f"{joint.input}_transmission")
        sub(element, "type", "transmission_interface/SimpleTransmission")
        sub(sub(element, "joint", name=joint.name), "hardwareInterface",
            "hardware_interface/EffortJointInterface")
        actuator = sub(element, "actuator", name=joint.input)
        sub(actuator, "mechanicalReduction", "1")
    robot.append(ET.Comment(f" gravity (the file cannot hold it): "
                            f"{vec(tree.gravity_in_world_m_s2)} m/s^2 in the world frame "))
    return document_bytes(robot, source.comment())


def springs_sidecar(source: ExportSource, model_file: str) -> dict[str, Any]:
    """What URDF cannot hold: the springs and dampers, one row per coordinate, and the tree's
    frames (link, xyz, rpy as in ``<origin>``; JSON, SI)."""
    rows = [{"joint": j.name, "stiffness_nm_rad": j.stiffness_nm_rad,
             "damping_nms_rad": j.damping_nms_rad, "rest_angle_rad": 0.0}
            for j in axis_joints(source.tree) if j.coordinate is not None]
    frames = [{"name": f.name, "link": f.body, "xyz": f.pose_in_body.translation.tolist(),
               "rpy": list(rpy(f.pose_in_body.rotation))} for f in source.tree.frames]
    return {"format": SIDECAR_FORMAT, "model_file": model_file,
            "law": "tau = -stiffness * q - damping * qdot on each joint, in N·m",
            "provenance": source.provenance, "joints": rows, "frames": frames}
