"""DART adapter (``dartpy``): the lumped club as one skeleton, an ``EulerJoint`` per node.

DART's ``EulerJoint`` (default axis order XYZ: R = Rx(q₀) Ry(q₁) Rz(q₂), the same coordinates as
the MuJoCo and Drake adapters) carries each node's three springs as the joint's own spring
stiffness and damping coefficients, which DART integrates implicitly; the time step is 1e-4 s.
External loads are re-applied before every step (``World.step`` clears them). Readings are in
the world frame (``getSpatialVelocity(offset, World, World)``). A non-finite state raises
:class:`~backends.base.SimulationError`.
"""

from __future__ import annotations

from importlib import metadata

import dartpy as dart
import numpy as np

from backends.base import (FIRST_ORDER_IMPLICIT, SETTLE_DAMPING_ALPHA_S, NumericalSettings,
                           SimulationError, check_fits, deflection_of, head_pose_of,
                           momentum_of_bodies, refuse_grip_load_when_clamped, step_until_at_rest)
from interchange.club_model import ClubModel
from interchange.rigs import Rig
from interchange.spatial import RigidTransform, ShaftDeflection

__all__ = ["BACKEND", "DartBackend", "DartPlant"]


def _offset(z: float) -> "dart.math.Isometry3":
    transform = dart.math.Isometry3()
    transform.set_identity()
    transform.set_translation(np.array([0.0, 0.0, float(z)]))
    return transform


def _pose(body) -> RigidTransform:
    t = body.getWorldTransform()
    return RigidTransform(np.array(t.rotation()), np.array(t.translation()))


