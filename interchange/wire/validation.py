"""Validation of parsed documents: JSON Schema first, then cross-field constraints.

The schemas (``schemas/*.json``, Draft 2020-12) hold every constraint JSON Schema can state.
The few it cannot — strictly increasing stations within the shaft length, unit quaternions
within a tolerance, increasing sample times, unique references — are checked here, after the
schema passes, and reported the same way: a :class:`~interchange.errors.Violation` with the JSON
pointer of the offending field, the constraint and the value found.
"""

from __future__ import annotations

import functools
import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema

from interchange.errors import Violation
from interchange.wire.jsonio import pointer_join

__all__ = ["QUATERNION_NORM_TOLERANCE", "schema_for", "schema_violations", "SCHEMA_FILES",
           "fitting_document_rules", "delivery_trajectory_rules", "fitting_report_rules"]

#: |‖q‖ − 1| allowed for a wire quaternion. Four printed decimals per component (as in the
#: article's example) put the norm within 1e-4 of 1; 1e-3 leaves room for that and nothing that
#: changes a rotation visibly (1e-3 of norm is < 0.06° of angle after normalisation).
QUATERNION_NORM_TOLERANCE = 1e-3

#: Schema file of every document kind the project validates: the wire formats (registered by
#: :func:`interchange.wire.formats.register`) and the project's own internal documents.
SCHEMA_FILES: dict[str, str] = {
    "interchange/head-manifest/v1": "head-manifest.v1.schema.json",
    "interchange/conformance-scenario/v1": "conformance-scenario.v1.schema.json",
    "interchange/conformance-budgets/v1": "conformance-budgets.v1.schema.json",
    "interchange/conformance-comparison/v1": "conformance-comparison.v1.schema.json",
    "interchange/conformance-result/v1": "conformance-result.v1.schema.json",
    "foxglove.FrameTransform": "foxglove-frame-transform.schema.json",
}


def _schema_text(name: str) -> str:
    """A schema file's text: from the installed package (``interchange.schemas``, where a wheel
    puts the top-level ``schemas/`` directory) or, when ``interchange`` is imported from a
    source tree (a checkout on ``sys.path``, e.g. ``python -m interchange`` run in the clone
    after a non-editable install, which the checkout then shadows), from that tree's
    ``schemas/`` beside the package."""
    try:
        return resources.files("interchange.schemas").joinpath(name).read_text(encoding="utf-8")
    except ModuleNotFoundError:
        source_tree = Path(__file__).resolve().parents[2] / "schemas"
        return (source_tree / name).read_text(encoding="utf-8")


@functools.cache
def schema_for(wire_version: str) -> dict[str, Any]:
    """The JSON Schema of a wire version (see :func:`_schema_text` for where it is read)."""
    return json.loads(_schema_text(SCHEMA_FILES[wire_version]))


@functools.cache
def _validator(wire_version: str) -> jsonschema.Draft202012Validator:
    schema = schema_for(wire_version)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _pointer(path) -> str:
    pointer = ""
    for token in path:
        pointer = pointer_join(pointer, token)
    return pointer


_BOUND_WORDS = {"minimum": "≥", "exclusiveMinimum": ">", "maximum": "≤", "exclusiveMaximum": "<"}


def _violations_of(error: jsonschema.ValidationError) -> list[Violation]:
    base = _pointer(error.absolute_path)
    kind, expected, found = error.validator, error.validator_value, error.instance
    if kind == "required":
        missing = [name for name in expected if isinstance(found, dict) and name not in found]
        return [Violation(pointer_join(base, name), "required field is missing", None)
                for name in missing]
    if kind == "additionalProperties":
        allowed = set(error.schema.get("properties", {}))
        extra = [name for name in found if name not in allowed]
        return [Violation(pointer_join(base, name),
                          "unknown field (not in the schema; vendor data belongs in /extensions)",
                          found[name]) for name in extra]
    if kind in _BOUND_WORDS:
        constraint = f"must be {_BOUND_WORDS[kind]} {expected}"
    elif kind == "type":
        constraint = f"must be of type {expected}"
    elif kind == "const":
        constraint = f"must be {expected!r}"
    elif kind == "enum":
        constraint = "must be one of " + ", ".join(repr(v) for v in expected)
    elif kind == "minItems":
        constraint = f"must have at least {expected} item(s)"
    elif kind == "maxItems":
        constraint = f"must have at most {expected} item(s)"
    elif kind == "minLength":
        constraint = "must not be empty"
    elif kind == "pattern":
        constraint = f"must match the pattern {expected}"
    elif kind == "uniqueItems":
        constraint = "items must be unique"
    else:
        constraint = error.message
    return [Violation(base, constraint, found)]


