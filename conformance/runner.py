"""Run scenarios on backends, compute the oracle's answers, and judge every comparison.

For each scenario: build the club for each backend, run the scenario's procedure, collect the
compared quantities; compute the oracle's values; then compare each backend with the oracle and
each pair of backends with each other (the later backend against the earlier), quantity by
quantity, within the budgets. :func:`run_suite` does this for many scenarios and backends and
turns every failure — a blow-up, an engine error, a quantity that cannot be measured, a bug —
into a failed verdict that carries its message; nothing but an interrupt escapes it. The time
spent inside the engines (stepping and settling) is measured separately so that the runner's own
overhead can be reported.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any

import numpy as np

from interchange.backends.base import NumericalSettings, declared_settings, get_backend
from interchange.club.model import DEFAULT_DAMPING_ALPHA_S, ClubModel, build_club_model
from interchange.club.plant import ClubPlant as Plant
from interchange.club.plant import build_plant, declared_club_settings, head_pose_from_tip
from interchange.club.rigs import CantileverRig, DrivenRig, FreeVibrationRig, Rig
from interchange.conformance.budgets import Budgets
from interchange.conformance.defects import Defect
from interchange.conformance.procedures import (
    decay_damping_ratio,
    drive,
    modal_response,
    release,
    static_response,
    zero_crossing_frequency_hz,
)
from interchange.conformance.quantities import QUANTITIES, error_and_scale, magnitude
from interchange.conformance.scenario import Scenario
from interchange.conformance.trajectory import Recording, resample
from interchange.counterfactual.case import swing_case
from interchange.counterfactual.forward import forward_counterfactual
from interchange.errors import AnalysisError, InterchangeError
from interchange.oracles import club_answers as oracles
from interchange.oracles.momentum import held_torque_ramp_momentum
from interchange.processes import sigint_deferred
from interchange.spatial import RigidTransform
from interchange.swing.delivery import face_normal_in_world
from interchange.swing.rig import swing_club_model, swing_tree
from interchange.swing.simulate import BALL, SwingOptions, run_swing
from interchange.swing.trajectory import swing_trajectory_json

__all__ = ["RunOutput", "Verdict", "Unavailable", "SuiteRun", "run_one", "run_suite",
           "oracle_values", "compare", "scenario_settings", "rest_head_pose",
           "planned_comparisons", "describe_failure", "run_safely"]


@dataclass(frozen=True)
class Unavailable:
    """A quantity a run could not produce, and why (becomes a failed verdict)."""

    reason: str


@dataclass(frozen=True, eq=False)
class RunOutput:
    scenario: str
    backend: str
    version: str
    settings: NumericalSettings
    values: dict[str, Any]
    recording: Recording | None
    rest_pose: RigidTransform
    engine_time_s: float
    wall_time_s: float
    defect: str | None = None
    #: A run that writes its own delivery-trajectory document (the swing: t = 0 at impact) has
    #: it here instead of a recording.
    trajectory: dict[str, Any] | None = None


@dataclass(frozen=True)
class Verdict:
    scenario: str
    backend: str
    reference: str
    quantity: str
    unit: str
    error: float | None
    rms: float | None
    scale: float | None
    budget: float | None
    passed: bool
    reason: str
    #: JSON pointer of the budget entry that judged it (None: no entry, or the run failed).
    budget_entry: str | None = None

    @staticmethod
    def failed_run(scenario: str, backend: str, reason: str) -> Verdict:
        """The verdict of a run that did not produce results (a blow-up, an engine error)."""
        return Verdict(scenario, backend, "-", "(run)", "", None, None, None, None, False, reason)

    @property
    def margin(self) -> float | None:
        if self.budget is None or self.error is None:
            return None
        return self.budget - self.error

    def to_json(self) -> dict[str, Any]:
        return {"scenario": self.scenario, "backend": self.backend, "reference": self.reference,
                "quantity": self.quantity, "unit": self.unit, "error": self.error,
                "rms": self.rms, "scale": self.scale, "budget": self.budget,
                "margin": self.margin, "pass": self.passed, "reason": self.reason,
                "budget_entry": self.budget_entry}


def describe_failure(exc: BaseException) -> str:
    """A failure's message for a verdict: the project's own errors as they are, anything else
    with its type (it is a bug in interchange or an engine, and says so)."""
    if isinstance(exc, InterchangeError):
        return str(exc)
    return f"unexpected {type(exc).__name__}: {exc} (a bug in interchange or the engine)"


class _Timed:
    """Forwards to a plant, adding the wall time of its stepping calls to ``clock[0]``."""

    _STEPPING = frozenset({"advance_to", "settle"})

    def __init__(self, plant: Plant, clock: list[float]) -> None:
        self._plant, self._clock = plant, clock

    def __getattr__(self, name: str):
        attr = getattr(self._plant, name)
        if name not in self._STEPPING:
            return attr

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return attr(*args, **kwargs)
            finally:
                self._clock[0] += time.perf_counter() - start
        return timed


def _rig(scenario: Scenario) -> Rig:
    if scenario.rig == "cantilever":
        return CantileverRig(scenario.clamp_m)
    if scenario.rig == "free_vibration":
        return FreeVibrationRig(scenario.clamp_m)
    return DrivenRig(scenario.document.grip.length_m)


def scenario_settings(scenario: Scenario, declared: NumericalSettings) -> NumericalSettings:
    """The settings a backend runs ``scenario``'s dynamics with: its declared ones, except that
    a fixed-step backend whose step is longer than the scenario's ``fixed_step_s`` takes that."""
    step = scenario.fixed_step_s
    if step is None or declared.variable_step or declared.time_step_s <= step:
        return declared
    return declared.with_time_step(step)


