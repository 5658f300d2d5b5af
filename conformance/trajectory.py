"""Recording a plant's state on a time grid, resampling between grids, and normalising a
recording to a ``swing-sim/delivery-trajectory/v1`` document.

Resampling (:func:`resample`) interpolates positions, velocities, momenta and deflections
linearly in time and orientations by spherical linear interpolation (slerp) of unit quaternions
along the shorter arc; it never extrapolates (target times must lie inside the source grid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from interchange import wire
from interchange.club.plant import ClubPlant as Plant
from interchange.club.plant import face_centre_velocity, head_pose_from_tip
from interchange.errors import AnalysisError
from interchange.spatial import matrices_to_quats, matrix_to_quat, quat_to_matrix
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory

__all__ = ["Recording", "record", "resample", "slerp", "to_delivery_trajectory", "trajectory_json",
           "WORLD_FRAME_STATEMENT", "HEAD_FRAME_STATEMENT"]

WORLD_FRAME_STATEMENT = ("rig world = butt frame of the undeformed club: z along the shaft from "
                         "butt to tip, x toward the face normal, y = z × x (right-handed), "
                         "origin at the butt end")
HEAD_FRAME_STATEMENT = ("head frame H of docs/conventions.md: origin at the CG, x face normal, "
                        "z toward the crown, y = z × x (right-handed for either hand)")

_LINEAR = ("position", "omega", "velocity_cg", "velocity_face_centre", "lead_lag", "droop",
           "twist", "linear_momentum", "angular_momentum", "segment_positions")


@dataclass(frozen=True, eq=False)
class Recording:
    """Samples of one run, SI, rig world frame; arrays indexed by sample first."""

    time_s: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    omega: np.ndarray
    velocity_cg: np.ndarray
    velocity_face_centre: np.ndarray
    lead_lag: np.ndarray
    droop: np.ndarray
    twist: np.ndarray
    linear_momentum: np.ndarray
    angular_momentum: np.ndarray
    segment_positions: np.ndarray
    segment_rotations: np.ndarray

    def __len__(self) -> int:
        return len(self.time_s)


def _sample(plant: Plant, segments: bool, momentum: bool) -> dict[str, np.ndarray | float]:
    tip = plant.tip_pose_in_world()  # read once: the head pose and face velocity derive from it
    head = head_pose_from_tip(plant.model, tip)
    omega, v_cg = plant.head_twist_at_cg()
    v_face = face_centre_velocity(plant.model, tip, omega, v_cg)
    linear, angular = plant.momentum_in_world() if momentum else (np.zeros(3), np.zeros(3))
    d = plant.shaft_deflection()
    poses = plant.segment_poses_in_world() if segments else []
    return {"time_s": plant.time_s, "position": head.translation, "rotation": head.rotation,
            "omega": omega, "velocity_cg": v_cg, "velocity_face_centre": v_face,
            "lead_lag": d.lead_lag_m, "droop": d.droop_m, "twist": d.twist_rad,
            "linear_momentum": linear, "angular_momentum": angular,
            "segment_positions": np.array([p.translation for p in poses]).reshape(-1, 3),
            "segment_rotations": np.array([p.rotation for p in poses]).reshape(-1, 3, 3)}


def record(plant: Plant, times_s: np.ndarray, before_step=None,
           segments: bool = True, momentum: bool = True) -> Recording:
    """Advance to each time and sample; ``before_step(plant)`` runs before each interval.
    ``segments=False`` skips the shaft-segment poses (only the archive's replay uses them) and
    ``momentum=False`` the momenta (recorded as zeros), when nothing compares them."""
    rows = []
    for t in np.asarray(times_s, float):
        if before_step is not None:
            before_step(plant)
        plant.advance_to(float(t))
        rows.append(_sample(plant, segments, momentum))
    return Recording(**{f.name: np.array([r[f.name] for r in rows], float)
                        for f in fields(Recording)})


def slerp(q0: np.ndarray, q1: np.ndarray, u: float) -> np.ndarray:
    """Spherical linear interpolation of unit quaternions (w, x, y, z), shorter arc."""
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    dot = float(q0 @ q1)
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 1.0 - 1e-12:
        q = q0 + u * (q1 - q0)
        return q / np.linalg.norm(q)
    theta = math.acos(min(1.0, dot))
    return (math.sin((1 - u) * theta) * q0 + math.sin(u * theta) * q1) / math.sin(theta)


def resample(rec: Recording, times_s: np.ndarray) -> Recording:
    """The recording on another time grid (linear in time; slerp for orientations)."""
    times = np.asarray(times_s, float)
    src = rec.time_s
    if np.array_equal(times, src):
        return rec  # same grid: resampling is the identity (and costs nothing)
    if len(times) and (times[0] < src[0] - 1e-12 or times[-1] > src[-1] + 1e-12):
        raise AnalysisError(f"resample: target times [{times[0]:g}, {times[-1]:g}] s leave the "
                         f"recorded span [{src[0]:g}, {src[-1]:g}] s (no extrapolation)")
    index = np.clip(np.searchsorted(src, times, side="right") - 1, 0, len(src) - 2)
    span = src[index + 1] - src[index]
    u = np.clip((times - src[index]) / span, 0.0, 1.0)

    def lerp(values: np.ndarray) -> np.ndarray:
        w = u.reshape((-1,) + (1,) * (values.ndim - 1))
        return (1 - w) * values[index] + w * values[index + 1]

    def rotations(values: np.ndarray) -> np.ndarray:
        out = np.empty((len(times),) + values.shape[1:])
        flat_in = values.reshape(len(src), -1, 3, 3)
        flat_out = out.reshape(len(times), -1, 3, 3)
        for k, (i, w) in enumerate(zip(index, u, strict=True)):
            for j in range(flat_in.shape[1]):
                q = slerp(matrix_to_quat(flat_in[i, j]), matrix_to_quat(flat_in[i + 1, j]), w)
                flat_out[k, j] = quat_to_matrix(q)
        return out

    changes = {name: lerp(getattr(rec, name)) for name in _LINEAR}
    changes["rotation"] = rotations(rec.rotation)
    changes["segment_rotations"] = rotations(rec.segment_rotations)
    return replace(rec, time_s=times.copy(), **changes)


def trajectory_json(rec: Recording, backend: str, version: str, integrator: str,
                    time_step_s: float, compatible_with: list[str], scenario: str
                    ) -> dict[str, Any]:
    """The recording as delivery-trajectory v1 JSON (wire units), not yet validated.

    Rig scenarios have no impact; their time origin (t = 0) is the scenario's start, which the
    ``extensions`` block states.
    """
    quats = matrices_to_quats(rec.rotation)
    lead_mm, droop_mm = (rec.lead_lag * 1e3).tolist(), (rec.droop * 1e3).tolist()
    twist_deg = np.degrees(rec.twist).tolist()
    samples = [{
        "time_seconds": t, "position_world_m": p, "orientation_quaternion_wxyz": q,
        "twist_se3": {"angular_velocity_rad_s": w, "linear_velocity_m_s": v},
        "shaft_deflection_mm": {"lead_lag": a, "droop": b, "twist_deg": c},
    } for t, p, q, w, v, a, b, c in zip(rec.time_s.tolist(), rec.position.tolist(),
                                        quats.tolist(), rec.omega.tolist(),
                                        rec.velocity_cg.tolist(), lead_mm, droop_mm, twist_deg,
                                        strict=True)]
    return {
        "wire_version": "swing-sim/delivery-trajectory/v1",
        "engine_metadata": {"source_backend": f"{backend} {version}",
                            "interchange_compatibility": sorted(set(compatible_with)),
                            "integrator": integrator, "time_step_seconds": time_step_s},
        "reference_frames": {"world": WORLD_FRAME_STATEMENT, "clubhead": HEAD_FRAME_STATEMENT},
        "trajectory_samples": samples,
        "extensions": {"interchange": {"scenario": scenario,
                                       "time_origin": "start of the scenario (no impact)"}},
    }


def to_delivery_trajectory(rec: Recording, backend: str, version: str, integrator: str,
                           time_step_s: float, compatible_with: list[str],
                           scenario: str) -> DeliveryTrajectory:
    """The recording as a validated delivery-trajectory v1 document (:func:`trajectory_json`)."""
    return wire.from_json(trajectory_json(rec, backend, version, integrator, time_step_s,
                                          compatible_with, scenario), f"<{scenario}/{backend}>")
