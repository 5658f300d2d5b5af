"""OpenSim adapter: the lumped club as an OpenSim ``Model`` built in Python, one
``GimbalJoint`` per node with a ``SpringGeneralizedForce`` on each of its three coordinates.

OpenSim's ``GimbalJoint`` is Simbody's body-fixed x-y-z gimbal, R = Rx(q₀) Ry(q₁) Rz(q₂): the
coordinates of the other adapters (checked to 1e-15 in tests/test_opensim_backend.py), so the
mass matrices compare entry by entry (4.8e-16 of MuJoCo's). Each spring carries stiffness k, rest length 0 and viscosity
c = α k. Nothing is written as an ``.osim`` string: bodies (``Body(name, m, com, Inertia)``, the
inertia about the CoM in body axes), joints, forces and load actuators are constructed through
the API and the model is only serialised on request (``OpenSimPlant.to_osim_xml``).

Integration: OpenSim's integrators are variable-step. The explicit ones (Runge–Kutta–Merson,
RK3, semi-explicit Euler) are held by the chain's stiff, damped torsion modes to steps of
~1e-6 s (measured 88–130 s wall per simulated second at N = 20); the implicit BDF integrator
CPodes, declared at accuracy 1e-7, runs at 1.44 s/s in one call and 5.4 s/s stopped at every
1 ms sample. Its steps are its own (about 1.7e-4 s in free vibration); ``advance_to(t)`` asks
``Manager.integrate(t)``, which ends a step exactly at t, so every reading is at the requested
sample time with no interpolation error (a run integrated in one call and one stopped every
0.5 ms differ by 4e-11 rad, measured). The states the Manager would record on its variable
grid are not kept (``setRecordStatesTrajectory`` is off), so memory stays flat over long runs.

Loads: a tip force at the shaft tip point and a torque, both fixed in world axes, are three
``PointActuator`` and three ``TorqueActuator`` (reaction on ground) whose actuation is
overridden in the state; so is the grip's load on a driven rig. A load change is a
discontinuity, so the integrator restarts from the current state (zero-order hold exact).

Statics (``settle``): the springs' viscosity is raised to α = SETTLE_DAMPING_ALPHA_S and the
model integrated to rest with the same implicit integrator, as the other engines do.

OpenSim's free joint uses body-fixed x-y-z Euler angles, singular when the middle angle reaches
±90°. The joint's frames are turned so that its axes are (y_B, x_B, −z_B): the swing's large
rotation, about the swing-plane normal y_B, is the first angle and the forearm roll about the
shaft the last, both unbounded; the middle one, a tilt about the face normal x_B, is the one
that must stay below 90°. A driven grip within 5° of it raises :class:`SimulationError`
rather than return a degraded answer. Logging is quieted to warnings on import.
"""

from __future__ import annotations

from importlib import metadata

import numpy as np
import opensim as osim

from backends.base import (SETTLE_DAMPING_ALPHA_S, NumericalSettings, SimulationError, check_fits,
                           deflection_of, head_pose_of, refuse_grip_load_when_clamped,
                           step_until_at_rest)
from interchange.club_model import ClubModel
from interchange.rigs import Rig
from interchange.spatial import RigidTransform, ShaftDeflection

__all__ = ["BACKEND", "OpenSimBackend", "OpenSimPlant", "INTEGRATOR_ACCURACY", "MAX_STEP_S"]

osim.Logger.setLevelString("warn")

_AXES = "xyz"
#: Relative accuracy asked of CPodes. Tightening it to 1e-9 changes the torsion ring-down's
#: sampled twist by < 1e-9 rad (measured); 1e-7 keeps the step near 1.7e-4 s.
INTEGRATOR_ACCURACY = 1e-7
#: The largest step CPodes may take, reported as the time step (its own steps are ~1.7e-4 s).
MAX_STEP_S = 1e-3
#: Orientation (body-fixed x-y-z Euler angles) of the free joint's frames in ground and in the
#: grip: the joint's axes are y_B, x_B and −z_B (module docstring).
_FREE_JOINT_EULER_XYZ_RAD = (np.pi, 0.0, -np.pi / 2)
#: Free-joint middle Euler angle (rad) beyond which the grip is too near its singularity.
_GIMBAL_LIMIT_RAD = np.deg2rad(85.0)


def _vec3(values) -> "osim.Vec3":
    x, y, z = (float(v) for v in values)
    return osim.Vec3(x, y, z)


