"""Engine-agnostic playback: engine A's swing, read from the generalised coordinates its delivery
trajectory carries (:mod:`~interchange.trajectories.coordinates`), played in engine B without a
second forward simulation (docs/trajectories.md, "Replay").

At A's states, B computes

* **inverse dynamics**, one torque vector per sample interval. A held each input u_k constant
  over [t_k, t_k+1] (zero-order hold), so along A's motion M(q) q̈ + b(q, q̇) = u_k at every
  instant of the interval, b the bias forces (Coriolis, gravity, the springs and dampers;
  docs/multibody.md), with u = 0 on the passive coordinates (the shaft's). B evaluates it at
  the interval's midpoint from the two samples that bound it: q_m = (q_k + q_k+1)/2,
  v_m = (v_k + v_k+1)/2, q̈_m = (v_k+1 − v_k)/Δ and τ_k = M(q_m) q̈_m + b(q_m, v_m); each of
  the three is the midpoint value to O(Δ²), so τ_k − u_k is O(Δ²) (the sampling's truncation
  error: measured 4.0× smaller per halving of Δ). A's own integrator adds its step error:
  A's samples are not the exact motion under u (first order in A's step for the fixed-step
  engines). The cubic Hermite interpolant of (q, v) gives q_m and v_m to O(Δ⁴) but the same
  q̈_m; it was measured 1.2–2× worse and is not used.
* **forward kinematics and twist** of the head CG frame at each sample's state, against the
  head samples A wrote (position, orientation, ω, v of the CG, world axes).

The last sample of a swing trajectory is the state at impact, interpolated linearly a fraction
w of the way through the last grid interval; the grid sample that ends that interval is
recovered exactly, q_end = q_i + (q_impact − q_i)/w, so the last interval is judged like the
others (left out when w < :data:`MIN_LAST_FRACTION`), and B's head at impact is interpolated
from B's head at the two grid states as A's was (linearly; the orientation geodesically).

Every difference is judged against the budgets of :data:`BUDGETS_FILE` (data, each with its
reason): the torque budgets scale with A's step and with Δ² from measured coefficients; the
head budgets are the engines' kinematic precision. :class:`ReplayResult` holds the report.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from interchange.errors import DocumentError, InterchangeError, ModelError, Violation
from interchange.spatial import quat_to_matrix, rotation_vector
from interchange.trajectories.coordinates import (
    POINTER,
    TrajectoryCoordinates,
    read_coordinates,
)
from interchange.trajectories.replay_budgets import (
    BUDGETS_FILE,
    HEAD_KEYS,
    ReplayBudgets,
    load_budgets,
)
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory

__all__ = ["replay", "ReplayResult", "ReplayBudgets", "Check", "load_budgets", "interval_torques",
           "plant_defect", "DEFECTS", "BUDGETS_FILE", "MIN_LAST_FRACTION", "HEAD_FRAME",
           "REPLAY_VERSION"]

REPLAY_VERSION = "interchange/replay/v1"
#: The frame whose pose and twist the head samples record.
HEAD_FRAME = "head_cg"
#: A last interval shorter than this fraction of the others is too short to read an
#: acceleration from (the recovered grid sample would amplify round-off by 1/w): left out.
MIN_LAST_FRACTION = 1e-6
#: Relative tolerance of the uniform sample grid (the times are differences of floats).
GRID_TOLERANCE = 1e-6

#: Planted defects (``--plant-defect``): a broken trajectory the verdict must refuse.
DEFECTS = {
    "scaled-inputs": "the held inputs scaled by 1.05 (a torque unit or gain error)",
    "stale-coordinates": "positions and velocities one sample late (a logging off-by-one)",
}


# ----------------------------------------------------------------------------- the estimator

def interval_torques(plant, positions: np.ndarray, velocities: np.ndarray,
                     sample_s: float) -> np.ndarray:
    """τ_k = M(q_m) q̈_m + b(q_m, v_m) at each interval's midpoint (module docstring): one row
    per interval of the (n, m) sample arrays, all intervals ``sample_s`` long."""
    q, v = np.asarray(positions, float), np.asarray(velocities, float)
    q_mid, v_mid = 0.5 * (q[1:] + q[:-1]), 0.5 * (v[1:] + v[:-1])
    accel = (v[1:] - v[:-1]) / sample_s
    out = np.empty_like(accel)
    for k in range(accel.shape[0]):
        plant.set_state(q_mid[k], v_mid[k])
        out[k] = plant.mass_matrix() @ accel[k] + plant.bias_forces()
    return out


# ----------------------------------------------------------------------------- the report

@dataclass(frozen=True)
class Check:
    """One judged difference: the worst ``error`` against ``budget`` (SI ``unit``)."""

    quantity: str
    error: float
    budget: float
    unit: str
    reason: str
    at_time_s: float | None = None

    @property
    def ok(self) -> bool:
        return bool(self.error <= self.budget)

    def to_json(self) -> dict[str, Any]:
        return {"quantity": self.quantity, "error": self.error, "budget": self.budget,
                "unit": self.unit, "margin": self.budget - self.error, "ok": self.ok,
                "at_time_s": self.at_time_s, "reason": self.reason}


@dataclass(frozen=True)
class ReplayResult:
    """What replaying a trajectory in one engine found (SI; times from impact, as the
    trajectory's)."""

    source: str
    source_backend: str
    source_engine: str
    source_step_s: float
    backend: str
    engine_version: str
    settings: dict[str, Any]
    sample_s: float
    last_fraction: float
    samples: int
    intervals: int
    torque_scale_nm: float
    inputs: list[dict[str, Any]]
    passive: dict[str, Any]
    passive_coordinates: list[dict[str, Any]]
    head: dict[str, dict[str, float]]
    checks: list[Check]
    budgets: str
    defect: str | None = None
    residual_nm: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    @property
    def exceeded(self) -> list[Check]:
        return [c for c in self.checks if not c.ok]

    def check(self, quantity: str) -> Check:
        return next(c for c in self.checks if c.quantity == quantity)

    def to_json(self) -> dict[str, Any]:
        return {
            "replay_version": REPLAY_VERSION,
            "trajectory": self.source,
            "source": {"backend": self.source_backend, "engine": self.source_engine,
                       "time_step_s": self.source_step_s},
            "replay": {"backend": self.backend, "engine_version": self.engine_version,
                       "settings": self.settings},
            "samples": self.samples, "intervals_judged": self.intervals,
            "sample_s": self.sample_s, "last_interval_fraction": self.last_fraction,
            "estimator": "midpoint: tau = M(q_m) (v_k+1 - v_k)/dt + b(q_m, v_m), "
                         "q_m, v_m the means of the interval's two samples",
            "torque_scale_nm": self.torque_scale_nm,
            "inputs": self.inputs, "passive": self.passive,
            "passive_coordinates": self.passive_coordinates,
            "head": self.head,
            "checks": [c.to_json() for c in self.checks],
            "budgets": self.budgets,
            "planted_defect": self.defect,
            "verdict": "within budgets" if self.ok else "over budget",
            "exceeded": [c.quantity for c in self.exceeded],
        }


# ----------------------------------------------------------------------------- defects

def plant_defect(coords: TrajectoryCoordinates, name: str) -> TrajectoryCoordinates:
    """``coords`` broken as :data:`DEFECTS` says."""
    if name == "scaled-inputs":
        return replace(coords, inputs_held_nm=coords.inputs_held_nm * 1.05)
    if name == "stale-coordinates":
        q, v = coords.positions_rad.copy(), coords.velocities_rad_s.copy()
        q[1:], v[1:] = coords.positions_rad[:-1], coords.velocities_rad_s[:-1]
        return replace(coords, positions_rad=q, velocities_rad_s=v)
    raise ModelError(f"unknown defect {name!r}; known: {', '.join(DEFECTS)}")


# ----------------------------------------------------------------------------- replay

def _grid(traj: DeliveryTrajectory, source: str) -> tuple[np.ndarray, float, float]:
    """The sample times, the grid interval Δ and the last interval's fraction w of it."""
    times = traj.times_s()
    if times.size < 2:
        raise DocumentError(source, [Violation("/trajectory_samples", "replay needs at least "
                                               "two samples", int(times.size))])
    steps = np.diff(times)
    dt = float(steps[0])
    if steps.size == 1:
        return times, dt, 1.0
    bad = np.flatnonzero(np.abs(steps[:-1] - dt) > GRID_TOLERANCE * dt)
    if dt <= 0.0 or bad.size:
        k = int(bad[0]) + 1 if bad.size else 1
        raise DocumentError(source, [Violation(
            f"/trajectory_samples/{k}/time_seconds", f"replay needs a uniform sample grid (the "
            f"first interval is {dt:g} s; only the last, at impact, may be shorter)",
            float(times[k]))])
    w = float(steps[-1] / dt)
    if not 0.0 < w <= 1.0 + GRID_TOLERANCE:
        raise DocumentError(source, [Violation(
            f"/trajectory_samples/{times.size - 1}/time_seconds", "the last interval must be "
            f"longer than 0 and at most the grid's {dt:g} s", float(times[-1]))])
    return times, dt, min(w, 1.0)


def _head_samples(traj: DeliveryTrajectory) -> dict[str, np.ndarray]:
    s = traj.samples
    return {"position": np.array([x.cg_position_in_world_m for x in s], float),
            "rotation": np.array([quat_to_matrix(x.orientation_wxyz) for x in s], float),
            "omega": np.array([x.twist.angular_velocity_in_world_rad_s for x in s], float),
            "v": np.array([x.twist.cg_velocity_in_world_m_s for x in s], float)}


def _head_readings(plant, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:
    """B's head CG frame at each state: positions, rotations, ω and v (world axes)."""
    rows = []
    for qk, vk in zip(q, v, strict=True):
        plant.set_state(qk, vk)
        pose = plant.frame_pose(HEAD_FRAME)
        omega, vel = plant.frame_twist(HEAD_FRAME)
        rows.append((pose.translation, pose.rotation, omega, vel))
    return tuple(np.array([r[i] for r in rows]) for i in range(4))


def _source_engine(traj: DeliveryTrajectory) -> str:
    return traj.engine_metadata.source_backend.split(" ", 1)[0].strip().lower()


def _check_budgets_cover(traj: DeliveryTrajectory, source: str, budgets: ReplayBudgets,
                         engine_a: str, engine_b: str) -> None:
    if engine_a not in budgets.integrator:
        raise DocumentError(source, [Violation(
            "/engine_metadata/source_backend", f"replay has integrator budgets for "
            f"{', '.join(budgets.integrator)} ({budgets.source}), not this engine",
            traj.engine_metadata.source_backend)])
    for engine in {engine_a, engine_b}:
        if engine not in budgets.head:
            raise InterchangeError(f"{budgets.source}: replay budgets: no head budget for "
                                   f"{engine!r} (has {', '.join(budgets.head)})")


def _grid_states(q: np.ndarray, v: np.ndarray, w: float) -> tuple[np.ndarray, np.ndarray, int]:
    """The states on the grid — the impact sample (w < 1) replaced by the grid sample that ends
    its interval (module docstring) — and the number of intervals judged."""
    q_grid, v_grid = q.copy(), v.copy()
    judged = len(q) - 1
    if w < 1.0:
        q_grid[-1] = q[-2] + (q[-1] - q[-2]) / w
        v_grid[-1] = v[-2] + (v[-1] - v[-2]) / w
        if w < MIN_LAST_FRACTION:
            judged -= 1
    return q_grid, v_grid, judged


def _in_engine(backend, coords: TrajectoryCoordinates, q: np.ndarray, v: np.ndarray, w: float,
               dt: float) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, Any], int]:
    """B's torques per judged interval, B's head at every sample (at impact interpolated from
    the grid as A's was) and B's settings."""
    from interchange.backends.plant import TreePlant
    from interchange.swing.simulate import interpolate_rotation, swing_settings

    q_grid, v_grid, judged = _grid_states(q, v, w)
    tree = coords.tree
    plant = TreePlant(backend.build(tree, swing_settings(backend, tree)))
    try:
        plant.reset()
        tau = interval_torques(plant, q_grid[:judged + 1], v_grid[:judged + 1], dt)
        position, rotation, omega, vel = _head_readings(
            plant, np.vstack([q[:-1], q_grid[-1:]]), np.vstack([v[:-1], v_grid[-1:]]))
        settings = plant.settings.to_json()
    finally:
        plant.close()
    if w < 1.0:
        position[-1] = (1 - w) * position[-2] + w * position[-1]
        omega[-1] = (1 - w) * omega[-2] + w * omega[-1]
        vel[-1] = (1 - w) * vel[-2] + w * vel[-1]
        rotation[-1] = interpolate_rotation(rotation[-2], rotation[-1], w)
    head = {"position": position, "rotation": rotation, "omega": omega, "v": vel}
    return tau, head, settings, judged


