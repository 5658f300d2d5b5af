"""PyBullet adapter: the lumped club as one multibody, three revolute joints per node, springs
and damping applied explicitly as joint torques every step.

PyBullet has no joint springs, so each step reads the joint states and commands
τ = −k q − c q̇ (``TORQUE_CONTROL``) after disabling the default velocity motors (force 0).
Because springs and damping are explicit, the step must resolve the chain's stiffest modes
*including their damping*: with c = α k (α = 1e-4 s) the limit is about 2/(α ω_max²), and
1e-5 s is unstable at N = 20 while 2e-6 s is stable (measured); 2e-6 s is declared on the
clamped rigs. On the driven rig the free grip (polar inertia 8.9e-7 kg·m² about the shaft)
and the shorter segments beyond a 267 mm grip make the stiffest damped mode stiffer: 2e-6 s
blows up within 1 ms (momentum ~1e2 from a 0.01 rad twist, even with no load; it is stable
there with α = 0, and at 1.5e-6 s), so the driven rig declares 1e-6 s.
PyBullet's own ``jointDamping`` cannot replace the explicit damping: it has no effect on
multibody joints (measured: q̇ unchanged after a step with jointDamping = 100). PyBullet's
defaults that would change the physics are removed and reported: link damping 0 (default
0.04), joint damping 0, joint-velocity clamp raised from 100 to 1e4 rad/s. Only principal moments of inertia are accepted, so each body's tensor is
eigen-decomposed and passed with its inertial-frame orientation (quaternions x, y, z, w). The
three joints at a node go through two massless links, so the coordinates are those of the other
adapters (x, then y, then z).

PyBullet's command arrays hold 128 degrees of freedom, so N ≤ 39 segments (at N = 40 the
torques on the last joints were silently dropped); larger N is refused.

Traps, measured here: ``changeDynamics(localInertiaDiagonal=…)`` ignores numpy floats, and is
dropped when the same call also sets ``maxJointVelocity`` (so the inertia is set in a call of
its own, with Python floats); ``calculateMassMatrix`` keeps the inertia of creation time, so the
mass matrix is measured by forward dynamics (one step from rest per unit joint torque:
Δq̇ = dt M⁻¹ e_j). Heavy damping for settling is unstable when explicit, so the static solution
is a fixed-point iteration on PyBullet's own kinematics, K q = J(q)ᵀ [F; τ].
"""

from __future__ import annotations

from dataclasses import replace
from importlib import metadata

import numpy as np

from backends.base import (NO_NUMERICAL_DAMPING, NumericalSettings, SimulationError, check_fits,
                           declared_settings, deflection_of, head_pose_of, momentum_of_bodies,
                           quiet_stderr, refuse_grip_load_when_clamped)

with quiet_stderr():  # PyBullet prints its build time on stderr when imported
    import pybullet as pb
from interchange.club_model import ClubModel
from interchange.errors import EngineLimitError, ModelError
from interchange.rigs import Rig
from interchange.spatial import (RigidTransform, ShaftDeflection, matrix_to_quat,
                                 quat_to_matrix, quat_xyzw_to_wxyz)

__all__ = ["BACKEND", "PybulletBackend", "PybulletPlant", "MAX_JOINT_VELOCITY_RAD_S"]

_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
MAX_JOINT_VELOCITY_RAD_S = 1e4
#: Declared step on the driven rig (free grip): 2e-6 s is unstable there, 1.5e-6 s stable
#: (measured); half the unstable step.
DRIVEN_TIME_STEP_S = 1e-6
#: PyBullet's command arrays hold 128 degrees of freedom including a base's 6: beyond that,
#: torques on the last joints are silently dropped (measured at N = 40: 123 joints + 6).
MAX_DOFS = 128


