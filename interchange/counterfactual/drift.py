"""The drift and the input map along a swing: a_d and B_a (:mod:`.affine`) at the achieved
states of a baseline run, evaluated in a fresh plant of the same engine, with the head CG's
accelerations they produce (J a_d and J B_a, J the head CG frame's Jacobian, world axes).

The evaluation grid is every ``stride``-th sample of the run up to impact, and the state at
impact itself (interpolated as the delivery is: linearly between the bracketing samples).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from interchange.counterfactual.affine import ControlAffine, control_affine, frame_map
from interchange.swing.rig import GOLFER_COORDINATES
from interchange.swing.simulate import SwingPlant, SwingRun

__all__ = ["DriftSample", "drift_along", "drift_at", "state_at_impact", "evaluation_rows",
           "HEAD_CG"]

#: The frame the projections read: the head's CG (docs/conventions.md, head frame H).
HEAD_CG = "head_cg"


@dataclass(frozen=True)
class DriftSample:
    """a_d, B_a at one state and the head CG's (angular, linear) accelerations of the drift
    (3,) and of each unit input (3 × m), world axes (rad/s², m/s²)."""

    time_s: float
    positions: np.ndarray
    velocities: np.ndarray
    affine: ControlAffine
    drift_angular_rad_s2: np.ndarray
    drift_linear_m_s2: np.ndarray
    input_angular_rad_s2_per_nm: np.ndarray
    input_linear_m_s2_per_nm: np.ndarray


def state_at_impact(run: SwingRun) -> tuple[np.ndarray, np.ndarray]:
    """(q, v) at the impact time, linearly between the two samples that bracket it."""
    i = int(np.searchsorted(run.time_s, run.impact_time_s)) - 1
    i = min(max(i, 0), len(run.time_s) - 2)
    w = (run.impact_time_s - run.time_s[i]) / (run.time_s[i + 1] - run.time_s[i])
    q = (1.0 - w) * run.positions[i] + w * run.positions[i + 1]
    v = (1.0 - w) * run.velocities[i] + w * run.velocities[i + 1]
    return q, v


def evaluation_rows(run: SwingRun, stride: int) -> list[int]:
    """Every ``stride``-th sample strictly before impact (the first included)."""
    before = int(np.searchsorted(run.time_s, run.impact_time_s - 1e-12))
    return list(range(0, before, max(1, int(stride))))


def drift_at(plant: SwingPlant, time_s: float, q: np.ndarray, v: np.ndarray,
             zero_velocity: bool = False) -> DriftSample:
    """a_d, B_a and their head-CG accelerations at (q, v) (v = 0 if ``zero_velocity``)."""
    tp = plant.tree_plant
    v = np.zeros_like(v) if zero_velocity else np.asarray(v, float)
    affine = control_affine(tp, q, v, GOLFER_COORDINATES)
    columns = np.column_stack([affine.drift_rad_s2, affine.input_map])
    angular, linear = frame_map(tp, HEAD_CG, q, columns)
    tp.set_state(q, v)
    return DriftSample(float(time_s), np.asarray(q, float).copy(), v.copy(), affine,
                       angular[:, 0], linear[:, 0], angular[:, 1:], linear[:, 1:])


def drift_along(plant_factory, run: SwingRun, stride: int,
                zero_velocity: bool = False) -> list[DriftSample]:
    """:func:`drift_at` on the run's evaluation grid and at impact, in a fresh plant from
    ``plant_factory()`` (closed afterwards)."""
    plant = plant_factory()
    try:
        rows = [drift_at(plant, float(run.time_s[k]), run.positions[k], run.velocities[k],
                         zero_velocity) for k in evaluation_rows(run, stride)]
        q, v = state_at_impact(run)
        rows.append(drift_at(plant, run.impact_time_s, q, v, zero_velocity))
        return rows
    finally:
        plant.tree_plant.close()