def _torque_statistics(coords: TrajectoryCoordinates, residual: np.ndarray, scale: float,
                       mid_t: np.ndarray, input_cols: list[int]
                       ) -> tuple[list[dict[str, Any]], dict[str, Any], list[dict[str, Any]]]:
    """Per input, for the passive coordinates together, and per passive coordinate: the worst
    and RMS residual (N·m), the worst relative to ``scale`` and when."""
    held = coords.inputs_held_nm

    def stats(col: int) -> dict[str, Any]:
        r = np.abs(residual[:, col])
        k = int(r.argmax())
        return {"name": coords.names[col], "max_abs_nm": float(r[k]),
                "rms_nm": float(np.sqrt(np.mean(r * r))),
                "max_relative": float(r[k] / scale), "at_time_s": float(mid_t[k])}

    inputs = [{**stats(c), "max_abs_input_nm": float(np.abs(held[:, j]).max())}
              for j, c in enumerate(input_cols)]
    passive_cols = [c for c in range(coords.tree.coordinate_count) if c not in input_cols]
    rows = [stats(c) for c in passive_cols]
    if not rows:
        return inputs, {"coordinates": 0, "max_abs_nm": 0.0, "rms_nm": 0.0,
                        "max_relative": 0.0, "worst_coordinate": None, "at_time_s": None}, rows
    worst = max(rows, key=lambda r: r["max_abs_nm"])
    block = residual[:, passive_cols]
    return inputs, {"coordinates": len(passive_cols), "max_abs_nm": worst["max_abs_nm"],
                    "rms_nm": float(np.sqrt(np.mean(block * block))),
                    "max_relative": worst["max_relative"], "worst_coordinate": worst["name"],
                    "at_time_s": worst["at_time_s"]}, rows


