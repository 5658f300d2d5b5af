"""PyBullet adapter: a multibody tree as one PyBullet multibody, springs and damping applied
explicitly as joint torques every step.

Tree → PyBullet: a body on a ``free`` joint is the multibody's base; without one the base is
massless and fixed at the world origin. Every other body is a link: a ``revolute`` joint one
revolute link, a ``fixed`` joint one fixed link, a ``gimbal_xyz`` joint three revolute links
(x, then y, then z) of which the first two are massless. A tree with a free body *and* bodies
hung from the world is refused (it would be two multibodies).

PyBullet has no joint springs, so each step reads the joint states and commands
τ = −k q − c q̇ + u (``TORQUE_CONTROL``, u the inputs) after disabling the default velocity
motors (force 0). Because springs and damping are explicit, the step must resolve the stiffest
modes *including their damping*: with c = α k (α = 1e-4 s) the limit is about 2/(α ω_max²). For
the lumped club at N = 20, 1e-5 s is unstable and 2e-6 s stable (measured): 2e-6 s is declared.
With a free base (the driven rig's grip, polar inertia 8.9e-7 kg·m² about the shaft) the
stiffest damped mode is stiffer: 2e-6 s blows up within 1 ms (stable with α = 0, and at
1.5e-6 s), so trees with a free joint declare 1e-6 s (``free_base_settings``).
PyBullet's own ``jointDamping`` cannot replace the explicit damping: it has no effect on
multibody joints (measured: q̇ unchanged after a step with jointDamping = 100). PyBullet's
defaults that would change the physics are removed and reported: link damping 0 (default
0.04), joint damping 0, joint-velocity clamp raised from 100 to 1e4 rad/s. Only principal
moments of inertia are accepted, so each body's tensor is eigen-decomposed and passed with its
inertial-frame orientation (quaternions x, y, z, w).

PyBullet's command arrays hold 128 degrees of freedom, so a tree with more (a base's 6
included) is refused: at 129 the torques on the last joints were silently dropped (measured).

Traps, measured here: ``changeDynamics(localInertiaDiagonal=…)`` ignores numpy floats, and is
dropped when the same call also sets ``maxJointVelocity`` (so the inertia is set in a call of
its own, with Python floats); ``calculateMassMatrix`` keeps the inertia of creation time, so the
mass matrix is measured by forward dynamics (one step from rest per unit generalised force:
Δq̇ = dt M⁻¹ e_j, the full system's with a free base, whose coordinates' block is returned), and
so are the bias forces (one step at zero torque: b = −M Δq̇ / dt). Heavy damping for settling is
unstable when explicit, so the static solution is a fixed-point iteration on PyBullet's own
kinematics, K q = Σ J(q)ᵀ [F; τ] over the applied wrenches.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from interchange.backends.base import (
    NO_NUMERICAL_DAMPING,
    EngineBackend,
    NumericalSettings,
    quiet_stderr,
)
from interchange.backends.plant import Wrench, momentum_of_bodies
from interchange.errors import EngineLimitError, ModelError, SimulationError
from interchange.multibody.tree import FIXED, FREE, WORLD, MultibodyTree
from interchange.spatial import (
    RigidTransform,
    cross3,
    matrix_to_quat,
    quat_to_matrix,
    quat_xyzw_to_wxyz,
)

with quiet_stderr():  # PyBullet prints its build time on stderr when imported
    import pybullet as pb

__all__ = ["BACKEND", "PybulletEngine", "MAX_JOINT_VELOCITY_RAD_S"]

MAX_JOINT_VELOCITY_RAD_S = 1e4
#: Declared step for a tree with a free base, measured on the lumped club's: 2e-6 s is unstable
#: with its free grip, 1.5e-6 s stable; half the unstable step. A new tree (the golfer's) needs
#: its own measurement.
FREE_BASE_TIME_STEP_S = 1e-6
#: PyBullet's command arrays hold 128 degrees of freedom including a base's 6: beyond that,
#: torques on the last joints are silently dropped (measured at N = 40: 123 joints + 6).
MAX_DOFS = 128
_IDENTITY_XYZW = [0.0, 0.0, 0.0, 1.0]


def _principal(inertia: np.ndarray) -> tuple[list[float], list[float], np.ndarray]:
    """Principal moments, the (x, y, z, w) orientation of the principal axes, and the axes."""
    moments, axes = np.linalg.eigh(np.asarray(inertia, float))
    if np.linalg.det(axes) < 0:
        axes[:, 0] *= -1.0
    return [float(m) for m in moments], _xyzw(axes), axes


def _xyzw(rotation: np.ndarray) -> list[float]:
    w, x, y, z = matrix_to_quat(rotation)
    return [float(x), float(y), float(z), float(w)]


def _floats(values) -> list[float]:
    return [float(v) for v in values]


class PybulletEngine:
    """A multibody tree in PyBullet (one DIRECT client per engine)."""

    label = "PyBullet"

    def __init__(self, tree: MultibodyTree, settings: NumericalSettings) -> None:
        dofs = tree.coordinate_count + 6
        if dofs > MAX_DOFS:
            raise EngineLimitError(f"PyBullet handles at most {MAX_DOFS} degrees of freedom; "
                                   f"this tree needs {dofs}")
        free = tree.free_joint
        if free is not None and any(j.parent == WORLD and j.kind != FREE for j in tree.joints):
            raise EngineLimitError("PyBullet builds a tree as one multibody: a free body and "
                                   "bodies hung from the world cannot be combined")
        self.tree, self.settings = tree, settings
        self._client = c = pb.connect(pb.DIRECT)
        pb.setGravity(*_floats(tree.gravity_in_world_m_s2), physicsClientId=c)
        pb.setTimeStep(settings.time_step_s, physicsClientId=c)
        pb.setPhysicsEngineParameter(numSubSteps=0, physicsClientId=c)
        links: dict[str, list] = {k: [] for k in ("mass", "pos", "orn", "ipos", "iorn", "axis",
                                                   "type", "parent")}
        moments: list[list[float]] = []
        self._body_link: list[int] = []  # the link carrying each tree body (-1: the base)
        for i, (body, joint) in enumerate(zip(tree.bodies, tree.joints, strict=True)):
            if joint.kind == FREE:
                self._body_link.append(-1)
                continue
            parent = 0 if joint.parent == WORLD else self._body_link[tree.parent_index(i)] + 1
            body_moments, body_orn, _ = _principal(body.inertial.inertia_about_com_kg_m2)
            axes = joint.axes_in_joint() if joint.kind != FIXED else [np.zeros(3)]
            for a, axis in enumerate(axes):
                last, first = a == len(axes) - 1, a == 0
                links["mass"].append(float(body.inertial.mass_kg) if last else 0.0)
                links["pos"].append(_floats(joint.origin_in_parent.translation) if first
                                    else [0.0, 0.0, 0.0])
                links["orn"].append(_xyzw(joint.origin_in_parent.rotation) if first
                                    else _IDENTITY_XYZW)
                links["ipos"].append(_floats(body.inertial.com_in_body_m) if last
                                     else [0.0, 0.0, 0.0])
                links["iorn"].append(body_orn if last else _IDENTITY_XYZW)
                links["axis"].append(_floats(axis))
                links["type"].append(pb.JOINT_FIXED if joint.kind == FIXED else pb.JOINT_REVOLUTE)
                links["parent"].append(parent)
                moments.append(body_moments if last else [0.0, 0.0, 0.0])
                parent = len(links["mass"])  # the next link hangs from this one (1-based)
            self._body_link.append(len(links["mass"]) - 1)
        n = len(links["mass"])
        base = {"mass": 0.0, "ipos": [0.0, 0.0, 0.0], "iorn": _IDENTITY_XYZW}
        self._base_axes, self._base_com = np.eye(3), np.zeros(3)
        self._base_pose = RigidTransform.identity()
        if free is not None:
            inertial = tree.bodies[free].inertial
            base_moments, base["iorn"], self._base_axes = _principal(
                inertial.inertia_about_com_kg_m2)
            base["mass"] = float(inertial.mass_kg)
            base["ipos"] = _floats(inertial.com_in_body_m)
            self._base_com = np.asarray(inertial.com_in_body_m, float)
            self._base_pose = tree.joints[free].origin_in_parent
        self._body = pb.createMultiBody(
            baseMass=base["mass"], baseCollisionShapeIndex=-1, baseVisualShapeIndex=-1,
            basePosition=[0.0, 0.0, 0.0], baseOrientation=_IDENTITY_XYZW,
            baseInertialFramePosition=base["ipos"], baseInertialFrameOrientation=base["iorn"],
            linkMasses=links["mass"], linkCollisionShapeIndices=[-1] * n,
            linkVisualShapeIndices=[-1] * n, linkPositions=links["pos"],
            linkOrientations=links["orn"], linkInertialFramePositions=links["ipos"],
            linkInertialFrameOrientations=links["iorn"], linkParentIndices=links["parent"],
            linkJointTypes=links["type"], linkJointAxis=links["axis"], physicsClientId=c)
        if free is not None:
            pb.changeDynamics(self._body, -1, linearDamping=0.0, angularDamping=0.0,
                              physicsClientId=c)
            pb.changeDynamics(self._body, -1, localInertiaDiagonal=base_moments,
                              physicsClientId=c)
        for k in range(n):
            pb.changeDynamics(self._body, k, linearDamping=0.0, angularDamping=0.0,
                              jointDamping=0.0, maxJointVelocity=MAX_JOINT_VELOCITY_RAD_S,
                              physicsClientId=c)
            pb.changeDynamics(self._body, k, localInertiaDiagonal=moments[k],
                              physicsClientId=c)  # its own call: see the module docstring
        self._joints = [k for k in range(n) if links["type"][k] == pb.JOINT_REVOLUTE]
        pb.setJointMotorControlArray(self._body, self._joints, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * len(self._joints), physicsClientId=c)
        self._stiffness = tree.stiffness_nm_rad()
        self._damping = tree.damping_nms_rad()
        self._coms = [b.inertial.com_in_body_m for b in tree.bodies]
        self._floating = free is not None
        self._wrenches: list[Wrench] = []
        self._inputs = np.zeros(len(self._joints))

    def close(self) -> None:
        if pb.isConnected(self._client):
            pb.disconnect(self._client)

    def __del__(self) -> None:  # one PyBullet client per engine: free it with the engine
        try:
            self.close()
        except Exception:  # interpreter shutdown
            pass

    # ------------------------------------------------------------------ state
    def _state(self) -> tuple[np.ndarray, np.ndarray]:
        states = pb.getJointStates(self._body, self._joints, physicsClientId=self._client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def _base_state(self):
        c = self._client
        return (pb.getBasePositionAndOrientation(self._body, physicsClientId=c),
                pb.getBaseVelocity(self._body, physicsClientId=c))

    def _restore_base(self, saved) -> None:
        (position, orientation), (linear, angular) = saved
        pb.resetBasePositionAndOrientation(self._body, position, orientation,
                                           physicsClientId=self._client)
        pb.resetBaseVelocity(self._body, linear, angular, physicsClientId=self._client)

    def reset(self) -> None:
        for k in self._joints:
            pb.resetJointState(self._body, k, 0.0, 0.0, physicsClientId=self._client)
        if self._floating:  # PyBullet places the base by its inertial (CoM, principal) frame
            rotation = self._base_pose.rotation @ self._base_axes
            pb.resetBasePositionAndOrientation(
                self._body, _floats(self._base_pose.apply_point(self._base_com)),
                _xyzw(rotation), physicsClientId=self._client)
            pb.resetBaseVelocity(self._body, [0, 0, 0], [0, 0, 0], physicsClientId=self._client)

    def positions(self) -> np.ndarray:
        return self._state()[0]

    def velocities(self) -> np.ndarray:
        return self._state()[1]

    def set_state(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        for k, q, v in zip(self._joints, positions, velocities, strict=True):
            pb.resetJointState(self._body, k, float(q), float(v), physicsClientId=self._client)

    def stop(self) -> None:
        self.set_state(self._state()[0], np.zeros(len(self._joints)))
        if self._floating:
            pb.resetBaseVelocity(self._body, [0, 0, 0], [0, 0, 0], physicsClientId=self._client)

    def set_damping(self, damping_nms_rad: np.ndarray) -> None:
        self._damping = np.asarray(damping_nms_rad, float).copy()

    # ------------------------------------------------------------------ loads
    def set_wrenches(self, wrenches: list[Wrench]) -> None:
        self._wrenches = [w for w in wrenches
                          if w.force_in_world_n.any() or w.torque_in_world_nm.any()]

    def set_generalized_forces(self, forces: np.ndarray) -> None:
        self._inputs = np.asarray(forces, float).copy()

    def _apply_wrenches(self) -> None:
        c, body = self._client, self._body
        for w in self._wrenches:  # external forces are cleared after every step
            link = self._body_link[w.body]
            force, torque = w.force_in_world_n.tolist(), w.torque_in_world_nm.tolist()
            if any(force):
                point = self.body_pose(w.body).apply_point(w.point_in_body_m)
                pb.applyExternalForce(body, link, force, point.tolist(), pb.WORLD_FRAME,
                                      physicsClientId=c)
            if any(torque):
                pb.applyExternalTorque(body, link, torque, pb.WORLD_FRAME, physicsClientId=c)

    # ------------------------------------------------------------------ stepping
    def step(self, count: int) -> None:
        c, body = self._client, self._body
        k = self._stiffness
        for done in range(1, count + 1):
            q, v = self._state()
            pb.setJointMotorControlArray(body, self._joints, pb.TORQUE_CONTROL,
                                         forces=(-k * q - self._damping * v
                                                 + self._inputs).tolist(), physicsClientId=c)
            self._apply_wrenches()
            pb.stepSimulation(physicsClientId=c)
            if done % 1000 == 0 and not np.isfinite(self._state()[0]).all():
                break
        q, v = self._state()
        if np.isfinite(v).all() and np.abs(v).max(initial=0.0) >= 0.999 * MAX_JOINT_VELOCITY_RAD_S:
            # An unstable explicit step does not always overflow: PyBullet clamps joint rates,
            # and the chain then spins steadily at the clamp (seen with a 1 g, 50 mm grip whose
            # polar inertia is 1.5e-7 kg·m²), finite and wrong.
            raise SimulationError(f"a joint rate reached its clamp of "
                                  f"{MAX_JOINT_VELOCITY_RAD_S:g} rad/s (the step is too long "
                                  "for this tree's stiffest mode)")

    # ------------------------------------------------------------------ statics
    def solve_static(self, tolerance_rad: float) -> None:
        """Static equilibrium with a fixed base: iterate K q = Σ J(q)ᵀ [F; τ] with PyBullet's
        own Jacobians at the wrenches' points until q stops changing."""
        if self._floating:
            raise ModelError("PyBullet's static solve needs a fixed base (this tree has a free "
                             "body)")
        if not (self._stiffness > 0.0).all():
            raise EngineLimitError("PyBullet's static solve needs a spring on every coordinate")
        q = self._state()[0]
        zeros = [0.0] * len(q)
        for _ in range(200):
            generalized = np.zeros(len(q))
            for w in self._wrenches:
                # localPosition is relative to the link frame (checked against finite
                # differences of getLinkState).
                jv, jw = pb.calculateJacobian(self._body, self._body_link[w.body],
                                              _floats(w.point_in_body_m), q.tolist(), zeros,
                                              zeros, physicsClientId=self._client)
                generalized += np.asarray(jv).T @ w.force_in_world_n
                generalized += np.asarray(jw).T @ w.torque_in_world_nm
            q_next = generalized / self._stiffness
            converged = np.abs(q_next - q).max() < tolerance_rad
            q = q_next
            if converged:
                break
        else:
            raise SimulationError("PyBullet's static iteration did not converge")
        self.set_state(q, np.zeros_like(q))

    # ------------------------------------------------------------------ readings
    def _link_state(self, link: int, velocity: bool = False):
        return pb.getLinkState(self._body, link, computeLinkVelocity=int(velocity),
                               computeForwardKinematics=1, physicsClientId=self._client)

    def body_pose(self, body: int) -> RigidTransform:
        link = self._body_link[body]
        if link >= 0:
            state = self._link_state(link)
            return RigidTransform(quat_to_matrix(quat_xyzw_to_wxyz(state[5])), np.array(state[4]))
        position, orientation = pb.getBasePositionAndOrientation(self._body,
                                                                  physicsClientId=self._client)
        # PyBullet reports the base's inertial frame; the body frame is offset from it.
        rotation = quat_to_matrix(quat_xyzw_to_wxyz(orientation)) @ self._base_axes.T
        return RigidTransform(rotation, np.asarray(position) - rotation @ self._base_com)

    def body_twist(self, body: int, point_in_body_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        link = self._body_link[body]
        if link >= 0:
            state = self._link_state(link, velocity=True)
            omega, v = np.array(state[7]), np.array(state[6])  # of the CoM
        else:
            linear, angular = pb.getBaseVelocity(self._body, physicsClientId=self._client)
            omega, v = np.array(angular), np.array(linear)
        if not np.array_equal(point_in_body_m, self._coms[body]):
            r = self.body_pose(body).apply_vector(np.asarray(point_in_body_m) - self._coms[body])
            v = v + cross3(omega, r)
        return omega, v

    def _response(self, torques: np.ndarray, base_wrench: np.ndarray | None = None) -> np.ndarray:
        """Velocity change over one step from the current state under joint torques (and a
        wrench on the base's CoM, world axes): base (v, ω) first with a free base."""
        saved_joints, saved_base = self._state(), self._base_state()
        c = self._client
        pb.setJointMotorControlArray(self._body, self._joints, pb.TORQUE_CONTROL,
                                     forces=_floats(torques), physicsClientId=c)
        if base_wrench is not None and base_wrench.any():
            com = list(saved_base[0][0])
            pb.applyExternalForce(self._body, -1, _floats(base_wrench[:3]), com, pb.WORLD_FRAME,
                                  physicsClientId=c)
            pb.applyExternalTorque(self._body, -1, _floats(base_wrench[3:]), pb.WORLD_FRAME,
                                   physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        after = self._state()[1] - saved_joints[1]
        if self._floating:
            linear, angular = pb.getBaseVelocity(self._body, physicsClientId=c)
            base = np.concatenate([np.array(linear) - saved_base[1][0],
                                   np.array(angular) - saved_base[1][1]])
            after = np.concatenate([base, after])
            self._restore_base(saved_base)
        self.set_state(*saved_joints)
        return after

    def _inverse_mass_matrix(self) -> np.ndarray:
        """M⁻¹ of the whole system by forward dynamics from rest at the current pose."""
        q, v = self._state()
        saved_base = self._base_state()
        n, dt = len(q), self.settings.time_step_s
        base = 6 if self._floating else 0
        self.set_state(q, np.zeros(n))
        if self._floating:
            pb.resetBaseVelocity(self._body, [0, 0, 0], [0, 0, 0], physicsClientId=self._client)
        rest = self._response(np.zeros(n))  # gravity's share, zero without gravity
        inverse = np.zeros((base + n, base + n))
        for j in range(base + n):
            unit = np.zeros(base + n)
            unit[j] = 1.0
            inverse[:, j] = (self._response(unit[base:], unit[:base] if base else None)
                             - rest) / dt
        self.set_state(q, v)
        if self._floating:
            self._restore_base(saved_base)
        return 0.5 * (inverse + inverse.T)

    def _full_mass_matrix(self) -> np.ndarray:
        m = np.linalg.inv(self._inverse_mass_matrix())
        return 0.5 * (m + m.T)

    def mass_matrix(self) -> np.ndarray:
        """Measured by forward dynamics at the current pose (calculateMassMatrix is stale)."""
        base = 6 if self._floating else 0
        return self._full_mass_matrix()[base:, base:]

    def bias_forces(self) -> np.ndarray:
        """−M q̈ at zero joint torque, measured over one step, plus the springs and dampers."""
        q, v = self._state()
        accel = self._response(np.zeros(len(q))) / self.settings.time_step_s
        base = 6 if self._floating else 0
        engine = -(self._full_mass_matrix() @ accel)[base:]
        return engine + self._stiffness * q + self._damping * v

    def stiffness(self) -> np.ndarray:
        return self._stiffness.copy()

    def momentum(self) -> tuple[np.ndarray, np.ndarray]:
        """From PyBullet's own CoM states (position, inertial-frame orientation, velocity) of
        every massive link and a free base, with the principal moments it was given."""
        c = self._client

        def world_inertia(orientation_xyzw, moments) -> np.ndarray:
            rot = quat_to_matrix(quat_xyzw_to_wxyz(orientation_xyzw))
            return rot @ np.diag(moments) @ rot.T

        rows = []
        for body, link in enumerate(self._body_link):
            mass = self.tree.bodies[body].inertial.mass_kg
            if mass == 0.0:
                continue
            moments = _principal(self.tree.bodies[body].inertial.inertia_about_com_kg_m2)[0]
            if link >= 0:
                s = self._link_state(link, velocity=True)
                rows.append((mass, np.array(s[0]), world_inertia(s[1], moments), np.array(s[6]),
                             np.array(s[7])))
            else:
                position, orientation = pb.getBasePositionAndOrientation(self._body,
                                                                          physicsClientId=c)
                linear, angular = pb.getBaseVelocity(self._body, physicsClientId=c)
                rows.append((mass, np.array(position), world_inertia(orientation, moments),
                             np.array(linear), np.array(angular)))
        return momentum_of_bodies(rows)


_SETTINGS = NumericalSettings(
    integrator="semi-implicit Euler (stepSimulation, no sub-steps)", time_step_s=2e-6,
    stiffness_treatment="explicit joint torques -k q each step (TORQUE_CONTROL)",
    damping_treatment="explicit joint torques -c qdot (c = alpha k); link and joint "
                      "damping 0; joint-velocity clamp raised to 1e4 rad/s",
    numerical_damping=NO_NUMERICAL_DAMPING)

BACKEND = EngineBackend(
    name="pybullet", extra="pybullet", distribution="pybullet", engine=PybulletEngine,
    default_settings=_SETTINGS,
    # A free base makes the stiffest damped mode stiffer (module docstring): 2e-6 s is
    # unstable there.
    free_base_settings=replace(_SETTINGS, time_step_s=FREE_BASE_TIME_STEP_S))
