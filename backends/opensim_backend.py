"""OpenSim adapter: a multibody tree as an OpenSim ``Model`` built in Python.

Tree → OpenSim: an ``osim.Body(name, m, com, Inertia)`` per tree body (inertia about the CoM in
body axes), hung by a ``GimbalJoint`` (``gimbal_xyz``: Simbody's body-fixed x-y-z gimbal,
R = Rx(q₀) Ry(q₁) Rz(q₂), the coordinates of the other adapters, checked to 1e-15 in
tests/test_opensim_backend.py), a ``PinJoint`` (``revolute``, its frames turned so that their z
is the axis), a ``WeldJoint`` (``fixed``) or a ``FreeJoint`` (``free``). Every coordinate
carries a ``SpringGeneralizedForce`` (stiffness k, rest length 0, viscosity c); every input is a
``CoordinateActuator``. Nothing is written as an ``.osim`` string: the model is only serialised
on request (``OpenSimEngine.to_osim_xml``).

Integration: OpenSim's integrators are variable-step. The explicit ones (Runge–Kutta–Merson,
RK3, semi-explicit Euler) are held by a lumped chain's stiff, damped torsion modes to steps of
~1e-6 s (measured 88–130 s wall per simulated second at N = 20); the implicit BDF integrator
CPodes, declared at accuracy 1e-7, runs at 1.44 s/s in one call and 5.4 s/s stopped at every
1 ms sample. Its steps are its own (about 1.7e-4 s in free vibration); ``integrate_to(t)`` asks
``Manager.integrate(t)``, which ends a step exactly at t, so every reading is at the requested
sample time with no interpolation error (a run integrated in one call and one stopped every
0.5 ms differ by 4e-11 rad, measured). The states the Manager would record on its variable
grid are not kept (``setRecordStatesTrajectory`` is off), so memory stays flat over long runs.

Loads: a force at a body point and a torque, both fixed in world axes, are three
``PointActuator`` and three ``TorqueActuator`` (reaction on ground) whose actuation is
overridden in the state, created the first time a point is loaded. A load or input change is a
discontinuity, so the integrator restarts from the current state (zero-order hold exact).

OpenSim's free joint uses body-fixed x-y-z Euler angles, singular when the middle angle reaches
±90°. The joint's frames are turned so that its axes are (y, x, −z) of the body: rotations about
the body's y (the first angle) and z (the last) are unbounded, and the tilt about its x (the
middle one) must stay below 90° — a choice of this adapter, made for the trees it builds today
(the driven club swings about its y and rolls about its z). A free body within 5° of the
singularity raises :class:`SimulationError` rather than return a degraded answer. Logging is
quieted to warnings on import, and kept out of files (no ``opensim.log`` in the user's folder).
"""

from __future__ import annotations

import math

import numpy as np
import opensim as osim

from interchange.backends.base import EngineBackend, NumericalSettings, SimulationError
from interchange.backends.plant import Wrench
from interchange.multibody.tree import FIXED, FREE, GIMBAL_XYZ, REVOLUTE, WORLD, MultibodyTree
from interchange.spatial import RigidTransform, rotation_about_axis

__all__ = ["BACKEND", "OpenSimEngine", "INTEGRATOR_ACCURACY", "MAX_STEP_S"]

# OpenSim logs to the terminal and, by default, to ./opensim.log in whatever folder the user runs
# from: only the terminal (a command never writes a file it was not asked for).
osim.Logger.removeFileSink()
osim.Logger.setLevelString("warn")

_AXES = "xyz"
#: Relative accuracy asked of CPodes. Tightening it to 1e-9 changes the torsion ring-down's
#: sampled twist by < 1e-9 rad (measured); 1e-7 keeps the step near 1.7e-4 s.
INTEGRATOR_ACCURACY = 1e-7
#: The largest step CPodes may take, reported as the time step (its own steps are ~1.7e-4 s).
MAX_STEP_S = 1e-3
#: Orientation (body-fixed x-y-z Euler angles) of the free joint's frames in ground and in the
#: body: the joint's axes are y, x and −z of the body (module docstring).
_FREE_JOINT_EULER_XYZ_RAD = (np.pi, 0.0, -np.pi / 2)
#: Free-joint middle Euler angle (rad) beyond which the body is too near its singularity.
_GIMBAL_LIMIT_RAD = np.deg2rad(85.0)


def _vec3(values) -> osim.Vec3:
    x, y, z = (float(v) for v in values)
    return osim.Vec3(x, y, z)


def _inertia(tensor: np.ndarray) -> osim.Inertia:
    t = np.asarray(tensor, float)
    return osim.Inertia(t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2])


def _array(vec) -> np.ndarray:
    return np.array(vec.to_numpy(), float)


