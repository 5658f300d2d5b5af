"""The rig procedures, engine-independent: static tip load, modal analysis, free vibration.

Each takes a built :class:`~backends.base.Plant` and returns plain results in SI, so the same
procedure runs on every backend and its result can be compared with the oracles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from backends.base import Plant
from conformance.chain_modal import chain_modes
from conformance.oracles import ModalAnswer
from interchange.spatial import ShaftDeflection, rotation_vector

__all__ = ["StaticResponse", "static_response", "modal_response", "ring_down",
           "zero_crossing_frequency_hz"]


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