def schema_violations(document: Any, wire_version: str) -> list[Violation]:
    """Every schema violation of ``document``, sorted by pointer for stable output."""
    found: list[Violation] = []
    for error in _validator(wire_version).iter_errors(document):
        found.extend(_violations_of(error))
    unique = {(v.pointer, v.constraint): v for v in found}
    return sorted(unique.values(), key=lambda v: (v.pointer, v.constraint))


# ----------------------------------------------------------------- cross-field constraints

def fitting_document_rules(doc: dict[str, Any]) -> list[Violation]:
    out: list[Violation] = []
    shaft = doc["shaft"]
    length = shaft["total_length_mm"]
    previous = None
    for i, sample in enumerate(shaft["ei_profile_samples"]):
        s = sample["station_from_butt_mm"]
        pointer = f"/shaft/ei_profile_samples/{i}/station_from_butt_mm"
        if previous is not None and not s > previous:
            out.append(Violation(pointer, f"stations must be strictly increasing (previous "
                                          f"station is {previous} mm)", s))
        if s > length:
            out.append(Violation(pointer, f"station must lie within the shaft length "
                                          f"(≤ total_length_mm = {length} mm)", s))
        previous = s
    if not shaft["balance_point_from_butt_mm"] < length:
        out.append(Violation("/shaft/balance_point_from_butt_mm",
                             f"must be < total_length_mm = {length} mm",
                             shaft["balance_point_from_butt_mm"]))
    if shaft["cut_mass_grams"] > shaft["raw_mass_grams"]:
        out.append(Violation("/shaft/cut_mass_grams",
                             f"must be ≤ raw_mass_grams = {shaft['raw_mass_grams']} g "
                             "(cutting removes material)", shaft["cut_mass_grams"]))
    if not doc["grip"]["length_mm"] < length:
        out.append(Violation("/grip/length_mm", f"must be < total_length_mm = {length} mm",
                             doc["grip"]["length_mm"]))
    return out


def delivery_trajectory_rules(doc: dict[str, Any]) -> list[Violation]:
    out: list[Violation] = []
    previous = None
    for i, sample in enumerate(doc["trajectory_samples"]):
        t = sample["time_seconds"]
        if previous is not None and not t > previous:
            out.append(Violation(f"/trajectory_samples/{i}/time_seconds",
                                 f"times must be strictly increasing (previous is {previous} s)",
                                 t))
        previous = t
        q = sample["orientation_quaternion_wxyz"]
        norm = math.sqrt(sum(c * c for c in q))
        if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
            out.append(Violation(f"/trajectory_samples/{i}/orientation_quaternion_wxyz",
                                 f"must be a unit quaternion (|‖q‖ − 1| ≤ "
                                 f"{QUATERNION_NORM_TOLERANCE}; ‖q‖ = {norm:.6g})", q))
    return out


def fitting_report_rules(doc: dict[str, Any]) -> list[Violation]:
    out: list[Violation] = []
    seen: dict[str, int] = {}
    for i, candidate in enumerate(doc["candidate_comparison"]):
        ref = candidate["club_config_ref"]
        if ref in seen:
            out.append(Violation(f"/candidate_comparison/{i}/club_config_ref",
                                 f"must be unique (also used by candidate {seen[ref]})", ref))
        seen.setdefault(ref, i)
    return out