def _inertia(tensor: np.ndarray) -> "osim.Inertia":
    t = np.asarray(tensor, float)
    return osim.Inertia(t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2])


def _array(vec) -> np.ndarray:
    return np.array(vec.to_numpy(), float)


def _pose(body, state) -> RigidTransform:
    transform = body.getTransformInGround(state)
    rotation = transform.R()
    matrix = np.array([[rotation.get(i, j) for j in range(3)] for i in range(3)])
    return RigidTransform(matrix, _array(transform.p()))


class _Load:
    """A force at a body point and a torque on the body, world axes, as six actuators."""

    def __init__(self, model: "osim.Model", body, name: str) -> None:
        self.actuators = []
        for i, axis in enumerate(_AXES):
            push = osim.PointActuator(body.getName())
            push.setName(f"{name}_force_{axis}")
            push.set_point(osim.Vec3(0.0, 0.0, 0.0))  # the body origin: tip or butt point
            push.set_point_is_global(False)
            push.set_direction(_vec3(np.eye(3)[i]))
            push.set_force_is_global(True)
            self.actuators.append(push)
        for i, axis in enumerate(_AXES):
            twist = osim.TorqueActuator(body, model.getGround(), _vec3(np.eye(3)[i]), True)
            twist.setName(f"{name}_torque_{axis}")
            self.actuators.append(twist)
        for actuator in self.actuators:  # unit gain, unbounded: the override is the load
            actuator.setOptimalForce(1.0)
            actuator.setMinControl(-np.inf)
            actuator.setMaxControl(np.inf)
            model.addForce(actuator)

    def write(self, state, values: np.ndarray) -> None:
        for actuator, value in zip(self.actuators, values, strict=True):
            actuator.overrideActuation(state, True)
            actuator.setOverrideActuation(state, float(value))


