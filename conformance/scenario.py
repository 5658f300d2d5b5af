"""Conformance scenarios as data: TOML files in ``conformance/scenarios/`` (or given paths).

Each file is checked against ``schemas/conformance-scenario.v1.schema.json`` and then for
consistency (the rig fits the procedure, the quantities exist and the procedure produces them,
the loads and sampling a procedure needs are given); problems are reported with the file and
JSON pointer.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from interchange import wire
from interchange.club.candidates import with_head_mass, with_tip_stiffness
from interchange.conformance.quantities import QUANTITIES
from interchange.errors import DocumentError, InterchangeError, UsageError, Violation
from interchange.wire.jsonio import read_toml_file
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.player import Player
from interchange.wire.validation import schema_violations

__all__ = ["Scenario", "load_scenario", "default_scenarios", "scenario_names",
           "SCENARIO_VERSION"]

SCENARIO_VERSION = "interchange/conformance-scenario/v1"

_RIG_OF = {"static": {"cantilever"}, "modal": {"cantilever"},
           "free_vibration": {"free_vibration"}, "driven": {"driven"}, "swing": {"swing"},
           "counterfactual": {"swing"}}
#: The swing's delivery at impact (scalars) and its trajectories up to ``duration_s``.
SWING_QUANTITIES = {"clubhead_speed", "impact_time", "velocity_face_centre_at_impact",
                    "face_normal_at_impact", "dynamic_loft", "dynamic_lie",
                    "lead_lag_at_impact", "droop_at_impact", "twist_at_impact",
                    "cg_displacement", "velocity_cg", "omega", "lead_lag", "droop", "twist"}
#: The forward twist counterfactual's changes at impact, candidate − baseline.
COUNTERFACTUAL_QUANTITIES = {"delta_clubhead_speed", "delta_impact_time", "delta_face_angle",
                             "delta_attack_angle", "delta_club_path", "delta_face_to_path",
                             "delta_impact_toe", "delta_impact_high",
                             "delta_dynamic_loft", "delta_dynamic_lie",
                             "delta_velocity_face_centre_at_impact", "delta_omega_at_impact",
                             "delta_velocity_cg_at_impact", "delta_lead_lag_at_impact",
                             "delta_droop_at_impact", "delta_twist_at_impact",
                             "delta_lead_slope_at_impact"}
_PRODUCES = {
    "static": {"tip_displacement", "tip_rotation", "lead_lag", "droop", "twist"},
    "modal": {"bending_x_1", "bending_x_2", "bending_y_1", "bending_y_2", "torsion_1"},
    "free_vibration": {"cg_displacement", "head_rotation", "omega", "velocity_cg",
                       "velocity_face_centre", "lead_lag", "droop", "twist", "ring_bending_x",
                       "ring_torsion", "ring_torsion_damping", "linear_momentum",
                       "angular_momentum"},
    "driven": {"cg_displacement", "head_rotation", "omega", "velocity_cg", "velocity_face_centre",
               "lead_lag", "droop", "twist", "linear_momentum", "angular_momentum"},
    "swing": SWING_QUANTITIES,
    "counterfactual": COUNTERFACTUAL_QUANTITIES,
}
_ORACLE_FOR = {"static": {"fe_static", "none"}, "modal": {"fe_modal", "none"},
               "free_vibration": {"fe_modal", "none"}, "driven": {"momentum", "none"},
               "swing": {"none"}, "counterfactual": {"none"}}


@dataclass(frozen=True, eq=False)
class Scenario:
    name: str
    description: str
    source: str
    document_ref: str
    document: FittingDocument
    document_bytes: bytes
    rig: str
    clamp_m: float
    segments: int
    procedure: str
    oracle: str
    quantities: tuple[str, ...]
    tip_force_n: np.ndarray
    tip_torque_nm: np.ndarray
    grip_torque_rate_nm_s: np.ndarray
    duration_s: float
    sample_interval_s: float
    #: The step a fixed-step backend runs this scenario at when its declared step is longer
    #: (None: every backend at its declared step).
    fixed_step_s: float | None = None
    #: The swing rig's player (None for the club rigs) and its file's bytes.
    player: Player | None = None
    player_bytes: bytes = b""
    #: The counterfactual's candidate club (the document with the declared changes), the
    #: changes themselves and the release event.
    candidate: FittingDocument | None = None
    candidate_changes: dict[str, float] | None = None
    release: str = "top"

    def sample_times_s(self) -> np.ndarray:
        """The common time grid: interval, 2·interval, …, duration."""
        n = int(round(self.duration_s / self.sample_interval_s))
        return np.arange(1, n + 1) * self.sample_interval_s


def _bundled_or_file(ref: str, base: Path, source: str, pointer: str) -> tuple[Any, bytes]:
    if ref.startswith("example:"):
        name = ref.split(":", 1)[1]
        item = resources.files("interchange.wire.examples").joinpath(name)
        if not item.is_file():
            raise DocumentError(source, [Violation(pointer, "no such bundled example", ref)])
        raw = item.read_bytes()
        return wire.loads(raw.decode("utf-8"), ref), raw
    path = base / ref
    if not path.is_file():
        raise DocumentError(source, [Violation(pointer, "no such file", str(path))])
    return wire.load(path), path.read_bytes()


def _player(ref: str, base: Path, source: str) -> tuple[Player, bytes]:
    model, raw = _bundled_or_file(ref, base, source, "/player")
    if not isinstance(model, Player):
        raise DocumentError(source, [Violation("/player", "must be a player document", ref)])
    return model, raw


def _document(ref: str, base: Path, source: str) -> tuple[FittingDocument, bytes]:
    model, raw = _bundled_or_file(ref, base, source, "/document")
    if not isinstance(model, FittingDocument):
        raise DocumentError(source, [Violation("/document", "must be a fitting document", ref)])
    return model, raw


def _check(data: dict[str, Any]) -> list[Violation]:
    problems = []
    procedure = data["procedure"]
    if data["rig"] not in _RIG_OF[procedure]:
        problems.append(Violation("/rig", f"procedure {procedure!r} runs on rig "
                                          f"{' or '.join(sorted(_RIG_OF[procedure]))}",
                                  data["rig"]))
    if data["oracle"] not in _ORACLE_FOR[procedure]:
        problems.append(Violation("/oracle", "must be one of "
                                  + ", ".join(sorted(_ORACLE_FOR[procedure])), data["oracle"]))
    for i, q in enumerate(data["quantities"]):
        if q not in QUANTITIES:
            problems.append(Violation(f"/quantities/{i}", "unknown quantity; known: "
                                      + ", ".join(QUANTITIES), q))
        elif q not in _PRODUCES[procedure]:
            problems.append(Violation(f"/quantities/{i}", f"not produced by procedure "
                                      f"{procedure!r}", q))
    if procedure in ("swing", "counterfactual") and "player" not in data:
        problems.append(Violation("/player", f"required by procedure {procedure!r}", None))
    if (procedure == "counterfactual") != ("candidate" in data):
        problems.append(Violation("/candidate", "required by procedure 'counterfactual' and "
                                  "only there", data.get("candidate")))
    if "release" in data and procedure != "counterfactual":
        problems.append(Violation("/release", "only for procedure 'counterfactual'",
                                  data["release"]))
    if procedure in ("free_vibration", "driven", "swing", "counterfactual"):
        for key in ("duration_s", "sample_interval_s"):
            if key not in data:
                problems.append(Violation(f"/{key}", "required by a dynamic procedure", None))
    if procedure == "driven" and "grip_torque_rate_nm_s" not in data:
        problems.append(Violation("/grip_torque_rate_nm_s", "required by procedure 'driven'",
                                  None))
    if "duration_s" in data and "sample_interval_s" in data \
            and data["duration_s"] / data["sample_interval_s"] > 1e6:
        problems.append(Violation("/sample_interval_s", "gives more than 1 000 000 samples over "
                                  "duration_s", data["sample_interval_s"]))
    if "fixed_step_s" in data and "sample_interval_s" in data:
        ratio = data["sample_interval_s"] / data["fixed_step_s"]
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            problems.append(Violation("/fixed_step_s", "must divide sample_interval_s into "
                                      "whole steps (engines count time in steps)",
                                      data["fixed_step_s"]))
    if data["rig"] not in ("driven", "swing") and "clamp_mm" not in data:
        problems.append(Violation("/clamp_mm", "required by a clamped rig", None))
    return problems


def load_scenario(path: str | Path) -> Scenario:
    """Read and check one scenario file."""
    path = Path(path)
    data = read_toml_file(path, "scenario")
    problems = schema_violations(data, SCENARIO_VERSION) or _check(data)
    if problems:
        raise DocumentError(str(path), problems)
    doc, raw = _document(data["document"], path.parent, str(path))
    player, player_raw = (_player(data["player"], path.parent, str(path)) if "player" in data
                          else (None, b""))
    candidate = (_candidate(doc, data["candidate"], str(path)) if "candidate" in data
                 else None)
    zeros = [0.0, 0.0, 0.0]
    return Scenario(
        name=data["name"], description=data["description"], source=str(path),
        document_ref=data["document"], document=doc, document_bytes=raw, rig=data["rig"],
        clamp_m=float(data.get("clamp_mm", 0.0)) / 1e3, segments=int(data["segments"]),
        procedure=data["procedure"], oracle=data["oracle"],
        quantities=tuple(data["quantities"]),
        tip_force_n=np.array(data.get("tip_force_n", zeros), float),
        tip_torque_nm=np.array(data.get("tip_torque_nm", zeros), float),
        grip_torque_rate_nm_s=np.array(data.get("grip_torque_rate_nm_s", zeros), float),
        duration_s=float(data.get("duration_s", 0.0)),
        sample_interval_s=float(data.get("sample_interval_s", 0.0)),
        fixed_step_s=float(data["fixed_step_s"]) if "fixed_step_s" in data else None,
        player=player, player_bytes=player_raw, candidate=candidate,
        candidate_changes=dict(data["candidate"]) if "candidate" in data else None,
        release=data.get("release", "top"))


def _candidate(doc: FittingDocument, changes: dict[str, float], source: str) -> FittingDocument:
    """The scenario's document with the declared changes (interchange/club/candidates.py)."""
    try:
        if "head_mass_delta_g" in changes:
            doc = with_head_mass(doc, changes["head_mass_delta_g"])
        if "tip_ei_scale" in changes:
            doc = with_tip_stiffness(doc, changes["tip_ei_scale"], changes["tip_from_butt_mm"])
    except InterchangeError as exc:
        raise DocumentError(source, [Violation("/candidate", str(exc), changes)]) from None
    return doc


