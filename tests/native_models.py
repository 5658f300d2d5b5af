"""Exported model files loaded by each engine's own parser (not this project's adapters), and
read back through the engine's own API: total mass, centre of mass, the mass matrix at the
reference pose in the tree's coordinate order (by joint name), and the springs where the file
holds them (tests/test_export.py)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class NativeModel:
    mass_kg: float
    com_in_world_m: np.ndarray
    #: Coordinate name → (row of the engine's mass matrix).
    index: dict[str, int]
    mass_matrix: np.ndarray
    #: Coordinate name → stiffness and damping as the engine holds them (None: not held).
    stiffness_nm_rad: dict[str, float] | None
    damping_nms_rad: dict[str, float] | None

    def mass_matrix_of(self, names: list[str]) -> np.ndarray:
        rows = [self.index[n] for n in names]
        return self.mass_matrix[np.ix_(rows, rows)]


def sidecar_springs(path: Path) -> tuple[dict[str, float], dict[str, float]]:
    rows = json.loads(path.with_name(f"{path.stem}.springs.json").read_text())["joints"]
    return ({r["joint"]: r["stiffness_nm_rad"] for r in rows},
            {r["joint"]: r["damping_nms_rad"] for r in rows})


def mujoco_mjcf(path: Path) -> NativeModel:
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in hinges]
    return NativeModel(float(m.body_mass.sum()), d.subtree_com[0].copy(),
                       {n: int(m.jnt_dofadr[j]) for n, j in zip(names, hinges)}, full,
                       {n: float(m.jnt_stiffness[j]) for n, j in zip(names, hinges)},
                       {n: float(m.dof_damping[m.jnt_dofadr[j]]) for n, j in zip(names, hinges)})


def pybullet_urdf(path: Path, fixed_base: bool) -> NativeModel:
    import pybullet as p

    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(path), useFixedBase=fixed_base,
                          flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
        joints = [p.getJointInfo(body, j, physicsClientId=client)
                  for j in range(p.getNumJoints(body, physicsClientId=client))]
        moving = [info for info in joints if info[2] != p.JOINT_FIXED]
        masses = [p.getDynamicsInfo(body, -1, physicsClientId=client)[0]]
        positions = [np.array(p.getBasePositionAndOrientation(body, physicsClientId=client)[0])]
        for j in range(len(joints)):
            masses.append(p.getDynamicsInfo(body, j, physicsClientId=client)[0])
            positions.append(np.array(p.getLinkState(body, j, computeForwardKinematics=True,
                                                     physicsClientId=client)[0]))
        masses_a = np.array(masses)
        com = (masses_a[:, None] * np.array(positions)).sum(axis=0) / masses_a.sum()
        full = np.array(p.calculateMassMatrix(body, [0.0] * len(moving),
                                              physicsClientId=client))
        base = full.shape[0] - len(moving)  # 6 for a floating base, 0 for a fixed one
        index = {info[1].decode(): base + k for k, info in enumerate(moving)}
        damping = {info[1].decode(): float(info[6]) for info in moving}
    finally:
        p.disconnect(client)
    stiffness, _ = sidecar_springs(path)
    return NativeModel(float(masses_a.sum()), com, index, full, stiffness, damping)


def _drake(path: Path):
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(path))
    plant.Finalize()
    context = plant.CreateDefaultContext()
    return plant, context


def drake_model(path: Path) -> NativeModel:
    from pydrake.multibody.tree import ForceElementIndex, JointIndex, RevoluteSpring

    plant, context = _drake(path)
    index, damping = {}, {}
    for i in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(i))
        if joint.num_velocities() == 1:
            index[joint.name()] = joint.velocity_start()
            damping[joint.name()] = float(joint.default_damping())
    if path.suffix == ".sdf":
        stiffness = {}
        for i in range(plant.num_force_elements()):
            element = plant.get_force_element(ForceElementIndex(i))
            if isinstance(element, RevoluteSpring):
                stiffness[element.joint().name()] = float(element.default_stiffness())
    else:
        stiffness, _ = sidecar_springs(path)
    return NativeModel(float(plant.CalcTotalMass(context)),
                       np.array(plant.CalcCenterOfMassPositionInWorld(context)), index,
                       np.array(plant.CalcMassMatrix(context)), stiffness, damping)


def dart_urdf(path: Path) -> NativeModel:
    import dartpy as dart

    skeleton = dart.utils.DartLoader().parseSkeleton(str(path.resolve()))
    index, damping = {}, {}
    for i in range(skeleton.getNumJoints()):
        joint = skeleton.getJoint(i)
        if joint.getNumDofs() == 1:
            index[joint.getName()] = int(joint.getIndexInSkeleton(0))
            damping[joint.getName()] = float(joint.getDampingCoefficient(0))
    stiffness, _ = sidecar_springs(path)
    return NativeModel(float(skeleton.getMass()), np.array(skeleton.getCOM()), index,
                       np.array(skeleton.getMassMatrix()), stiffness, damping)


def opensim_osim(path: Path) -> NativeModel:
    import opensim as osim

    model = osim.Model(str(path))
    state = model.initSystem()
    coordinates = model.getCoordinateSet()
    index = {}
    for i in range(coordinates.getSize()):  # each coordinate's mobility, found by probing
        c = coordinates.get(i)
        state.updU().setToZero()
        c.setSpeedValue(state, 1.0)
        index[c.getName()] = int(np.flatnonzero(state.getU().to_numpy())[0])
    state.updU().setToZero()
    model.realizePosition(state)
    n = state.getNU()
    matrix = osim.Matrix(n, n)
    model.getMatterSubsystem().calcM(state, matrix)
    full = np.array([[matrix.get(i, j) for j in range(n)] for i in range(n)])
    stiffness, damping = {}, {}
    forces = model.getForceSet()
    for i in range(forces.getSize()):
        spring = osim.SpringGeneralizedForce.safeDownCast(forces.get(i))
        if spring is not None:
            name = spring.get_coordinate()
            stiffness[name], damping[name] = spring.getStiffness(), spring.getViscosity()
    com = model.calcMassCenterPosition(state)
    return NativeModel(float(model.getTotalMass(state)),
                       np.array([com.get(0), com.get(1), com.get(2)]), index, full,
                       stiffness, damping)
