"""Each backend against the oracles: uniform closed forms, the example club's FE, free vibration,
handedness, blow-up detection, and the registry. Tolerances: the issue's 2 %, and tighter
checks where the lumped model's own error is known (docs/club-model.md)."""

from __future__ import annotations

import functools
from importlib import resources

import numpy as np
import pytest

from backends import base
from backends.base import BackendUnavailableError, NumericalSettings, SimulationError
from conformance import oracles
from conformance.procedures import (modal_response, ring_down, static_response,
                                    zero_crossing_frequency_hz)
from interchange import wire
from interchange.club_model import build_club_model
from interchange.rigs import CantileverRig, FreeVibrationRig
from interchange.shaft_profile import ShaftProfile
from tests.conftest import crafted_club, example_json, require_module

EXAMPLE_PATH = resources.files("interchange.examples").joinpath("fitting-document.json")
ENGINE_MODULES = {"mujoco": "mujoco", "drake": "pydrake", "dart": "dartpy",
                  "pybullet": "pybullet", "opensim": "opensim"}
BACKENDS = list(ENGINE_MODULES)
N = 20


def _backend(name: str):
    require_module(ENGINE_MODULES[name])
    return base.get_backend(name)


@functools.cache
def _example():
    return wire.from_json(example_json("golf-club/fitting-document/v1"))


@functools.cache
def _uniform(head_inertia_g_cm2: float = 1e-3, handedness: str = "right"):
    return wire.from_json(crafted_club(
        inertia_g_cm2=(head_inertia_g_cm2,) * 3 + (0.0, 0.0, 0.0), handedness=handedness))


def _plant(name, doc, clamp_m, segments=N, rig=None):
    backend = _backend(name)
    model = build_club_model(doc, segments=segments, root_m=clamp_m)
    return backend.build(model, rig or CantileverRig(clamp_m))


@pytest.mark.parametrize("name", BACKENDS)
def test_uniform_static_tip_force_and_torque(name):
    plant = _plant(name, _uniform(), 0.0)
    delta, slope = oracles.uniform_tip_force(1.0, 1.0, 30.0)
    r = static_response(plant, (1.0, 0.0, 0.0))
    error = r.tip_displacement_m[0] / delta - 1.0
    assert abs(error) < 0.02
    # The chain's own error is +1/(2N²) = +0.125 %; the large-rotation equilibrium the engine
    # finds is ~0.013 % stiffer at this 11 mm deflection (measured 0.112 %).
    assert error == pytest.approx(1 / (2 * N * N), abs=3e-4)
    assert r.tip_rotation_rad[1] == pytest.approx(slope, rel=0.02)
    r = static_response(plant, torque_in_butt_nm=(0.0, 0.0, 0.1))
    assert r.tip_rotation_rad[2] == pytest.approx(oracles.uniform_torsion(0.1, 1.0, 12.0),
                                                  rel=1e-5)


@pytest.mark.parametrize("name", BACKENDS)
def test_uniform_bending_and_torsion_frequencies(name):
    bending = oracles.uniform_bending_hz(1.0, 30.0, 0.05, 0.2)[0]
    answer = modal_response(_plant(name, _uniform(), 0.0), name)
    for f in (answer.bending_x_hz[0], answer.bending_y_hz[0]):
        assert f == pytest.approx(bending, rel=0.02)
        assert f == pytest.approx(bending, rel=1e-3)  # measured −0.065 % at N = 20
    doc = _uniform(head_inertia_g_cm2=2000.0)
    profile = ShaftProfile.from_shaft(doc.shaft)
    s = np.linspace(0.0, 1.0, 10001)
    mean_polar = np.trapezoid(profile.polar_mass_kg_m(s), s)  # tapered tube: j is not uniform
    torsion = oracles.uniform_torsion_hz(1.0, 12.0, mean_polar, 2000e-7)
    answer = modal_response(_plant(name, doc, 0.0), name)
    assert answer.torsion_hz[0] == pytest.approx(torsion, rel=0.02)
    assert answer.torsion_hz[0] == pytest.approx(oracles.fe_modal(doc, 0.0).torsion_hz[0],
                                                 rel=1e-6)


