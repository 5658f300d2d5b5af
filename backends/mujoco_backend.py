"""MuJoCo adapter: the lumped club built with ``MjSpec`` (no XML), three hinges per node.

Settings (ENGINE_NOTES.md, re-measured in tests/test_backends.py): the discrete integrator
(``mjINT_DISCRETE``) at 1e-4 s, under which joint stiffness and damping are integrated
implicitly, so the chain's ~10 kHz torsion modes do not limit the step. Joint springs are
MuJoCo joint ``stiffness`` and ``damping`` (c = α k). A non-finite state, or MuJoCo's
bad-acceleration warning (after which it silently resets the state), raises
:class:`~backends.base.SimulationError`.
"""

from __future__ import annotations

import mujoco
import numpy as np

from backends.base import (SETTLE_DAMPING_ALPHA_S, NumericalSettings, SimulationError,
                           step_until_at_rest)
from interchange.club_model import ClubModel
from interchange.rigs import Rig
from interchange.spatial import RigidTransform, ShaftDeflection, quat_to_matrix, shaft_deflection

__all__ = ["BACKEND", "MujocoBackend", "MujocoPlant"]

_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def _set_inertial(body, mass: float, cg: np.ndarray, inertia: np.ndarray) -> None:
    body.explicitinertial = True  # ipos must be set too, or MuJoCo moves the body (NaN)
    body.mass = float(mass)
    body.ipos = np.asarray(cg, float)
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1],
                        inertia[0, 2], inertia[1, 2]]


