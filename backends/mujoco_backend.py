"""MuJoCo adapter: a multibody tree built with ``MjSpec`` (no XML).

Tree → MuJoCo: a body per tree body, placed by its joint's origin; a ``revolute`` joint is a
hinge, a ``gimbal_xyz`` joint three hinges about x, y, z in one body (MuJoCo composes a body's
joints in order: R = Rx Ry Rz), a ``free`` joint a free joint, a ``fixed`` joint none (the body
is welded to its parent). Springs and dampers are the hinges' ``stiffness`` and ``damping``;
inputs are ``qfrc_applied``; wrenches are ``xfrc_applied``, which acts at the body's CoM, so
each force is moved there with its moment (and re-applied every step while the lever turns).

Settings (measured in tests/test_backends.py and docs/club-model.md): the discrete integrator
(``mjINT_DISCRETE``) at 1e-4 s, under which joint stiffness and damping are integrated
implicitly, so a lumped chain's ~10 kHz torsion modes do not limit the step. MuJoCo's
bad-acceleration warning (after which it silently resets the state) raises
:class:`~interchange.errors.SimulationError`; its warnings are captured while stepping instead
of going to the terminal and a ``MUJOCO_LOG.TXT`` in the user's directory.
"""

from __future__ import annotations

import warnings
from contextlib import contextmanager

import mujoco
import numpy as np

from interchange.backends.base import (
    FIRST_ORDER_IMPLICIT,
    EngineBackend,
    NumericalSettings,
    SimulationError,
)
from interchange.backends.plant import Wrench
from interchange.multibody.tree import FIXED, FREE, WORLD, MultibodyTree
from interchange.spatial import RigidTransform, cross3, matrix_to_quat, quat_to_matrix

__all__ = ["BACKEND", "MujocoEngine"]


@contextmanager
def _warnings_captured(into: list[str]):
    """MuJoCo's warnings go to ``into`` meanwhile; the handler is global, so the previous one
    is put back afterwards."""
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(into.append)
    try:
        yield into
    finally:
        mujoco.set_mju_user_warning(previous)


def _set_inertial(body, inertial) -> None:
    body.explicitinertial = True  # ipos must be set too, or MuJoCo moves the body (NaN)
    body.mass = float(inertial.mass_kg)
    body.ipos = np.asarray(inertial.com_in_body_m, float)
    i = inertial.inertia_about_com_kg_m2
    body.fullinertia = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]


