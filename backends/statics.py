"""Static equilibrium of a tree with a fixed base, solved directly: Newton on the engine's own
generalised forces and kinematics, instead of stepping with added damping until at rest.

At rest (q̇ = 0) the generalised force on the coordinates is

    r(q) = Σ_w J_w(q)ᵀ [F_w; τ_w] + u − b(q),

with ``b`` the engine's own bias forces (:meth:`Engine.bias_forces`: the springs k q and gravity
at rest), ``u`` the held inputs, and ``J_w`` the Jacobian of each held wrench's point and body
as the engine's own kinematics give it: central differences of :meth:`Engine.body_pose` about
q (step :data:`POSE_STEP_RAD`, truncation and round-off both ~1e-11 of the answer). The
equilibrium is r(q) = 0.

Newton's matrix starts as A₀ = −∂b/∂q, forward-differenced from the engine's bias forces (the
springs' and gravity's stiffness, exactly; what it leaves out is the loads' own geometric
stiffness, small for a club's deflections), and is improved by Broyden's rank-one update
after every step, so that the iteration converges superlinearly without ever differencing r
itself. The answer does not depend on A's accuracy, only the number of iterations does; it is
converged when a step moves no coordinate by more than the tolerance.

Cost: A₀ takes N + 1 evaluations of the bias forces and each residual 2N + 1 engine
evaluations, a handful of iterations in all: O(N) engine calls, each O(N), against stepping's
thousands of steps (docs/club-model.md, "Speed").
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from interchange.errors import SimulationError

if TYPE_CHECKING:
    from interchange.backends.plant import TreePlant

__all__ = ["solve_static_newton", "POSE_STEP_RAD", "MAX_NEWTON_ITERATIONS"]

#: Central-difference step of the pose Jacobians: near ε^(1/3) for coordinates of order 1 rad,
#: where truncation (h²) and round-off (ε/h) errors are both about 1e-11.
POSE_STEP_RAD = 5e-6
#: Forward-difference step of the starting matrix (its error only slows convergence).
MATRIX_STEP_RAD = 1e-7
MAX_NEWTON_ITERATIONS = 30


def _vee(m: np.ndarray) -> np.ndarray:
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def external_generalized_force(plant: TreePlant, q: np.ndarray) -> np.ndarray:
    """Σ J(q)ᵀ [F; τ] of the held loads, J from the engine's poses by central differences."""
    engine, tree = plant.engine, plant.tree
    loads = [(tree.body_index(tree.frame(name).body),
              tree.frame(name).pose_in_body.translation, force, torque)
             for name, (force, torque) in plant.held_loads().items()]
    out = np.zeros(len(q))
    if not loads:
        return out
    zeros = np.zeros(len(q))
    h = POSE_STEP_RAD
    for j in range(len(q)):
        poses = []
        for sign in (1.0, -1.0):
            shifted = q.copy()
            shifted[j] += sign * h
            engine.set_state(shifted, zeros)
            poses.append([engine.body_pose(body) for body, _, _, _ in loads])
        for (_, point, force, torque), plus, minus in zip(loads, *poses, strict=True):
            dp = (plus.apply_point(point) - minus.apply_point(point)) / (2.0 * h)
            relative = plus.rotation @ minus.rotation.T  # a rotation by ω 2h
            omega = _vee(relative - relative.T) / (4.0 * h)
            out[j] += force @ dp + torque @ omega
    return out


def _residual(plant: TreePlant, q: np.ndarray) -> np.ndarray:
    external = external_generalized_force(plant, q)
    plant.engine.set_state(q, np.zeros(len(q)))
    return external + plant.held_inputs() - np.asarray(plant.engine.bias_forces(), float)


def _bias_matrix(plant: TreePlant, q: np.ndarray) -> np.ndarray:
    """−∂b/∂q by forward differences of the engine's bias forces at rest."""
    zeros = np.zeros(len(q))
    plant.engine.set_state(q, zeros)
    b0 = np.asarray(plant.engine.bias_forces(), float)
    a = np.empty((len(q), len(q)))
    for j in range(len(q)):
        shifted = q.copy()
        shifted[j] += MATRIX_STEP_RAD
        plant.engine.set_state(shifted, zeros)
        a[:, j] = -(np.asarray(plant.engine.bias_forces(), float) - b0) / MATRIX_STEP_RAD
    return a


def solve_static_newton(plant: TreePlant, tolerance_rad: float) -> int:
    """Put ``plant`` at its static equilibrium under the held loads and inputs, at rest;
    returns the iterations taken. Raises :class:`SimulationError` when it does not
    converge."""
    q = plant.positions()
    a = _bias_matrix(plant, q)
    r = _residual(plant, q)
    for iteration in range(1, MAX_NEWTON_ITERATIONS + 1):
        try:
            step = np.linalg.solve(a, -r)
        except np.linalg.LinAlgError:
            raise SimulationError(f"{plant.engine_name}'s static Newton matrix is singular (a "
                                  "coordinate without stiffness?)") from None
        q = q + step
        r_next = _residual(plant, q)
        if not np.isfinite(r_next).all():
            raise SimulationError(f"{plant.engine_name}'s static Newton iteration produced "
                                  "non-finite states")
        if np.abs(step).max() <= tolerance_rad:
            plant.engine.set_state(q, np.zeros(len(q)))
            return iteration
        # Broyden: the matrix that maps this step onto the residual's change
        a += np.outer(r_next - r - a @ step, step) / float(step @ step)
        r = r_next
    raise SimulationError(f"{plant.engine_name}'s static Newton iteration did not converge in "
                          f"{MAX_NEWTON_ITERATIONS} iterations")