class DartPlant:
    """A club on a rig in DART; world = the undeformed butt frame."""

    def __init__(self, model: ClubModel, rig: Rig, settings: NumericalSettings) -> None:
        check_fits(model, rig)
        self.model, self.rig, self.settings = model, rig, settings
        self._world = dart.simulation.World()
        self._world.setGravity(np.zeros(3))
        self._world.setTimeStep(settings.time_step_s)
        skel = dart.dynamics.Skeleton("club")
        parent, previous_s = None, 0.0
        self._grip = None
        if not rig.clamped:
            _joint, self._grip = skel.createFreeJointAndBodyNodePair(None)
            self._grip.setInertia(dart.dynamics.Inertia(
                model.root.mass_kg, model.root.cg_in_butt_m, model.root.inertia_cg_in_butt_kg_m2))
            parent = self._grip
        self._joints, self._segments = [], []
        parts = [(seg.mass_kg, seg.cg_in_butt_m - [0, 0, j.s_m], seg.inertia_cg_in_butt_kg_m2, j)
                 for seg, j in zip(model.segments, model.joints[:-1], strict=True)]
        parts.append((model.head.mass_kg, model.head.cg_from_tip_in_butt_m,
                      model.head.inertia_cg_in_butt_kg_m2, model.joints[-1]))
        for mass, cg, inertia, joint in parts:
            euler, body = skel.createEulerJointAndBodyNodePair(parent)
            euler.setTransformFromParentBodyNode(_offset(joint.s_m - previous_s))
            body.setInertia(dart.dynamics.Inertia(float(mass), np.asarray(cg, float),
                                                  np.asarray(inertia, float)))
            for i in range(3):
                euler.setSpringStiffness(i, float(joint.stiffness_nm_rad[i]))
                euler.setDampingCoefficient(i, float(joint.damping_nms_rad[i]))
                euler.setRestPosition(i, 0.0)
            self._joints.append(euler)
            self._segments.append(body)
            parent, previous_s = body, joint.s_m
        self._head = self._segments.pop()
        self._skel = skel
        self._world.addSkeleton(skel)
        self._free = 6 if self._grip is not None else 0
        self._stiffness = np.array([k for j in model.joints for k in j.stiffness_nm_rad])
        self._damping = np.array([c for j in model.joints for c in j.damping_nms_rad])
        self._bodies = ([self._grip] if self._grip is not None else []) + self._segments \
            + [self._head]
        self._loads = np.zeros((2, 6))
        self._steps = 0

    # ------------------------------------------------------------------ state and loads
    @property
    def time_s(self) -> float:
        return self._steps * self.settings.time_step_s

    def reset(self) -> None:
        self._skel.setPositions(np.zeros(self._skel.getNumDofs()))
        self._skel.setVelocities(np.zeros(self._skel.getNumDofs()))
        self._world.setTime(0.0)
        self._loads[:] = 0.0
        self._steps = 0

    def joint_angles_rad(self) -> np.ndarray:
        return np.asarray(self._skel.getPositions())[self._free:].reshape(-1, 3)

    def set_joint_state(self, angles_rad: np.ndarray, rates_rad_s: np.ndarray) -> None:
        q = np.asarray(self._skel.getPositions(), float)
        v = np.asarray(self._skel.getVelocities(), float)
        q[self._free:] = np.asarray(angles_rad, float).ravel()
        v[self._free:] = np.asarray(rates_rad_s, float).ravel()
        self._skel.setPositions(q)
        self._skel.setVelocities(v)

    def set_tip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        self._loads[0] = np.concatenate([force_in_world_n, torque_in_world_nm])

    def set_grip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        refuse_grip_load_when_clamped(self.rig)
        self._loads[1] = np.concatenate([force_in_world_n, torque_in_world_nm])

    def advance_to(self, time_s: float) -> None:
        dt = self.settings.time_step_s
        target = int(round(time_s / dt))
        loaded = [(body, row) for row, body in ((0, self._head), (1, self._grip))
                  if body is not None and self._loads[row].any()]
        zero = np.zeros(3)
        while self._steps < target:
            for body, row in loaded:  # World.step() clears external forces
                body.addExtForce(self._loads[row, :3], zero, False, True)
                body.addExtTorque(self._loads[row, 3:], False)
            self._world.step()
            self._steps += 1
        if not np.isfinite(self._skel.getPositions()).all():
            raise SimulationError(f"DART became unstable at t = {self.time_s:.6g} s "
                                  f"(dt = {dt:g} s)")

    def settle(self, tolerance_rad: float = 1e-12, max_time_s: float = 30.0) -> None:
        """Static solve: damp near-critically (α = SETTLE_DAMPING_ALPHA_S) and step to rest."""
        self._set_damping(SETTLE_DAMPING_ALPHA_S * self._stiffness)
        try:
            step_until_at_rest(self, tolerance_rad, max_time_s)
        finally:
            self._set_damping(self._damping)
            v = np.asarray(self._skel.getVelocities(), float)
            v[:] = 0.0
            self._skel.setVelocities(v)

    def _set_damping(self, values: np.ndarray) -> None:
        for n, joint in enumerate(self._joints):
            for i in range(3):
                joint.setDampingCoefficient(i, float(values[3 * n + i]))

    # ------------------------------------------------------------------------ readings
    def tip_pose_in_world(self) -> RigidTransform:
        return _pose(self._head)

    def head_pose_in_world(self) -> RigidTransform:
        return head_pose_of(self)

    def head_twist_at_cg(self) -> tuple[np.ndarray, np.ndarray]:
        world = dart.dynamics.Frame.World()
        twist = np.asarray(self._head.getSpatialVelocity(
            np.asarray(self.model.head.cg_from_tip_in_butt_m, float), world, world))
        return twist[:3].copy(), twist[3:].copy()

    def segment_poses_in_world(self) -> list[RigidTransform]:
        return [_pose(b) for b in self._segments]

    def butt_pose_in_world(self) -> RigidTransform:
        return RigidTransform.identity() if self._grip is None else _pose(self._grip)

    def shaft_deflection(self) -> ShaftDeflection:
        return deflection_of(self)

    def mass_matrix(self) -> np.ndarray:
        full = np.asarray(self._skel.getMassMatrix())
        return full[self._free:, self._free:]

    def stiffness_matrix(self) -> np.ndarray:
        return np.diag(np.array([j.getSpringStiffness(i) for j in self._joints
                                 for i in range(3)]))

    def momentum_in_world(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum and angular momentum about the club's CoM (world axes)."""
        world = dart.dynamics.Frame.World()

        def rows():
            for body in self._bodies:
                inertia = body.getInertia()
                local_com = np.asarray(inertia.getLocalCOM())
                twist = np.asarray(body.getSpatialVelocity(local_com, world, world))
                pose = _pose(body)
                yield (inertia.getMass(), pose.apply_point(local_com),
                       pose.rotation @ np.asarray(inertia.getMoment()) @ pose.rotation.T,
                       twist[3:], twist[:3])
        return momentum_of_bodies(rows())

    def energies_j(self) -> dict[str, float]:
        v = np.asarray(self._skel.getVelocities())
        q = self.joint_angles_rad().ravel()
        return {"kinetic": float(0.5 * v @ np.asarray(self._skel.getMassMatrix()) @ v),
                "elastic": float(0.5 * np.sum(self._stiffness * q * q))}


class DartBackend:
    name = "dart"
    extra = "dart"
    capabilities = frozenset({"static", "modal", "free_vibration", "driven", "energies",
                              "momentum"})
    default_settings = NumericalSettings(
        integrator="semi-implicit Euler (DART World.step)", time_step_s=1e-4,
        stiffness_treatment="implicit (EulerJoint spring stiffness)",
        damping_treatment="implicit joint damping coefficients c = α k",
        numerical_damping=FIRST_ORDER_IMPLICIT)

    def version(self) -> str:
        return metadata.version("dartpy")

    def build(self, model: ClubModel, rig: Rig,
              settings: NumericalSettings | None = None) -> DartPlant:
        return DartPlant(model, rig, settings or self.default_settings)


BACKEND = DartBackend()
