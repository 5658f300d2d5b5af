"""The momentum oracle of a driven free club: impulse = change of momentum.

A free club driven through its grip by a torque T(t) = Ṫ·t held per sample (zero-order hold
over intervals of Δt, the value at the start of each), with no force and no gravity, has zero
linear momentum and an angular momentum equal to the torque's impulse:
H(t_k) = Σ_{j<k} Ṫ·(j Δt)·Δt = Ṫ Δt² k(k − 1)/2 at t_k = k Δt (Newton–Euler for the whole
system; the shaft's springs and dampers are internal forces and cancel).
"""

from __future__ import annotations

import numpy as np

__all__ = ["held_torque_ramp_momentum"]


def held_torque_ramp_momentum(times_s: np.ndarray, interval_s: float,
                              torque_rate_nm_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(linear, angular) momentum at ``times_s`` (multiples of ``interval_s``) under the held
    ramp of ``torque_rate_nm_s`` (N·m/s, world axes), from rest."""
    k = np.rint(np.asarray(times_s, float) / interval_s)
    impulse = (interval_s ** 2 * k * (k - 1) / 2.0)[:, None] * np.asarray(torque_rate_nm_s,
                                                                          float)[None, :]
    return np.zeros((len(k), 3)), impulse
