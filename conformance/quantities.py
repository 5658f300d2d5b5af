"""The quantities `interchange conform` compares, their units and how their errors are measured.

Kinds:

* ``scalar`` — error |a − b|, scale |b|;
* ``vector`` — error ‖a − b‖ (Euclidean), scale ‖b‖;
* ``series`` — a scalar per sample: error max_t |a − b| (RMS reported too), scale max_t |b|;
* ``vector_series`` — a 3-vector per sample: error max_t ‖a − b‖, scale max_t ‖b‖;
* ``rotation_series`` — a rotation per sample (relative to the rest orientation): error max_t
  of the angle of R_a R_bᵀ (rad), scale max_t of the angle of R_b (how far the reference turns).

Trajectory quantities are of the head, in the rig's world frame: the CG's displacement from its
rest position and the head frame's rotation from its rest orientation (so that a relative budget
scales with how far the head moves, not with its distance from the origin), ω, CG velocity and
face-centre velocity; lead/lag, droop (m) and twist (rad) of the shaft tip relative to the butt
section; momenta of the whole club. On the swing rig the trajectories are in the world frame W
and the CG displacement is from its position at the top of the backswing. The rest pose is the
undeformed club's (joint angles 0, the grip at the rig's origin), computed from the scenario's
club model, not read from the engine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from interchange.errors import AnalysisError

__all__ = ["Quantity", "QUANTITIES", "error_and_scale", "magnitude"]


@dataclass(frozen=True)
class Quantity:
    name: str
    kind: str
    unit: str
    description: str


QUANTITIES: dict[str, Quantity] = {q.name: q for q in (
    Quantity("tip_displacement", "vector", "m", "static tip-point displacement, butt frame"),
    Quantity("tip_rotation", "vector", "rad", "static tip rotation vector, butt frame"),
    Quantity("bending_x_1", "scalar", "Hz", "first bending frequency toward the face normal"),
    Quantity("bending_x_2", "scalar", "Hz", "second bending frequency toward the face normal"),
    Quantity("bending_y_1", "scalar", "Hz", "first bending frequency in the toe plane"),
    Quantity("bending_y_2", "scalar", "Hz", "second bending frequency in the toe plane"),
    Quantity("torsion_1", "scalar", "Hz", "first torsion frequency"),
    Quantity("ring_bending_x", "scalar", "Hz", "ring-down frequency of lead/lag (zero crossings)"),
    Quantity("ring_torsion", "scalar", "Hz", "ring-down frequency of twist (zero crossings)"),
    Quantity("ring_torsion_damping", "scalar", "1",
             "damping ratio of the twist ring-down (least-squares fit of one damped mode), "
             "less the numerical damping the backend's declared step adds (ω·dt/2 for a "
             "first-order implicit step): the model's damping as the engine realises it"),
    Quantity("cg_displacement", "vector_series", "m",
             "head CG displacement from its rest position, world axes"),
    Quantity("head_rotation", "rotation_series", "rad",
             "head frame rotation from its rest orientation, world axes"),
    Quantity("omega", "vector_series", "rad/s", "head angular velocity, world axes"),
    Quantity("velocity_cg", "vector_series", "m/s", "head CG velocity, world axes"),
    Quantity("velocity_face_centre", "vector_series", "m/s", "face-centre velocity, world axes"),
    Quantity("lead_lag", "series", "m", "lead (+) / lag (−) of the shaft tip"),
    Quantity("droop", "series", "m", "droop of the shaft tip (negative toe-down)"),
    Quantity("twist", "series", "rad", "twist of the shaft tip (positive closing)"),
    Quantity("linear_momentum", "vector_series", "kg·m/s", "linear momentum of the club"),
    Quantity("angular_momentum", "vector_series", "kg·m²/s",
             "angular momentum of the club about its CoM"),
    # The swing's delivery at impact (docs/conventions.md, "Delivery").
    Quantity("clubhead_speed", "scalar", "m/s", "face-centre speed at impact"),
    Quantity("impact_time", "scalar", "s", "impact time from the top of the backswing"),
    Quantity("velocity_face_centre_at_impact", "vector", "m/s",
             "face-centre velocity at impact, world axes (its direction is the attack angle and "
             "the club path; compared as a vector, since both angles are near zero in a square "
             "swing and a relative budget on them would pass a signal stuck at zero)"),
    Quantity("face_normal_at_impact", "vector", "1",
             "face normal at impact, world axes (its direction is the face angle and the "
             "dynamic loft)"),
    Quantity("dynamic_loft", "scalar", "rad", "dynamic loft at impact"),
    Quantity("dynamic_lie", "scalar", "rad", "dynamic lie at impact"),
    Quantity("lead_lag_at_impact", "scalar", "m", "lead (+) / lag (−) of the shaft at impact"),
    Quantity("droop_at_impact", "scalar", "m", "droop of the shaft at impact (toe-down −)"),
    Quantity("twist_at_impact", "scalar", "rad", "twist of the shaft at impact (closing +)"),
    # The forward twist counterfactual: candidate − baseline at each one's impact.
    Quantity("delta_clubhead_speed", "scalar", "m/s", "change of the clubhead speed at impact"),
    Quantity("delta_impact_time", "scalar", "s", "change of the impact time"),
    Quantity("delta_face_angle", "scalar", "rad", "change of the face angle at impact"),
    Quantity("delta_attack_angle", "scalar", "rad", "change of the attack angle at impact"),
    Quantity("delta_club_path", "scalar", "rad", "change of the club path at impact"),
    Quantity("delta_face_to_path", "scalar", "rad", "change of the face to path at impact"),
    Quantity("delta_impact_toe", "scalar", "m",
             "change of the impact location along the face's toe direction"),
    Quantity("delta_impact_high", "scalar", "m",
             "change of the impact location along the face's upward direction"),
    Quantity("delta_dynamic_loft", "scalar", "rad", "change of the dynamic loft at impact"),
    Quantity("delta_dynamic_lie", "scalar", "rad", "change of the dynamic lie at impact"),
    Quantity("delta_velocity_face_centre_at_impact", "vector", "m/s",
             "change of the face centre's velocity at impact (Δξ at the face, linear), world"),
    Quantity("delta_omega_at_impact", "vector", "rad/s",
             "change of the head's angular velocity at impact (Δξ, angular), world"),
    Quantity("delta_velocity_cg_at_impact", "vector", "m/s",
             "change of the head CG's velocity at impact (Δξ at the CG, linear), world"),
    Quantity("delta_lead_lag_at_impact", "scalar", "m", "change of lead/lag at impact"),
    Quantity("delta_droop_at_impact", "scalar", "m", "change of droop at impact"),
    Quantity("delta_twist_at_impact", "scalar", "rad", "change of twist at impact"),
    Quantity("delta_lead_slope_at_impact", "scalar", "rad",
             "change of the shaft tip's lead slope at impact (the loft the lead bend adds)"),
)}


def _rotation_angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles of R_a R_bᵀ, via atan2(sin, cos): accurate for small angles too (arccos is not)."""
    relative = np.einsum("nij,nkj->nik", a, b)
    cos = (np.trace(relative, axis1=1, axis2=2) - 1.0) / 2.0
    axial = np.stack([relative[:, 2, 1] - relative[:, 1, 2], relative[:, 0, 2] - relative[:, 2, 0],
                      relative[:, 1, 0] - relative[:, 0, 1]], axis=1)
    sin = 0.5 * np.linalg.norm(axial, axis=1)
    return np.arctan2(sin, cos)


