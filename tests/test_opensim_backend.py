"""What is particular to the OpenSim adapter: its gimbal coordinates are the other adapters',
its model is built (and serialisable) through the API, readings land exactly on the requested
sample times of its variable-step integrator, and its integration is accurate enough to hold
the momentum balance to the integrator's tolerance (the first-order engines hold it to O(dt))."""

from __future__ import annotations

import numpy as np
import pytest

from interchange import wire
from interchange.backends import base
from interchange.backends.base import SimulationError
from interchange.club.model import build_club_model
from interchange.club.plant import build_plant
from interchange.club.rigs import CantileverRig, DrivenRig, FreeVibrationRig
from tests.conftest import example_json, require_module

N = 20


def _doc():
    return wire.from_json(example_json("golf-club/fitting-document/v1"))


def _plant(name: str, rig):
    require_module({"opensim": "opensim", "mujoco": "mujoco"}[name])
    doc = _doc()
    model = build_club_model(doc, segments=N, root_m=rig.root_m)
    return build_plant(base.get_backend(name), model, rig)


def _rotation(axis: int, angle: float) -> np.ndarray:
    """The right-handed rotation by ``angle`` about coordinate axis ``axis``."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


@pytest.mark.parametrize("root_m", [0.127, 0.2667])
def test_gimbal_coordinates_are_x_then_y_then_z(root_m):
    # Clamped, and on the driven rig, whose free joint keeps a spare q slot (70 q's for 69
    # u's): the spring angles are addressed by name, so they round-trip either way.
    plant = _plant("opensim", CantileverRig(root_m) if root_m < 0.2 else DrivenRig(root_m))
    angles, rates = np.zeros((N + 1, 3)), np.zeros((N + 1, 3))
    angles[0], angles[N], rates[3] = (0.3, -0.2, 0.5), (0.0, 0.0, 0.01), (1.0, 2.0, 3.0)
    plant.set_joint_state(angles, rates)
    np.testing.assert_array_equal(plant.joint_angles_rad(), angles)
    first = plant.butt_pose_in_world().inverse() @ plant.segment_poses_in_world()[0]
    expected = _rotation(0, 0.3) @ _rotation(1, -0.2) @ _rotation(2, 0.5)
    np.testing.assert_allclose(first.rotation, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(first.translation, [0.0, 0.0, root_m], rtol=0, atol=1e-15)


@pytest.mark.parametrize("rig", [CantileverRig(0.127), DrivenRig(0.2667)])
def test_mass_matrix_is_mujocos(rig):
    doc = _doc()
    rig = rig if rig.clamped else DrivenRig(doc.grip.length_m)
    m_os = _plant("opensim", rig).mass_matrix()
    m_mj = _plant("mujoco", rig).mass_matrix()
    np.testing.assert_allclose(m_os, m_mj, rtol=0, atol=1e-12 * np.abs(m_mj).max())


def test_the_model_serialises_and_reloads_to_the_same_mass_matrix(tmp_path):
    import opensim as osim

    plant = _plant("opensim", CantileverRig(0.127))
    plant.set_tip_load(np.array([1.0, 0.0, 0.0]), np.zeros(3))  # makes the load's actuators
    path = tmp_path / "club.osim"
    plant.tree_plant.engine.to_osim_xml(str(path))
    reloaded = osim.Model(str(path))
    state = reloaded.initSystem()
    matrix = osim.Matrix()
    reloaded.getMatterSubsystem().calcM(state, matrix)
    m = np.array([[matrix.get(i, j) for j in range(matrix.ncol())] for i in range(matrix.nrow())])
    np.testing.assert_allclose(m, plant.mass_matrix(), rtol=0, atol=1e-15)
    assert reloaded.getForceSet().getSize() == 3 * (N + 1) + 6  # springs and tip load


def test_readings_land_exactly_on_the_requested_times():
    # One call to 10.5 ms against 21 stops 0.5 ms apart: the integrator ends a step at each
    # stop instead of interpolating, so the times are exact and the answers differ only by the
    # integrator's tolerance (measured 4e-11 rad on a 0.01 rad twist).
    runs = []
    for stops in (1, 21):
        plant = _plant("opensim", FreeVibrationRig(0.127))
        angles = np.zeros((N + 1, 3))
        angles[N, 2] = 0.01
        plant.set_joint_state(angles, np.zeros_like(angles))
        for k in range(1, stops + 1):
            plant.advance_to(0.0105 * k / stops)
            assert plant.time_s == pytest.approx(0.0105 * k / stops, abs=1e-15)
        runs.append(plant.joint_angles_rad())
    np.testing.assert_allclose(runs[0], runs[1], rtol=0, atol=1e-9)


def test_momentum_balance_holds_to_the_integrator_tolerance():
    # First-order engines at 1e-4 s miss τ t by 0.7 % (tests/test_backends.py); CPodes at
    # accuracy 1e-7 holds it to 1e-6 of it.
    doc = _doc()
    plant = _plant("opensim", DrivenRig(doc.grip.length_m))
    torque = np.array([0.1, 0.0, 0.2])
    plant.set_grip_load(np.zeros(3), torque)
    plant.advance_to(0.2)
    linear, angular = plant.momentum_in_world()
    np.testing.assert_allclose(angular, 0.2 * torque, rtol=0, atol=1e-6 * np.linalg.norm(torque))
    # A pure torque leaves the linear momentum at 0: measured 1.1e-7 kg·m/s (MuJoCo at 1e-4 s:
    # ~1e-4, its O(dt) residue).
    assert np.linalg.norm(linear) < 5e-7


def test_the_swing_rotation_is_not_limited_by_the_free_joints_singularity():
    # A torque about the swing-plane normal y_B turns the club well past 90° (the first Euler
    # angle of the turned free joint); the same about the face normal x_B reaches the middle
    # angle's singularity and is refused.
    doc = _doc()
    plant = _plant("opensim", DrivenRig(doc.grip.length_m))
    plant.set_grip_load(np.zeros(3), np.array([0.0, 1.0, 0.0]))
    angles = []
    for k in range(1, 13):
        plant.advance_to(0.05 * k)
        butt = plant.butt_pose_in_world().rotation
        angles.append(np.arctan2(butt[0, 2], butt[2, 2]))  # z_B's turn about y
    assert np.degrees(np.unwrap(angles)[-1]) > 150.0  # measured 171° after 0.6 s
    plant.reset()
    plant.set_grip_load(np.zeros(3), np.array([40.0, 0.0, 0.0]))
    with pytest.raises(SimulationError, match="singularity"):
        for k in range(1, 101):
            plant.advance_to(0.005 * k)


def test_mujoco_converges_to_opensims_answer_at_first_order():
    # The lead/lag of a step-torqued free club after 0.2 s: MuJoCo's error against OpenSim
    # halves with each halving of its step, and its Richardson extrapolation meets OpenSim's
    # answer (measured: OpenSim −6.7143 mm, MuJoCo extrapolated −6.7127 mm).
    from interchange.backends.base import NumericalSettings

    doc = _doc()
    torque = np.array([0.1, 0.0, 0.2])

    def lead_lag(name, settings=None):
        require_module(name)
        model = build_club_model(doc, segments=N, root_m=doc.grip.length_m)
        plant = build_plant(base.get_backend(name), model, DrivenRig(doc.grip.length_m), settings)
        plant.set_grip_load(np.zeros(3), torque)
        plant.advance_to(0.2)
        return plant.shaft_deflection().lead_lag_m

    exact = lead_lag("opensim")
    steps = (5e-5, 2.5e-5, 1.25e-5)
    mujoco = [lead_lag("mujoco", NumericalSettings("mjINT_DISCRETE", dt, "implicit", "implicit"))
              for dt in steps]
    errors = [m - exact for m in mujoco]
    assert 1.7 < errors[0] / errors[1] < 2.1 and 1.7 < errors[1] / errors[2] < 2.1
    assert 2 * mujoco[2] - mujoco[1] == pytest.approx(exact, rel=5e-4)


def test_same_run_same_numbers():
    # Variable steps, Newton iterations and restarts at load changes are all deterministic:
    # two identical driven runs agree bit for bit (the archive test does this for MuJoCo).
    doc = _doc()
    runs = []
    for _ in range(2):
        plant = _plant("opensim", DrivenRig(doc.grip.length_m))
        for k in range(1, 21):
            plant.set_grip_load(np.zeros(3), np.array([0.0, 5.0 * 0.001 * (k - 1), 0.0]))
            plant.advance_to(0.001 * k)
        runs.append(np.concatenate([plant.joint_angles_rad().ravel(),
                                    plant.head_pose_in_world().translation]))
    assert np.array_equal(runs[0], runs[1])
