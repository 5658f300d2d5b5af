"""MuJoCo adapter: the lumped club built with ``MjSpec`` (no XML), three hinges per node.

Settings (measured in tests/test_backends.py and docs/club-model.md): the discrete integrator
(``mjINT_DISCRETE``) at 1e-4 s, under which joint stiffness and damping are integrated
implicitly, so the chain's ~10 kHz torsion modes do not limit the step. Joint springs are
MuJoCo joint ``stiffness`` and ``damping`` (c = α k). A non-finite state, or MuJoCo's
bad-acceleration warning (after which it silently resets the state), raises
:class:`~backends.base.SimulationError`.
"""

from __future__ import annotations

from contextlib import contextmanager

import mujoco
import numpy as np

from backends.base import (FIRST_ORDER_IMPLICIT, SETTLE_DAMPING_ALPHA_S, NumericalSettings,
                           SimulationError, check_fits, deflection_of, head_pose_of,
                           refuse_grip_load_when_clamped, step_until_at_rest)
from interchange.club_model import ClubModel
from interchange.rigs import Rig
from interchange.spatial import RigidTransform, ShaftDeflection, cross3, quat_to_matrix

__all__ = ["BACKEND", "MujocoBackend", "MujocoPlant"]

_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


@contextmanager
def _warnings_captured(into: list[str]):
    """MuJoCo's warnings go to ``into`` while stepping, instead of to the terminal and a
    ``MUJOCO_LOG.TXT`` in the user's directory (MuJoCo's default handler); the handler is
    global, so the previous one is put back afterwards."""
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(into.append)
    try:
        yield into
    finally:
        mujoco.set_mju_user_warning(previous)


def _set_inertial(body, mass: float, cg: np.ndarray, inertia: np.ndarray) -> None:
    body.explicitinertial = True  # ipos must be set too, or MuJoCo moves the body (NaN)
    body.mass = float(mass)
    body.ipos = np.asarray(cg, float)
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1],
                        inertia[0, 2], inertia[1, 2]]