def rest_head_pose(model: ClubModel) -> RigidTransform:
    """The head frame of the undeformed club (all spring angles 0, butt frame = world)."""
    return head_pose_from_tip(model, RigidTransform(np.eye(3), np.array([0.0, 0.0,
                                                                         model.length_m])))


def _series(q: str, rec: Recording, rest: RigidTransform) -> Any:
    if q == "cg_displacement":
        return rec.position - rest.translation
    if q == "head_rotation":
        return np.einsum("nij,kj->nik", rec.rotation, rest.rotation)
    return getattr(rec, q)


def _ring_value(q: str, rec: Recording, settings: NumericalSettings) -> float:
    if q == "ring_bending_x":
        return zero_crossing_frequency_hz(rec.time_s, rec.lead_lag)
    if q == "ring_torsion":
        return zero_crossing_frequency_hz(rec.time_s, rec.twist)
    # ring_torsion_damping: the model's damping as the engine realises it, i.e. the fitted ζ
    # less the share the declared step adds (ω·dt/2 for a first-order implicit step), so that
    # engines at different steps compare like with like and a missing damping model fails.
    omega = 2.0 * np.pi * zero_crossing_frequency_hz(rec.time_s, rec.twist)
    return decay_damping_ratio(rec.time_s, rec.twist) - settings.step_damping_ratio(omega)


def _is_series(q: str) -> bool:
    return QUANTITIES[q].kind.endswith("series")


def _measured(compute: Callable[[], Any]) -> Any:
    try:
        value = compute()
    except Exception as exc:  # a quantity that cannot be measured fails its own verdict
        return Unavailable(describe_failure(exc))
    return value


def _from_recording(rec: Recording, quantities: tuple[str, ...], rest: RigidTransform,
                    settings: NumericalSettings | None = None) -> dict[str, Any]:
    """The scenario's quantities from a recording (only the time series without ``settings``,
    which the ring-down measurements need)."""
    values: dict[str, Any] = {}
    for q in quantities:
        if _is_series(q):
            values[q] = _measured(lambda q=q: _series(q, rec, rest))
        elif settings is not None:
            values[q] = _measured(lambda q=q: _ring_value(q, rec, settings))
    return values