class OpenSimPlant:
    """A club on a rig in OpenSim; ground = the undeformed butt frame."""

    def __init__(self, model: ClubModel, rig: Rig, settings: NumericalSettings) -> None:
        check_fits(model, rig)
        self.model, self.rig, self.settings = model, rig, settings
        sim = osim.Model()
        sim.setName("club")
        sim.setGravity(osim.Vec3(0.0, 0.0, 0.0))
        parent, previous_s = sim.getGround(), 0.0
        self._grip = None
        if not rig.clamped:
            self._grip = osim.Body("grip", float(model.root.mass_kg),
                                   _vec3(model.root.cg_in_butt_m),
                                   _inertia(model.root.inertia_cg_in_butt_kg_m2))
            sim.addBody(self._grip)
            sim.addJoint(osim.FreeJoint("grip_free", sim.getGround(), osim.Vec3(0),
                                        _vec3(_FREE_JOINT_EULER_XYZ_RAD), self._grip,
                                        osim.Vec3(0), _vec3(_FREE_JOINT_EULER_XYZ_RAD)))
            parent = self._grip
        parts = [(f"segment_{i + 1}", seg.mass_kg, seg.cg_in_butt_m - [0, 0, j.s_m],
                  seg.inertia_cg_in_butt_kg_m2, j)
                 for i, (seg, j) in enumerate(zip(model.segments, model.joints[:-1],
                                                  strict=True))]
        parts.append(("head", model.head.mass_kg, model.head.cg_from_tip_in_butt_m,
                      model.head.inertia_cg_in_butt_kg_m2, model.joints[-1]))
        self._bodies, self._coordinates, self._springs = [], [], []
        for index, (name, mass, cg, inertia, joint) in enumerate(parts):
            body = osim.Body(name, float(mass), _vec3(cg), _inertia(inertia))
            sim.addBody(body)
            gimbal = osim.GimbalJoint(f"node_{index}", parent, _vec3([0, 0, joint.s_m - previous_s]),
                                      osim.Vec3(0), body, osim.Vec3(0), osim.Vec3(0))
            for axis_index, axis in enumerate(_AXES):
                coordinate = gimbal.upd_coordinates(axis_index)
                coordinate.setName(f"q_{index}_{axis}")
                spring = osim.SpringGeneralizedForce(coordinate.getName())
                spring.setName(f"spring_{index}_{axis}")
                spring.setStiffness(float(joint.stiffness_nm_rad[axis_index]))
                spring.setRestLength(0.0)
                spring.setViscosity(float(joint.damping_nms_rad[axis_index]))
                self._springs.append(spring)
            sim.addJoint(gimbal)
            for spring in self._springs[-3:]:
                sim.addForce(spring)
            self._bodies.append(body)
            parent, previous_s = body, joint.s_m
        self._head = self._bodies[-1]
        self._segments = self._bodies[:-1]
        self._tip_load = _Load(sim, self._head, "tip")
        self._grip_load = None if self._grip is None else _Load(sim, self._grip, "grip")
        self._sim = sim
        self._stiffness = np.array([k for j in model.joints for k in j.stiffness_nm_rad])
        self._damping = np.array([c for j in model.joints for c in j.damping_nms_rad])
        self._free = 0 if self._grip is None else 6  # the grip's generalized speeds come first
        self._loads = np.zeros((2, 6))
        self._state = sim.initSystem()
        # Spring angles and rates are addressed by name in the state-variable vector: Simbody
        # keeps a spare q slot in the free joint (70 q's, 69 u's on the driven rig), so Q
        # indices are not U indices.
        array = sim.getStateVariableNames()
        names = [array.get(i) for i in range(array.getSize())]
        paths = [f"/jointset/node_{n}/q_{n}_{axis}" for n in range(len(model.joints))
                 for axis in _AXES]
        self._value_index = np.array([names.index(f"{p}/value") for p in paths])
        self._speed_index = np.array([names.index(f"{p}/speed") for p in paths])
        self._tilt = None if self._grip is None else \
            sim.getCoordinateSet().get("grip_free_coord_1")
        self._manager = None
        self.reset()

    # ------------------------------------------------------------------ state and loads
    @property
    def time_s(self) -> float:
        return float(self._state.getTime())

    def reset(self) -> None:
        self._state.setTime(0.0)
        self._state.setQ(osim.Vector(self._state.getNQ(), 0.0))
        self._state.setU(osim.Vector(self._state.getNU(), 0.0))
        self._loads[:] = 0.0
        self._restart()

    def _restart(self) -> None:
        """The integrator starts afresh from the current state (after any discontinuity)."""
        self._tip_load.write(self._state, self._loads[0])
        if self._grip_load is not None:
            self._grip_load.write(self._state, self._loads[1])
        self._sim.realizeAcceleration(self._state)
        self._manager = None

    def joint_angles_rad(self) -> np.ndarray:
        values = _numbers(self._sim.getStateVariableValues(self._state))
        return values[self._value_index].reshape(-1, 3)

    def set_joint_state(self, angles_rad: np.ndarray, rates_rad_s: np.ndarray) -> None:
        values = _numbers(self._sim.getStateVariableValues(self._state))
        values[self._value_index] = np.asarray(angles_rad, float).ravel()
        values[self._speed_index] = np.asarray(rates_rad_s, float).ravel()
        self._sim.setStateVariableValues(self._state, _to_vector(values))
        self._restart()

    def set_tip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        self._loads[0] = np.concatenate([force_in_world_n, torque_in_world_nm])
        self._restart()

    def set_grip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        refuse_grip_load_when_clamped(self.rig)
        self._loads[1] = np.concatenate([force_in_world_n, torque_in_world_nm])
        self._restart()

    def advance_to(self, time_s: float) -> None:
        if time_s <= self.time_s:
            return
        if self._manager is None:
            manager = osim.Manager(self._sim)
            manager.setIntegratorMethod(osim.Manager.IntegratorMethod_CPodes)
            manager.setIntegratorAccuracy(INTEGRATOR_ACCURACY)
            manager.setIntegratorMaximumStepSize(self.settings.time_step_s)
            manager.setRecordStatesTrajectory(False)
            manager.setWriteToStorage(False)
            manager.initialize(self._state)
            self._manager = manager
        try:
            self._state = osim.State(self._manager.integrate(float(time_s)))
        except RuntimeError as exc:
            self._manager = None
            raise SimulationError(f"OpenSim failed before t = {time_s:.6g} s: {exc}") from None
        q = _numbers(self._state.getQ())
        if not (np.isfinite(q).all() and np.isfinite(_numbers(self._state.getU())).all()):
            raise SimulationError(f"OpenSim became unstable at t = {self.time_s:.6g} s")
        if self._tilt is not None and abs(self._tilt.getValue(self._state)) > _GIMBAL_LIMIT_RAD:
            raise SimulationError(
                f"the grip has tilted within 5° of 90° about its face normal x_B, the "
                f"singularity of OpenSim's free-joint Euler angles, at "
                f"t = {self.time_s:.6g} s; OpenSim's answer would degrade")
        self._sim.realizeAcceleration(self._state)

    def settle(self, tolerance_rad: float = 1e-12, max_time_s: float = 30.0) -> None:
        """Static solve: damp near-critically (α = SETTLE_DAMPING_ALPHA_S) and integrate to
        rest."""
        self._set_damping(SETTLE_DAMPING_ALPHA_S * self._stiffness)
        try:
            step_until_at_rest(self, tolerance_rad, max_time_s)
        finally:
            self._set_damping(self._damping)
            self._state.setU(osim.Vector(self._state.getNU(), 0.0))
            self._restart()

    def _set_damping(self, values: np.ndarray) -> None:
        """Viscosity is a model property: change it, rebuild the system, carry the state over."""
        time_s, q, u = self.time_s, _numbers(self._state.getQ()), _numbers(self._state.getU())
        for spring, value in zip(self._springs, values, strict=True):
            spring.setViscosity(float(value))
        self._state = self._sim.initSystem()
        self._state.setTime(time_s)
        self._state.setQ(_to_vector(q))
        self._state.setU(_to_vector(u))
        self._restart()

    # ------------------------------------------------------------------------ readings
    def tip_pose_in_world(self) -> RigidTransform:
        return _pose(self._head, self._state)

    def head_pose_in_world(self) -> RigidTransform:
        return head_pose_of(self)

    def head_twist_at_cg(self) -> tuple[np.ndarray, np.ndarray]:
        twist = self._head.getVelocityInGround(self._state)
        v_cg = self._head.findStationVelocityInGround(
            self._state, _vec3(self.model.head.cg_from_tip_in_butt_m))
        return _array(twist.get(0)), _array(v_cg)

    def segment_poses_in_world(self) -> list[RigidTransform]:
        return [_pose(body, self._state) for body in self._segments]

    def butt_pose_in_world(self) -> RigidTransform:
        return RigidTransform.identity() if self._grip is None else _pose(self._grip, self._state)

    def shaft_deflection(self) -> ShaftDeflection:
        return deflection_of(self)

    def _full_mass_matrix(self) -> np.ndarray:
        matrix = osim.Matrix()
        self._sim.getMatterSubsystem().calcM(self._state, matrix)
        return np.array(matrix.to_numpy(), float)

    def mass_matrix(self) -> np.ndarray:
        return self._full_mass_matrix()[self._free:, self._free:]

    def stiffness_matrix(self) -> np.ndarray:
        return np.diag(np.array([spring.getStiffness() for spring in self._springs]))

    def momentum_in_world(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum, and angular momentum about the system's CoM (ground axes)."""
        return (_array(self._sim.calcLinearMomentum(self._state)),
                _array(self._sim.calcAngularMomentum(self._state)))

    def energies_j(self) -> dict[str, float]:
        q = self.joint_angles_rad().ravel()
        return {"kinetic": float(self._sim.calcKineticEnergy(self._state)),
                "elastic": float(0.5 * np.sum(self._stiffness * q * q))}

    def to_osim_xml(self, path: str) -> None:
        """Write the model OpenSim built, as an ``.osim`` file, for inspection in its GUI."""
        self._sim.printToXML(path)


def _numbers(vector: "osim.Vector") -> np.ndarray:
    return np.array(vector.to_numpy(), float)  # a copy: never a view of OpenSim's memory


def _to_vector(values: np.ndarray) -> "osim.Vector":
    return osim.Vector.createFromMat(np.ascontiguousarray(values, float))


class OpenSimBackend:
    name = "opensim"
    extra = "opensim"
    capabilities = frozenset({"static", "modal", "free_vibration", "driven", "energies",
                              "momentum"})
    default_settings = NumericalSettings(
        integrator=f"CPodes (implicit BDF, variable step up to the time step), accuracy "
                   f"{INTEGRATOR_ACCURACY:g}",
        time_step_s=MAX_STEP_S,
        stiffness_treatment="implicit (SpringGeneralizedForce, Newton iterations of CPodes)",
        damping_treatment="implicit SpringGeneralizedForce viscosity c = α k",
        variable_step=True)

    def version(self) -> str:
        return metadata.version("opensim")

    def build(self, model: ClubModel, rig: Rig,
              settings: NumericalSettings | None = None) -> OpenSimPlant:
        return OpenSimPlant(model, rig, settings or self.default_settings)


BACKEND = OpenSimBackend()
