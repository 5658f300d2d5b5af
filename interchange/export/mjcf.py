"""The tree as MJCF, MuJoCo's model format (loads with ``mujoco.MjModel.from_xml_path``).

A body per tree body, nested as the tree is, at its joint's origin (``pos``, ``quat`` w x y z);
its inertial explicit (``fullinertia``: the tensor's elements about the CoM in body axes), so no
geometry changes the mass properties. A ``revolute`` joint is a ``hinge``, a ``gimbal_xyz`` joint
three hinges about x, y, z in one body (MuJoCo composes a body's joints in order: R = Rx Ry Rz,
the tree's convention), a ``free`` joint a ``freejoint``, a ``fixed`` joint none. Springs and
dampers are the hinges' ``stiffness`` and ``damping`` (rest angle 0: ``springref`` 0); every input
is a ``motor`` (gear 1: the control is the torque in N·m). Gravity is the tree's; the time step
and integrator are those this project's MuJoCo adapter runs (:data:`INTEGRATOR`,
:data:`TIME_STEP_S`). A head mesh is a ``mesh`` asset and a visual-only geom (no contact,
density 0) on the head body.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from interchange.export.source import ExportSource
from interchange.export.xml_text import document_bytes, num, sub, vec
from interchange.multibody.tree import FIXED, FREE, WORLD
from interchange.spatial import matrix_to_quat

__all__ = ["write_mjcf", "INTEGRATOR", "TIME_STEP_S"]

#: The settings this project's MuJoCo adapter runs (backends/mujoco_backend.py, checked equal in
#: tests/test_export.py): the discrete integrator, which integrates joint stiffness and damping
#: implicitly, so the shaft's stiff torsion modes do not limit the step; MuJoCo's defaults
#: (Euler at 2 ms, explicit stiffness) blow up within milliseconds.
INTEGRATOR = "discrete"
#: Time step per rig: the adapter's declared step, and the swing's at most 1e-5 s
#: (interchange/swing/simulate.py).
TIME_STEP_S = {"cantilever": 1e-4, "free": 1e-4, "swing": 1e-5}


def write_mjcf(source: ExportSource) -> bytes:
    """The MJCF document of ``source``'s tree."""
    tree = source.tree
    root = ET.Element("mujoco", model=tree.name)
    sub(root, "compiler", angle="radian", autolimits="true")
    sub(root, "option", timestep=num(TIME_STEP_S[source.rig]), integrator=INTEGRATOR,
        gravity=vec(tree.gravity_in_world_m_s2))
    if source.visuals:
        assets = sub(root, "asset")
        for visual in source.visuals:
            sub(assets, "mesh", name=visual.name, file=visual.relative_path)
    world = sub(root, "worldbody")
    elements = {WORLD: world}
    motors = []
    for body, joint in zip(tree.bodies, tree.joints, strict=True):
        origin = joint.origin_in_parent
        attrs = {"name": body.name, "pos": vec(origin.translation)}
        if not np.array_equal(origin.rotation, np.eye(3)):
            attrs["quat"] = vec(matrix_to_quat(origin.rotation))
        element = sub(elements[joint.parent], "body", **attrs)
        i = body.inertial.inertia_about_com_kg_m2
        sub(element, "inertial", pos=vec(body.inertial.com_in_body_m),
            mass=num(body.inertial.mass_kg),
            fullinertia=vec([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]))
        for visual in source.visuals:
            if visual.body == body.name:  # seen, never touching: no contact, no mass
                sub(element, "geom", name=visual.name, type="mesh", mesh=visual.name,
                    contype="0", conaffinity="0", group="1", density="0")
        if joint.kind == FREE:
            sub(element, "freejoint", name=joint.name)
        elif joint.kind != FIXED:
            for k, (name, axis) in enumerate(zip(joint.coordinate_names(), joint.axes_in_joint(),
                                                 strict=True)):
                sub(element, "joint", name=name, type="hinge", axis=vec(axis),
                    stiffness=num(joint.stiffness_nm_rad[k]),
                    damping=num(joint.damping_nms_rad[k]), springref="0")
                if joint.inputs[k] is not None:
                    motors.append((joint.inputs[k], name))
        elements[body.name] = element
    for frame in tree.frames:
        parent = elements[frame.body]
        attrs = {"name": frame.name, "pos": vec(frame.pose_in_body.translation)}
        if not np.array_equal(frame.pose_in_body.rotation, np.eye(3)):
            attrs["quat"] = vec(matrix_to_quat(frame.pose_in_body.rotation))
        sub(parent, "site", **attrs, size="0.002")
    if motors:
        actuators = sub(root, "actuator")
        for name, joint_name in motors:
            sub(actuators, "motor", name=name, joint=joint_name, gear="1")
    return document_bytes(root, source.comment())
