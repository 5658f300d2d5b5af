"""Drake adapter: the lumped club in a discrete ``MultibodyPlant`` (SAP), three revolute joints
per node through two massless intermediate bodies.

Settings (measured in tests/test_backends.py and docs/club-model.md): time step 1e-4 s with the
SAP solver. Spring stiffness is a ``JointActuator`` with ``PdControllerGains(p = k, d = 0)``
and desired state 0, which SAP treats implicitly; damping is joint damping c = α k, also
implicit. (``RevoluteSpring`` and bushings are applied explicitly and are unstable at this
step.) The three joints at a node rotate about x, then y, then z of the parent section, the
same coordinates as the MuJoCo adapter, so the two mass matrices are directly comparable.
"""

from __future__ import annotations

from importlib import metadata

import numpy as np
from pydrake.math import RigidTransform as DrakeTransform
from pydrake.multibody.plant import (DiscreteContactApproximation, ExternallyAppliedSpatialForce,
                                     MultibodyPlant)
from pydrake.multibody.tree import (FixedOffsetFrame, PdControllerGains, RevoluteJoint,
                                    RotationalInertia, SpatialInertia)
from pydrake.multibody.math import SpatialForce
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from backends.base import (FIRST_ORDER_IMPLICIT, SETTLE_DAMPING_ALPHA_S, NumericalSettings,
                           SimulationError, check_fits, deflection_of, head_pose_of,
                           refuse_grip_load_when_clamped, step_until_at_rest)
from interchange.club_model import ClubModel
from interchange.rigs import Rig
from interchange.spatial import RigidTransform, ShaftDeflection, cross3

__all__ = ["BACKEND", "DrakeBackend", "DrakePlant"]

_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
#: Settling stops when no angle moves more than this fraction of the largest joint angle in
#: 0.05 s: SAP converges to a relative tolerance, and at rest its angles jitter by ~1e-10 rad per
#: 0.05 s under a 1 N tip load (largest joint angle 1.5e-3 rad: 7e-8 of it) and proportionally
#: less under smaller loads (measured). 3e-7 is 4.5e-10 rad at 1 N; an absolute 5e-10 rad, used
#: before, stopped a 0.01 N equilibrium 0.2 % short.
SAP_SETTLE_RELATIVE = 3e-7


def _inertia(mass: float, cg: np.ndarray, inertia: np.ndarray) -> SpatialInertia:
    rot = RotationalInertia(inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1],
                            inertia[0, 2], inertia[1, 2])
    return SpatialInertia.MakeFromCentralInertia(mass, np.asarray(cg, float), rot)