def _bundled_dir() -> Path:
    return Path(str(resources.files("interchange.conformance").joinpath("scenarios")))


def scenario_names() -> list[str]:
    """Names of the bundled scenarios, in run order."""
    order = ["static_tip_load", "modes", "free_vibration", "torsion_ring", "driven_torque",
             "swing", "counterfactual"]
    found = sorted(p.stem for p in _bundled_dir().glob("*.toml"))
    return [n for n in order if n in found] + [n for n in found if n not in order]


def default_scenarios(names: list[str] | None = None) -> list[Scenario]:
    """The bundled scenarios (all, or those named); a name may also be a path to a file."""
    chosen = names or scenario_names()
    out = []
    repeated = sorted({n for n in chosen if chosen.count(n) > 1})
    if repeated:
        raise UsageError(f"scenario {', '.join(repeated)} named more than once")
    for name in chosen:
        path = Path(name)
        if path.suffix == ".toml":  # a file of the user's: missing or bad is an input error
            if not path.is_file():
                raise InterchangeError(f"{path}: no such scenario file")
            out.append(load_scenario(path))
            continue
        bundled = _bundled_dir() / f"{name}.toml"
        if not bundled.is_file():
            raise UsageError(f"unknown scenario {name!r}; bundled: "
                             f"{', '.join(scenario_names())} (or a path to a .toml file)")
        out.append(load_scenario(bundled))
    return out
