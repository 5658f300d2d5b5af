"""The golfer holding a rigid club is a double pendulum: every engine reproduces one integrated
independently, and converges to it at its integrator's order.

The mechanism: the golfer part of a player (:func:`interchange.swing.golfer.golfer_part`) with
the lead shoulder at the hub centre (``lead_shoulder_offset_mm`` 0) and a rigid, axisymmetric
club welded to the hands at the wrist hinge, its axis the hands' local z (the downhill line d
at address). Gravity is replaced by its component in the swing plane, g − (g·n) n. From a
state in the plane (shoulder_lift = forearm_roll = 0, at rest) with every body symmetric about
its long axis, every force and every rate of change of angular momentum about an in-plane axis
vanishes, so the out-of-plane joints get no generalised force and stay at 0: the motion is
exactly planar.

The oracle, from first principles (Lagrange). All in-plane hinges turn about the swing plane's
normal n (golfer docstring: positive from d toward the target ŷ, n × d = ŷ), so the absolute
angles are φ₁ = θ_torso + θ_shoulder_swing for link 1 (shoulder link + upper arm + forearm,
about the hub centre C) and φ₂ = φ₁ + θ_wrist for link 2 (hands + club, about the wrist W at
l₁ = upper arm + forearm length from C, along u(φ₁) = cos φ₁ d + sin φ₁ ŷ). With

* I₁ = link 1's inertia about n through C (each segment's transverse inertia plus m r²),
* m₂, c₂ = link 2's mass and CoM distance from W, J₂ = its inertia about n through its CoM,
* A = (Σ₁ m r + m₂ l₁) g_d, B = m₂ c₂ g_d, g_d = g·d = 9.80665 sin β (the in-plane gravity
  points along d, so V = −A cos φ₁ − B cos φ₂),

the kinetic energy is ½ I₁ φ̇₁² + m₂ l₁ c₂ cos(φ₁ − φ₂) φ̇₁ φ̇₂ + ½ (J₂ + m₂ c₂²) φ̇₂², and

    M(φ) φ̈ + h(φ, φ̇) = Q − ∂V/∂φ,
    M₁₁ = I₁ + m₂ l₁²,  M₁₂ = m₂ l₁ c₂ cos(φ₁ − φ₂),  M₂₂ = J₂ + m₂ c₂²,
    h = m₂ l₁ c₂ sin(φ₁ − φ₂) (φ̇₂², −φ̇₁²),  Q = (τ_s − τ_w, τ_w)

(τ_s does work on φ₁ − θ_torso, τ_w on φ₂ − φ₁). The torso, on the same axis through C with its
CoM on that axis, decouples: I_t θ̈_t = τ_t − τ_s, I_t its inertia about n (the torso's long
axis is n, so this is its *axial* inertia). scipy's DOP853 at rtol = atol = 1e-12 integrates it;
:func:`test_the_oracle_conserves_energy_without_torques` and
:func:`test_the_oracles_mass_matrix_is_the_trees` check the oracle without any engine (the
second against the forward-kinematics mass matrix of tests/test_multibody_tree.py).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from interchange.backends import base
from interchange.wire.models.player import JOINTS
from tests.conftest import ENGINE_MODULES as ENGINES
from tests.conftest import require_module
from tests.double_pendulum import (
    ANGLE_TOLERANCE_RAD,
    END_S,
    IN_PLANE,
    OUT_OF_PLANE,
    TORQUES_NM,
    DoublePendulum,
    pendulum_tree,
    run_engine,
    start_state,
    swing_player,
    to_absolute,
    to_coordinates,
)


# ---------------------------------------------------------------------- the oracle, engine-free
def test_the_oracle_conserves_energy_without_torques():
    """No inputs: the oracle's energy is constant to 1e-9 of the largest kinetic energy (the
    datum-free scale) over 1 s of falling from the top, the torso turning at 2 rad/s."""
    pendulum = DoublePendulum.of(swing_player())
    q0, v0 = start_state()
    y0 = to_absolute(q0, v0)
    y0[3] = 2.0
    sol = pendulum.solve(y0, {}, 1.0, t_eval=np.linspace(0.0, 1.0, 201))
    energy = np.array([pendulum.energy_j(y) for y in sol.y.T])
    kinetic = energy - np.array([pendulum.energy_j(np.concatenate([y[:3], np.zeros(3)]))
                                 for y in sol.y.T])
    assert kinetic.max() > 10.0  # it does fall (measured 25 J)
    assert np.abs(energy - energy[0]).max() <= 1e-9 * kinetic.max()


def test_the_oracles_work_is_the_inputs():
    """Constant inputs: the energy gained is the work Σ τ Δq over the joint coordinates (the
    generalised forces Q of the module docstring), to 1e-9."""
    pendulum = DoublePendulum.of(swing_player())
    q0, v0 = start_state()
    sol = pendulum.solve(to_absolute(q0, v0), TORQUES_NM, END_S)
    gained = pendulum.energy_j(sol.y[:, -1]) - pendulum.energy_j(sol.y[:, 0])
    dq = to_coordinates(sol.y[:, -1]) - q0
    work = sum(TORQUES_NM[n] * dq[JOINTS.index(n)] for n in TORQUES_NM)
    assert work > 50.0
    assert gained == pytest.approx(work, rel=1e-9)


def _planar(q_in_plane) -> np.ndarray:
    q = np.zeros(len(JOINTS))
    q[IN_PLANE] = q_in_plane
    return q


#: Planar poses (torso, shoulder swing, wrist), rad: the start, the oracle's end, and others.
POSES = [np.radians([-60.0, -75.0, -90.0]), np.radians([11.6, -68.1, -89.0]),
         np.array([0.3, 1.2, -2.0]), np.array([-1.0, 2.5, 0.7])]


def test_the_oracles_mass_matrix_and_potential_are_the_trees():
    """The oracle's composite masses, CoM distances and inertias against the tree itself: its
    forward-kinematics mass matrix (tests/test_multibody_tree.py, by finite differences) is
    Sᵀ diag(I_t, M(φ)) S on the in-plane coordinates (S maps them to θ_t, φ₁, φ₂) and has no
    in-plane/out-of-plane coupling at a planar pose; its potential −Σ m g·c differs from the
    oracle's −A cos φ₁ − B cos φ₂ by a constant."""
    from tests.kinematics_oracle import forward_kinematics, oracle_mass_matrix

    player = swing_player()
    tree, pendulum = pendulum_tree(player), DoublePendulum.of(player)
    assert [c.name for c in tree.coordinates()] == list(JOINTS)
    s = np.array([[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]])
    offsets = []
    for angles in POSES:
        q = _planar(angles)
        matrix = oracle_mass_matrix(tree, q)
        phi = (s @ angles)[1:]
        expected = np.zeros((3, 3))
        expected[0, 0] = pendulum.torso_inertia
        expected[1:, 1:] = pendulum.mass_matrix(phi)
        expected = s.T @ expected @ s
        scale = np.abs(expected).max()
        assert np.abs(matrix[np.ix_(IN_PLANE, IN_PLANE)] - expected).max() <= 1e-9 * scale
        assert np.abs(matrix[np.ix_(IN_PLANE, OUT_OF_PLANE)]).max() <= 1e-9 * scale
        poses = forward_kinematics(tree, q)
        g = tree.gravity_in_world_m_s2
        potential = -sum(body.inertial.mass_kg
                         * float(g @ pose.apply_point(body.inertial.com_in_body_m))
                         for body, pose in zip(tree.bodies, poses, strict=True))
        a, b = pendulum.gravity_moments()
        offsets.append(potential - (-a * math.cos(phi[0]) - b * math.cos(phi[1])))
    assert np.ptp(offsets) <= 1e-12 * (a + b)