def _principal(inertia: np.ndarray) -> tuple[list[float], list[float], np.ndarray]:
    """Principal moments, the (x, y, z, w) orientation of the principal axes, and the axes."""
    moments, axes = np.linalg.eigh(np.asarray(inertia, float))
    if np.linalg.det(axes) < 0:
        axes[:, 0] *= -1.0
    w, x, y, z = matrix_to_quat(axes)
    return [float(m) for m in moments], [float(x), float(y), float(z), float(w)], axes


class PybulletPlant:
    """A club on a rig in PyBullet (one DIRECT client per plant); world = the butt frame."""

    def __init__(self, model: ClubModel, rig: Rig, settings: NumericalSettings) -> None:
        check_fits(model, rig)
        dofs = 3 * len(model.joints) + 6
        if dofs > MAX_DOFS:
            raise EngineLimitError(f"PyBullet handles at most {MAX_DOFS} degrees of freedom; "
                             f"{len(model.segments)} segments need {dofs} (use N ≤ 39)")
        self.model, self.rig, self.settings = model, rig, settings
        self._client = c = pb.connect(pb.DIRECT)
        pb.setGravity(0.0, 0.0, 0.0, physicsClientId=c)
        pb.setTimeStep(settings.time_step_s, physicsClientId=c)
        pb.setPhysicsEngineParameter(numSubSteps=0, physicsClientId=c)
        parts = [(s.mass_kg, s.cg_in_butt_m - [0, 0, j.s_m], s.inertia_cg_in_butt_kg_m2, j)
                 for s, j in zip(model.segments, model.joints[:-1], strict=True)]
        parts.append((model.head.mass_kg, model.head.cg_from_tip_in_butt_m,
                      model.head.inertia_cg_in_butt_kg_m2, model.joints[-1]))
        links: dict[str, list] = {k: [] for k in ("mass", "pos", "ipos", "iorn", "axis")}
        self._moments: list[list[float]] = []
        previous_s = 0.0
        for mass, cg, inertia, joint in parts:
            moments, orientation, _ = _principal(inertia)
            for a, axis in enumerate(_AXES):
                body = a == 2
                links["mass"].append(float(mass) if body else 0.0)
                links["pos"].append([0.0, 0.0, float(joint.s_m - previous_s)] if a == 0
                                    else [0.0, 0.0, 0.0])
                links["ipos"].append([float(x) for x in cg] if body else [0.0, 0.0, 0.0])
                links["iorn"].append(orientation if body else [0.0, 0.0, 0.0, 1.0])
                links["axis"].append(list(axis))
                self._moments.append(moments if body else [0.0, 0.0, 0.0])
            previous_s = joint.s_m
        n = len(links["mass"])
        base = {"mass": 0.0, "ipos": [0.0, 0.0, 0.0], "iorn": [0.0, 0.0, 0.0, 1.0]}
        if not rig.clamped:
            base_moments, base["iorn"], self._base_axes = _principal(
                model.root.inertia_cg_in_butt_kg_m2)
            base["mass"] = float(model.root.mass_kg)
            base["ipos"] = [float(x) for x in model.root.cg_in_butt_m]
        self._body = pb.createMultiBody(
            baseMass=base["mass"], baseCollisionShapeIndex=-1, baseVisualShapeIndex=-1,
            basePosition=[0.0, 0.0, 0.0], baseOrientation=[0.0, 0.0, 0.0, 1.0],
            baseInertialFramePosition=base["ipos"], baseInertialFrameOrientation=base["iorn"],
            linkMasses=links["mass"], linkCollisionShapeIndices=[-1] * n,
            linkVisualShapeIndices=[-1] * n, linkPositions=links["pos"],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]] * n,
            linkInertialFramePositions=links["ipos"], linkInertialFrameOrientations=links["iorn"],
            linkParentIndices=list(range(n)), linkJointTypes=[pb.JOINT_REVOLUTE] * n,
            linkJointAxis=links["axis"], physicsClientId=c)
        if not rig.clamped:
            pb.changeDynamics(self._body, -1, linearDamping=0.0, angularDamping=0.0,
                              physicsClientId=c)
            pb.changeDynamics(self._body, -1, localInertiaDiagonal=base_moments,
                              physicsClientId=c)
        for k in range(n):
            pb.changeDynamics(self._body, k, linearDamping=0.0, angularDamping=0.0,
                              jointDamping=0.0, maxJointVelocity=MAX_JOINT_VELOCITY_RAD_S,
                              physicsClientId=c)
            pb.changeDynamics(self._body, k, localInertiaDiagonal=self._moments[k],
                              physicsClientId=c)  # its own call: see the module docstring
        self._joints = list(range(n))
        pb.setJointMotorControlArray(self._body, self._joints, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * n, physicsClientId=c)
        self._stiffness = np.array([k for j in model.joints for k in j.stiffness_nm_rad])
        self._damping = np.array([d for j in model.joints for d in j.damping_nms_rad])
        self._masses = links["mass"]
        self._head_link = n - 1
        self._segment_links = [3 * i + 2 for i in range(len(model.segments))]
        self._loads = np.zeros((2, 6))
        self._steps = 0

    def close(self) -> None:
        if pb.isConnected(self._client):
            pb.disconnect(self._client)

    def __del__(self) -> None:  # one PyBullet client per plant: free it with the plant
        try:
            self.close()
        except Exception:  # interpreter shutdown
            pass

    # ------------------------------------------------------------------ state and loads
    @property
    def time_s(self) -> float:
        return self._steps * self.settings.time_step_s

    def _state(self) -> tuple[np.ndarray, np.ndarray]:
        states = pb.getJointStates(self._body, self._joints, physicsClientId=self._client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def reset(self) -> None:
        for k in self._joints:
            pb.resetJointState(self._body, k, 0.0, 0.0, physicsClientId=self._client)
        if not self.rig.clamped:  # PyBullet places the base by its inertial (CoM, principal) frame
            w, x, y, z = matrix_to_quat(self._base_axes)
            pb.resetBasePositionAndOrientation(
                self._body, [float(v) for v in self.model.root.cg_in_butt_m],
                [float(x), float(y), float(z), float(w)], physicsClientId=self._client)
            pb.resetBaseVelocity(self._body, [0, 0, 0], [0, 0, 0], physicsClientId=self._client)
        self._loads[:] = 0.0
        self._steps = 0

    def joint_angles_rad(self) -> np.ndarray:
        return self._state()[0].reshape(-1, 3)

    def set_joint_state(self, angles_rad: np.ndarray, rates_rad_s: np.ndarray) -> None:
        for k, q, v in zip(self._joints, np.ravel(angles_rad), np.ravel(rates_rad_s),
                           strict=True):
            pb.resetJointState(self._body, k, float(q), float(v), physicsClientId=self._client)

    def set_tip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        self._loads[0] = np.concatenate([force_in_world_n, torque_in_world_nm])

    def set_grip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        refuse_grip_load_when_clamped(self.rig)
        self._loads[1] = np.concatenate([force_in_world_n, torque_in_world_nm])

    def _point(self, link: int) -> list[float]:
        """World position of the load point: the head link's frame origin, or the butt."""
        if link >= 0:
            return list(pb.getLinkState(self._body, link, computeForwardKinematics=1,
                                        physicsClientId=self._client)[4])
        return self.butt_pose_in_world().translation.tolist()

    def advance_to(self, time_s: float) -> None:
        c, body = self._client, self._body
        target = int(round(time_s / self.settings.time_step_s))
        loads = [(link, row) for row, link in ((0, self._head_link), (1, -1))
                 if self._loads[row].any()]
        k, d = self._stiffness, self._damping
        while self._steps < target:
            q, v = self._state()
            pb.setJointMotorControlArray(body, self._joints, pb.TORQUE_CONTROL,
                                         forces=(-k * q - d * v).tolist(), physicsClientId=c)
            for link, row in loads:  # external forces are cleared after every step
                force, torque = self._loads[row, :3].tolist(), self._loads[row, 3:].tolist()
                if any(force):
                    pb.applyExternalForce(body, link, force, self._point(link), pb.WORLD_FRAME,
                                          physicsClientId=c)
                if any(torque):
                    pb.applyExternalTorque(body, link, torque, pb.WORLD_FRAME,
                                           physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
            self._steps += 1
            if self._steps % 1000 == 0 and not np.isfinite(self._state()[0]).all():
                break
        q, v = self._state()
        if not (np.isfinite(q).all() and np.isfinite(v).all()):
            raise SimulationError(f"PyBullet became unstable at t = {self.time_s:.6g} s "
                                  f"(dt = {self.settings.time_step_s:g} s)")
        if np.abs(v).max() >= 0.999 * MAX_JOINT_VELOCITY_RAD_S:
            # An unstable explicit step does not always overflow: PyBullet clamps joint rates,
            # and the chain then spins steadily at the clamp (seen with a 1 g, 50 mm grip whose
            # polar inertia is 1.5e-7 kg·m²), finite and wrong.
            raise SimulationError(f"PyBullet became unstable at t = {self.time_s:.6g} s: a "
                                  f"joint rate reached its clamp of {MAX_JOINT_VELOCITY_RAD_S:g} "
                                  f"rad/s (dt = {self.settings.time_step_s:g} s is too long "
                                  "for this club's stiffest mode)")

    def settle(self, tolerance_rad: float = 1e-12, max_time_s: float = 30.0) -> None:
        """Static equilibrium of a clamped club: iterate K q = J(q)ᵀ [F; τ] with PyBullet's
        own Jacobians at the tip point until q stops changing."""
        if not self.rig.clamped:
            raise ModelError("a static equilibrium needs a clamped rig")
        force, torque = self._loads[0, :3], self._loads[0, 3:]
        tolerance_rad = min(tolerance_rad, 1e-13)  # iterations are cheap; converge fully
        # The head link's frame origin is the tip point; calculateJacobian's localPosition is
        # relative to that frame (checked against finite differences of getLinkState).
        point = [0.0, 0.0, 0.0]
        q = self._state()[0]
        zeros = [0.0] * len(q)
        for _ in range(200):
            jv, jw = pb.calculateJacobian(self._body, self._head_link, point, q.tolist(), zeros,
                                          zeros, physicsClientId=self._client)
            q_next = (np.asarray(jv).T @ force + np.asarray(jw).T @ torque) / self._stiffness
            converged = np.abs(q_next - q).max() < tolerance_rad
            q = q_next
            if converged:
                break
        else:
            raise SimulationError("PyBullet's static iteration did not converge")
        self.set_joint_state(q, np.zeros_like(q))

    # ------------------------------------------------------------------------ readings
    def _link_pose(self, link: int) -> RigidTransform:
        state = pb.getLinkState(self._body, link, computeForwardKinematics=1,
                                physicsClientId=self._client)
        return RigidTransform(quat_to_matrix(quat_xyzw_to_wxyz(state[5])), np.array(state[4]))

    def tip_pose_in_world(self) -> RigidTransform:
        return self._link_pose(self._head_link)

    def head_pose_in_world(self) -> RigidTransform:
        return head_pose_of(self)

    def head_twist_at_cg(self) -> tuple[np.ndarray, np.ndarray]:
        state = pb.getLinkState(self._body, self._head_link, computeLinkVelocity=1,
                                computeForwardKinematics=1, physicsClientId=self._client)
        return np.array(state[7]), np.array(state[6])  # CoM angular, CoM linear velocity

    def segment_poses_in_world(self) -> list[RigidTransform]:
        return [self._link_pose(k) for k in self._segment_links]

    def butt_pose_in_world(self) -> RigidTransform:
        if self.rig.clamped:
            return RigidTransform.identity()
        position, orientation = pb.getBasePositionAndOrientation(self._body,
                                                                  physicsClientId=self._client)
        # PyBullet reports the base's inertial frame; the butt frame is offset from it.
        rotation = quat_to_matrix(quat_xyzw_to_wxyz(orientation)) @ self._base_axes.T
        origin = np.asarray(position) - rotation @ self.model.root.cg_in_butt_m
        return RigidTransform(rotation, origin)

    def shaft_deflection(self) -> ShaftDeflection:
        return deflection_of(self)

    def mass_matrix(self) -> np.ndarray:
        """Measured by forward dynamics at the current pose (calculateMassMatrix is stale)."""
        q, v = self._state()
        n, dt = len(q), self.settings.time_step_s
        inverse = np.zeros((n, n))
        for j in range(n):
            self.set_joint_state(q, np.zeros(n))
            torques = np.zeros(n)
            torques[j] = 1.0
            pb.setJointMotorControlArray(self._body, self._joints, pb.TORQUE_CONTROL,
                                         forces=torques.tolist(), physicsClientId=self._client)
            pb.stepSimulation(physicsClientId=self._client)
            inverse[:, j] = self._state()[1] / dt
        self.set_joint_state(q, v)
        m = np.linalg.inv(0.5 * (inverse + inverse.T))
        return 0.5 * (m + m.T)

    def stiffness_matrix(self) -> np.ndarray:
        return np.diag(self._stiffness.copy())

    def momentum_in_world(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum and angular momentum about the club's CoM, over the massive links
        and a free base (world axes)."""
        c = self._client

        def world_inertia(orientation_xyzw, moments) -> np.ndarray:
            rot = quat_to_matrix(quat_xyzw_to_wxyz(orientation_xyzw))
            return rot @ np.diag(moments) @ rot.T

        rows = []
        for k in self._joints:
            if self._masses[k] == 0.0:
                continue
            s = pb.getLinkState(self._body, k, computeLinkVelocity=1, computeForwardKinematics=1,
                                physicsClientId=c)
            rows.append((self._masses[k], np.array(s[0]), world_inertia(s[1], self._moments[k]),
                         np.array(s[6]), np.array(s[7])))
        if not self.rig.clamped:
            position, orientation = pb.getBasePositionAndOrientation(self._body,
                                                                      physicsClientId=c)
            lin, ang = pb.getBaseVelocity(self._body, physicsClientId=c)
            moments = _principal(self.model.root.inertia_cg_in_butt_kg_m2)[0]
            rows.append((self.model.root.mass_kg, np.array(position),
                         world_inertia(orientation, moments), np.array(lin), np.array(ang)))
        return momentum_of_bodies(rows)

    def energies_j(self) -> dict[str, float]:
        q, v = self._state()
        return {"kinetic": float(0.5 * v @ self.mass_matrix() @ v),
                "elastic": float(0.5 * np.sum(self._stiffness * q * q))}


class PybulletBackend:
    name = "pybullet"
    extra = "pybullet"
    capabilities = frozenset({"static", "modal", "free_vibration", "driven", "energies",
                              "momentum"})
    default_settings = NumericalSettings(
        integrator="semi-implicit Euler (stepSimulation, no sub-steps)", time_step_s=2e-6,
        stiffness_treatment="explicit joint torques -k q each step (TORQUE_CONTROL)",
        damping_treatment="explicit joint torques -c qdot (c = alpha k); link and joint "
                          "damping 0; joint-velocity clamp raised to 1e4 rad/s",
        numerical_damping=NO_NUMERICAL_DAMPING)
    #: The driven rig's step: a free grip makes the stiffest damped mode stiffer (see the
    #: module docstring), and 2e-6 s is unstable there.
    driven_settings = replace(default_settings, time_step_s=DRIVEN_TIME_STEP_S)

    def version(self) -> str:
        return metadata.version("pybullet")

    def build(self, model: ClubModel, rig: Rig,
              settings: NumericalSettings | None = None) -> PybulletPlant:
        return PybulletPlant(model, rig, settings or declared_settings(self, rig))


BACKEND = PybulletBackend()
