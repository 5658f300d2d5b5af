"""The rig procedures, engine-independent: static tip load, modal analysis, free vibration.

Each takes a built :class:`~backends.base.Plant` and returns plain results in SI, so the same
procedure runs on every backend and its result can be compared with the oracles.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from backends.base import Plant
from conformance.chain_modal import chain_modes
from conformance.oracles import ModalAnswer
from interchange.spatial import ShaftDeflection, rotation_vector

__all__ = ["StaticResponse", "static_response", "modal_response", "ring_down",
           "zero_crossing_frequency_hz", "decay_damping_ratio", "run_driven", "GripControl"]

#: u(t) of a driven rig: time (s) → (force at the butt point N, torque N·m), world axes.
GripControl = Callable[[float], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True, eq=False)
class StaticResponse:
    """Tip point displacement (m), tip rotation vector (rad), deflection, in the butt frame."""

    tip_displacement_m: np.ndarray
    tip_rotation_rad: np.ndarray
    deflection: ShaftDeflection
    settled_at_s: float


def static_response(plant: Plant, force_in_butt_n=(0.0, 0.0, 0.0),
                    torque_in_butt_nm=(0.0, 0.0, 0.0)) -> StaticResponse:
    """Equilibrium under a tip force (at the shaft tip point) and torque, from rest."""
    plant.reset()
    plant.set_tip_load(np.asarray(force_in_butt_n, float), np.asarray(torque_in_butt_nm, float))
    plant.settle()
    tip = plant.tip_pose_in_world()
    return StaticResponse(tip.translation - np.array([0.0, 0.0, plant.model.length_m]),
                          rotation_vector(tip.rotation), plant.shaft_deflection(), plant.time_s)


def modal_response(plant: Plant, source: str) -> ModalAnswer:
    """Linear modes from the engine's mass matrix and spring stiffness at rest."""
    plant.reset()
    return chain_modes(plant.mass_matrix(), plant.stiffness_matrix(), source)


def ring_down(plant: Plant, force_in_butt_n=(0.0, 0.0, 0.0), torque_in_butt_nm=(0.0, 0.0, 0.0),
              duration_s: float = 1.0, sample_dt_s: float = 1e-3
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Release from the static shape of a tip load: times, tip displacement, tip rotation."""
    static_response(plant, force_in_butt_n, torque_in_butt_nm)
    plant.set_tip_load(np.zeros(3), np.zeros(3))
    start = plant.time_s
    times, disp, rot = [], [], []
    steps = int(round(duration_s / sample_dt_s))
    for i in range(1, steps + 1):
        plant.advance_to(start + i * sample_dt_s)
        tip = plant.tip_pose_in_world()
        times.append(plant.time_s - start)
        disp.append(tip.translation - [0.0, 0.0, plant.model.length_m])
        rot.append(rotation_vector(tip.rotation))
    return np.array(times), np.array(disp), np.array(rot)


def zero_crossing_frequency_hz(times_s: np.ndarray, signal: np.ndarray) -> float:
    """Mean frequency from the first to the last upward zero crossing (linear interpolation)."""
    x = np.asarray(signal, float) - np.mean(signal)
    up = np.flatnonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))
    if len(up) < 2:
        raise ValueError("fewer than two upward zero crossings: record longer")
    t = times_s[up] - x[up] * (times_s[up + 1] - times_s[up]) / (x[up + 1] - x[up])
    return (len(t) - 1) / (t[-1] - t[0])


def run_driven(plant: Plant, control: GripControl, sample_times_s: np.ndarray
               ) -> list[dict[str, np.ndarray | float]]:
    """Drive the grip with u(t), held constant over each sample interval (zero-order hold, the
    control evaluated at the interval's start), and record the state at each sample time."""
    samples = []
    for t in np.asarray(sample_times_s, float):
        force, torque = control(plant.time_s)
        plant.set_grip_load(np.asarray(force, float), np.asarray(torque, float))
        plant.advance_to(float(t))
        head = plant.head_pose_in_world()
        omega, v_cg = plant.head_twist_at_cg()
        linear, angular = plant.momentum_in_world()
        d = plant.shaft_deflection()
        samples.append({"time_s": plant.time_s, "head_cg_in_world_m": head.translation,
                        "head_rotation_in_world": head.rotation, "omega_in_world_rad_s": omega,
                        "cg_velocity_in_world_m_s": v_cg, "linear_momentum_kg_m_s": linear,
                        "angular_momentum_about_com": angular,
                        "deflection_m_m_rad": np.array([d.lead_lag_m, d.droop_m, d.twist_rad])})
    return samples


def decay_damping_ratio(times_s: np.ndarray, signal: np.ndarray) -> float:
    """Damping ratio of a ringing signal from its peak envelope: a least-squares line through
    ln |peak| against time gives the decay rate σ, and ζ = σ / √(σ² + ω_d²) with ω_d from the
    peak spacing."""
    x = np.asarray(signal, float) - np.mean(signal)
    inner = np.flatnonzero((np.abs(x[1:-1]) >= np.abs(x[:-2])) & (np.abs(x[1:-1]) > np.abs(x[2:]))
                           & (np.sign(x[1:-1]) == np.sign(x[:-2]))) + 1
    peaks = inner[x[inner] > 0]
    if len(peaks) < 3:
        raise ValueError("fewer than three positive peaks: record longer")
    slope, _ = np.polyfit(times_s[peaks], np.log(x[peaks]), 1)
    omega_d = 2.0 * np.pi * (len(peaks) - 1) / (times_s[peaks[-1]] - times_s[peaks[0]])
    sigma = -slope
    return float(sigma / np.hypot(sigma, omega_d))