def _head_differences(traj: DeliveryTrajectory, head_b: dict[str, np.ndarray],
                      times: np.ndarray) -> dict[str, dict[str, float]]:
    """The worst and RMS difference between B's head and A's samples, and when."""
    recorded = _head_samples(traj)
    angle = np.array([np.linalg.norm(rotation_vector(a.T @ b))
                      for a, b in zip(recorded["rotation"], head_b["rotation"], strict=True)])
    diffs = {"position_m": np.linalg.norm(head_b["position"] - recorded["position"], axis=1),
             "orientation_rad": angle,
             "angular_velocity_rad_s": np.linalg.norm(head_b["omega"] - recorded["omega"],
                                                      axis=1),
             "linear_velocity_m_s": np.linalg.norm(head_b["v"] - recorded["v"], axis=1)}
    out = {}
    for key, d in diffs.items():
        k = int(d.argmax())
        out[key] = {"max": float(d[k]), "rms": float(np.sqrt(np.mean(d * d))),
                    "at_time_s": float(times[k])}
    return out


def _checks(budgets: ReplayBudgets, engine_a: str, engine_b: str, step_a: float, dt: float,
            scale: float, inputs: list[dict[str, Any]], passive: dict[str, Any],
            head: dict[str, dict[str, float]]) -> list[Check]:
    """Every difference against its budget."""
    checks = []
    rel_in, why_in = budgets.torque_relative(engine_a, step_a, dt, "input")
    for row in inputs:
        checks.append(Check(f"torque:{row['name']}", row["max_abs_nm"], rel_in * scale, "N·m",
                            why_in, row["at_time_s"]))
    rel_p, why_p = budgets.torque_relative(engine_a, step_a, dt, "passive")
    checks.append(Check("torque:passive", passive["max_abs_nm"], rel_p * scale, "N·m", why_p,
                        passive["at_time_s"]))
    units = dict(zip(HEAD_KEYS, ("m", "rad", "rad/s", "m/s"), strict=True))
    for key in HEAD_KEYS:
        # the coarser of A's recorded head and B's kinematics
        coarse = max(sorted({engine_a, engine_b}), key=lambda e: budgets.head[e][key])
        budget = budgets.factor * budgets.head[coarse][key]
        reason = (f"{budgets.factor:g} × the kinematic precision of {coarse}, the coarser of "
                  f"{engine_a} and {engine_b}: {budgets.head[coarse]['reason']}")
        checks.append(Check(f"head:{key}", head[key]["max"], budget, units[key], reason,
                            head[key]["at_time_s"]))
    return checks