def run_one(scenario: Scenario, backend_name: str, segment_poses: bool = True,
            defect: Defect | None = None) -> RunOutput:
    """Run one scenario on one backend (``segment_poses`` records every segment's pose too;
    ``defect`` plants a deliberately broken model or plant,
    :mod:`interchange.conformance.defects`)."""
    start = time.perf_counter()
    backend = get_backend(backend_name)
    if scenario.procedure == "swing":
        return _run_swing(scenario, backend, defect, start)
    if scenario.procedure == "counterfactual":
        return _run_counterfactual(scenario, backend, defect, start)
    rig = _rig(scenario)
    model = build_club_model(scenario.document, segments=scenario.segments, root_m=rig.root_m)
    built = defect.model(model) if defect is not None else model
    clock = [0.0]

    def plant(settings: NumericalSettings) -> Plant:
        p = build_plant(backend, built, rig, settings)
        return _Timed(defect.plant(p) if defect is not None else p, clock)

    declared = declared_club_settings(backend, built, rig)
    settings = scenario_settings(scenario, declared)
    rest = rest_head_pose(model)
    recording = None
    momentum = bool({"linear_momentum", "angular_momentum"} & set(scenario.quantities))
    if scenario.procedure == "static":
        r = static_response(plant(declared), scenario.tip_force_n, scenario.tip_torque_nm)
        values = {"tip_displacement": r.tip_displacement_m, "tip_rotation": r.tip_rotation_rad,
                  "lead_lag": r.deflection.lead_lag_m, "droop": r.deflection.droop_m,
                  "twist": r.deflection.twist_rad}
    elif scenario.procedure == "modal":
        m = modal_response(plant(declared), backend_name)
        values = {"bending_x_1": m.bending_x_hz[0], "bending_x_2": m.bending_x_hz[1],
                  "bending_y_1": m.bending_y_hz[0], "bending_y_2": m.bending_y_hz[1],
                  "torsion_1": m.torsion_hz[0]}
    elif scenario.procedure == "free_vibration":
        # The static shape is found at the declared step (it does not depend on the step) and
        # released on a plant at the scenario's step when that differs.
        settle_plant = plant(declared)
        shape = static_response(settle_plant, scenario.tip_force_n,
                                scenario.tip_torque_nm).joint_angles_rad
        run_plant = settle_plant if settings == declared else plant(settings)
        recording = release(run_plant, shape, scenario.sample_times_s(),
                            segments=segment_poses, momentum=momentum)
        values = _from_recording(recording, scenario.quantities, rest, settings)
    else:  # driven: grip torque τ = rate · t, held over each sample interval
        rate = scenario.grip_torque_rate_nm_s
        recording = drive(plant(settings), lambda t: (np.zeros(3), rate * t),
                          scenario.sample_times_s(), segments=segment_poses, momentum=momentum)
        values = _from_recording(recording, scenario.quantities, rest, settings)
    values = {q: values[q] for q in scenario.quantities}
    return RunOutput(scenario.name, backend.name, backend.version(), settings, values,
                     recording, rest, clock[0], time.perf_counter() - start,
                     defect.name if defect is not None else None)