def _numbers(vector: osim.Vector) -> np.ndarray:
    return np.array(vector.to_numpy(), float)  # a copy: never a view of OpenSim's memory


def _to_vector(values: np.ndarray) -> osim.Vector:
    return osim.Vector.createFromMat(np.ascontiguousarray(values, float))


def _euler_xyz(rotation: np.ndarray) -> tuple[float, float, float]:
    """Body-fixed x-y-z Euler angles of R = Rx(a) Ry(b) Rz(c)."""
    r = np.asarray(rotation, float)
    b = math.asin(max(-1.0, min(1.0, r[0, 2])))
    return math.atan2(-r[1, 2], r[2, 2]), b, math.atan2(-r[0, 1], r[0, 0])


def _euler_rotation(angles) -> np.ndarray:
    a, b, c = angles
    return (rotation_about_axis([1, 0, 0], a) @ rotation_about_axis([0, 1, 0], b)
            @ rotation_about_axis([0, 0, 1], c))


def _z_onto(axis: np.ndarray) -> np.ndarray:
    """A rotation taking z onto ``axis`` (unit)."""
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ axis)
    if c > 1.0 - 1e-15:
        return np.eye(3)
    if c < -1.0 + 1e-15:
        return rotation_about_axis([1.0, 0.0, 0.0], np.pi)
    k = np.cross(z, axis)
    return rotation_about_axis(k / np.linalg.norm(k), math.acos(c))


def _pose(body, state) -> RigidTransform:
    transform = body.getTransformInGround(state)
    rotation = transform.R()
    matrix = np.array([[rotation.get(i, j) for j in range(3)] for i in range(3)])
    return RigidTransform(matrix, _array(transform.p()))


class _Load:
    """A force at a body point and a torque on the body, world axes, as six actuators."""

    def __init__(self, model: osim.Model, body, point: np.ndarray, name: str) -> None:
        self.actuators = []
        for i, axis in enumerate(_AXES):
            push = osim.PointActuator(body.getName())
            push.setName(f"{name}_force_{axis}")
            push.set_point(_vec3(point))
            push.set_point_is_global(False)
            push.set_direction(_vec3(np.eye(3)[i]))
            push.set_force_is_global(True)
            self.actuators.append(push)
        for i, axis in enumerate(_AXES):
            twist = osim.TorqueActuator(body, model.getGround(), _vec3(np.eye(3)[i]), True)
            twist.setName(f"{name}_torque_{axis}")
            self.actuators.append(twist)
        _add_overridden(model, self.actuators)

    def write(self, state, values: np.ndarray) -> None:
        for actuator, value in zip(self.actuators, values, strict=True):
            actuator.overrideActuation(state, True)
            actuator.setOverrideActuation(state, float(value))


def _add_overridden(model: osim.Model, actuators) -> None:
    for actuator in actuators:  # unit gain, unbounded: the override is the load
        actuator.setOptimalForce(1.0)
        actuator.setMinControl(-np.inf)
        actuator.setMaxControl(np.inf)
        model.addForce(actuator)