def magnitude(kind: str, value) -> float:
    """The scale a relative budget multiplies: |x| (scalar), ‖x‖ (vector), max_t |x| or ‖x‖
    (series), max_t of the rotation angle (rotation series, relative to the rest pose)."""
    x = np.asarray(value, float)
    if kind == "scalar":
        return abs(float(x))
    if kind == "vector":
        return float(np.linalg.norm(x))
    if kind == "series":
        return float(np.abs(x).max())
    if kind == "vector_series":
        return float(np.linalg.norm(x, axis=1).max())
    if kind == "rotation_series":
        return float(_rotation_angles(x, np.broadcast_to(np.eye(3), x.shape)).max())
    raise AnalysisError(f"unknown quantity kind {kind!r}")


def error_and_scale(kind: str, value, reference) -> tuple[float, float, float]:
    """(max-abs error, RMS error, reference scale) of ``value`` against ``reference``."""
    a, b = np.asarray(value, float), np.asarray(reference, float)
    if a.shape != b.shape:
        raise AnalysisError(f"shapes differ: {a.shape} vs {b.shape}")
    if kind in ("scalar", "vector"):
        e = float(np.linalg.norm(np.atleast_1d(a - b)))
        return e, e, magnitude(kind, b)
    if kind == "series":
        d = np.abs(a - b)
    elif kind == "vector_series":
        d = np.linalg.norm(a - b, axis=1)
    elif kind == "rotation_series":
        d = _rotation_angles(a, b)
    else:
        raise AnalysisError(f"unknown quantity kind {kind!r}")
    return float(d.max()), float(np.sqrt(np.mean(d * d))), magnitude(kind, b)
