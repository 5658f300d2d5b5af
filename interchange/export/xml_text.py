"""XML for the model files: elements built in a fixed order, numbers in Python's shortest
round-trip form (a float read back is the float written), and one layout, so the same tree
gives the same bytes.

Also the pieces the URDF and SDF writers share: a tree's joints as single-axis joints
(:func:`axis_joints`: a ``gimbal_xyz`` joint becomes three revolute joints about x, y and z
through two massless links, R = Rx Ry Rz as in the tree) and roll-pitch-yaw angles
(:func:`rpy`, the fixed-axis x-y-z convention both formats use: R = Rz(yaw) Ry(pitch)
Rx(roll)).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from interchange.multibody.tree import FIXED, FREE, GIMBAL_XYZ, REVOLUTE, MultibodyTree
from interchange.spatial import RigidTransform

__all__ = ["num", "vec", "sub", "document_bytes", "rpy", "AxisJoint", "axis_joints"]


def num(value: float) -> str:
    """A number as written: the shortest string that reads back as the same float."""
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"a model file cannot hold {value}")
    if value == 0.0:
        return "0"
    text = repr(value)
    return text[:-2] if text.endswith(".0") else text


def vec(values: Iterable[float]) -> str:
    return " ".join(num(v) for v in values)


def sub(parent: ET.Element, tag: str, text: str | None = None, **attrs: str) -> ET.Element:
    """A child element (attributes in the order given)."""
    element = ET.SubElement(parent, tag, {k.rstrip("_"): v for k, v in attrs.items()})
    if text is not None:
        element.text = text
    return element


def document_bytes(root: ET.Element, comment: str) -> bytes:
    """The document with the provenance comment first inside the root element."""
    root.insert(0, ET.Comment(comment.replace("--", "- -")))
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="unicode", short_empty_elements=True)
    return ('<?xml version="1.0" encoding="utf-8"?>\n' + body + "\n").encode("utf-8")


def rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """Fixed-axis roll, pitch, yaw of ``rotation`` = Rz(yaw) Ry(pitch) Rx(roll)."""
    r = np.asarray(rotation, float)
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if math.hypot(r[0, 0], r[1, 0]) < 1e-12:  # gimbal lock: yaw folded into roll
        return math.atan2(-r[1, 2], r[1, 1]), pitch, 0.0
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


@dataclass(frozen=True)
class AxisJoint:
    """One single-axis (or fixed, or free) joint of a format without multi-axis spring joints.

    ``child`` is a body of the tree or a massless link (``massless``); ``coordinate`` names the
    tree coordinate it carries (None for fixed and free)."""

    name: str
    kind: str
    parent: str
    child: str
    origin_in_parent: RigidTransform
    axis: np.ndarray | None
    coordinate: str | None
    stiffness_nm_rad: float
    damping_nms_rad: float
    input: str | None
    massless: bool


def axis_joints(tree: MultibodyTree) -> list[AxisJoint]:
    """The tree's joints as single-axis joints, in tree order (module docstring)."""
    out: list[AxisJoint] = []
    identity = RigidTransform.identity()
    for joint in tree.joints:
        if joint.kind in (FIXED, FREE):
            out.append(AxisJoint(joint.name, joint.kind, joint.parent, joint.child,
                                 joint.origin_in_parent, None, None, 0.0, 0.0, None, False))
            continue
        names = joint.coordinate_names()
        axes = joint.axes_in_joint()
        parent = joint.parent
        for i, (name, axis) in enumerate(zip(names, axes, strict=True)):
            last = i == len(names) - 1
            child = joint.child if last else f"{name}_link"
            out.append(AxisJoint(name, REVOLUTE, parent, child,
                                 joint.origin_in_parent if i == 0 else identity,
                                 np.asarray(axis, float), name,
                                 float(joint.stiffness_nm_rad[i]), float(joint.damping_nms_rad[i]),
                                 joint.inputs[i], not last))
            parent = child
        assert joint.kind in (REVOLUTE, GIMBAL_XYZ)
    return out
