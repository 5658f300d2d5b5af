"""A swing run as a ``swing-sim/delivery-trajectory/v1`` document, t = 0 at impact.

Samples are the head CG's position, orientation (head frame H) and twist in the world frame W,
and the shaft's deflection, on the run's sample grid shifted so that impact is t = 0 (earlier
samples negative), ending with the state at impact itself, interpolated between the two samples
that bracket it as the delivery is (linearly; the orientation geodesically); the sample after
impact is dropped. ``extensions.interchange`` records the player, the document, the
impact definition and time, and the sample interval, and (from ``interchange swing``) the
model's generalised coordinates and held inputs (:mod:`interchange.trajectories.coordinates`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from interchange import wire
from interchange.errors import ModelError
from interchange.spatial import matrices_to_quats
from interchange.swing.rig import GOLFER_COORDINATES
from interchange.swing.simulate import SwingRun, interpolate_rotation
from interchange.trajectories.coordinates import coordinates_block
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.player import Player

__all__ = ["swing_trajectory_json", "swing_trajectory", "swing_coordinates", "SWING_WORLD_FRAME"]

SWING_WORLD_FRAME = ("world frame W of docs/conventions.md: Z up, Y along the target line, X to "
                     "the right looking down the target line from behind the ball; origin of the "
                     "player document's golfer frame (mirrored in x for a left-hander)")
_HEAD_FRAME = ("head frame H of docs/conventions.md: origin at the CG, x face normal, z toward the "
               "crown, y = z × x (right-handed for either hand)")


def _impact_rows(run: SwingRun) -> tuple[np.ndarray, int, float]:
    """The samples kept (before impact), the last one's index i and the impact's fraction w of
    the interval (t_i, t_{i+1}] (a fixed horizon: w = 1)."""
    keep = run.time_s < run.impact_time_s - 1e-12
    i = int(keep.sum()) - 1
    w = (run.impact_time_s - run.time_s[i]) / (run.time_s[i + 1] - run.time_s[i])
    return keep, i, float(w)


def _with_impact(run: SwingRun, values: np.ndarray) -> np.ndarray:
    """``values`` on the trajectory's samples: those kept, then the impact (interpolated)."""
    keep, i, w = _impact_rows(run)
    return np.vstack([values[keep], (1.0 - w) * values[i] + w * values[i + 1]])


def swing_coordinates(run: SwingRun, document: FittingDocument, player: Player,
                      segments: int) -> dict[str, Any]:
    """The run's generalised coordinates on the trajectory's samples, with the torques held
    over each interval (:mod:`interchange.trajectories.coordinates`)."""
    keep, i, _w = _impact_rows(run)
    return coordinates_block(_with_impact(run, run.positions), _with_impact(run, run.velocities),
                             run.inputs_nm[:i + 1], list(GOLFER_COORDINATES), document, player,
                             segments)


def swing_trajectory_json(run: SwingRun, player_id: str, document: str,
                          coordinates: dict[str, Any] | None = None) -> dict[str, Any]:
    """The run's trajectory as wire JSON (not yet validated); ``coordinates``
    (:func:`swing_coordinates`) go into ``extensions.interchange``. A run that recorded only
    its impact (``SwingOptions.record = "impact"``) has no trajectory to give."""
    if run.options.record != "all":
        raise ModelError(f"this swing recorded only its impact (record = "
                         f"{run.options.record!r}): it has no trajectory; swing it with "
                         "record = 'all'")
    keep, i, w = _impact_rows(run)
    times = np.append(run.time_s[keep] - run.impact_time_s, 0.0)

    def with_impact(values: np.ndarray) -> np.ndarray:
        return _with_impact(run, values)

    rotations = np.concatenate([run.rotation[keep],
                                [interpolate_rotation(run.rotation[i], run.rotation[i + 1], w)]])
    quats = matrices_to_quats(rotations)
    deflection = with_impact(run.deflection)
    samples = [{"time_seconds": float(t), "position_world_m": p, "orientation_quaternion_wxyz": q,
                "twist_se3": {"angular_velocity_rad_s": omega, "linear_velocity_m_s": v},
                "shaft_deflection_mm": {"lead_lag": float(d[0] * 1e3),
                                        "droop": float(d[1] * 1e3),
                                        "twist_deg": float(np.degrees(d[2]))}}
               for t, p, q, omega, v, d in zip(times, with_impact(run.cg).tolist(), quats.tolist(),
                                           with_impact(run.omega).tolist(),
                                           with_impact(run.v_cg).tolist(), deflection,
                                           strict=True)]
    return {
        "wire_version": "swing-sim/delivery-trajectory/v1",
        "engine_metadata": {"source_backend": f"{run.backend} {run.version}",
                            "interchange_compatibility": [run.backend],
                            "integrator": run.settings.integrator,
                            "time_step_seconds": run.settings.time_step_s},
        "reference_frames": {"world": SWING_WORLD_FRAME, "clubhead": _HEAD_FRAME},
        "trajectory_samples": samples,
        "extensions": {"interchange": {"scenario": "swing", "player": player_id,
                                       "document": document, "impact": run.impact_kind,
                                       "impact_time_from_top_s": run.impact_time_s,
                                       "sample_s": run.options.sample_s,
                                       "time_origin": "impact",
                                       **({"generalised_coordinates": coordinates}
                                          if coordinates is not None else {})}},
    }


def swing_trajectory(run: SwingRun, player_id: str, document: str,
                     coordinates: dict[str, Any] | None = None) -> DeliveryTrajectory:
    """The validated delivery-trajectory document of a swing run."""
    return wire.from_json(swing_trajectory_json(run, player_id, document, coordinates),
                          f"<swing/{run.backend}>")
