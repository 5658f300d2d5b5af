"""A multibody tree built by hand (no club): every engine builds the same mechanism.

The tree has a free base, a branch, a revolute joint with an actuated axis, a three-axis spring
joint, a fixed joint, full (off-diagonal) inertia tensors, rotated joint frames and gravity. All
five engines must give the same coordinates' mass matrix and bias forces at one state, and the
same motion over one step. The mass matrix is also checked against an engine-free oracle: the
tree's own kinematics (forward kinematics of docs/multibody.md, differentiated numerically)
summed over the bodies, M = Σ m J_vᵀ J_v + J_ωᵀ I J_ω. That kinematics is written here
independently (scipy's rotations), and the library's (interchange.multibody.kinematics) is
checked against it.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from interchange.backends import base
from interchange.backends.plant import TreePlant
from interchange.errors import ModelError
from interchange.multibody.tree import (
    FIXED,
    FREE,
    GIMBAL_XYZ,
    REVOLUTE,
    WORLD,
    Body,
    Frame,
    Inertial,
    Joint,
    MultibodyTree,
)
from interchange.spatial import RigidTransform, rotation_about_axis
from tests.conftest import ENGINE_MODULES as ENGINES
from tests.conftest import require_module
from tests.kinematics_oracle import forward_kinematics, oracle_mass_matrix

#: One step, the same for every fixed-step engine (stable for PyBullet's explicit springs).
STEP_S = 1e-5


def _unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _inertia(a, b, c, xy, xz, yz) -> np.ndarray:
    return np.array([[a, xy, xz], [xy, b, yz], [xz, yz, c]])


def _pose(axis, angle, translation) -> RigidTransform:
    return RigidTransform(rotation_about_axis(_unit(axis), angle), np.asarray(translation, float))


def hand_built_tree() -> MultibodyTree:
    bodies = (
        Body("base", Inertial(2.0, [0.01, 0.02, -0.03],
                              _inertia(0.02, 0.03, 0.025, 1e-3, -2e-3, 1.5e-3))),
        Body("arm", Inertial(1.0, [0.0, 0.01, 0.15],
                             _inertia(8e-3, 9e-3, 2e-3, 0.0, 4e-4, -3e-4))),
        Body("hand", Inertial(0.5, [0.01, 0.0, 0.05],
                              _inertia(2e-3, 2.5e-3, 1e-3, 2e-4, 0.0, 1e-4))),
        Body("tool", Inertial(0.3, [0.0, 0.02, 0.1],
                              _inertia(1.2e-3, 1e-3, 4e-4, 0.0, 1e-4, 0.0))),
        Body("branch", Inertial(0.4, [0.05, 0.0, 0.0],
                                _inertia(4e-4, 1e-3, 1.1e-3, 1e-4, 0.0, 0.0))),
    )
    joints = (
        Joint("float", FREE, WORLD, "base", _pose([1, 2, 3], 0.3, [0.1, -0.2, 0.5])),
        Joint("shoulder", REVOLUTE, "base", "arm", _pose([0, 0, 1], 0.2, [0.0, 0.1, 0.2]),
              axis=_unit([0.2, 0.9, 0.1]), damping_nms_rad=[0.01], inputs=("shoulder",)),
        Joint("wrist", GIMBAL_XYZ, "arm", "hand", _pose([1, 0, 0], -0.1, [0.0, 0.0, 0.3]),
              stiffness_nm_rad=[50.0, 60.0, 20.0], damping_nms_rad=[0.05, 0.06, 0.02]),
        Joint("grip", FIXED, "hand", "tool", _pose([0, 1, 0], 0.4, [0.02, 0.0, 0.1])),
        Joint("elbow", REVOLUTE, "base", "branch", _pose([0, 1, 0], 0.5, [0.0, -0.1, 0.0]),
              axis=np.array([0.0, 0.0, 1.0]), stiffness_nm_rad=[30.0], damping_nms_rad=[0.03]),
    )
    frames = (Frame("tool_tip", "tool", _pose([1, 1, 0], 0.2, [0.0, 0.0, 0.2])),)
    return MultibodyTree(bodies, joints, frames, np.array([0.0, 0.0, -9.81]), name="hand_built")


Q = np.array([0.3, 0.1, -0.2, 0.15, 0.25])  # shoulder, wrist x y z, elbow
V = np.array([1.0, 0.5, -0.3, 0.8, -0.7])
INPUT_NM = 0.5
LOAD_FORCE_N = np.array([3.0, -2.0, 5.0])
LOAD_TORQUE_NM = np.array([0.1, 0.2, -0.1])


def test_the_library_kinematics_are_the_oracles():
    from interchange.multibody.kinematics import body_poses

    tree = hand_built_tree()
    for q in (Q, np.random.default_rng(3).uniform(-2.0, 2.0, Q.shape)):
        for got, expected in zip(body_poses(tree, q), forward_kinematics(tree, q), strict=True):
            np.testing.assert_allclose(got.rotation, expected.rotation, atol=1e-15)
            np.testing.assert_allclose(got.translation, expected.translation, atol=1e-15)


@functools.cache
def engine_answers(name: str) -> dict[str, np.ndarray]:
    require_module(ENGINES[name])
    backend = base.get_backend(name)
    tree = hand_built_tree()
    settings = backend.default_settings
    if not settings.variable_step:
        settings = settings.with_time_step(STEP_S)
    plant = TreePlant(backend.build(tree, settings))
    plant.reset()
    plant.set_state(Q, V)
    out = {"positions": plant.positions(), "mass_matrix": plant.mass_matrix(),
           "bias": plant.bias_forces(),
           "poses": [plant.body_pose(b.name).as_matrix() for b in tree.bodies],
           "tool_tip": plant.frame_pose("tool_tip").as_matrix()}
    plant.set_inputs({"shoulder": INPUT_NM})
    plant.set_load("tool_tip", LOAD_FORCE_N, LOAD_TORQUE_NM)  # a load off the body's origin
    plant.advance_to(STEP_S)
    out["time_s"] = plant.time_s
    out["dv"] = plant.velocities() - V
    out["dq"] = plant.positions() - Q
    out["twists"] = [np.concatenate(plant.frame_twist("tool_tip"))]
    out["base_velocity"] = np.concatenate(plant.engine.body_twist(0, np.zeros(3)))
    plant.close()
    return out


def test_the_tree_refuses_what_it_cannot_mean():
    tree = hand_built_tree()
    with pytest.raises(ModelError, match="listed before"):
        MultibodyTree(tree.bodies[::-1], tree.joints[::-1])
    with pytest.raises(ModelError, match="unit vector"):
        Joint("j", REVOLUTE, WORLD, "b", axis=[0.0, 0.0, 2.0])
    with pytest.raises(ModelError, match="hang from the world"):
        Joint("j", FREE, "a", "b")
    with pytest.raises(ModelError, match="one input"):
        Joint("j", GIMBAL_XYZ, WORLD, "b", inputs=("a",))
    with pytest.raises(ModelError, match="a Frame, not a Body"):
        Inertial(0.0, np.zeros(3), np.zeros((3, 3)))
    with pytest.raises(ModelError, match="coordinate names must be unique"):
        MultibodyTree((Body("a", tree.bodies[1].inertial), Body("b", tree.bodies[1].inertial)),
                      (Joint("wrist", GIMBAL_XYZ, WORLD, "a"),
                       Joint("wrist_x", REVOLUTE, "a", "b", axis=np.array([1.0, 0.0, 0.0]))))
    assert [c.name for c in tree.coordinates()] == ["shoulder", "wrist_x", "wrist_y", "wrist_z",
                                                    "elbow"]
    assert tree.inputs() == {"shoulder": 0}
    assert tree.total_mass_kg == pytest.approx(4.2)


#: Absolute pose error (m, and rotation-matrix entries): float64 round-off, except PyBullet,
#: which holds link frames in single precision (measured 1.0e-7 here; cf. tests/test_backends.py).
KINEMATICS_ATOL = {"pybullet": 3e-7}
#: Relative bias-force difference from MuJoCo's. Drake, DART and OpenSim compute it in closed
#: form and agree to round-off (measured 3.6e-17, 3.6e-17, 1.8e-17: the bound is round-off of a
#: sum of ~10 terms); PyBullet measures it by forward dynamics over one step (4.4e-14).
BIAS_TOLERANCE = {"drake": 1e-15, "dart": 1e-15, "opensim": 1e-15, "pybullet": 2e-13}
#: Relative difference of the velocity change over one 1e-5 s step (with an input and a load off
#: a body's origin) from MuJoCo's. DART takes the same first-order implicit step as MuJoCo
#: (measured 5.7e-15); PyBullet's springs are explicit, and Drake (Radau3, accuracy 1e-4) and
#: OpenSim (CPodes, 1e-7) integrate accurately, so they differ by the schemes' own truncation
#: error, dt²·ȧ and ½ dt²·ȧ (measured 1.9e-4, and 9.4e-5 and 9.3e-5; the ratio is checked).
STEP_TOLERANCE = {"drake": 3e-4, "dart": 1e-12, "pybullet": 6e-4, "opensim": 3e-4}
#: The same for the tool-tip frame's twist after the step (measured 9.9e-7, 5.1e-16, 1.6e-6,
#: 9.8e-7) and for the free body's (4.9e-5, 9.7e-15, 1.0e-4, 4.9e-5).
TWIST_TOLERANCE = {"drake": 3e-6, "dart": 1e-13, "pybullet": 5e-6, "opensim": 3e-6}
BASE_TOLERANCE = {"drake": 1.5e-4, "dart": 1e-12, "pybullet": 3e-4, "opensim": 1.5e-4}
#: How a step moves the coordinates: q advances by dt·(v + θ·Δv), θ = 1 in the fixed-step
#: engines (semi-implicit and implicit Euler; measured 3.4e-11 of dt·Δv, round-off of q + Δq)
#: and θ = ½ to second order in an accurate integrator (the third-order term: measured 1.5e-5
#: of dt·Δv in Drake's Radau3, 2.4e-3 in OpenSim's CPodes, whose step is lower order).
SCHEME_RULE = {"drake": (0.5, 1e-4), "opensim": (0.5, 1e-2)}


@pytest.mark.parametrize("name", ENGINES)
def test_every_engine_builds_the_trees_kinematics(name):
    got = engine_answers(name)
    atol = KINEMATICS_ATOL.get(name, 1e-12)
    np.testing.assert_allclose(got["positions"], Q, rtol=0, atol=1e-12)
    for pose, expected in zip(got["poses"], forward_kinematics(hand_built_tree(), Q), strict=True):
        np.testing.assert_allclose(pose, expected.as_matrix(), rtol=0, atol=atol)
    tool_tip = forward_kinematics(hand_built_tree(), Q)[3] @ hand_built_tree().frame(
        "tool_tip").pose_in_body
    np.testing.assert_allclose(got["tool_tip"], tool_tip.as_matrix(), rtol=0, atol=atol)


@pytest.mark.parametrize("name", ENGINES)
def test_every_engine_gives_the_oracles_mass_matrix(name):
    expected = oracle_mass_matrix(hand_built_tree(), Q)
    got = engine_answers(name)["mass_matrix"]
    # The oracle's central differences are good to ~1e-10 of the largest entry (measured 8.5e-11
    # in every engine).
    assert np.abs(got - expected).max() <= 1e-9 * np.abs(expected).max()


@pytest.mark.parametrize("name", [n for n in ENGINES if n != "mujoco"])
def test_every_engine_gives_the_same_bias_forces(name):
    reference = engine_answers("mujoco")["bias"]
    got = engine_answers(name)["bias"]
    assert np.abs(got - reference).max() <= BIAS_TOLERANCE[name] * np.abs(reference).max()


@pytest.mark.parametrize("name", [n for n in ENGINES if n != "mujoco"])
def test_every_engine_takes_the_same_step(name):
    reference, got = engine_answers("mujoco"), engine_answers(name)
    assert got["time_s"] == pytest.approx(STEP_S, rel=1e-12)
    scale = np.abs(reference["dv"]).max()
    assert np.abs(got["dv"] - reference["dv"]).max() <= STEP_TOLERANCE[name] * scale
    twist = reference["twists"][0]
    assert np.abs(got["twists"][0] - twist).max() <= TWIST_TOLERANCE[name] * np.abs(twist).max()
    base = reference["base_velocity"]  # the free body, set in motion by the step
    assert np.abs(got["base_velocity"] - base).max() <= BASE_TOLERANCE[name] * np.abs(base).max()


@pytest.mark.parametrize("name", ENGINES)
def test_every_engine_moves_the_coordinates_by_its_schemes_rule(name):
    """q advances by dt·v(t+dt) in the fixed-step engines and by dt·(v + Δv/2) to second order
    in an accurate integrator (:data:`SCHEME_RULE`)."""
    got = engine_answers(name)
    theta, tolerance = SCHEME_RULE.get(name, (1.0, 1e-9))
    predicted = STEP_S * (V + theta * got["dv"])
    assert np.abs(got["dq"] - predicted).max() <= tolerance * STEP_S * np.abs(got["dv"]).max()


def test_the_engines_step_differences_are_their_schemes_truncation_errors():
    """Explicit springs (PyBullet) and an accurate integrator (OpenSim) differ from the implicit
    step by dt²·ȧ and ½ dt²·ȧ: the first difference is twice the second (measured to 4.2 %);
    Drake's Radau3, the other accurate integrator, gives OpenSim's step (to 0.63 % of the
    difference from the implicit one)."""
    reference = engine_answers("mujoco")["dv"]
    explicit = engine_answers("pybullet")["dv"] - reference
    accurate = engine_answers("opensim")["dv"] - reference
    assert np.linalg.norm(explicit - 2.0 * accurate) <= 0.15 * np.linalg.norm(explicit)
    radau = engine_answers("drake")["dv"] - reference
    assert np.linalg.norm(radau - accurate) <= 0.02 * np.linalg.norm(accurate)


@pytest.mark.parametrize("name", ENGINES)
def test_an_input_torque_on_a_pendulum_gives_u_over_its_axial_inertia(name):
    """One body on an actuated revolute joint from the world, no gravity, no spring: from rest
    the angular acceleration is u / I_n, I_n = n·(I_c + m(|r|² 1 − r rᵀ))·n (closed form), and a
    step takes Δq̇ = dt u / I_n exactly (the velocity is constant-acceleration linear in t)."""
    require_module(ENGINES[name])
    backend = base.get_backend(name)
    axis, r, mass = _unit([0.3, -0.4, 0.85]), np.array([0.05, 0.1, -0.2]), 1.5
    inertia = _inertia(0.01, 0.02, 0.015, 2e-3, -1e-3, 5e-4)
    tree = MultibodyTree((Body("rod", Inertial(mass, r, inertia)),),
                         (Joint("hinge", REVOLUTE, WORLD, "rod", _pose([1, 0, 0], 0.3, [0.1, 0, 0]),
                                axis=axis, inputs=("drive",)),))
    settings = backend.default_settings
    if not settings.variable_step:
        settings = settings.with_time_step(STEP_S)
    plant = TreePlant(backend.build(tree, settings))
    plant.reset()
    with pytest.raises(ModelError, match="unknown input"):
        plant.set_inputs({"hinge": 1.0})
    plant.set_inputs({"drive": 0.2})
    plant.advance_to(STEP_S)
    axial = float(axis @ (inertia + mass * (float(r @ r) * np.eye(3) - np.outer(r, r))) @ axis)
    assert plant.velocities()[0] == pytest.approx(STEP_S * 0.2 / axial, rel=1e-9)
    assert plant.mass_matrix()[0, 0] == pytest.approx(axial, rel=1e-9)
    plant.close()


def test_a_part_grafted_onto_a_body_is_built_as_one_tree():
    """The club held in a hand: the club's part (its grip welded to the part's world) hung
    from a body of another tree. The engine's mass matrix is the tree's (the forward-kinematics
    oracle), and a free joint cannot be grafted."""
    require_module("mujoco")
    from interchange import wire
    from interchange.club.model import build_club_model
    from interchange.club.tree import club_part
    from interchange.wire.formats import FORMATS
    from tests.conftest import example_json

    doc = wire.from_json(example_json(next(iter(FORMATS))))
    model = build_club_model(doc, segments=4, root_m=doc.grip.length_m)
    host = MultibodyTree(hand_built_tree().bodies[:3], hand_built_tree().joints[:3],
                         gravity_in_world_m_s2=np.array([0.0, 0.0, -9.81]), name="arm")
    held = host.graft(club_part(model, FIXED), "hand", _pose([0, 1, 0], 1.2, [0.0, 0.0, 0.08]))
    assert held.total_mass_kg == pytest.approx(host.total_mass_kg + model.total_mass_kg)
    assert held.frame("face_centre").body == "head" and held.frame("butt").body == "grip"
    # the middle of the 267 mm grip lies on the grip body (root 267 mm) here, on the first
    # segment when the clamp (127 mm) holds the root
    np.testing.assert_allclose(held.frame("grip_point").pose_in_body.translation,
                               [0.0, 0.0, 0.5 * doc.grip.length_m], rtol=0, atol=1e-15)
    from interchange.club.rigs import CantileverRig
    from interchange.club.tree import club_tree
    clamped = club_tree(build_club_model(doc, segments=4, root_m=0.127), CantileverRig(0.127))
    frame = clamped.frame("grip_point")
    assert frame.body == "segment_1"
    assert frame.pose_in_body.translation[2] == pytest.approx(0.5 * doc.grip.length_m - 0.127)
    assert held.joints[3].parent == "hand" and held.coordinate_count == 4 + 3 * 5
    with pytest.raises(ModelError, match="free joint cannot be grafted"):
        host.graft(club_part(model, FREE), "hand")
    backend = base.get_backend("mujoco")
    plant = TreePlant(backend.build(held, backend.default_settings))
    plant.reset()
    q = np.linspace(-0.2, 0.3, held.coordinate_count)
    plant.set_state(q, np.zeros_like(q))
    expected = oracle_mass_matrix(held, q)
    assert np.abs(plant.mass_matrix() - expected).max() <= 1e-8 * np.abs(expected).max()
    for body, pose in zip(held.bodies, forward_kinematics(held, q), strict=True):
        np.testing.assert_allclose(plant.body_pose(body.name).as_matrix(), pose.as_matrix(),
                                   rtol=0, atol=1e-12)