# ---------------------------------------------------------------------- every engine
#: (engine, integrator or None for the declared one, dt, order): each run at dt and dt/2, both
#: dividing END_S. The declared schemes are first order (semi-implicit or implicit Euler): the
#: torso, at constant acceleration a = (τ_t − τ_s)/I_t = 40 rad/s², is off by exactly ½ a t dt =
#: 5 dt, so ≤ 1e-5 rad needs dt/2 ≤ 2e-6 s (where it is 1e-5 less 1e-12: too close), hence
#: dt/2 = 1e-6 s; MuJoCo's RK4 (4th order, exact for the torso) is at ~1e-9 rad already at 2 ms.
#: Measured error at dt/2 and wall time of both runs (2 shared cores):
FIXED_STEP_CASES = [
    pytest.param("mujoco", "mjINT_RK4", 2e-3, 4, id="mujoco-rk4"),  # 6.1e-11 rad, 0.005 s
    pytest.param("mujoco", None, 2e-6, 1, id="mujoco"),  # 5.0e-6 rad, 1.2 s
    pytest.param("dart", None, 2e-6, 1, id="dart", marks=pytest.mark.full),  # 5.0e-6, 2.7 s
    pytest.param("pybullet", None, 2e-6, 1, id="pybullet", marks=pytest.mark.full),  # 5.0e-6, 4.4 s
]
#: The band of err(dt) / err(dt/2) about 2^order (measured: 2.000 for every first-order engine
#: and coordinate, 15.95–16.04 for RK4).
RATIO_BAND = {1: (1.9, 2.1), 4: (14.0, 18.0)}
#: Errors below this are round-off (RK4 integrates the torso's constant acceleration exactly:
#: 2e-16 rad), and their ratio means nothing.
ROUND_OFF_RAD = 1e-12
#: The out-of-plane joints stay at round-off (measured ≤ 4.2e-16 rad in every engine).
OUT_OF_PLANE_RAD = 1e-12


