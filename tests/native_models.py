"""Exported model files loaded by each engine's own parser (not this project's adapters), and
read back through the engine's own API: total mass, centre of mass, the mass matrix at the
reference pose and at test coordinates in the tree's coordinate order (by joint name), and the
springs where the file holds them (tests/test_export.py)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from interchange.export.formats import sidecar_path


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
    #: The mass matrix at the loader's test coordinates (None when none were asked).
    mass_matrix_at_test: np.ndarray | None = None

    def mass_matrix_of(self, names: list[str], at_test: bool = False) -> np.ndarray:
        rows = [self.index[n] for n in names]
        matrix = self.mass_matrix_at_test if at_test else self.mass_matrix
        return matrix[np.ix_(rows, rows)]


def sidecar_springs(path: Path) -> tuple[dict[str, float], dict[str, float]]:
    rows = json.loads(sidecar_path(path).read_text())["joints"]
    return ({r["joint"]: r["stiffness_nm_rad"] for r in rows},
            {r["joint"]: r["damping_nms_rad"] for r in rows})


def mujoco_mjcf(path: Path, q_test: dict[str, float] | None = None) -> NativeModel:
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in hinges]

    def full_mass_matrix() -> np.ndarray:
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        return full

    full = full_mass_matrix()
    com = d.subtree_com[0].copy()
    at_test = None
    if q_test is not None:
        for name, j in zip(names, hinges):
            d.qpos[m.jnt_qposadr[j]] = q_test[name]
        at_test = full_mass_matrix()
    return NativeModel(float(m.body_mass.sum()), com,
                       {n: int(m.jnt_dofadr[j]) for n, j in zip(names, hinges)}, full,
                       {n: float(m.jnt_stiffness[j]) for n, j in zip(names, hinges)},
                       {n: float(m.dof_damping[m.jnt_dofadr[j]]) for n, j in zip(names, hinges)},
                       at_test)


def pybullet_urdf(path: Path, fixed_base: bool,
                  q_test: dict[str, float] | None = None) -> NativeModel:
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
        at_test = None
        if q_test is not None:
            q = [q_test[info[1].decode()] for info in moving]
            at_test = np.array(p.calculateMassMatrix(body, q, physicsClientId=client))
        base = full.shape[0] - len(moving)  # 6 for a floating base, 0 for a fixed one
        index = {info[1].decode(): base + k for k, info in enumerate(moving)}
        damping = {info[1].decode(): float(info[6]) for info in moving}
    finally:
        p.disconnect(client)
    stiffness, _ = sidecar_springs(path)
    return NativeModel(float(masses_a.sum()), com, index, full, stiffness, damping, at_test)


def _drake(path: Path):
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(path))
    plant.Finalize()
    context = plant.CreateDefaultContext()
    return plant, context


def drake_model(path: Path, q_test: dict[str, float] | None = None) -> NativeModel:
    from pydrake.multibody.tree import ForceElementIndex, JointIndex, RevoluteSpring

    plant, context = _drake(path)
    index, damping, revolute = {}, {}, []
    for i in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(i))
        if joint.num_velocities() == 1:
            index[joint.name()] = joint.velocity_start()
            damping[joint.name()] = float(joint.default_damping())
            revolute.append(joint)
    if path.suffix == ".sdf":
        stiffness = {}
        for i in range(plant.num_force_elements()):
            element = plant.get_force_element(ForceElementIndex(i))
            if isinstance(element, RevoluteSpring):
                stiffness[element.joint().name()] = float(element.default_stiffness())
    else:
        stiffness, _ = sidecar_springs(path)
    full = np.array(plant.CalcMassMatrix(context))
    com = np.array(plant.CalcCenterOfMassPositionInWorld(context))
    at_test = None
    if q_test is not None:
        for joint in revolute:
            joint.set_angle(context, q_test[joint.name()])
        at_test = np.array(plant.CalcMassMatrix(context))
    return NativeModel(float(plant.CalcTotalMass(context)), com, index, full, stiffness, damping,
                       at_test)


def dart_urdf(path: Path, q_test: dict[str, float] | None = None) -> NativeModel:
    import dartpy as dart

    skeleton = dart.utils.DartLoader().parseSkeleton(str(path.resolve()))
    index, damping = {}, {}
    for i in range(skeleton.getNumJoints()):
        joint = skeleton.getJoint(i)
        if joint.getNumDofs() == 1:
            index[joint.getName()] = int(joint.getIndexInSkeleton(0))
            damping[joint.getName()] = float(joint.getDampingCoefficient(0))
    stiffness, _ = sidecar_springs(path)
    full, com = np.array(skeleton.getMassMatrix()), np.array(skeleton.getCOM())
    at_test = None
    if q_test is not None:
        for name, i in index.items():
            skeleton.setPosition(i, q_test[name])
        at_test = np.array(skeleton.getMassMatrix())
    return NativeModel(float(skeleton.getMass()), com, index, full, stiffness, damping, at_test)


def opensim_osim(path: Path, q_test: dict[str, float] | None = None) -> NativeModel:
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

    def mass_matrix() -> np.ndarray:
        model.realizePosition(state)
        n = state.getNU()
        matrix = osim.Matrix(n, n)
        model.getMatterSubsystem().calcM(state, matrix)
        return np.array([[matrix.get(i, j) for j in range(n)] for i in range(n)])

    full = mass_matrix()
    com = model.calcMassCenterPosition(state)
    com = np.array([com.get(0), com.get(1), com.get(2)])
    at_test = None
    if q_test is not None:
        for i in range(coordinates.getSize()):
            c = coordinates.get(i)
            if c.getName() in q_test:
                c.setValue(state, q_test[c.getName()], False)
        at_test = mass_matrix()
    stiffness, damping = {}, {}
    forces = model.getForceSet()
    for i in range(forces.getSize()):
        spring = osim.SpringGeneralizedForce.safeDownCast(forces.get(i))
        if spring is not None:
            name = spring.get_coordinate()
            stiffness[name], damping[name] = spring.getStiffness(), spring.getViscosity()
    return NativeModel(float(model.getTotalMass(state)), com, index, full, stiffness, damping,
                       at_test)