def replay(traj: DeliveryTrajectory, source: str, backend_name: str,
           budgets: ReplayBudgets | None = None, defect: str | None = None) -> ReplayResult:
    """Play ``traj`` (read from ``source``, named in errors) in ``backend_name`` and judge it
    (module docstring). ``defect`` plants one of :data:`DEFECTS` first."""
    from interchange.backends.base import get_backend

    backend = get_backend(backend_name)          # an unknown or missing engine: exit 2
    budgets = budgets or load_budgets()
    coords = read_coordinates(traj, source)
    if defect is not None:
        coords = plant_defect(coords, defect)
    times, dt, w = _grid(traj, source)
    engine_a = _source_engine(traj)
    _check_budgets_cover(traj, source, budgets, engine_a, backend.name)
    step_a = float(traj.engine_metadata.time_step_s)
    held = coords.inputs_held_nm
    scale = float(np.abs(held).max())
    if scale <= 0.0:
        raise DocumentError(source, [Violation(POINTER + "/inputs_held_nm", "replay judges "
                                               "torques relative to the largest input; all "
                                               "are zero", 0.0)])
    tau, head_b, settings_json, judged = _in_engine(backend, coords, coords.positions_rad,
                                                    coords.velocities_rad_s, w, dt)
    index = coords.tree.inputs()
    input_cols = [index[name] for name in coords.input_names]
    u = np.zeros_like(tau)
    u[:, input_cols] = held[:judged]
    residual = tau - u
    mid_t = 0.5 * (times[:judged] + times[1:judged + 1])
    mid_t[-1] = times[judged - 1] + 0.5 * dt  # the recovered last interval's midpoint
    inputs, passive, passive_rows = _torque_statistics(coords, residual, scale, mid_t,
                                                       input_cols)
    head = _head_differences(traj, head_b, times)
    checks = _checks(budgets, engine_a, backend.name, step_a, dt, scale, inputs, passive, head)
    return ReplayResult(
        source=source, source_backend=traj.engine_metadata.source_backend,
        source_engine=engine_a, source_step_s=step_a, backend=backend.name,
        engine_version=backend.version(), settings=settings_json, sample_s=dt,
        last_fraction=w, samples=coords.sample_count, intervals=judged, torque_scale_nm=scale,
        inputs=inputs, passive=passive, passive_coordinates=passive_rows, head=head,
        checks=checks, budgets=budgets.source, defect=defect, residual_nm=residual)
