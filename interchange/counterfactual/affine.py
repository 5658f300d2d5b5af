"""Control-affine access: at a state x = (q, v) of a plant, the drift acceleration a_d(x) and
the input map B_a(x) of v̇ = a_d(x) + B_a(x) u (../shared/seed/DEFINITIONS.md), from the
engine's own mass matrix M(q) and bias forces b(q, v):

* b is the generalised force that gives zero acceleration with no input: Coriolis and
  centrifugal terms, gravity, the springs and the dampers (the passive forces), so
  a_d = −M⁻¹ b holds all of the drift;
* B_a = M⁻¹ Bᵀ, Bᵀ the n × m map from the inputs (in the order asked for) to the generalised
  forces: column j is the unit vector of input j's coordinate.

The swing rig is a tree in joint coordinates: its joints' constraint reactions do no work on
the coordinates and are eliminated exactly by M and b (the multibody description has no
closed loops, whose constraint forces would have to be added here). Projections W are read
from the engine too: the twist of a frame is J(q) v, linear in v, so J(q) x for any vector x
is the frame's twist at velocity x (:func:`frame_map`), exact to round-off, and m + 1
readings instead of n.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from interchange.backends.plant import TreePlant
from interchange.errors import ModelError

__all__ = ["ControlAffine", "control_affine", "frame_map", "input_matrix"]


@dataclass(frozen=True)
class ControlAffine:
    """v̇ = a_d + B_a u at one state: ``drift_rad_s2`` (n), ``input_map`` (n × m, rad/s² per
    N·m), the engine's ``mass_matrix`` (n × n, kg·m²) and ``bias_nm`` (n)."""

    inputs: tuple[str, ...]
    drift_rad_s2: np.ndarray
    input_map: np.ndarray
    mass_matrix: np.ndarray
    bias_nm: np.ndarray

    def acceleration(self, u_nm: np.ndarray) -> np.ndarray:
        return self.drift_rad_s2 + self.input_map @ np.asarray(u_nm, float)


def input_matrix(plant: TreePlant, inputs: Sequence[str]) -> np.ndarray:
    """Bᵀ: n × m, column j the unit generalised force of input ``inputs[j]``."""
    index = plant.tree.inputs()
    unknown = [name for name in inputs if name not in index]
    if unknown:
        raise ModelError(f"unknown input(s) {', '.join(unknown)}; the tree's: {', '.join(index)}")
    bt = np.zeros((plant.tree.coordinate_count, len(inputs)))
    for j, name in enumerate(inputs):
        bt[index[name], j] = 1.0
    return bt


def control_affine(plant: TreePlant, positions: np.ndarray, velocities: np.ndarray,
                   inputs: Sequence[str]) -> ControlAffine:
    """a_d and B_a at (q, v) (module docstring). The plant is left at that state."""
    if plant.tree.free_joint is not None:
        raise ModelError("control-affine access needs a tree without a free body (its mass "
                         "matrix and bias forces here are the coordinates' blocks only)")
    plant.set_state(positions, velocities)
    mass = plant.mass_matrix()
    bias = plant.bias_forces()
    bt = input_matrix(plant, inputs)
    return ControlAffine(tuple(inputs), np.linalg.solve(mass, -bias), np.linalg.solve(mass, bt),
                         mass, bias)


def frame_map(plant: TreePlant, frame: str, positions: np.ndarray,
              vectors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J(q) x for each column x of ``vectors`` (n × k): the frame's (angular, linear) rows, each
    3 × k (world axes; rad/s² and m/s² when x is an acceleration). The plant is left at q with
    the velocity of the last column."""
    vectors = np.asarray(vectors, float)
    angular, linear = np.zeros((3, vectors.shape[1])), np.zeros((3, vectors.shape[1]))
    for j in range(vectors.shape[1]):
        plant.set_state(positions, vectors[:, j])
        angular[:, j], linear[:, j] = plant.frame_twist(frame)
    return angular, linear
