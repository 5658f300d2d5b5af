"""Run scenarios on backends, compute the oracle's answers, and judge every comparison.

For each scenario: build the club for each backend, run the scenario's procedure, collect the
compared quantities; compute the oracle's values; then compare each backend with the oracle and
each pair of backends with each other (the later backend against the earlier), quantity by
quantity, within the budgets. The time spent inside the engines (stepping and settling) is
measured separately so that the runner's own overhead can be reported.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from itertools import combinations
from typing import Any

import numpy as np

from backends.base import NumericalSettings, Plant, get_backend
from conformance import oracles
from conformance.budgets import Budgets
from conformance.procedures import (decay_damping_ratio, modal_response, static_response,
                                    zero_crossing_frequency_hz)
from conformance.quantities import QUANTITIES, error_and_scale
from conformance.scenario import Scenario
from conformance.trajectory import Recording, record, resample
from interchange.club_model import DEFAULT_DAMPING_ALPHA_S, build_club_model
from interchange.rigs import CantileverRig, DrivenRig, FreeVibrationRig

__all__ = ["RunOutput", "Verdict", "run_one", "oracle_values", "compare"]


@dataclass(frozen=True, eq=False)
class RunOutput:
    scenario: str
    backend: str
    version: str
    settings: NumericalSettings
    values: dict[str, Any]
    recording: Recording | None
    engine_time_s: float
    wall_time_s: float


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

    @staticmethod
    def failed_run(scenario: str, backend: str, reason: str) -> "Verdict":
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
                "margin": self.margin, "pass": self.passed, "reason": self.reason}


class _Timed:
    """Forwards to a plant, adding the wall time of its stepping calls to ``engine_s``."""

    _STEPPING = frozenset({"advance_to", "settle"})

    def __init__(self, plant: Plant) -> None:
        self._plant, self.engine_s = plant, 0.0

    def __getattr__(self, name: str):
        attr = getattr(self._plant, name)
        if name not in self._STEPPING:
            return attr

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return attr(*args, **kwargs)
            finally:
                self.engine_s += time.perf_counter() - start
        return timed


def _rig(scenario: Scenario):
    if scenario.rig == "cantilever":
        return CantileverRig(scenario.clamp_m)
    if scenario.rig == "free_vibration":
        return FreeVibrationRig(scenario.clamp_m)
    return DrivenRig(scenario.document.grip.length_m)


def _from_recording(rec: Recording, quantities: tuple[str, ...]) -> dict[str, Any]:
    values: dict[str, Any] = {}
    for q in quantities:
        if q == "orientation":
            values[q] = rec.rotation
        elif q == "ring_bending_x":
            values[q] = zero_crossing_frequency_hz(rec.time_s, rec.lead_lag)
        elif q == "ring_torsion":
            values[q] = zero_crossing_frequency_hz(rec.time_s, rec.twist)
        elif q == "ring_torsion_damping":
            values[q] = decay_damping_ratio(rec.time_s, rec.twist)
        else:
            values[q] = getattr(rec, q)
    return values


def run_one(scenario: Scenario, backend_name: str, segment_poses: bool = True) -> RunOutput:
    """Run one scenario on one backend (``segment_poses`` records every segment's pose too)."""
    start = time.perf_counter()
    backend = get_backend(backend_name)
    rig = _rig(scenario)
    model = build_club_model(scenario.document, segments=scenario.segments, root_m=rig.root_m)
    plant = _Timed(backend.build(model, rig))
    recording = None
    if scenario.procedure == "static":
        r = static_response(plant, scenario.tip_force_n, scenario.tip_torque_nm)
        all_values = {"tip_displacement": r.tip_displacement_m, "tip_rotation": r.tip_rotation_rad,
                      "lead_lag": r.deflection.lead_lag_m, "droop": r.deflection.droop_m,
                      "twist": r.deflection.twist_rad}
        values = {q: all_values[q] for q in scenario.quantities}
    elif scenario.procedure == "modal":
        m = modal_response(plant, backend_name)
        all_values = {"bending_x_1": m.bending_x_hz[0], "bending_x_2": m.bending_x_hz[1],
                      "bending_y_1": m.bending_y_hz[0], "bending_y_2": m.bending_y_hz[1],
                      "torsion_1": m.torsion_hz[0]}
        values = {q: all_values[q] for q in scenario.quantities}
    elif scenario.procedure == "free_vibration":
        static_response(plant, scenario.tip_force_n, scenario.tip_torque_nm)
        plant.set_tip_load(np.zeros(3), np.zeros(3))
        origin = plant.time_s
        recording = record(plant, origin + scenario.sample_times_s(), segments=segment_poses,
                           momentum=_wants_momentum(scenario))
        recording = _shift(recording, origin)
        values = _from_recording(recording, scenario.quantities)
    else:  # driven: grip torque τ = rate · t, held over each sample interval
        plant.reset()
        rate = scenario.grip_torque_rate_nm_s

        def hold(p):
            p.set_grip_load(np.zeros(3), rate * p.time_s)
        recording = record(plant, scenario.sample_times_s(), before_step=hold,
                           segments=segment_poses, momentum=_wants_momentum(scenario))
        values = _from_recording(recording, scenario.quantities)
    return RunOutput(scenario.name, backend.name, backend.version(), plant.settings, values,
                     recording, plant.engine_s, time.perf_counter() - start)


def _wants_momentum(scenario: Scenario) -> bool:
    return bool({"linear_momentum", "angular_momentum"} & set(scenario.quantities))


def _shift(rec: Recording, origin: float) -> Recording:
    return replace(rec, time_s=rec.time_s - origin)


_ORACLE_CACHE: dict[tuple, tuple[str, dict[str, Any]] | None] = {}


def oracle_values(scenario: Scenario) -> tuple[str, dict[str, Any]] | None:
    """(reference name, quantity → value) of the scenario's oracle, or None (memoised: the FE
    solution of one document and clamp serves every scenario that uses it)."""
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
        times = scenario.sample_times_s()
        k = np.rint(times / scenario.sample_interval_s)
        impulse = (scenario.sample_interval_s ** 2 * k * (k - 1) / 2.0)[:, None] \
            * scenario.grip_torque_rate_nm_s[None, :]
        return "oracle:momentum", {"linear_momentum": np.zeros((len(times), 3)),
                                   "angular_momentum": impulse}
    return None


def _judge(scenario: Scenario, backend: str, reference: str, quantity: str, value, ref_value,
           budgets: Budgets, backends: tuple[str, ...], against: str) -> Verdict:
    q = QUANTITIES[quantity]
    error, rms, scale = error_and_scale(q.kind, value, ref_value)
    budget = budgets.find(scenario.name, quantity, backends, against)
    if budget is None:
        return Verdict(scenario.name, backend, reference, quantity, q.unit, error, rms, scale,
                       None, False, f"no budget in {budgets.source} for this comparison")
    limit = budget.limit(scale)
    return Verdict(scenario.name, backend, reference, quantity, q.unit, error, rms, scale, limit,
                   bool(error <= limit), budget.reason)


def compare(scenario: Scenario, outputs: list[RunOutput], budgets: Budgets) -> list[Verdict]:
    """Verdicts against the oracle (where it has the quantity) and between backend pairs."""
    verdicts: list[Verdict] = []
    oracle = oracle_values(scenario)
    for out in outputs:
        if oracle is None:
            break
        reference, values = oracle
        for q in scenario.quantities:
            if q in values:
                verdicts.append(_judge(scenario, out.backend, reference, q, out.values[q],
                                       values[q], budgets, (out.backend,), "oracle"))
    for first, second in combinations(outputs, 2):
        values = second.values
        if first.recording is not None and second.recording is not None:
            # Put the second backend on the first's grid (identity when the grids agree).
            values = _from_recording(resample(second.recording, first.recording.time_s),
                                     scenario.quantities)
        for q in scenario.quantities:
            verdicts.append(_judge(scenario, second.backend, first.backend, q, values[q],
                                   first.values[q], budgets, (first.backend, second.backend),
                                   "backend"))
    return verdicts