def _run_swing(scenario: Scenario, backend, defect: Defect | None, start: float) -> RunOutput:
    """The player's swing to impact: the delivery (scalars) and the trajectories on the sample
    grid up to ``duration_s`` (the same grid in every engine: the swing samples at
    ``sample_interval_s`` from the top). A defect changes the tree (golfer defects) or the club
    model; the harness's plant defects do not apply to the swing."""
    doc = scenario.document
    model = swing_club_model(doc, scenario.segments)
    built = defect.model(model) if defect is not None else model
    tree = swing_tree(scenario.player, built)
    settings = scenario_settings(scenario, declared_settings(backend, tree))
    options = SwingOptions(sample_s=scenario.sample_interval_s, impact=BALL)
    began = time.perf_counter()
    run = run_swing(backend, scenario.player, built, doc.head.nominal_loft_rad, options,
                    settings, tree_edit=defect.tree if defect is not None else None)
    simulated = time.perf_counter() - began
    d = run.delivery
    grid = scenario.sample_times_s()
    if run.time_s[-1] < grid[-1]:
        raise AnalysisError(f"impact at {run.impact_time_s:.4f} s comes before the compared "
                            f"span ends ({grid[-1]:g} s): shorten duration_s")
    rows = np.searchsorted(run.time_s, grid - 1e-12)
    series = {"cg_displacement": run.cg[rows] - run.cg[0], "velocity_cg": run.v_cg[rows],
              "omega": run.omega[rows], "lead_lag": run.deflection[rows, 0],
              "droop": run.deflection[rows, 1], "twist": run.deflection[rows, 2]}
    lead, droop, twist = run.deflection_at_impact
    values = {**series, "clubhead_speed": d.clubhead_speed_m_s, "impact_time": run.impact_time_s,
              "velocity_face_centre_at_impact": run.v_face_centre_at_impact,
              "face_normal_at_impact": face_normal_in_world(run.rotation_at_impact,
                                                            doc.head.nominal_loft_rad),
              "dynamic_loft": d.dynamic_loft_rad,
              "dynamic_lie": d.dynamic_lie_rad, "lead_lag_at_impact": float(lead),
              "droop_at_impact": float(droop), "twist_at_impact": float(twist)}
    values = {q: values[q] for q in scenario.quantities}
    trajectory = swing_trajectory_json(run, scenario.player.metadata.player_id,
                                       scenario.document_ref)
    return RunOutput(scenario.name, backend.name, backend.version(), settings, values, None,
                     RigidTransform.identity(), simulated, time.perf_counter() - start,
                     defect.name if defect is not None else None, trajectory)


def _run_counterfactual(scenario: Scenario, backend, defect: Defect | None,
                        start: float) -> RunOutput:
    """The forward twist counterfactual of the scenario's candidate against its document, with
    the player's torques held (interchange/counterfactual/forward.py): the changes at impact.
    A defect changes the club models (both), the tree, or the candidate's swap."""
    doc, candidate_doc = scenario.document, scenario.candidate
    base_model = swing_club_model(doc, scenario.segments)
    cand_model = swing_club_model(candidate_doc, scenario.segments)
    if defect is not None:
        base_model, cand_model = defect.model(base_model), defect.model(cand_model)
        cand_model = defect.candidate(base_model, cand_model)
    tree_edit = defect.tree if defect is not None else None
    settings = scenario_settings(scenario, declared_settings(
        backend, swing_tree(scenario.player, base_model)))
    options = SwingOptions(sample_s=scenario.sample_interval_s, impact=BALL)
    began = time.perf_counter()
    case = swing_case(doc, scenario.player, backend.name, scenario.segments, options, settings,
                      scenario.document_ref, tree_edit=tree_edit, model=base_model)
    result = forward_counterfactual(case, candidate_doc, scenario.release, cand_model)
    simulated = time.perf_counter() - began
    b, c = result.baseline, result.candidate
    db, dc = b.delivery, c.delivery
    values = {
        "delta_clubhead_speed": dc.clubhead_speed_m_s - db.clubhead_speed_m_s,
        "delta_impact_time": c.impact_time_s - b.impact_time_s,
        "delta_face_angle": dc.face_angle_rad - db.face_angle_rad,
        "delta_attack_angle": dc.attack_angle_rad - db.attack_angle_rad,
        "delta_club_path": dc.club_path_rad - db.club_path_rad,
        "delta_face_to_path": dc.face_to_path_rad - db.face_to_path_rad,
        "delta_impact_toe": dc.impact_toe_m - db.impact_toe_m,
        "delta_impact_high": dc.impact_high_m - db.impact_high_m,
        "delta_dynamic_loft": dc.dynamic_loft_rad - db.dynamic_loft_rad,
        "delta_dynamic_lie": dc.dynamic_lie_rad - db.dynamic_lie_rad,
        "delta_velocity_face_centre_at_impact": c.v_face_centre_at_impact
        - b.v_face_centre_at_impact,
        "delta_omega_at_impact": c.omega_at_impact - b.omega_at_impact,
        "delta_velocity_cg_at_impact": c.v_cg_at_impact - b.v_cg_at_impact,
        "delta_lead_lag_at_impact": float(c.deflection_at_impact[0] - b.deflection_at_impact[0]),
        "delta_droop_at_impact": float(c.deflection_at_impact[1] - b.deflection_at_impact[1]),
        "delta_twist_at_impact": float(c.deflection_at_impact[2] - b.deflection_at_impact[2]),
        "delta_lead_slope_at_impact": c.lead_slope_at_impact_rad - b.lead_slope_at_impact_rad,
    }
    values = {q: values[q] for q in scenario.quantities}
    trajectory = swing_trajectory_json(c, scenario.player.metadata.player_id,
                                       f"{scenario.document_ref} (candidate: "
                                       f"{json.dumps(scenario.candidate_changes, sort_keys=True)})")
    return RunOutput(scenario.name, backend.name, backend.version(), settings, values, None,
                     RigidTransform.identity(), simulated, time.perf_counter() - start,
                     defect.name if defect is not None else None, trajectory)