@pytest.mark.parametrize("name", BACKENDS)
def test_example_club_against_the_fe_oracle(name):
    doc = _example()
    plant = _plant(name, doc, 0.127)
    modal, fe = modal_response(plant, name), oracles.fe_modal(doc, 0.127)
    assert modal.bending_x_hz[0] == pytest.approx(fe.bending_x_hz[0], rel=0.02)
    assert modal.bending_y_hz[0] == pytest.approx(fe.bending_y_hz[0], rel=0.02)
    assert modal.torsion_hz[0] == pytest.approx(fe.torsion_hz[0], rel=0.02)
    assert modal.bending_x_hz[0] == pytest.approx(fe.bending_x_hz[0], rel=1e-3)  # −0.07 %
    for force in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)):
        r = static_response(plant, force)
        expected = oracles.fe_static(doc, 0.127, force).tip_displacement_m
        axis = int(np.argmax(np.abs(force)))
        assert r.tip_displacement_m[axis] == pytest.approx(expected[axis], rel=0.02)
        assert r.tip_displacement_m[axis] == pytest.approx(expected[axis], rel=2e-3)
    r = static_response(plant, torque_in_butt_nm=(0.0, 0.0, 0.1))
    expected = oracles.fe_static(doc, 0.127, torque_in_butt_nm=(0.0, 0.0, 0.1)).tip_rotation_rad
    assert r.tip_rotation_rad[2] == pytest.approx(expected[2], rel=1e-4)


@pytest.mark.parametrize("name", BACKENDS)
def test_free_vibration_rings_at_the_modal_frequency(name):
    doc = _example()
    plant = _plant(name, doc, 0.127, rig=FreeVibrationRig(0.127))
    modal = modal_response(plant, name)
    t, disp, _ = ring_down(plant, force_in_butt_n=(1.0, 0.0, 0.0), duration_s=1.0)
    assert zero_crossing_frequency_hz(t, disp[:, 0]) == pytest.approx(modal.bending_x_hz[0],
                                                                      rel=2e-3)
    t, _, rot = ring_down(plant, torque_in_butt_nm=(0.0, 0.0, 0.1), duration_s=0.3,
                          sample_dt_s=2e-4)
    assert zero_crossing_frequency_hz(t, rot[:, 2]) == pytest.approx(modal.torsion_hz[0],
                                                                     rel=2e-3)


