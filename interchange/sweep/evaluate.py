"""One sweep task (a point in one engine), as a worker runs it: the candidate club built from the
baseline by the point's changes, swung with the baseline swing's torques held (the forward twist
counterfactual, released at the top), and the row of results.

A task carries everything it needs as bytes and plain values (it is pickled to a Dask worker);
its key is the SHA-256 of those inputs and of the interchange and engine versions, which is what
the resume cache files results under. The baseline swing is computed once per worker process and
engine (memoised by its inputs' hash). Any failure — an invalid candidate, a blow-up, an engine
error — becomes a ``failed`` row with its message; nothing but an interrupt escapes.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from typing import Any

from interchange.sweep.spec import APPLY_ORDER
from interchange.sweep.table import FACTORS

__all__ = ["Task", "task_key", "evaluate_task", "candidate_document", "engine_versions"]

#: The counterfactual's release, fixed for every sweep.
RELEASE = "top"


@dataclass(frozen=True)
class Task:
    point: int
    engine: str
    #: (name, kind, value, from_butt_mm, to_butt_mm) per parameter, in the spec's order.
    changes: tuple[tuple[str, str, Any, float, float | None], ...]
    labels: dict[str, Any]
    baseline_bytes: bytes
    player_bytes: bytes
    shaft_bytes: bytes | None
    segments: int | None
    outputs: tuple[str, ...]
    versions: dict[str, str] = field(default_factory=dict)
    key: str = ""


def task_key(task: Task) -> str:
    """SHA-256 of what a task's row depends on: the documents, the changes, the engine and
    its version, the segments, the outputs and interchange's version."""
    from interchange.wire import canonical_json

    digest = hashlib.sha256()
    for part in (task.baseline_bytes, task.player_bytes, task.shaft_bytes or b""):
        digest.update(hashlib.sha256(part).digest())
    digest.update(canonical_json.dumps({
        "engine": task.engine, "changes": [list(c) for c in task.changes],
        "segments": task.segments, "outputs": list(task.outputs), "release": RELEASE,
        "versions": task.versions}).encode("utf-8"))
    return digest.hexdigest()


def engine_versions(engines: tuple[str, ...]) -> dict[str, str]:
    """interchange's and each engine's version, as a worker has them."""
    from interchange._version import __version__
    from interchange.backends.base import get_backend

    out = {"interchange": __version__}
    for name in engines:
        try:
            out[name] = get_backend(name).version()
        except Exception as exc:  # reported in every row of that engine
            out[name] = f"unavailable: {exc}"
    return out


def candidate_document(baseline, task: Task):
    """The baseline with the task's changes, applied in :data:`APPLY_ORDER`."""
    from interchange import wire
    from interchange.club import candidates

    doc = baseline
    by_kind = {kind: [c for c in task.changes if c[1] == kind] for kind in APPLY_ORDER}
    for kind in APPLY_ORDER:
        for _name, _, value, start, end in by_kind[kind]:
            if kind == "shaft":
                doc = candidates.with_shaft_from(doc, wire.loads(task.shaft_bytes.decode(), value))
            elif kind == "length_delta_mm":
                doc = candidates.with_length_delta(doc, value)
            elif kind == "ei_scale":
                doc = candidates.with_ei_section_scale(doc, value, start, end)
            elif kind == "head_mass_delta_g":
                doc = candidates.with_head_mass(doc, value)
            else:
                doc = candidates.with_hosel_setting(doc, value["setting_id"],
                                                    value["loft_delta_deg"],
                                                    value["lie_delta_deg"],
                                                    value["face_angle_delta_deg"])
    return doc


_BASELINES: dict[tuple, Any] = {}


def _baseline_case(task: Task, baseline, player):
    from interchange.counterfactual.case import swing_case
    from interchange.swing.api import SWING_SEGMENTS

    key = (task.engine, hashlib.sha256(task.baseline_bytes).hexdigest(),
           hashlib.sha256(task.player_bytes).hexdigest(), task.segments)
    if key not in _BASELINES:
        _BASELINES[key] = swing_case(baseline, player, task.engine,
                                     task.segments or SWING_SEGMENTS)
    return _BASELINES[key]