@pytest.mark.parametrize(("name", "integrator", "dt", "order"), FIXED_STEP_CASES)
def test_every_engine_converges_to_the_double_pendulum_at_its_order(name, integrator, dt, order):
    require_module(ENGINES[name])
    settings = base.declared_settings(base.get_backend(name), pendulum_tree(swing_player()))
    if integrator is not None:
        settings = dataclasses.replace(settings, integrator=integrator)
    coarse = run_engine(name, settings.with_time_step(dt))
    fine = run_engine(name, settings.with_time_step(dt / 2))
    print(f"\n{name} {settings.integrator}: dt {dt:g} s error {coarse['error']:.3e} rad "
          f"({coarse['wall_s']:.2f} s), dt {dt / 2:g} s error {fine['error']:.3e} rad "
          f"({fine['wall_s']:.2f} s), ratio {coarse['error'] / fine['error']:.4f}, per "
          f"coordinate {np.round(coarse['errors'] / fine['errors'], 4)}, out of plane "
          f"{max(coarse['out_of_plane'], fine['out_of_plane']):.1e} rad")
    assert fine["error"] <= ANGLE_TOLERANCE_RAD
    low, high = RATIO_BAND[order]
    assert low <= coarse["error"] / fine["error"] <= high
    for big, small in zip(coarse["errors"], fine["errors"], strict=True):
        if big > ROUND_OFF_RAD:
            assert low <= big / small <= high
    assert max(coarse["out_of_plane"], fine["out_of_plane"]) <= OUT_OF_PLANE_RAD


#: The error-controlled engines' relative accuracies, a decade apart, run with the largest step
#: END_S (the declared 1 ms cap would take over at the loose end): (module, constant, accuracies,
#: the slope band of error against accuracy on a log-log fit). Measured: OpenSim's CPodes 1e-4 to
#: 1e-11, slope 0.88; Drake's Radau3 1e-3 to 1e-7 (2.7e-5 → 8.1e-9 rad), slope 0.85, below which
#: it reaches its floor (4e-9 to 7e-9 rad).
ACCURACY_CASES = {
    "opensim": ("opensim_backend", "INTEGRATOR_ACCURACY", [10.0 ** -k for k in range(4, 12)]),
    "drake": ("drake_backend", "RADAU_ACCURACY", [10.0 ** -k for k in range(3, 8)]),
}


@pytest.mark.parametrize("name", list(ACCURACY_CASES))
def test_an_error_controlled_engine_converges_as_its_accuracy_tightens(monkeypatch, name):
    """OpenSim and Drake step by error control: the error must fall as the accuracy tightens.
    The accuracy is not a setting (``NumericalSettings.integrator`` only names it): the adapter
    reads its module constant when it creates its integrator, so it is patched."""
    import importlib

    require_module(ENGINES[name])
    module_name, constant, accuracies = ACCURACY_CASES[name]
    module = importlib.import_module(f"interchange.backends.{module_name}")
    settings = base.get_backend(name).default_settings
    declared = run_engine(name, settings)  # the declared accuracy, steps ≤ 1 ms
    assert declared["error"] <= ANGLE_TOLERANCE_RAD  # measured 4.1e-7 rad, Drake 6.6e-9 rad
    assert declared["out_of_plane"] <= OUT_OF_PLANE_RAD
    runs = []
    for accuracy in accuracies:
        monkeypatch.setattr(module, constant, accuracy)
        runs.append(run_engine(name, settings.with_time_step(END_S)))
    errors = np.array([r["error"] for r in runs])
    print(f"\n{name}: declared error {declared['error']:.3e} rad ({declared['wall_s']:.3f} s); "
          f"accuracy → error: " + ", ".join(f"{a:.0e} → {e:.2e}"
                                             for a, e in zip(accuracies, errors, strict=True)))
    assert (errors[2:] <= errors[:-2] / 4.0).all()  # each 100× tighter: ≥ 4× smaller
    slope = np.polyfit(np.log10(accuracies), np.log10(errors), 1)[0]
    assert 0.7 <= slope <= 1.2  # error ∝ accuracy^slope (measured 0.88 and 0.85)
    assert errors[-1] <= 1e-3 * ANGLE_TOLERANCE_RAD
    # The out-of-plane joints have no forcing: they stay at round-off in OpenSim, and in
    # Drake within 1e-4 of the in-plane error (its Newton iterations on a finite-difference
    # Jacobian are not exactly symmetric: 1.4e-10 rad at accuracy 1e-3, worst 5.6e-5 of the
    # in-plane error at 1e-5, 3e-16 rad at 1e-7).
    for run in runs:
        assert run["out_of_plane"] <= max(OUT_OF_PLANE_RAD, 1e-4 * run["error"])