@pytest.mark.parametrize("name", BACKENDS)
def test_left_and_right_handed_clubs_deflect_as_mirror_images(name):
    # A force at the head CG (the tip force plus its moment about the tip) loads the shaft
    # through the head's offset CG, so the handedness of the head matters. Mirroring maps
    # butt-frame polar vectors by diag(1, −1, 1) and rotation vectors by −diag(1, −1, 1).
    mirror = np.diag([1.0, -1.0, 1.0])
    results = {}
    for hand in ("right", "left"):
        doc = wire.from_json(crafted_club(cg_mm=(35.0, 20.0, -12.0), handedness=hand,
                                          inertia_g_cm2=(4000, 2500, 4500, 80, -60, 40)))
        plant = _plant(name, doc, 0.0)
        cg = plant.model.head.cg_from_tip_in_butt_m
        force = np.array([1.0, 0.5, 0.2]) if hand == "right" else mirror @ [1.0, 0.5, 0.2]
        results[hand] = (static_response(plant, force, np.cross(cg, force)),
                         modal_response(plant, name), cg)
    right, left = results["right"], results["left"]
    np.testing.assert_allclose(left[2], mirror @ right[2], atol=1e-15)
    np.testing.assert_allclose(left[0].tip_displacement_m, mirror @ right[0].tip_displacement_m,
                               rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(left[0].tip_rotation_rad, -mirror @ right[0].tip_rotation_rad,
                               rtol=1e-6, atol=1e-9)
    assert left[0].deflection.lead_lag_m == pytest.approx(right[0].deflection.lead_lag_m,
                                                          rel=1e-6)
    assert left[0].deflection.droop_m == pytest.approx(right[0].deflection.droop_m, rel=1e-6)
    assert left[0].deflection.twist_rad == pytest.approx(right[0].deflection.twist_rad, rel=1e-5)
    assert left[1].bending_x_hz == pytest.approx(right[1].bending_x_hz, rel=1e-9)


def test_mujoco_and_drake_build_the_same_mass_matrix():
    doc = _example()
    m_mj = _plant("mujoco", doc, 0.127).mass_matrix()
    m_dr = _plant("drake", doc, 0.127).mass_matrix()
    np.testing.assert_allclose(m_mj, m_dr, rtol=0, atol=1e-12 * np.abs(m_mj).max())


def test_a_mujoco_blow_up_is_an_error_not_data():
    backend = _backend("mujoco")
    model = build_club_model(_example(), segments=N, root_m=0.127, damping_alpha_s=0.0)
    explicit = NumericalSettings("mjINT_EULER", 1e-3, "explicit", "none")
    plant = backend.build(model, CantileverRig(0.127), explicit)
    plant.set_tip_load(np.array([1.0, 0.0, 0.0]), np.zeros(3))
    with pytest.raises(SimulationError, match="unstable"):
        plant.advance_to(1.0)


@pytest.mark.parametrize("name", BACKENDS)
def test_settings_are_declared_and_reported(name):
    backend = _backend(name)
    plant = _plant(name, _uniform(), 0.0)
    assert plant.settings == backend.default_settings
    assert set(plant.settings.to_json()) == {"integrator", "time_step_s",
                                             "stiffness_treatment", "damping_treatment"}
    assert {"static", "modal", "free_vibration"} <= backend.capabilities


def test_registry_errors_name_installed_backends_and_the_extra(monkeypatch):
    with pytest.raises(BackendUnavailableError, match="unknown backend 'nope'; known: "):
        base.get_backend("nope")
    monkeypatch.setitem(base.REGISTRY, "ghost", ("backends.no_such_module", "ghost"))
    with pytest.raises(BackendUnavailableError, match=r'pip install "interchange-golf\[ghost\]"'):
        base.get_backend("ghost")
    row = next(r for r in base.backend_status() if r["name"] == "ghost")
    assert row["installed"] is False and row["version"] is None


@pytest.mark.parametrize("name", BACKENDS)
def test_head_twist_at_cg_and_face_centre_while_vibrating(name):
    doc = _example()
    plant = _plant(name, doc, 0.127, rig=FreeVibrationRig(0.127))
    ring_down(plant, torque_in_butt_nm=(0.0, 0.0, 0.1), duration_s=0.01, sample_dt_s=0.01)
    omega, v_cg = plant.head_twist_at_cg()
    assert np.linalg.norm(omega) > 0.1  # twisting back
    # The CG velocity against the finite difference of the CG position over 1 ms, compared
    # with the mean velocity over the interval (PyBullet's float32 poses, ~1e-7 m at 1.2 m,
    # make shorter differences meaningless; its atol term is that quantisation over 1 ms).
    h = 1e-3
    before = plant.head_pose_in_world().translation
    plant.advance_to(plant.time_s + h)
    after = plant.head_pose_in_world().translation
    _, v_next = plant.head_twist_at_cg()
    np.testing.assert_allclose((after - before) / h, 0.5 * (v_cg + v_next), rtol=0,
                               atol=2e-2 * np.abs(v_next).max() + (2e-4 if name == "pybullet"
                                                                   else 0.0))
    omega, v_face = base.head_twist_at_face_centre(plant)
    r = plant.tip_pose_in_world().apply_vector(plant.model.face_centre_from_tip_in_butt_m
                                               - plant.model.head.cg_from_tip_in_butt_m)
    np.testing.assert_allclose(v_face, v_next + np.cross(omega, r), rtol=1e-12)
    # The face centre is ahead of the CG by the CG depth plus the face progression.
    assert np.linalg.norm(r) == pytest.approx(
        doc.head.cg_offset_from_hosel.depth_rearward_m + doc.head.face_progression_m, rel=1e-9)


def _driven(name, settings=None):
    from interchange.rigs import DrivenRig

    doc = _example()
    backend = _backend(name)
    if "driven" not in backend.capabilities:
        pytest.skip(f"{name} does not declare the driven capability (see its adapter)")
    model = build_club_model(doc, segments=N, root_m=doc.grip.length_m)
    return backend.build(model, DrivenRig(doc.grip.length_m), settings)


@pytest.mark.parametrize("name", BACKENDS)
def test_driven_grip_obeys_the_momentum_balance(name):
    """A free club pushed at the butt: linear momentum = F t; torqued: angular momentum about
    the CoM = τ t. Both integrators are first order, so the balance holds to O(h): measured
    0.24 % (force) and 0.7 % (torque) of F t, τ t after 0.2 s at 1e-4 s, in both engines."""
    plant = _driven(name)
    force = np.array([0.0, 2.0, 0.5])
    plant.set_grip_load(force, np.zeros(3))
    plant.advance_to(0.2)
    linear, _ = plant.momentum_in_world()
    np.testing.assert_allclose(linear, 0.2 * force, rtol=0, atol=5e-3 * np.linalg.norm(0.2 * force))
    plant.reset()
    torque = np.array([0.1, 0.0, 0.2])
    plant.set_grip_load(np.zeros(3), torque)
    plant.advance_to(0.2)
    linear, angular = plant.momentum_in_world()
    np.testing.assert_allclose(angular, 0.2 * torque, rtol=0,
                               atol=1e-2 * np.linalg.norm(0.2 * torque))
    assert np.linalg.norm(linear) < 5e-3
    # The shaft lags and twists relative to the grip, not relative to the world. The step
    # torque sets the shaft vibrating, which the first-order engines damp numerically: MuJoCo's
    # lead/lag is −6.585, −6.642, −6.675, −6.694 mm at dt = 1e-4 … 1.25e-5 s (first order,
    # extrapolating to −6.713 mm), OpenSim's −6.714 mm (tests/test_opensim_backend.py).
    deflection = plant.shaft_deflection()
    assert deflection.lead_lag_m == pytest.approx(-6.713e-3, rel=0.025)
    assert deflection.twist_rad == pytest.approx(0.020201, rel=1e-3)


def test_mujoco_momentum_error_is_first_order_in_the_step():
    errors = []
    for dt in (1e-4, 2.5e-5):
        plant = _driven("mujoco", NumericalSettings("mjINT_DISCRETE", dt, "implicit", "implicit"))
        plant.set_grip_load(np.zeros(3), np.array([0.1, 0.0, 0.2]))
        plant.advance_to(0.2)
        errors.append(np.linalg.norm(plant.momentum_in_world()[1] - [0.02, 0.0, 0.04]))
    assert 3.5 < errors[0] / errors[1] < 4.5


def test_grip_loads_need_a_driven_rig():
    plant = _plant("mujoco", _uniform(), 0.0)
    with pytest.raises(ValueError, match="driven rig"):
        plant.set_grip_load(np.ones(3), np.zeros(3))


@pytest.mark.parametrize("name", BACKENDS)
def test_driven_by_a_time_varying_control(name):
    # u(t) = a torque ramp about z_B held per 10 ms interval: H(t) = Σ τ(t_k) Δt exactly for
    # a rigid body; the flexible club follows to the integrator's first-order error.
    from conformance.procedures import run_driven

    plant = _driven(name)
    times = np.arange(1, 11) * 0.01
    samples = run_driven(plant, lambda t: (np.zeros(3), np.array([0.0, 0.0, 2.0 * t])), times)
    impulse = sum(2.0 * t * 0.01 for t in times - 0.01)
    assert samples[-1]["time_s"] == pytest.approx(0.1, abs=1e-12)
    assert samples[-1]["angular_momentum_about_com"][2] == pytest.approx(impulse, rel=5e-3)
    assert samples[-1]["deflection_m_m_rad"][2] != 0.0


@pytest.mark.parametrize("name", BACKENDS)
def test_elastic_energy_at_equilibrium_is_half_the_work(name):
    # Clapeyron: a linear elastic system in equilibrium under a load stores ½ F·δ.
    plant = _plant(name, _example(), 0.127)
    r = static_response(plant, (1.0, 0.5, 0.0), (0.0, 0.0, 0.05))
    work = 1.0 * r.tip_displacement_m[0] + 0.5 * r.tip_displacement_m[1] \
        + 0.05 * r.tip_rotation_rad[2]
    energies = plant.energies_j()
    assert energies["elastic"] == pytest.approx(0.5 * work, rel=2e-3)
    assert energies["kinetic"] == pytest.approx(0.0, abs=1e-12)


def test_pybullet_refuses_more_segments_than_its_command_arrays_hold(capsys):
    require_module("pybullet")
    from interchange.cli import main

    assert main(["modal", str(EXAMPLE_PATH), "--backend", "pybullet", "--segments", "40"]) == 2
    assert "at most 128 degrees of freedom" in capsys.readouterr().err