_ORACLE_CACHE: dict[tuple, tuple[str, dict[str, Any]] | None] = {}


def oracle_values(scenario: Scenario) -> tuple[str, dict[str, Any]] | None:
    """(reference name, quantity → value) of the scenario's oracle, or None (memoised: the FE
    solution of one document and clamp serves every scenario that uses it). The damping
    ratio is the model's, α ω / 2, which each run's measurement is reduced to (the fitted ζ
    less its declared step's ω·dt/2)."""
    key = (scenario.document_bytes, scenario.oracle, scenario.clamp_m,
           tuple(scenario.tip_force_n), tuple(scenario.tip_torque_nm),
           tuple(scenario.grip_torque_rate_nm_s), scenario.duration_s,
           scenario.sample_interval_s)
    if key not in _ORACLE_CACHE:
        _ORACLE_CACHE[key] = _oracle_values(scenario)
    return _ORACLE_CACHE[key]


def _oracle_values(scenario: Scenario) -> tuple[str, dict[str, Any]] | None:
    doc = scenario.document
    if scenario.oracle == "fe_static":
        a = oracles.fe_static(doc, scenario.clamp_m, scenario.tip_force_n, scenario.tip_torque_nm)
        d = a.deflection(doc.shaft.total_length_m, doc.metadata.handedness)
        values = {"tip_displacement": a.tip_displacement_m, "tip_rotation": a.tip_rotation_rad,
                  "lead_lag": d.lead_lag_m, "droop": d.droop_m, "twist": d.twist_rad}
        return "oracle:fe_static", values
    if scenario.oracle == "fe_modal":
        a = oracles.fe_modal(doc, scenario.clamp_m)
        values = {"bending_x_1": a.bending_x_hz[0], "bending_x_2": a.bending_x_hz[1],
                  "bending_y_1": a.bending_y_hz[0], "bending_y_2": a.bending_y_hz[1],
                  "torsion_1": a.torsion_hz[0], "ring_bending_x": a.bending_x_hz[0],
                  "ring_torsion": a.torsion_hz[0],
                  # ζ = α ω / 2 of the model's stiffness-proportional damping
                  "ring_torsion_damping": DEFAULT_DAMPING_ALPHA_S * np.pi * a.torsion_hz[0]}
        return "oracle:fe_modal", values
    if scenario.oracle == "momentum":
        linear, angular = held_torque_ramp_momentum(scenario.sample_times_s(),
                                                    scenario.sample_interval_s,
                                                    scenario.grip_torque_rate_nm_s)
        return "oracle:momentum", {"linear_momentum": linear, "angular_momentum": angular}
    return None


def _judge(scenario: Scenario, backend: str, reference: str, quantity: str, value, ref_value,
           budgets: Budgets, backends: tuple[str, ...], against: str) -> Verdict:
    q = QUANTITIES[quantity]
    failed = [(who, v.reason) for who, v in ((backend, value), (reference, ref_value))
              if isinstance(v, Unavailable)]
    if failed:
        reason = "; ".join(f"{who} could not produce it: {why}" for who, why in failed)
        return Verdict(scenario.name, backend, reference, quantity, q.unit, None, None, None,
                       None, False, reason)
    try:
        error, rms, scale = error_and_scale(q.kind, value, ref_value)
        if against == "backend":  # symmetric: the verdict must not depend on --backends order
            scale = max(scale, magnitude(q.kind, value))
    except Exception as exc:
        return Verdict(scenario.name, backend, reference, quantity, q.unit, None, None, None,
                       None, False, describe_failure(exc))
    try:
        budget = budgets.find(scenario.name, quantity, backends, against)
    except InterchangeError as exc:  # ambiguous entries: the budgets file must say which
        return Verdict(scenario.name, backend, reference, quantity, q.unit, error, rms, scale,
                       None, False, str(exc))
    if budget is None:
        return Verdict(scenario.name, backend, reference, quantity, q.unit, error, rms, scale,
                       None, False, f"no budget in {budgets.source} for this comparison")
    limit = budget.limit(scale)
    return Verdict(scenario.name, backend, reference, quantity, q.unit, error, rms, scale, limit,
                   bool(error <= limit), budget.reason, budget.pointer)