class DrakePlant:
    """A club on a clamped rig in Drake; world = the undeformed butt frame."""

    def __init__(self, model: ClubModel, rig: Rig, settings: NumericalSettings) -> None:
        check_fits(model, rig)
        self.model, self.rig, self.settings = model, rig, settings
        builder = DiagramBuilder()
        plant = builder.AddSystem(MultibodyPlant(settings.time_step_s))
        plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
        self._joints: list[RevoluteJoint] = []
        self._actuators = []
        parent_frame, previous_s = plant.world_frame(), 0.0
        self._grip = None
        if not rig.clamped:  # a free grip body (Drake adds its floating joint at Finalize)
            self._grip = plant.AddRigidBody("grip", _inertia(
                model.root.mass_kg, model.root.cg_in_butt_m, model.root.inertia_cg_in_butt_kg_m2))
            parent_frame = self._grip.body_frame()
        bodies = [(f"segment_{i + 1}", seg.mass_kg, seg.cg_in_butt_m - [0, 0, j.s_m],
                   seg.inertia_cg_in_butt_kg_m2, j)
                  for i, (seg, j) in enumerate(zip(model.segments, model.joints[:-1],
                                                   strict=True))]
        tip = model.joints[-1]
        bodies.append(("head", model.head.mass_kg, model.head.cg_from_tip_in_butt_m,
                       model.head.inertia_cg_in_butt_kg_m2, tip))
        for index, (name, mass, cg, inertia, joint) in enumerate(bodies):
            node = plant.AddFrame(FixedOffsetFrame(
                f"node_{index}_on_parent", parent_frame,
                DrakeTransform([0.0, 0.0, joint.s_m - previous_s])))
            frame = node
            for axis_index, axis in enumerate(_AXES):
                last = axis_index == 2
                child = plant.AddRigidBody(
                    name if last else f"node_{index}_gimbal_{axis_index}",
                    _inertia(mass, cg, inertia) if last else SpatialInertia.Zero())
                revolute = plant.AddJoint(RevoluteJoint(
                    f"node_{index}_{'xyz'[axis_index]}", frame, child.body_frame(),
                    np.array(axis), float(joint.damping_nms_rad[axis_index])))
                actuator = plant.AddJointActuator(f"spring_{index}_{'xyz'[axis_index]}",
                                                  revolute)
                actuator.set_controller_gains(
                    PdControllerGains(p=float(joint.stiffness_nm_rad[axis_index]), d=0.0))
                self._joints.append(revolute)
                self._actuators.append(actuator)
                frame = child.body_frame()
            parent_frame, previous_s = frame, joint.s_m
        plant.Finalize()
        self._plant = plant
        self._head = plant.GetBodyByName("head")
        self._segments = [plant.GetBodyByName(f"segment_{i + 1}")
                          for i in range(len(model.segments))]
        self._diagram = builder.Build()
        self._simulator = Simulator(self._diagram)
        self._context = self._simulator.get_mutable_context()
        self._plant_context = plant.GetMyMutableContextFromRoot(self._context)
        nu = plant.num_actuated_dofs()
        plant.get_actuation_input_port().FixValue(self._plant_context, np.zeros(nu))
        plant.get_desired_state_input_port(plant.GetModelInstanceByName("DefaultModelInstance")
                                           ).FixValue(self._plant_context, np.zeros(2 * nu))
        self._velocity_index = np.array([j.velocity_start() for j in self._joints])
        self._position_index = np.array([j.position_start() for j in self._joints])
        self._stiffness = np.array([g for j in model.joints for g in j.stiffness_nm_rad])
        self._damping = np.array([g for j in model.joints for g in j.damping_nms_rad])
        self._default_q = plant.GetPositions(plant.CreateDefaultContext())
        self._loads = np.zeros((2, 6))  # rows: tip, grip; (force, torque) in world axes
        self._push_loads()
        self._steps = 0
        self._simulator.Initialize()

    # ------------------------------------------------------------------ state and loads
    @property
    def time_s(self) -> float:
        return self._steps * self.settings.time_step_s

    def reset(self) -> None:
        self._context.SetTime(0.0)
        self._steps = 0
        self._plant.SetPositions(self._plant_context, self._default_q)
        self._plant.SetVelocities(self._plant_context, np.zeros(self._plant.num_velocities()))
        self._loads[:] = 0.0
        self._push_loads()
        self._simulator.Initialize()

    def joint_angles_rad(self) -> np.ndarray:
        q = self._plant.GetPositions(self._plant_context)
        return q[self._position_index].reshape(-1, 3)

    def set_joint_state(self, angles_rad: np.ndarray, rates_rad_s: np.ndarray) -> None:
        q = self._default_q.copy()  # a free grip's quaternion must stay a unit quaternion
        v = np.zeros(self._plant.num_velocities())
        q[self._position_index] = np.asarray(angles_rad, float).ravel()
        v[self._velocity_index] = np.asarray(rates_rad_s, float).ravel()
        self._plant.SetPositions(self._plant_context, q)
        self._plant.SetVelocities(self._plant_context, v)

    def set_tip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        self._loads[0] = np.concatenate([force_in_world_n, torque_in_world_nm])
        self._push_loads()

    def set_grip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        refuse_grip_load_when_clamped(self.rig)
        self._loads[1] = np.concatenate([force_in_world_n, torque_in_world_nm])
        self._push_loads()

    def _push_loads(self) -> None:
        # Each load acts at its body's origin: the head body's is the shaft tip point, the
        # grip body's the butt point.
        loads = []
        for row, body in ((0, self._head), (1, self._grip)):
            if body is None:
                continue
            load = ExternallyAppliedSpatialForce()
            load.body_index = body.index()
            load.p_BoBq_B = np.zeros(3)
            load.F_Bq_W = SpatialForce(self._loads[row, 3:].copy(), self._loads[row, :3].copy())
            loads.append(load)
        self._plant.get_applied_spatial_force_input_port().FixValue(self._plant_context, loads)

    def advance_to(self, time_s: float) -> None:
        # Whole discrete steps. Drake's periodic update at t_k = k·dt (the first at t = 0) sets
        # the state for [t_k, t_k+1), so the state after n updates is reached just after
        # t_(n−1); advancing to (n − ½)·dt gets exactly n updates whatever the round-off in t,
        # and a sample at t = n·dt is the state after n steps, as in MuJoCo.
        dt = self.settings.time_step_s
        target = int(round(time_s / dt))
        if target <= self._steps:
            return
        try:
            self._simulator.AdvanceTo((target - 0.5) * dt)
            self._steps = target
        except RuntimeError as exc:
            raise SimulationError(f"Drake failed at t = {self.time_s:.6g} s: {exc}") from None
        if not np.isfinite(self._plant.GetPositionsAndVelocities(self._plant_context)).all():
            raise SimulationError(f"Drake became unstable at t = {self.time_s:.6g} s "
                                  f"(dt = {self.settings.time_step_s:g} s)")

    def settle(self, tolerance_rad: float = 1e-12, max_time_s: float = 30.0) -> None:
        """Static solve: damp near-critically (α = SETTLE_DAMPING_ALPHA_S) and step to rest,
        to ``tolerance_rad`` plus SAP's relative floor (:data:`SAP_SETTLE_RELATIVE`)."""
        for joint, k in zip(self._joints, self._stiffness, strict=True):
            joint.SetDamping(self._plant_context, SETTLE_DAMPING_ALPHA_S * float(k))
        try:
            step_until_at_rest(self, tolerance_rad, max_time_s, relative=SAP_SETTLE_RELATIVE)
        finally:
            for joint, c in zip(self._joints, self._damping, strict=True):
                joint.SetDamping(self._plant_context, float(c))
            self._plant.SetVelocities(self._plant_context,
                                      np.zeros(self._plant.num_velocities()))

    # ------------------------------------------------------------------------ readings
    def tip_pose_in_world(self) -> RigidTransform:
        pose = self._plant.EvalBodyPoseInWorld(self._plant_context, self._head)
        return RigidTransform(pose.rotation().matrix().copy(), pose.translation().copy())

    def head_pose_in_world(self) -> RigidTransform:
        return head_pose_of(self)

    def head_twist_at_cg(self) -> tuple[np.ndarray, np.ndarray]:
        twist = self._plant.EvalBodySpatialVelocityInWorld(self._plant_context, self._head)
        omega, v_origin = twist.rotational().copy(), twist.translational().copy()
        r = self.tip_pose_in_world().apply_vector(self.model.head.cg_from_tip_in_butt_m)
        return omega, v_origin + cross3(omega, r)

    def segment_poses_in_world(self) -> list[RigidTransform]:
        poses = []
        for body in self._segments:
            pose = self._plant.EvalBodyPoseInWorld(self._plant_context, body)
            poses.append(RigidTransform(pose.rotation().matrix().copy(),
                                        pose.translation().copy()))
        return poses

    def butt_pose_in_world(self) -> RigidTransform:
        if self._grip is None:
            return RigidTransform.identity()
        pose = self._plant.EvalBodyPoseInWorld(self._plant_context, self._grip)
        return RigidTransform(pose.rotation().matrix().copy(), pose.translation().copy())

    def shaft_deflection(self) -> ShaftDeflection:
        return deflection_of(self)

    def mass_matrix(self) -> np.ndarray:
        full = self._plant.CalcMassMatrix(self._plant_context)
        return full[np.ix_(self._velocity_index, self._velocity_index)]

    def stiffness_matrix(self) -> np.ndarray:
        gains = [a.get_controller_gains().p for a in self._actuators]
        return np.diag(np.array(gains, float))

    def momentum_in_world(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum and angular momentum about the club's CoM, world axes."""
        com = self._plant.CalcCenterOfMassPositionInWorld(self._plant_context)
        h = self._plant.CalcSpatialMomentumInWorldAboutPoint(self._plant_context, com)
        return h.translational().copy(), h.rotational().copy()

    def energies_j(self) -> dict[str, float]:
        q = self.joint_angles_rad().ravel()
        v_all = self._plant.GetVelocities(self._plant_context)
        kinetic = 0.5 * v_all @ self._plant.CalcMassMatrix(self._plant_context) @ v_all
        return {"kinetic": float(kinetic),
                "elastic": float(0.5 * np.sum(self._stiffness * q * q))}


class DrakeBackend:
    name = "drake"
    extra = "drake"
    capabilities = frozenset({"static", "modal", "free_vibration", "driven", "energies",
                              "momentum"})
    default_settings = NumericalSettings(
        integrator="discrete SAP", time_step_s=1e-4,
        stiffness_treatment="implicit (JointActuator PD gains p = k, desired state 0, in SAP)",
        damping_treatment="implicit joint damping c = α k",
        numerical_damping=FIRST_ORDER_IMPLICIT)

    def version(self) -> str:
        return metadata.version("drake")

    def build(self, model: ClubModel, rig: Rig,
              settings: NumericalSettings | None = None) -> DrakePlant:
        return DrakePlant(model, rig, settings or self.default_settings)


BACKEND = DrakeBackend()
