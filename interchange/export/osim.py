"""The tree as an OpenSim 4 model file (``.osim``; loads with ``opensim.Model(path)``). A ``Body``
per tree body (mass, ``mass_center``, ``inertia`` about the CoM in body axes: Ixx Iyy Izz Ixy
Ixz Iyz, the tensor's elements). Each joint's parent frame is a ``PhysicalOffsetFrame`` at J
(translation and body-fixed x-y-z Euler angles); the child frame is the child body's (turned
for a pin). A ``gimbal_xyz`` joint is a ``GimbalJoint`` (Simbody's body-fixed x-y-z gimbal: R =
Rx(q₀) Ry(q₁) Rz(q₂), the tree's convention, coordinates ``NAME_x``, ``_y``, ``_z``), a
``revolute`` joint a ``PinJoint`` with both frames turned so that their z is the axis (R_a with
R_a z = a in J and in the child: child = J R_a Rz(q) R_aᵀ = J R(a, q)), a ``fixed`` joint a
``WeldJoint``, a ``free`` joint a ``FreeJoint`` (coordinates ``NAME_rx`` … ``NAME_tz``, zero at
the reference pose). Every coordinate with a spring or damper carries a
``SpringGeneralizedForce`` (stiffness k, rest length 0, viscosity c); every input is a
``CoordinateActuator`` (optimal force 1 N·m: the control is the torque). The tree's frames are
``Marker``s (a marker is a point: the frames' orientations are not held). Gravity is the
model's ``<gravity>``. A head mesh is a ``Mesh`` attached to the head body.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from interchange.export.source import ExportSource
from interchange.export.xml_text import document_bytes, num, sub, vec
from interchange.multibody.tree import FIXED, FREE, GIMBAL_XYZ, REVOLUTE, WORLD, Joint
from interchange.spatial import rotation_about_axis

__all__ = ["write_osim", "euler_xyz", "FREE_COORDINATES"]

#: The coordinate suffixes of a free joint, in OpenSim's order (rotations, then translations).
FREE_COORDINATES = ("rx", "ry", "rz", "tx", "ty", "tz")


def euler_xyz(rotation: np.ndarray) -> tuple[float, float, float]:
    """Body-fixed x-y-z Euler angles (a, b, c) of ``rotation`` = Rx(a) Ry(b) Rz(c); b from
    atan2 (accurate at every angle, where asin loses half the digits near ±90°)."""
    r = np.asarray(rotation, float)
    cos_b = math.hypot(r[0, 0], r[0, 1])
    b = math.atan2(r[0, 2], cos_b)
    if cos_b < 1e-12:  # gimbal lock: c folded into a
        return math.atan2(r[2, 1], r[1, 1]), b, 0.0
    return math.atan2(-r[1, 2], r[2, 2]), b, math.atan2(-r[0, 1], r[0, 0])


def _turn_z_to(axis: np.ndarray) -> np.ndarray:
    """A rotation taking z to the unit vector ``axis``: about z × axis by the angle between
    them (atan2: accurate for any axis, −z included, where it is a half turn about x)."""
    z = np.array([0.0, 0.0, 1.0])
    a = np.asarray(axis, float)
    normal = np.cross(z, a)
    sine = float(np.linalg.norm(normal))
    if sine < 1e-15:
        return np.eye(3) if a[2] > 0.0 else np.diag([1.0, -1.0, -1.0])
    return rotation_about_axis(normal / sine, math.atan2(sine, float(z @ a)))


def _path(body: str) -> str:
    return "/ground" if body == WORLD else f"/bodyset/{body}"


def _offset(frames: ET.Element, name: str, body: str, translation, rotation) -> None:
    frame = sub(frames, "PhysicalOffsetFrame", name=name)
    sub(frame, "socket_parent", _path(body))
    sub(frame, "translation", vec(translation))
    sub(frame, "orientation", vec(euler_xyz(rotation)))


def _coordinates(joint: Joint) -> list[str]:
    if joint.kind == FREE:
        return [f"{joint.name}_{s}" for s in FREE_COORDINATES]
    return joint.coordinate_names()


def _joint(joints: ET.Element, joint: Joint) -> None:
    tag = {GIMBAL_XYZ: "GimbalJoint", REVOLUTE: "PinJoint", FIXED: "WeldJoint",
           FREE: "FreeJoint"}[joint.kind]
    element = sub(joints, tag, name=joint.name)
    sub(element, "socket_parent_frame", f"{joint.name}_in_parent")
    sub(element, "socket_child_frame", f"{joint.name}_in_child")
    names = _coordinates(joint)
    if names:
        coordinates = sub(element, "coordinates")
        for name in names:
            coordinate = sub(coordinates, "Coordinate", name=name)
            sub(coordinate, "default_value", "0")
            sub(coordinate, "clamped", "false")
    turn = _turn_z_to(joint.axis) if joint.kind == REVOLUTE else np.eye(3)
    frames = sub(element, "frames")
    origin = joint.origin_in_parent
    _offset(frames, f"{joint.name}_in_parent", joint.parent, origin.translation,
            origin.rotation @ turn)
    _offset(frames, f"{joint.name}_in_child", joint.child, np.zeros(3), turn)


def write_osim(source: ExportSource) -> bytes:
    """The ``.osim`` document of ``source``'s tree."""
    tree = source.tree
    root = ET.Element("OpenSimDocument", Version="40000")
    model = sub(root, "Model", name=tree.name.replace(" ", "_"))
    sub(model, "gravity", vec(tree.gravity_in_world_m_s2))
    bodies = sub(sub(model, "BodySet", name="bodyset"), "objects")
    for body in tree.bodies:
        element = sub(bodies, "Body", name=body.name)
        sub(element, "mass", num(body.inertial.mass_kg))
        sub(element, "mass_center", vec(body.inertial.com_in_body_m))
        i = body.inertial.inertia_about_com_kg_m2
        sub(element, "inertia", vec([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]))
        shown = [v for v in source.visuals if v.body == body.name]
        if shown:
            geometry = sub(element, "attached_geometry")
            for visual in shown:
                mesh = sub(geometry, "Mesh", name=visual.name)
                sub(mesh, "socket_frame", f"/bodyset/{body.name}")
                sub(mesh, "mesh_file", visual.relative_path)
    joints = sub(sub(model, "JointSet", name="jointset"), "objects")
    for joint in tree.joints:
        _joint(joints, joint)
    forces = sub(sub(model, "ForceSet", name="forceset"), "objects")
    for c in tree.coordinates():
        if c.stiffness_nm_rad > 0.0 or c.damping_nms_rad > 0.0:
            spring = sub(forces, "SpringGeneralizedForce", name=f"{c.name}_spring")
            sub(spring, "coordinate", c.name)
            sub(spring, "stiffness", num(c.stiffness_nm_rad))
            sub(spring, "rest_length", "0")
            sub(spring, "viscosity", num(c.damping_nms_rad))
    for c in tree.coordinates():
        if c.input is not None:
            actuator = sub(forces, "CoordinateActuator", name=c.input)
            sub(actuator, "coordinate", c.name)
            sub(actuator, "optimal_force", "1")
    markers = sub(sub(model, "MarkerSet", name="markerset"), "objects")
    for frame in tree.frames:
        marker = sub(markers, "Marker", name=frame.name)
        sub(marker, "socket_parent_frame", _path(frame.body))
        sub(marker, "location", vec(frame.pose_in_body.translation))
    return document_bytes(root, source.comment())
