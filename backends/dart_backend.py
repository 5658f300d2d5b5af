"""DART adapter (``dartpy``): a multibody tree as one skeleton.

Tree → DART: a body node per tree body, hung by a ``RevoluteJoint`` (``revolute``), an
``EulerJoint`` (``gimbal_xyz``: DART's default axis order XYZ, R = Rx(q₀) Ry(q₁) Rz(q₂)), a
``WeldJoint`` (``fixed``) or a ``FreeJoint`` (``free``), placed by
``setTransformFromParentBodyNode``. Springs and dampers are the joints' own spring stiffness
and damping coefficients, which DART integrates implicitly; the time step is 1e-4 s. Wrenches
and inputs are re-applied before every step (``World.step`` clears them). Readings are in the
world frame (``getSpatialVelocity(offset, World, World)``).
"""

from __future__ import annotations

import dartpy as dart
import numpy as np

from interchange.backends.base import FIRST_ORDER_IMPLICIT, EngineBackend, NumericalSettings
from interchange.backends.plant import Wrench
from interchange.multibody.tree import FIXED, FREE, GIMBAL_XYZ, REVOLUTE, WORLD, MultibodyTree
from interchange.spatial import RigidTransform

__all__ = ["BACKEND", "DartEngine"]


def _isometry(pose: RigidTransform) -> dart.math.Isometry3:
    transform = dart.math.Isometry3()
    transform.set_identity()
    if not np.array_equal(pose.rotation, np.eye(3)):
        transform.set_rotation(np.asarray(pose.rotation, float))
    transform.set_translation(np.asarray(pose.translation, float))
    return transform


_CREATE = {FREE: "createFreeJointAndBodyNodePair", FIXED: "createWeldJointAndBodyNodePair",
           REVOLUTE: "createRevoluteJointAndBodyNodePair",
           GIMBAL_XYZ: "createEulerJointAndBodyNodePair"}


class DartEngine:
    """A multibody tree in a DART world."""

    label = "DART"

    def __init__(self, tree: MultibodyTree, settings: NumericalSettings) -> None:
        self.tree, self.settings = tree, settings
        self._world = dart.simulation.World()
        self._world.setGravity(tree.gravity_in_world_m_s2.copy())
        self._world.setTimeStep(settings.time_step_s)
        skel = dart.dynamics.Skeleton(tree.name)
        nodes: dict[str, object] = {}
        self._axes: list[tuple[object, int]] = []  # (DART joint, index) per tree coordinate
        for body, joint in zip(tree.bodies, tree.joints, strict=True):
            parent = None if joint.parent == WORLD else nodes[joint.parent]
            dart_joint, node = getattr(skel, _CREATE[joint.kind])(parent)
            dart_joint.setName(joint.name)
            node.setName(body.name)
            if joint.kind == FREE:
                if not np.array_equal(joint.origin_in_parent.as_matrix(), np.eye(4)):
                    dart_joint.setTransformFromParentBodyNode(_isometry(joint.origin_in_parent))
            else:
                dart_joint.setTransformFromParentBodyNode(_isometry(joint.origin_in_parent))
            if joint.kind == REVOLUTE:
                dart_joint.setAxis(np.asarray(joint.axis, float))
            inertial = body.inertial
            node.setInertia(dart.dynamics.Inertia(float(inertial.mass_kg),
                                                  np.asarray(inertial.com_in_body_m, float),
                                                  np.asarray(inertial.inertia_about_com_kg_m2,
                                                             float)))
            for i in range(joint.coordinate_count):
                dart_joint.setSpringStiffness(i, float(joint.stiffness_nm_rad[i]))
                dart_joint.setDampingCoefficient(i, float(joint.damping_nms_rad[i]))
                dart_joint.setRestPosition(i, 0.0)
                self._axes.append((dart_joint, i))
            nodes[body.name] = node
        self._skel = skel
        self._world.addSkeleton(skel)
        self._nodes = [nodes[b.name] for b in tree.bodies]
        self._index = np.array([j.getIndexInSkeleton(i) for j, i in self._axes], dtype=int)
        self._wrenches: list[Wrench] = []
        self._forces = np.zeros(skel.getNumDofs())

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        self._skel.setPositions(np.zeros(self._skel.getNumDofs()))
        self._skel.setVelocities(np.zeros(self._skel.getNumDofs()))
        self._world.setTime(0.0)

    def positions(self) -> np.ndarray:
        return np.asarray(self._skel.getPositions())[self._index]

    def velocities(self) -> np.ndarray:
        return np.asarray(self._skel.getVelocities())[self._index]

    def set_state(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        q = np.asarray(self._skel.getPositions(), float)
        v = np.asarray(self._skel.getVelocities(), float)
        q[self._index], v[self._index] = positions, velocities
        self._skel.setPositions(q)
        self._skel.setVelocities(v)

    def stop(self) -> None:
        self._skel.setVelocities(np.zeros(self._skel.getNumDofs()))

    def set_damping(self, damping_nms_rad: np.ndarray) -> None:
        for (joint, i), c in zip(self._axes, damping_nms_rad, strict=True):
            joint.setDampingCoefficient(i, float(c))

    # ------------------------------------------------------------------ loads
    def set_wrenches(self, wrenches: list[Wrench]) -> None:
        self._wrenches = [w for w in wrenches
                          if w.force_in_world_n.any() or w.torque_in_world_nm.any()]

    def set_generalized_forces(self, forces: np.ndarray) -> None:
        self._forces = np.zeros(self._skel.getNumDofs())
        self._forces[self._index] = forces

    # ------------------------------------------------------------------ stepping
    def step(self, count: int) -> None:
        inputs = self._forces.any()
        for _ in range(count):
            for w in self._wrenches:  # World.step() clears external forces and commands
                node = self._nodes[w.body]
                node.addExtForce(w.force_in_world_n, w.point_in_body_m, False, True)
                node.addExtTorque(w.torque_in_world_nm, False)
            if inputs:
                self._skel.setForces(self._forces)
            self._world.step()

    # ------------------------------------------------------------------ readings
    def body_pose(self, body: int) -> RigidTransform:
        t = self._nodes[body].getWorldTransform()
        return RigidTransform(np.array(t.rotation()), np.array(t.translation()))

    def body_twist(self, body: int, point_in_body_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        world = dart.dynamics.Frame.World()
        twist = np.asarray(self._nodes[body].getSpatialVelocity(
            np.asarray(point_in_body_m, float), world, world))
        return twist[:3].copy(), twist[3:].copy()

    def mass_matrix(self) -> np.ndarray:
        return np.asarray(self._skel.getMassMatrix())[np.ix_(self._index, self._index)]

    def bias_forces(self) -> np.ndarray:
        engine = np.asarray(self._skel.getCoriolisAndGravityForces())[self._index]
        c = np.array([j.getDampingCoefficient(i) for j, i in self._axes], float)
        return engine + self.stiffness() * self.positions() + c * self.velocities()

    def stiffness(self) -> np.ndarray:
        return np.array([j.getSpringStiffness(i) for j, i in self._axes], float)


BACKEND = EngineBackend(
    name="dart", extra="dart", distribution="dartpy", engine=DartEngine,
    default_settings=NumericalSettings(
        integrator="semi-implicit Euler (DART World.step)", time_step_s=1e-4,
        stiffness_treatment="implicit (EulerJoint spring stiffness)",
        damping_treatment="implicit joint damping coefficients c = α k",
        numerical_damping=FIRST_ORDER_IMPLICIT))