class OpenSimEngine:
    """A multibody tree as an OpenSim model."""

    label = "OpenSim"

    def __init__(self, tree: MultibodyTree, settings: NumericalSettings) -> None:
        self.tree, self.settings = tree, settings
        sim = osim.Model()
        sim.setName(tree.name.replace(" ", "_"))
        sim.setGravity(_vec3(tree.gravity_in_world_m_s2))
        bodies: dict[str, object] = {}
        self._springs, self._coordinates, self._input_actuators = [], [], []
        paths = []
        self._tilt_name = None
        for body, joint in zip(tree.bodies, tree.joints, strict=True):
            inertial = body.inertial
            o_body = osim.Body(body.name, float(inertial.mass_kg), _vec3(inertial.com_in_body_m),
                               _inertia(inertial.inertia_about_com_kg_m2))
            sim.addBody(o_body)
            parent = sim.getGround() if joint.parent == WORLD else bodies[joint.parent]
            origin = joint.origin_in_parent
            location = _vec3(origin.translation)
            if joint.kind == FREE:
                special = _euler_rotation(_FREE_JOINT_EULER_XYZ_RAD)
                in_parent = (_FREE_JOINT_EULER_XYZ_RAD if np.array_equal(origin.rotation, np.eye(3))
                             else _euler_xyz(origin.rotation @ special))
                o_joint = osim.FreeJoint(joint.name, parent, location, _vec3(in_parent), o_body,
                                         osim.Vec3(0), _vec3(_FREE_JOINT_EULER_XYZ_RAD))
                self._tilt_name = f"{joint.name}_coord_1"
            elif joint.kind == REVOLUTE:
                turn = _z_onto(joint.axis)
                o_joint = osim.PinJoint(joint.name, parent, location,
                                        _vec3(_euler_xyz(origin.rotation @ turn)), o_body,
                                        osim.Vec3(0), _vec3(_euler_xyz(turn)))
            else:
                orientation = _vec3(_euler_xyz(origin.rotation))
                kind = osim.GimbalJoint if joint.kind == GIMBAL_XYZ else osim.WeldJoint
                assert joint.kind in (GIMBAL_XYZ, FIXED)
                o_joint = kind(joint.name, parent, location, orientation, o_body, osim.Vec3(0),
                               osim.Vec3(0))
            new_springs = []
            for a, name in enumerate(joint.coordinate_names()):
                coordinate = o_joint.upd_coordinates(a)
                coordinate.setName(name)
                spring = osim.SpringGeneralizedForce(name)
                spring.setName(f"spring_{name}")
                spring.setStiffness(float(joint.stiffness_nm_rad[a]))
                spring.setRestLength(0.0)
                spring.setViscosity(float(joint.damping_nms_rad[a]))
                new_springs.append(spring)
                paths.append(f"/jointset/{joint.name}/{name}")
            sim.addJoint(o_joint)
            for spring in new_springs:
                sim.addForce(spring)
            self._springs.extend(new_springs)
            bodies[body.name] = o_body
        for c, coordinate in enumerate(tree.coordinates()):
            if coordinate.input is not None:
                actuator = osim.CoordinateActuator(coordinate.name)
                actuator.setName(f"input_{coordinate.input}")
                _add_overridden(sim, [actuator])
                self._input_actuators.append((c, actuator))
        self._sim = sim
        self._bodies = [bodies[b.name] for b in tree.bodies]
        self._loads: dict[tuple, _Load] = {}
        self._wrenches: list[Wrench] = []
        self._inputs = np.zeros(tree.coordinate_count)
        self._manager = None
        self._paths = paths
        self._init_system()
        self.reset()

    def _init_system(self) -> None:
        """(Re)build the system (after a model change) and index its state by name: Simbody
        keeps a spare q slot in a free joint, so Q indices are not U indices."""
        self._state = self._sim.initSystem()
        array = self._sim.getStateVariableNames()
        names = [array.get(i) for i in range(array.getSize())]
        self._value_index = np.array([names.index(f"{p}/value") for p in self._paths], dtype=int)
        self._speed_index = np.array([names.index(f"{p}/speed") for p in self._paths], dtype=int)
        self._u_index = self._find_u_indices()
        self._tilt = (None if self._tilt_name is None
                      else self._sim.getCoordinateSet().get(self._tilt_name))

    def _find_u_indices(self) -> np.ndarray:
        """Each coordinate's index in U (the mass matrix's order), found by setting its speed."""
        values = _numbers(self._sim.getStateVariableValues(self._state))
        found = []
        for index in self._speed_index:
            probe = np.zeros_like(values)
            probe[index] = 1.0
            self._sim.setStateVariableValues(self._state, _to_vector(probe))
            found.append(int(np.flatnonzero(_numbers(self._state.getU()))[0]))
        self._sim.setStateVariableValues(self._state, _to_vector(values))
        return np.array(found, dtype=int)

    # ------------------------------------------------------------------ time and state
    @property
    def time_s(self) -> float:
        return float(self._state.getTime())

    def reset(self) -> None:
        self._state.setTime(0.0)
        self._state.setQ(osim.Vector(self._state.getNQ(), 0.0))
        self._state.setU(osim.Vector(self._state.getNU(), 0.0))
        self._restart()

    def _restart(self) -> None:
        """The integrator starts afresh from the current state (after any discontinuity)."""
        written = set()
        for w in self._wrenches:
            key = (w.body, tuple(w.point_in_body_m))
            self._loads[key].write(self._state, np.concatenate([w.force_in_world_n,
                                                                w.torque_in_world_nm]))
            written.add(key)
        for key, load in self._loads.items():
            if key not in written:
                load.write(self._state, np.zeros(6))
        for c, actuator in self._input_actuators:
            actuator.overrideActuation(self._state, True)
            actuator.setOverrideActuation(self._state, float(self._inputs[c]))
        self._sim.realizeAcceleration(self._state)
        self._manager = None

    def _values(self) -> np.ndarray:
        return _numbers(self._sim.getStateVariableValues(self._state))

    def positions(self) -> np.ndarray:
        return self._values()[self._value_index]

    def velocities(self) -> np.ndarray:
        return self._values()[self._speed_index]

    def set_state(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        values = self._values()
        values[self._value_index] = positions
        values[self._speed_index] = velocities
        self._sim.setStateVariableValues(self._state, _to_vector(values))
        self._restart()

    def stop(self) -> None:
        self._state.setU(osim.Vector(self._state.getNU(), 0.0))
        self._restart()

    def _rebuild(self) -> None:
        """A model property changed: rebuild the system and carry the state over."""
        time_s, q, u = self.time_s, _numbers(self._state.getQ()), _numbers(self._state.getU())
        self._init_system()
        self._state.setTime(time_s)
        self._state.setQ(_to_vector(q))
        self._state.setU(_to_vector(u))
        self._restart()

    def set_damping(self, damping_nms_rad: np.ndarray) -> None:
        """Viscosity is a model property: change it and rebuild the system."""
        for spring, value in zip(self._springs, damping_nms_rad, strict=True):
            spring.setViscosity(float(value))
        self._rebuild()

    # ------------------------------------------------------------------ loads
    def set_wrenches(self, wrenches: list[Wrench]) -> None:
        self._wrenches = list(wrenches)
        new = False
        for w in wrenches:
            key = (w.body, tuple(w.point_in_body_m))
            if key not in self._loads:
                self._loads[key] = _Load(self._sim, self._bodies[w.body], w.point_in_body_m,
                                         f"load_{len(self._loads)}")
                new = True
        if new:
            self._rebuild()
        else:
            self._restart()

    def set_generalized_forces(self, forces: np.ndarray) -> None:
        self._inputs = np.asarray(forces, float).copy()
        unactuated = [c for c in np.flatnonzero(self._inputs)
                      if c not in {i for i, _ in self._input_actuators}]
        if unactuated:
            raise SimulationError("generalised forces on coordinates without an input")
        self._restart()

    # ------------------------------------------------------------------ integration
    def integrate_to(self, time_s: float) -> None:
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
        if self._tilt is not None and abs(self._tilt.getValue(self._state)) > _GIMBAL_LIMIT_RAD:
            raise SimulationError(
                f"the free body has tilted within 5° of 90° about its x axis, the "
                f"singularity of OpenSim's free-joint Euler angles, at "
                f"t = {self.time_s:.6g} s; OpenSim's answer would degrade")
        self._sim.realizeAcceleration(self._state)

    # ------------------------------------------------------------------ readings
    def body_pose(self, body: int) -> RigidTransform:
        return _pose(self._bodies[body], self._state)

    def body_twist(self, body: int, point_in_body_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        o_body = self._bodies[body]
        twist = o_body.getVelocityInGround(self._state)
        v = o_body.findStationVelocityInGround(self._state, _vec3(point_in_body_m))
        return _array(twist.get(0)), _array(v)

    def _full_mass_matrix(self) -> np.ndarray:
        matrix = osim.Matrix()
        self._sim.getMatterSubsystem().calcM(self._state, matrix)
        return np.array(matrix.to_numpy(), float)

    def mass_matrix(self) -> np.ndarray:
        return self._full_mass_matrix()[np.ix_(self._u_index, self._u_index)]

    def bias_forces(self) -> np.ndarray:
        """OpenSim's inverse dynamics at zero acceleration, with every load and input off."""
        held_wrenches, held_inputs = self._wrenches, self._inputs
        self._wrenches, self._inputs = [], np.zeros_like(held_inputs)
        self._restart()
        try:
            solver = osim.InverseDynamicsSolver(self._sim)
            tau = _numbers(solver.solve(self._state, osim.Vector(self._state.getNU(), 0.0)))
        finally:
            self._wrenches, self._inputs = held_wrenches, held_inputs
            self._restart()
        return tau[self._u_index]

    def stiffness(self) -> np.ndarray:
        return np.array([spring.getStiffness() for spring in self._springs], float)

    def momentum(self) -> tuple[np.ndarray, np.ndarray]:
        """OpenSim's own, about the system's CoM (ground axes)."""
        return (_array(self._sim.calcLinearMomentum(self._state)),
                _array(self._sim.calcAngularMomentum(self._state)))

    def to_osim_xml(self, path: str) -> None:
        """Write the model OpenSim built, as an ``.osim`` file, for inspection in its GUI."""
        self._sim.printToXML(path)


BACKEND = EngineBackend(
    name="opensim", extra="opensim", distribution="opensim", engine=OpenSimEngine,
    default_settings=NumericalSettings(
        integrator=f"CPodes (implicit BDF, variable step up to the time step), accuracy "
                   f"{INTEGRATOR_ACCURACY:g}",
        time_step_s=MAX_STEP_S,
        stiffness_treatment="implicit (SpringGeneralizedForce, Newton iterations of CPodes)",
        damping_treatment="implicit SpringGeneralizedForce viscosity c = α k",
        variable_step=True))