def compare(scenario: Scenario, outputs: list[RunOutput], budgets: Budgets) -> list[Verdict]:
    """Verdicts against the oracle (where it has the quantity) and between backend pairs."""
    verdicts: list[Verdict] = []
    try:
        oracle = oracle_values(scenario)
    except Exception as exc:  # an oracle that fails fails every comparison against it
        oracle = ("oracle:" + scenario.oracle, {q: Unavailable(describe_failure(exc))
                                                for q in scenario.quantities})
    for out in outputs:
        if oracle is None:
            break
        reference, values = oracle
        for q in scenario.quantities:
            if q in values:
                verdicts.append(_judge(scenario, out.backend, reference, q, out.values[q],
                                       values[q], budgets, (out.backend,), "oracle"))
    for first, second in combinations(outputs, 2):
        values = dict(second.values)
        if first.recording is not None and second.recording is not None:
            # Put the second backend's series on the first's grid (identity when they agree).
            resampled = _measured(lambda first=first, second=second: _from_recording(
                resample(second.recording, first.recording.time_s), scenario.quantities,
                second.rest_pose))
            if isinstance(resampled, Unavailable):
                resampled = {q: resampled for q in scenario.quantities if _is_series(q)}
            values.update(resampled)
        for q in scenario.quantities:
            verdicts.append(_judge(scenario, second.backend, first.backend, q, values[q],
                                   first.values[q], budgets, (first.backend, second.backend),
                                   "backend"))
    return verdicts


def planned_comparisons(scenarios: list[Scenario], backends: int) -> int:
    """How many comparisons a run of ``scenarios`` on ``backends`` engines makes (no engine
    needed: the oracle's answers, memoised, say what it covers)."""
    total = 0
    for s in scenarios:
        oracle = oracle_values(s)
        covered = len(set(s.quantities) & set(oracle[1] if oracle else ()))
        total += backends * covered + backends * (backends - 1) // 2 * len(s.quantities)
    return total


def run_safely(scenario: Scenario, backend: str, segment_poses: bool = False,
               defect: Defect | None = None) -> RunOutput | Verdict:
    """:func:`run_one`, or the failed ``(run)`` verdict of whatever it raised."""
    try:
        return run_one(scenario, backend, segment_poses=segment_poses, defect=defect)
    except Exception as exc:
        return Verdict.failed_run(scenario.name, backend, describe_failure(exc))


def _expected_cost(scenario: Scenario, backend: str) -> float:
    """A rough ordering of runs by their cost (only the order in which parallel workers take
    them depends on it, never a result): the span simulated, twice for a counterfactual (two
    swings), three times on an engine that resolves time (error-controlled or microsecond
    steps; measured 2-10x a first-order engine's time, docs/conformance.md)."""
    span = scenario.duration_s or 0.0
    if scenario.procedure == "counterfactual":
        span *= 2.0
    settings = get_backend(backend).default_settings
    return span * (3.0 if settings.variable_step or settings.time_step_s < 1e-5 else 1.0)


@dataclass
class SuiteRun:
    """What :func:`run_suite` produced: every verdict, every output, and the runs skipped
    because a backend does not declare a scenario's capability."""

    verdicts: list[Verdict] = field(default_factory=list)
    outputs: list[RunOutput] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)