def _results(task: Task) -> dict[str, float]:
    from interchange import wire
    from interchange.ball.atmosphere import air
    from interchange.ball.contact_data import default_contact_data
    from interchange.ball.shot import fly, swing_shot
    from interchange.counterfactual.forward import forward_counterfactual
    from interchange.errors import InterchangeError

    baseline = wire.loads(task.baseline_bytes.decode("utf-8"), "<baseline>")
    player = wire.loads(task.player_bytes.decode("utf-8"), "<player>")
    try:
        candidate = candidate_document(baseline, task)
    except InterchangeError as exc:
        raise InterchangeError(f"invalid candidate: {exc}") from None
    case = _baseline_case(task, baseline, player)
    result = forward_counterfactual(case, candidate, RELEASE)
    b, c = result.baseline, result.candidate
    d, db = c.delivery, b.delivery
    si: dict[str, float] = {}
    if "delivery" in task.outputs:
        lead, droop, twist = (float(x) for x in c.deflection_at_impact)
        si.update(clubhead_speed_m_s=d.clubhead_speed_m_s, impact_time_s=c.impact_time_s,
                  attack_angle_deg=d.attack_angle_rad, club_path_deg=d.club_path_rad,
                  face_angle_deg=d.face_angle_rad, face_to_path_deg=d.face_to_path_rad,
                  dynamic_loft_deg=d.dynamic_loft_rad, dynamic_lie_deg=d.dynamic_lie_rad,
                  impact_toe_mm=d.impact_toe_m, impact_high_mm=d.impact_high_m,
                  lead_lag_at_impact_mm=lead, droop_at_impact_mm=droop,
                  twist_at_impact_deg=twist)
    if "counterfactual" in task.outputs:
        si.update(
            delta_clubhead_speed_m_s=d.clubhead_speed_m_s - db.clubhead_speed_m_s,
            delta_impact_time_s=c.impact_time_s - b.impact_time_s,
            delta_attack_angle_deg=d.attack_angle_rad - db.attack_angle_rad,
            delta_club_path_deg=d.club_path_rad - db.club_path_rad,
            delta_face_angle_deg=d.face_angle_rad - db.face_angle_rad,
            delta_face_to_path_deg=d.face_to_path_rad - db.face_to_path_rad,
            delta_dynamic_loft_deg=d.dynamic_loft_rad - db.dynamic_loft_rad,
            delta_dynamic_lie_deg=d.dynamic_lie_rad - db.dynamic_lie_rad,
            delta_twist_at_impact_deg=float(c.deflection_at_impact[2]
                                            - b.deflection_at_impact[2]))
    if {"launch", "carry"} & set(task.outputs):
        contact = default_contact_data()
        shot = swing_shot(candidate, c, contact)
        if "launch" in task.outputs:
            launch = shot.launch
            si.update(ball_speed_m_s=launch.ball_speed_m_s,
                      launch_angle_deg=launch.launch_angle_rad,
                      launch_direction_deg=launch.launch_direction_rad,
                      spin_rpm=launch.spin_rad_s, spin_axis_tilt_deg=launch.spin_axis_tilt_rad)
        if "carry" in task.outputs:
            flight = fly(shot.impact.ball_velocity_m_s, shot.impact.ball_spin_rad_s, air(),
                         contact).result
            si.update(carry_m=float(flight.carry_m[0]), lateral_m=float(flight.lateral_m[0]),
                      peak_height_m=float(flight.peak_height_m[0]),
                      flight_time_s=float(flight.flight_time_s[0]))
    out = {}
    for name, value in si.items():
        value = float(value) * FACTORS[name]
        if not math.isfinite(value):
            raise InterchangeError(f"{name} is not finite ({value}): the swing blew up")
        out[name] = value
    return out


def evaluate_task(task: Task) -> dict[str, Any]:
    """The task's row (:mod:`interchange.sweep.table`): its results, or ``failed`` with the
    error. BLAS runs on one thread, as in ``conform``, so rows do not depend on the worker."""
    from interchange.conformance.runner import describe_failure
    from interchange.processes import one_blas_thread

    row: dict[str, Any] = {"point": task.point, "engine": task.engine, "status": "ok",
                           "error": "", "input_sha256": task.key,
                           "engine_version": task.versions.get(task.engine, ""), **task.labels}
    try:
        with one_blas_thread():
            row.update(_results(task))
    except Exception as exc:
        row.update(status="failed", error=describe_failure(exc))
    return row