class MujocoEngine:
    """A multibody tree in MuJoCo."""

    label = "MuJoCo"

    def __init__(self, tree: MultibodyTree, settings: NumericalSettings) -> None:
        self.tree, self.settings = tree, settings
        spec = mujoco.MjSpec()
        spec.option.timestep = settings.time_step_s
        spec.option.integrator = getattr(mujoco.mjtIntegrator, settings.integrator)
        spec.option.gravity = [float(g) for g in tree.gravity_in_world_m_s2]
        bodies, hinge_names = {}, []
        for body, joint in zip(tree.bodies, tree.joints, strict=True):
            parent = spec.worldbody if joint.parent == WORLD else bodies[joint.parent]
            mj_body = parent.add_body()
            mj_body.name = body.name
            mj_body.pos = np.asarray(joint.origin_in_parent.translation, float)
            if not np.array_equal(joint.origin_in_parent.rotation, np.eye(3)):
                mj_body.quat = matrix_to_quat(joint.origin_in_parent.rotation)
            _set_inertial(mj_body, body.inertial)
            if joint.kind == FREE:
                mj_body.add_freejoint().name = joint.name
            elif joint.kind != FIXED:
                for i, (axis, name) in enumerate(zip(joint.axes_in_joint(),
                                                     joint.coordinate_names(), strict=True)):
                    hinge = mj_body.add_joint()
                    hinge.name = name
                    hinge.type = mujoco.mjtJoint.mjJNT_HINGE
                    hinge.axis = [float(a) for a in axis]
                    hinge.stiffness[0] = float(joint.stiffness_nm_rad[i])
                    hinge.damping[0] = float(joint.damping_nms_rad[i])
                    hinge_names.append(hinge.name)
            bodies[body.name] = mj_body
        with _warnings_captured([]) as said:  # never a MUJOCO_LOG.TXT in the user's folder
            self._mj = spec.compile()
        for text in said:  # shown as Python warnings instead
            warnings.warn(f"MuJoCo, compiling {tree.name!r}: {text}", RuntimeWarning,
                          stacklevel=3)
        self._data = mujoco.MjData(self._mj)
        self._body_ids = np.array([mujoco.mj_name2id(self._mj, mujoco.mjtObj.mjOBJ_BODY, b.name)
                                   for b in tree.bodies])
        hinges = np.array([mujoco.mj_name2id(self._mj, mujoco.mjtObj.mjOBJ_JOINT, n)
                           for n in hinge_names], dtype=int)
        self._hinges = hinges
        self._qpos = self._mj.jnt_qposadr[hinges]
        self._dofs = self._mj.jnt_dofadr[hinges]
        self._coms = [b.inertial.com_in_body_m for b in tree.bodies]
        self._wrenches: list[Wrench] = []
        mujoco.mj_forward(self._mj, self._data)

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        mujoco.mj_resetData(self._mj, self._data)
        self._apply_wrenches()
        mujoco.mj_forward(self._mj, self._data)

    def positions(self) -> np.ndarray:
        return self._data.qpos[self._qpos].copy()

    def velocities(self) -> np.ndarray:
        return self._data.qvel[self._dofs].copy()

    def set_state(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        self._data.qpos[self._qpos] = positions
        self._data.qvel[self._dofs] = velocities
        mujoco.mj_forward(self._mj, self._data)

    def stop(self) -> None:
        self._data.qvel[:] = 0.0
        mujoco.mj_forward(self._mj, self._data)

    def set_damping(self, damping_nms_rad: np.ndarray) -> None:
        self._mj.dof_damping[self._dofs] = damping_nms_rad

    # ------------------------------------------------------------------ loads
    def set_wrenches(self, wrenches: list[Wrench]) -> None:
        self._wrenches = list(wrenches)
        self._apply_wrenches()

    def set_generalized_forces(self, forces: np.ndarray) -> None:
        self._data.qfrc_applied[:] = 0.0
        self._data.qfrc_applied[self._dofs] = forces

    def _apply_wrenches(self) -> None:
        # xfrc_applied acts at the body's CoM: move each force there with its moment.
        d = self._data
        d.xfrc_applied[:] = 0.0
        for w in self._wrenches:
            body = self._body_ids[w.body]
            point = d.xpos[body] + d.xmat[body].reshape(3, 3) @ w.point_in_body_m
            lever = point - d.xipos[body]
            d.xfrc_applied[body, :3] += w.force_in_world_n
            d.xfrc_applied[body, 3:] += w.torque_in_world_nm + cross3(lever, w.force_in_world_n)

    # ------------------------------------------------------------------ stepping
    def step(self, count: int) -> None:
        with _warnings_captured([]) as warnings:
            if not any(w.force_in_world_n.any() for w in self._wrenches):
                self._apply_wrenches()  # no force whose lever turns: step in C
                mujoco.mj_step(self._mj, self._data, nstep=count)
            else:  # a force's moment about the CoM changes with the pose: re-apply it
                for _ in range(count):
                    self._apply_wrenches()
                    mujoco.mj_step(self._mj, self._data)
                    if not np.isfinite(self._data.qpos[0]):
                        break
        # MuJoCo resets the state after a bad acceleration, so the warning counter (which
        # persists) is the evidence.
        if self._data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
            said = f"; MuJoCo: {warnings[-1]}" if warnings else ""
            raise SimulationError(f"bad accelerations ({self.settings.integrator}){said}")
        # mj_step leaves the derived quantities (xpos, xquat, cvel, ...) at the state *before*
        # its last step; recompute them so every reading is of the current state (found by the
        # cross-engine free-vibration comparison: readings lagged Drake's by one step).
        mujoco.mj_forward(self._mj, self._data)

    # ------------------------------------------------------------------ readings
    def body_pose(self, body: int) -> RigidTransform:
        b, d = self._body_ids[body], self._data
        if body == self.tree.free_joint:  # its orientation is the state's own quaternion
            return RigidTransform(quat_to_matrix(d.xquat[b]), d.xpos[b].copy())
        return RigidTransform(d.xmat[b].reshape(3, 3).copy(), d.xpos[b].copy())

    def body_twist(self, body: int, point_in_body_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        b, d = self._body_ids[body], self._data
        out = np.zeros(6)  # (ω, v of the body's CoM), world axes
        mujoco.mj_objectVelocity(self._mj, d, mujoco.mjtObj.mjOBJ_BODY, b, out, 0)
        omega, v = out[:3], out[3:]
        com = self._coms[body]
        if point_in_body_m is not com and not np.array_equal(point_in_body_m, com):
            r = d.xpos[b] + d.xmat[b].reshape(3, 3) @ point_in_body_m - d.xipos[b]
            v = v + cross3(omega, r)
        return omega, v

    def _full_mass_matrix(self) -> np.ndarray:
        mujoco.mj_forward(self._mj, self._data)
        full = np.zeros((self._mj.nv, self._mj.nv))
        mujoco.mj_fullM(self._mj, self._data, full)
        return full

    def mass_matrix(self) -> np.ndarray:
        return self._full_mass_matrix()[np.ix_(self._dofs, self._dofs)]

    def bias_forces(self) -> np.ndarray:
        # qfrc_bias: C q̇ − gravity; qfrc_passive: the springs and dampers
        mujoco.mj_forward(self._mj, self._data)
        return (self._data.qfrc_bias - self._data.qfrc_passive)[self._dofs].copy()

    def stiffness(self) -> np.ndarray:
        return self._mj.jnt_stiffness[self._hinges].copy()

    def energies(self) -> tuple[float, float]:
        """(kinetic, gravitational potential −Σ m g·c) in J, MuJoCo's own: ½ q̇ᵀ M q̇ by its
        sparse mass-matrix product, and its bodies' CoM positions (current after every step
        and state change). One call instead of a pose and a twist per body."""
        d = self._data
        mq = np.zeros(self._mj.nv)
        mujoco.mj_mulM(self._mj, d, mq, d.qvel)
        kinetic = 0.5 * float(d.qvel @ mq)
        weight = self._mj.body_mass[1:] @ d.xipos[1:]  # Σ m c over the bodies (not the world)
        return kinetic, -float(self._mj.opt.gravity @ weight)

    def momentum(self) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo's own: the world body's subtree (every body) about the system's CoM."""
        mujoco.mj_subtreeVel(self._mj, self._data)  # positions and cvel are current
        mass = float(self._mj.body_subtreemass[0])
        return mass * self._data.subtree_linvel[0].copy(), self._data.subtree_angmom[0].copy()


BACKEND = EngineBackend(
    name="mujoco", extra="mujoco", distribution="mujoco", engine=MujocoEngine,
    default_settings=NumericalSettings(
        integrator="mjINT_DISCRETE", time_step_s=1e-4,
        stiffness_treatment="implicit (joint stiffness in the discrete integrator)",
        damping_treatment="implicit, stiffness-proportional joint damping c = α k",
        numerical_damping=FIRST_ORDER_IMPLICIT))