def run_suite(scenarios: list[Scenario], backends: list[str], budgets: Budgets, *,
              segment_poses: bool = False, defects: dict[str, Defect] | None = None,
              on_start: Callable[[Scenario, str], None] | None = None,
              on_output: Callable[[Scenario, RunOutput, list[int]], None] | None = None,
              on_verdicts: Callable[[list[Verdict], list[int], str], None] | None = None,
              jobs: int = 1) -> SuiteRun:
    """Every scenario on every backend, judged. ``defects`` plants a defect in the backends it
    names. A run that raises becomes a failed ``(run)`` verdict with the message; only
    ``KeyboardInterrupt`` (and other non-``Exception`` signals) propagate. ``jobs`` > 1 runs
    them in that many worker processes (:mod:`interchange.conformance.parallel`).

    The callbacks stream the work as it finishes, each with its canonical ``position`` (a list
    of integers; sorting by it gives the plan's order): ``on_output(scenario, output,
    position)`` for each finished run, ``on_verdicts(verdicts, position, scenario_name)`` for
    a failed run's verdict and for a scenario's comparisons once all its runs are in.
    ``on_start(scenario, backend)`` is called as each run finishes. The returned verdicts and
    outputs are in the plan's order whatever ``jobs``. On ``KeyboardInterrupt`` the runs that
    had finished are still passed to the callbacks before it propagates."""
    from interchange.conformance.parallel import RunPool
    from interchange.processes import one_blas_thread

    suite = SuiteRun()
    defects = defects or {}
    wanted: dict[int, list[str]] = {}
    for index, scenario in enumerate(scenarios):
        wanted[index] = []
        for name in backends:
            if scenario.procedure in get_backend(name).capabilities:
                wanted[index].append(name)
            else:
                suite.skipped.append(f"{scenario.name} skipped on {name}: the backend does "
                                     f"not declare the {scenario.procedure!r} capability")
    got: dict[tuple[int, str], RunOutput | Verdict] = {}
    judged: dict[int, list[Verdict]] = {}

    def take(key: tuple[int, str], out: RunOutput | Verdict) -> None:
        with sigint_deferred():  # a block reaches the archive whole, or not at all
            _take(key, out)

    def _take(key: tuple[int, str], out: RunOutput | Verdict) -> None:
        index, name = key
        scenario = scenarios[index]
        got[key] = out
        if on_start is not None:
            on_start(scenario, name)
        position = [index, backends.index(name)]
        if isinstance(out, Verdict):
            if on_verdicts is not None:
                on_verdicts([out], position, scenario.name)
        elif on_output is not None:
            on_output(scenario, out, position)
        if all((index, n) in got for n in wanted[index]):
            outputs = [got[(index, n)] for n in wanted[index]]
            judged[index] = compare(scenario, [o for o in outputs if isinstance(o, RunOutput)],
                                    budgets)
            if on_verdicts is not None:
                on_verdicts(judged[index], [index, len(backends)], scenario.name)

    with one_blas_thread(), RunPool(jobs, segment_poses) as pool:
        runs = [(index, name) for index in wanted for name in wanted[index]]
        if jobs > 1:  # the longest first, so that no worker starts a long run last
            runs.sort(key=lambda run: -_expected_cost(scenarios[run[0]], run[1]))
        for index, name in runs:
            pool.submit(index, scenarios[index], name, defects.get(name))
        for index in [i for i in wanted if not wanted[i]]:  # nothing passes by omission
            scenario = scenarios[index]
            judged[index] = [Verdict.failed_run(
                scenario.name, "-", f"no backend of this run declares the "
                                    f"{scenario.procedure!r} capability")]
            if on_verdicts is not None:
                on_verdicts(judged[index], [index, len(backends)], scenario.name)
        try:
            for key, out in pool.finished():
                take(key, out)
        except KeyboardInterrupt:
            for key, out in pool.finished_now():
                take(key, out)
            raise
    for index in range(len(scenarios)):
        for name in wanted[index]:
            out = got[(index, name)]
            if isinstance(out, Verdict):
                suite.verdicts.append(out)
            else:
                suite.outputs.append(out)
        suite.verdicts.extend(judged[index])
    return suite
