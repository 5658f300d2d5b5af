"""Drake adapter: a multibody tree in a ``MultibodyPlant``, continuous (the default) or discrete.

Tree → Drake: a rigid body per tree body; a ``revolute`` joint is a ``RevoluteJoint`` at a
``FixedOffsetFrame`` of the parent, a ``gimbal_xyz`` joint three of them (about x, then y, then
z) through two massless intermediate bodies, a ``fixed`` joint a ``WeldJoint``, a ``free`` joint
Drake's own floating joint (added at ``Finalize``). A damper is the joint's damping c. Inputs go
to the applied-generalized-force port, wrenches to the applied-spatial-force port (at their point
on the body).

Two ways to integrate, chosen by the settings (``NumericalSettings.variable_step``):

* **Continuous, Radau3** (:data:`BACKEND`'s declared settings). A continuous plant whose springs
  are ``RevoluteSpring`` force elements, integrated by Drake's error-controlled, L-stable,
  third-order implicit Radau IIA integrator at target accuracy :data:`RADAU_ACCURACY`, its steps
  no longer than the declared ``time_step_s``. It resolves the chain's dynamics in time with no
  numerical damping of its own (measured against OpenSim's CPodes and PyBullet: docs/club-
  model.md), and it is 6-20x faster than SAP at the 1e-5 s step the first-order engines need
  for the same agreement (benchmarks/bench_conform.py). ``integrate_to(t)`` ends a step exactly
  at t (``Simulator.AdvanceTo``), so every reading is at its sample time.
* **Discrete, SAP** (:data:`DISCRETE_SAP_SETTINGS`): a discrete plant whose springs are
  ``JointActuator`` + ``PdControllerGains(p = k, d = 0)`` with desired state 0, which SAP treats
  implicitly (first-order implicit, like MuJoCo's and DART's steps; ``RevoluteSpring`` and
  bushings are applied explicitly there and are unstable at 1e-4 s). Settling stops at a
  relative floor (:data:`SAP_SETTLE_RELATIVE`).
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform as DrakeTransform
from pydrake.math import RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    DiscreteContactApproximation,
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
)
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    RevoluteJoint,
    RevoluteSpring,
    RotationalInertia,
    SpatialInertia,
    WeldJoint,
)
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder

from interchange.backends.base import (
    FIRST_ORDER_IMPLICIT,
    NO_NUMERICAL_DAMPING,
    EngineBackend,
    NumericalSettings,
    SimulationError,
)
from interchange.backends.plant import Wrench
from interchange.multibody.tree import FIXED, FREE, GIMBAL_XYZ, WORLD, MultibodyTree
from interchange.spatial import RigidTransform, cross3

__all__ = ["BACKEND", "DrakeEngine", "SAP_SETTLE_RELATIVE", "RADAU_ACCURACY", "RADAU_MAX_STEP_S",
           "DISCRETE_SAP_SETTINGS"]

#: Target accuracy of the Radau3 integrator (Drake's relative local error measure). Measured on
#: the example club against OpenSim's CPodes at 1e-7: 1e-4 keeps every ring-down, driven and
#: swing trajectory within 0.15 % of OpenSim's, and 1e-5 costs 2-2.5x the time for about half the
#: error (docs/club-model.md, "Drake's integrator").
RADAU_ACCURACY = 1e-4
#: The longest step Radau3 may take, reported as the time step.
RADAU_MAX_STEP_S = 1e-3

#: Settling stops when no angle moves more than this fraction of the largest joint angle in
#: 0.05 s: SAP converges to a relative tolerance, and at rest its angles jitter in proportion to
#: the load (measured on the lumped club: ~1e-10 rad per 0.05 s under a 1 N tip load, whose
#: largest joint angle is 1.5e-3 rad: 7e-8 of it, and proportionally less under smaller loads).
#: 3e-7 is 4.5e-10 rad at 1 N; an absolute 5e-10 rad, used before, stopped a 0.01 N equilibrium
#: 0.2 % short.
SAP_SETTLE_RELATIVE = 3e-7


def _inertia(inertial) -> SpatialInertia:
    i = inertial.inertia_about_com_kg_m2
    rot = RotationalInertia(i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2])
    return SpatialInertia.MakeFromCentralInertia(float(inertial.mass_kg),
                                                 np.asarray(inertial.com_in_body_m, float), rot)


def _drake_transform(pose: RigidTransform) -> DrakeTransform:
    if np.array_equal(pose.rotation, np.eye(3)):
        return DrakeTransform(np.asarray(pose.translation, float))
    return DrakeTransform(RotationMatrix(np.asarray(pose.rotation, float)),
                          np.asarray(pose.translation, float))


class DrakeEngine:
    """A multibody tree in a discrete Drake ``MultibodyPlant``."""

    label = "Drake"

    def __init__(self, tree: MultibodyTree, settings: NumericalSettings) -> None:
        self.tree, self.settings = tree, settings
        self.continuous = bool(settings.variable_step)
        builder = DiagramBuilder()
        plant = builder.AddSystem(MultibodyPlant(0.0 if self.continuous
                                                 else settings.time_step_s))
        if not self.continuous:
            plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
        plant.mutable_gravity_field().set_gravity_vector(tree.gravity_in_world_m_s2.copy())
        self._revolutes: list[RevoluteJoint] = []  # one per tree coordinate
        self._actuators: list = []  # the SAP spring of each coordinate, or None
        self._stiffness: list[float] = []
        bodies = {}
        for body, joint in zip(tree.bodies, tree.joints, strict=True):
            if joint.kind == FREE:
                bodies[body.name] = plant.AddRigidBody(body.name, _inertia(body.inertial))
                continue
            parent = (plant.world_frame() if joint.parent == WORLD
                      else bodies[joint.parent].body_frame())
            frame = plant.AddFrame(FixedOffsetFrame(f"{joint.name}_on_parent", parent,
                                                    _drake_transform(joint.origin_in_parent)))
            if joint.kind == FIXED:
                bodies[body.name] = plant.AddRigidBody(body.name, _inertia(body.inertial))
                plant.AddJoint(WeldJoint(joint.name, frame, bodies[body.name].body_frame(),
                                         DrakeTransform()))
                continue
            count = joint.coordinate_count
            for a, (axis, name) in enumerate(zip(joint.axes_in_joint(),
                                                 joint.coordinate_names(), strict=True)):
                last = a == count - 1
                child = plant.AddRigidBody(
                    body.name if last else f"{joint.name}_gimbal_{a}",
                    _inertia(body.inertial) if last else SpatialInertia.Zero())
                revolute = plant.AddJoint(RevoluteJoint(
                    name, frame, child.body_frame(), np.asarray(axis, float),
                    float(joint.damping_nms_rad[a])))
                k = float(joint.stiffness_nm_rad[a])
                actuator = None
                if k > 0.0 and self.continuous:
                    plant.AddForceElement(RevoluteSpring(revolute, 0.0, k))
                elif k > 0.0:
                    actuator = plant.AddJointActuator(f"spring_{name}", revolute)
                    actuator.set_controller_gains(PdControllerGains(p=k, d=0.0))
                self._revolutes.append(revolute)
                self._actuators.append(actuator)
                self._stiffness.append(k)
                frame = child.body_frame()
                if last:
                    bodies[body.name] = child
            assert joint.kind == GIMBAL_XYZ or count == 1
        plant.Finalize()
        self._plant = plant
        self._bodies = [bodies[b.name] for b in tree.bodies]
        free = tree.free_joint
        if free is not None and not np.array_equal(tree.joints[free].origin_in_parent.as_matrix(),
                                                    np.eye(4)):
            plant.SetDefaultFloatingBaseBodyPose(
                self._bodies[free], _drake_transform(tree.joints[free].origin_in_parent))
        self._diagram = builder.Build()
        self._simulator = Simulator(self._diagram)
        if self.continuous:
            ResetIntegratorFromFlags(self._simulator, "radau3", settings.time_step_s)
            self._simulator.get_mutable_integrator().set_target_accuracy(RADAU_ACCURACY)
        self._context = self._simulator.get_mutable_context()
        self._ctx = plant.GetMyMutableContextFromRoot(self._context)
        nu = plant.num_actuated_dofs()
        if nu:
            plant.get_actuation_input_port().FixValue(self._ctx, np.zeros(nu))
            plant.get_desired_state_input_port(
                plant.GetModelInstanceByName("DefaultModelInstance")).FixValue(
                    self._ctx, np.zeros(2 * nu))
        self._v = np.array([j.velocity_start() for j in self._revolutes], dtype=int)
        self._q = np.array([j.position_start() for j in self._revolutes], dtype=int)
        self._default_q = plant.GetPositions(plant.CreateDefaultContext())
        self._steps = 0
        self._stale_integrator = False
        self.set_wrenches([])
        self.set_generalized_forces(np.zeros(tree.coordinate_count))
        self._simulator.Initialize()

    @property
    def settle_relative(self) -> float:
        """SAP converges to a relative tolerance; the continuous plant needs no floor."""
        return 0.0 if self.continuous else SAP_SETTLE_RELATIVE

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        self._context.SetTime(0.0)
        self._steps = 0
        self._plant.SetPositions(self._ctx, self._default_q)
        self._plant.SetVelocities(self._ctx, np.zeros(self._plant.num_velocities()))
        self._simulator.Initialize()
        self._stale_integrator = False

    def positions(self) -> np.ndarray:
        return self._plant.GetPositions(self._ctx)[self._q]

    def velocities(self) -> np.ndarray:
        return self._plant.GetVelocities(self._ctx)[self._v]

    def set_state(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        q = self._plant.GetPositions(self._ctx).copy()
        v = self._plant.GetVelocities(self._ctx).copy()
        q[self._q], v[self._v] = positions, velocities
        self._plant.SetPositions(self._ctx, q)
        self._plant.SetVelocities(self._ctx, v)
        self._restart()

    def stop(self) -> None:
        self._plant.SetVelocities(self._ctx, np.zeros(self._plant.num_velocities()))
        self._restart()

    def _restart(self) -> None:
        """A state set from outside is a discontinuity: the error-controlled integrator starts
        again from it (its step-size history belongs to the old trajectory), at the next
        integration (a static solve sets the state hundreds of times without integrating)."""
        self._stale_integrator = self.continuous

    def set_damping(self, damping_nms_rad: np.ndarray) -> None:
        for joint, c in zip(self._revolutes, damping_nms_rad, strict=True):
            joint.SetDamping(self._ctx, float(c))

    # ------------------------------------------------------------------ loads
    def set_wrenches(self, wrenches: list[Wrench]) -> None:
        loads = []
        for w in wrenches:
            load = ExternallyAppliedSpatialForce()
            load.body_index = self._bodies[w.body].index()
            load.p_BoBq_B = np.asarray(w.point_in_body_m, float)
            load.F_Bq_W = SpatialForce(np.asarray(w.torque_in_world_nm, float).copy(),
                                       np.asarray(w.force_in_world_n, float).copy())
            loads.append(load)
        self._plant.get_applied_spatial_force_input_port().FixValue(self._ctx, loads)

    def set_generalized_forces(self, forces: np.ndarray) -> None:
        port = self._plant.get_applied_generalized_force_input_port()
        if not np.any(forces) and not port.HasValue(self._ctx):
            return  # nothing to apply: leave the port unconnected (Drake reads it as zero)
        full = np.zeros(self._plant.num_velocities())
        full[self._v] = forces
        port.FixValue(self._ctx, full)

    # ------------------------------------------------------------------ stepping
    @property
    def time_s(self) -> float:
        """The continuous plant's clock (the discrete one counts whole steps in the plant)."""
        return float(self._context.get_time())

    def integrate_to(self, time_s: float) -> None:
        """Continuous plant: integrate to ``time_s`` (a step ends exactly there)."""
        try:
            if self._stale_integrator:
                self._simulator.Initialize()
                self._stale_integrator = False
            self._simulator.AdvanceTo(float(time_s))
        except RuntimeError as exc:
            raise SimulationError(f"Drake failed: {exc}") from None

    def step(self, count: int) -> None:
        # Drake's periodic update at t_k = k·dt (the first at t = 0) sets the state for
        # [t_k, t_k+1), so the state after n updates is reached just after t_(n−1); advancing
        # to (n − ½)·dt gets exactly n updates whatever the round-off in t.
        target = self._steps + count
        try:
            self._simulator.AdvanceTo((target - 0.5) * self.settings.time_step_s)
            self._steps = target
        except RuntimeError as exc:
            raise SimulationError(f"Drake failed: {exc}") from None

    # ------------------------------------------------------------------ readings
    def body_pose(self, body: int) -> RigidTransform:
        pose = self._plant.EvalBodyPoseInWorld(self._ctx, self._bodies[body])
        return RigidTransform(pose.rotation().matrix().copy(), pose.translation().copy())

    def body_twist(self, body: int, point_in_body_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        twist = self._plant.EvalBodySpatialVelocityInWorld(self._ctx, self._bodies[body])
        omega, v_origin = twist.rotational().copy(), twist.translational().copy()
        r = self.body_pose(body).apply_vector(point_in_body_m)
        return omega, v_origin + cross3(omega, r)

    def mass_matrix(self) -> np.ndarray:
        return self._plant.CalcMassMatrix(self._ctx)[np.ix_(self._v, self._v)]

    def bias_forces(self) -> np.ndarray:
        full = (self._plant.CalcBiasTerm(self._ctx)
                - self._plant.CalcGravityGeneralizedForces(self._ctx))
        c = np.array([j.GetDamping(self._ctx) for j in self._revolutes], float)
        return full[self._v] + self.stiffness() * self.positions() + c * self.velocities()

    def stiffness(self) -> np.ndarray:
        if self.continuous:
            return np.array(self._stiffness, float)
        return np.array([0.0 if a is None else a.get_controller_gains().p
                         for a in self._actuators], float)

    def momentum(self) -> tuple[np.ndarray, np.ndarray]:
        """Drake's own, about the system's CoM."""
        com = self._plant.CalcCenterOfMassPositionInWorld(self._ctx)
        h = self._plant.CalcSpatialMomentumInWorldAboutPoint(self._ctx, com)
        return h.translational().copy(), h.rotational().copy()


#: The discrete SAP plant at 1e-4 s, first-order implicit (module docstring): what the adapter
#: declared before Radau3, kept for models that will need contact; tests/test_backends.py runs
#: it beside MuJoCo.
DISCRETE_SAP_SETTINGS = NumericalSettings(
    integrator="discrete SAP", time_step_s=1e-4,
    stiffness_treatment="implicit (JointActuator PD gains p = k, desired state 0, in SAP)",
    damping_treatment="implicit joint damping c = α k",
    numerical_damping=FIRST_ORDER_IMPLICIT)

BACKEND = EngineBackend(
    name="drake", extra="drake", distribution="drake", engine=DrakeEngine,
    default_settings=NumericalSettings(
        integrator=f"Radau3 (implicit, error-controlled, variable step up to the time step), "
                   f"accuracy {RADAU_ACCURACY:g}",
        time_step_s=RADAU_MAX_STEP_S,
        stiffness_treatment="implicit (RevoluteSpring force elements, Newton iterations of "
                            "Radau3)",
        damping_treatment="implicit joint damping c = α k",
        variable_step=True, numerical_damping=NO_NUMERICAL_DAMPING))