class MujocoPlant:
    """A club on a clamped rig in MuJoCo; world = the undeformed butt frame."""

    def __init__(self, model: ClubModel, rig: Rig, settings: NumericalSettings) -> None:
        if abs(rig.clamp_m - model.root_m) > 1e-12:
            raise ValueError("the club model's root length must equal the rig's clamp length")
        self.model, self.rig, self.settings = model, rig, settings
        spec = mujoco.MjSpec()
        spec.option.timestep = settings.time_step_s
        spec.option.integrator = getattr(mujoco.mjtIntegrator, settings.integrator)
        spec.option.gravity = [0.0, 0.0, 0.0]
        parent, previous_s = spec.worldbody, 0.0
        self._joint_names: list[str] = []
        for i, (segment, joint) in enumerate(zip(model.segments, model.joints[:-1], strict=True)):
            body = parent.add_body()
            body.name = f"segment_{i + 1}"
            body.pos = [0.0, 0.0, joint.s_m - previous_s]
            _set_inertial(body, segment.mass_kg, segment.cg_in_butt_m - [0, 0, joint.s_m],
                          segment.inertia_cg_in_butt_kg_m2)
            self._add_hinges(body, joint, i)
            parent, previous_s = body, joint.s_m
        tip = model.joints[-1]
        head = parent.add_body()
        head.name = "head"
        head.pos = [0.0, 0.0, tip.s_m - previous_s]
        _set_inertial(head, model.head.mass_kg, model.head.cg_from_tip_in_butt_m,
                      model.head.inertia_cg_in_butt_kg_m2)
        self._add_hinges(head, tip, len(model.joints) - 1)
        self._mj = spec.compile()
        self._data = mujoco.MjData(self._mj)
        self._head_id = mujoco.mj_name2id(self._mj, mujoco.mjtObj.mjOBJ_BODY, "head")
        self._force = np.zeros(3)
        self._torque = np.zeros(3)
        mujoco.mj_forward(self._mj, self._data)

    def _add_hinges(self, body, joint, index: int) -> None:
        for axis, k, c, label in zip(_AXES, joint.stiffness_nm_rad, joint.damping_nms_rad, "xyz",
                                     strict=True):
            hinge = body.add_joint()
            hinge.name = f"node_{index}_{label}"
            hinge.type = mujoco.mjtJoint.mjJNT_HINGE
            hinge.axis = list(axis)
            hinge.stiffness[0] = float(k)
            hinge.damping[0] = float(c)
            self._joint_names.append(hinge.name)

    # ------------------------------------------------------------------ state and loads
    @property
    def time_s(self) -> float:
        return float(self._data.time)

    def reset(self) -> None:
        mujoco.mj_resetData(self._mj, self._data)
        self._force[:], self._torque[:] = 0.0, 0.0
        self._apply_load()
        mujoco.mj_forward(self._mj, self._data)

    def joint_angles_rad(self) -> np.ndarray:
        return self._data.qpos.reshape(-1, 3).copy()

    def set_joint_state(self, angles_rad: np.ndarray, rates_rad_s: np.ndarray) -> None:
        self._data.qpos[:] = np.asarray(angles_rad, float).ravel()
        self._data.qvel[:] = np.asarray(rates_rad_s, float).ravel()
        mujoco.mj_forward(self._mj, self._data)

    def set_tip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        self._force = np.asarray(force_in_world_n, float).copy()
        self._torque = np.asarray(torque_in_world_nm, float).copy()
        self._apply_load()

    def _apply_load(self) -> None:
        # xfrc_applied acts at the body's CoM: move the tip force there with its moment.
        d = self._data
        lever = d.xpos[self._head_id] - d.xipos[self._head_id]
        d.xfrc_applied[self._head_id, :3] = self._force
        d.xfrc_applied[self._head_id, 3:] = self._torque + np.cross(lever, self._force)

    def _check(self) -> None:
        # MuJoCo resets the state after a bad acceleration, so the warning counter (which
        # persists) is the evidence; non-finite values are the other.
        if (self._data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0
                or not np.isfinite(self._data.qpos).all()):
            raise SimulationError(f"MuJoCo became unstable at t = {self.time_s:.6g} s "
                                  f"({self.settings.integrator}, dt = "
                                  f"{self.settings.time_step_s:g} s)")

    def advance_to(self, time_s: float) -> None:
        dt = self.settings.time_step_s
        steps = max(0, int(round((time_s - self.time_s) / dt)))
        if not self._force.any():  # the load does not move with the tip: step in C
            self._apply_load()
            if steps:
                mujoco.mj_step(self._mj, self._data, nstep=steps)
        else:  # a tip force's moment about the CoM changes with the pose: re-apply each step
            for _ in range(steps):
                self._apply_load()
                mujoco.mj_step(self._mj, self._data)
                if not np.isfinite(self._data.qpos[0]):
                    break
        self._check()

    def settle(self, tolerance_rad: float = 1e-9, max_time_s: float = 30.0) -> None:
        """Static solve: damp near-critically (α = SETTLE_DAMPING_ALPHA_S) and step to rest."""
        saved = self._mj.dof_damping.copy()
        self._mj.dof_damping[:] = SETTLE_DAMPING_ALPHA_S * self._mj.jnt_stiffness
        try:
            step_until_at_rest(self, tolerance_rad, max_time_s)
        finally:
            self._mj.dof_damping[:] = saved
            self._data.qvel[:] = 0.0
            mujoco.mj_forward(self._mj, self._data)

    # ------------------------------------------------------------------------ readings
    def tip_pose_in_world(self) -> RigidTransform:
        d = self._data
        return RigidTransform(quat_to_matrix(d.xquat[self._head_id]),
                              d.xpos[self._head_id].copy())

    def head_pose_in_world(self) -> RigidTransform:
        tip = self.tip_pose_in_world()
        return RigidTransform(tip.rotation @ self.model.head_rotation_in_tip,
                              tip.apply_point(self.model.head.cg_from_tip_in_butt_m))

    def head_twist_at_cg(self) -> tuple[np.ndarray, np.ndarray]:
        out = np.zeros(6)
        mujoco.mj_objectVelocity(self._mj, self._data, mujoco.mjtObj.mjOBJ_BODY,
                                 self._head_id, out, 0)
        return out[:3].copy(), out[3:].copy()

    def shaft_deflection(self) -> ShaftDeflection:
        tip = self.tip_pose_in_world()
        return shaft_deflection(tip.translation, tip.rotation, self.model.length_m,
                                self.model.handedness)

    def mass_matrix(self) -> np.ndarray:
        mujoco.mj_forward(self._mj, self._data)
        full = np.zeros((self._mj.nv, self._mj.nv))
        mujoco.mj_fullM(self._mj, self._data, full)
        return full

    def stiffness_matrix(self) -> np.ndarray:
        return np.diag(self._mj.jnt_stiffness.copy())

    def energies_j(self) -> dict[str, float]:
        q, v = self._data.qpos, self._data.qvel
        return {"kinetic": float(0.5 * v @ self.mass_matrix() @ v),
                "elastic": float(0.5 * np.sum(self._mj.jnt_stiffness * q * q))}


class MujocoBackend:
    name = "mujoco"
    extra = "mujoco"
    capabilities = frozenset({"static", "modal", "free_vibration", "energies"})
    default_settings = NumericalSettings(
        integrator="mjINT_DISCRETE", time_step_s=1e-4,
        stiffness_treatment="implicit (joint stiffness in the discrete integrator)",
        damping_treatment="implicit, stiffness-proportional joint damping c = α k")

    def version(self) -> str:
        return mujoco.__version__

    def build(self, model: ClubModel, rig: Rig,
              settings: NumericalSettings | None = None) -> MujocoPlant:
        return MujocoPlant(model, rig, settings or self.default_settings)


BACKEND = MujocoBackend()