class MujocoPlant:
    """A club on a clamped rig in MuJoCo; world = the undeformed butt frame."""

    def __init__(self, model: ClubModel, rig: Rig, settings: NumericalSettings) -> None:
        check_fits(model, rig)
        self.model, self.rig, self.settings = model, rig, settings
        spec = mujoco.MjSpec()
        spec.option.timestep = settings.time_step_s
        spec.option.integrator = getattr(mujoco.mjtIntegrator, settings.integrator)
        spec.option.gravity = [0.0, 0.0, 0.0]
        parent, previous_s = spec.worldbody, 0.0
        self._joint_names: list[str] = []
        if not rig.clamped:  # a free grip body carries the chain
            root = parent.add_body()
            root.name = "grip"
            _set_inertial(root, model.root.mass_kg, model.root.cg_in_butt_m,
                          model.root.inertia_cg_in_butt_kg_m2)
            root.add_freejoint().name = "grip_free"
            parent = root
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
        self._root_id = (mujoco.mj_name2id(self._mj, mujoco.mjtObj.mjOBJ_BODY, "grip")
                         if not rig.clamped else 1)
        ids = [mujoco.mj_name2id(self._mj, mujoco.mjtObj.mjOBJ_JOINT, n)
               for n in self._joint_names]
        self._hinges = np.array(ids)
        self._segment_ids = [mujoco.mj_name2id(self._mj, mujoco.mjtObj.mjOBJ_BODY,
                                               f"segment_{i + 1}")
                             for i in range(len(model.segments))]
        self._qpos = self._mj.jnt_qposadr[self._hinges]
        self._dofs = self._mj.jnt_dofadr[self._hinges]
        self._loads = np.zeros((2, 6))  # rows: tip, grip; (force, torque) in world axes
        self._steps = 0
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
        # Counted in whole steps: MuJoCo's own d.time accumulates round-off (0.151 s became
        # 0.15099999999998 after 1 510 steps), which made round() take one step too few or
        # too many at some sample times.
        return self._steps * self.settings.time_step_s

    def reset(self) -> None:
        mujoco.mj_resetData(self._mj, self._data)
        self._steps = 0
        self._loads[:] = 0.0
        self._apply_load()
        mujoco.mj_forward(self._mj, self._data)

    def joint_angles_rad(self) -> np.ndarray:
        return self._data.qpos[self._qpos].reshape(-1, 3).copy()

    def set_joint_state(self, angles_rad: np.ndarray, rates_rad_s: np.ndarray) -> None:
        self._data.qpos[self._qpos] = np.asarray(angles_rad, float).ravel()
        self._data.qvel[self._dofs] = np.asarray(rates_rad_s, float).ravel()
        mujoco.mj_forward(self._mj, self._data)

    def set_tip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        self._loads[0] = np.concatenate([force_in_world_n, torque_in_world_nm])
        self._apply_load()

    def set_grip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        refuse_grip_load_when_clamped(self.rig)
        self._loads[1] = np.concatenate([force_in_world_n, torque_in_world_nm])
        self._apply_load()

    def _apply_load(self) -> None:
        # xfrc_applied acts at the body's CoM: move each force there with its moment. The tip
        # load acts at the head body's origin (the tip point), the grip load at the butt point
        # (the grip body's origin).
        d = self._data
        for row, body in ((0, self._head_id), (1, self._root_id)):
            force, torque = self._loads[row, :3], self._loads[row, 3:]
            if row == 1 and self.rig.clamped:
                continue
            lever = d.xpos[body] - d.xipos[body]
            d.xfrc_applied[body, :3] = force
            d.xfrc_applied[body, 3:] = torque + cross3(lever, force)

    def _check(self, warnings: list[str]) -> None:
        # MuJoCo resets the state after a bad acceleration, so the warning counter (which
        # persists) is the evidence; non-finite values are the other.
        if (self._data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0
                or not np.isfinite(self._data.qpos).all()):
            said = f"; MuJoCo: {warnings[-1]}" if warnings else ""
            raise SimulationError(f"MuJoCo became unstable at t = {self.time_s:.6g} s "
                                  f"({self.settings.integrator}, dt = "
                                  f"{self.settings.time_step_s:g} s){said}")

    def advance_to(self, time_s: float) -> None:
        dt = self.settings.time_step_s
        steps = max(0, int(round(time_s / dt)) - self._steps)
        self._steps += steps
        with _warnings_captured([]) as warnings:
            if not self._loads[:, :3].any():  # no force whose lever moves: step in C
                self._apply_load()
                if steps:
                    mujoco.mj_step(self._mj, self._data, nstep=steps)
            else:  # a tip force's moment about the CoM changes with the pose: re-apply it
                for _ in range(steps):
                    self._apply_load()
                    mujoco.mj_step(self._mj, self._data)
                    if not np.isfinite(self._data.qpos[0]):
                        break
        self._check(warnings)
        # mj_step leaves the derived quantities (xpos, xquat, cvel, ...) at the state *before*
        # its last step; recompute them so every reading is of the current state (found by the
        # cross-engine free-vibration comparison: readings lagged Drake's by one step).
        mujoco.mj_forward(self._mj, self._data)

    def settle(self, tolerance_rad: float = 1e-12, max_time_s: float = 30.0) -> None:
        """Static solve: damp near-critically (α = SETTLE_DAMPING_ALPHA_S) and step to rest."""
        saved = self._mj.dof_damping.copy()
        self._mj.dof_damping[self._dofs] = SETTLE_DAMPING_ALPHA_S * self._mj.jnt_stiffness[
            self._hinges]
        try:
            step_until_at_rest(self, tolerance_rad, max_time_s)
        finally:
            self._mj.dof_damping[:] = saved
            self._data.qvel[:] = 0.0
            mujoco.mj_forward(self._mj, self._data)

    # ------------------------------------------------------------------------ readings
    def tip_pose_in_world(self) -> RigidTransform:
        d = self._data
        return RigidTransform(d.xmat[self._head_id].reshape(3, 3).copy(),
                              d.xpos[self._head_id].copy())

    def head_pose_in_world(self) -> RigidTransform:
        return head_pose_of(self)

    def head_twist_at_cg(self) -> tuple[np.ndarray, np.ndarray]:
        out = np.zeros(6)
        mujoco.mj_objectVelocity(self._mj, self._data, mujoco.mjtObj.mjOBJ_BODY,
                                 self._head_id, out, 0)
        return out[:3].copy(), out[3:].copy()

    def segment_poses_in_world(self) -> list[RigidTransform]:
        d = self._data
        mats = d.xmat[self._segment_ids].reshape(-1, 3, 3)
        return [RigidTransform(r.copy(), p.copy())
                for r, p in zip(mats, d.xpos[self._segment_ids], strict=True)]

    def butt_pose_in_world(self) -> RigidTransform:
        if self.rig.clamped:
            return RigidTransform.identity()
        d = self._data
        return RigidTransform(quat_to_matrix(d.xquat[self._root_id]), d.xpos[self._root_id].copy())

    def shaft_deflection(self) -> ShaftDeflection:
        return deflection_of(self)

    def mass_matrix(self) -> np.ndarray:
        """Spring-coordinate block (with a free grip: the mass matrix with the grip held)."""
        mujoco.mj_forward(self._mj, self._data)
        full = np.zeros((self._mj.nv, self._mj.nv))
        mujoco.mj_fullM(self._mj, self._data, full)
        return full[np.ix_(self._dofs, self._dofs)]

    def stiffness_matrix(self) -> np.ndarray:
        return np.diag(self._mj.jnt_stiffness[self._hinges].copy())

    def momentum_in_world(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum and angular momentum about the club's CoM, world axes."""
        mujoco.mj_subtreeVel(self._mj, self._data)  # positions and cvel are current (advance_to)
        root = self._root_id
        mass = float(self._mj.body_subtreemass[root])
        return (mass * self._data.subtree_linvel[root].copy(),
                self._data.subtree_angmom[root].copy())

    def energies_j(self) -> dict[str, float]:
        mujoco.mj_forward(self._mj, self._data)
        full = np.zeros((self._mj.nv, self._mj.nv))
        mujoco.mj_fullM(self._mj, self._data, full)
        q = self._data.qpos[self._qpos]
        v = self._data.qvel
        return {"kinetic": float(0.5 * v @ full @ v),
                "elastic": float(0.5 * np.sum(self._mj.jnt_stiffness[self._hinges] * q * q))}


class MujocoBackend:
    name = "mujoco"
    extra = "mujoco"
    capabilities = frozenset({"static", "modal", "free_vibration", "driven", "energies",
                              "momentum"})
    default_settings = NumericalSettings(
        integrator="mjINT_DISCRETE", time_step_s=1e-4,
        stiffness_treatment="implicit (joint stiffness in the discrete integrator)",
        damping_treatment="implicit, stiffness-proportional joint damping c = α k",
        numerical_damping=FIRST_ORDER_IMPLICIT)

    def version(self) -> str:
        return mujoco.__version__

    def build(self, model: ClubModel, rig: Rig,
              settings: NumericalSettings | None = None) -> MujocoPlant:
        return MujocoPlant(model, rig, settings or self.default_settings)


BACKEND = MujocoBackend()
