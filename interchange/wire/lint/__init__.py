"""Physical-consistency lint: findings beyond the schema, with thresholds as data.

:func:`lint` takes a typed model and its wire JSON and returns the findings sorted by
severity, then pointer, then code (a stable order for output and tests).
"""

from __future__ import annotations

from typing import Any

from interchange.wire.lint.findings import SEVERITY_ORDER, Finding
from interchange.wire.lint.fitting_document import lint_fitting_document
from interchange.wire.lint.other_formats import lint_delivery_trajectory, lint_fitting_report, lint_text
from interchange.wire.models import DeliveryTrajectory, FittingDocument, FittingReport

__all__ = ["lint", "Finding", "sort_findings"]


def sort_findings(findings: list[Finding]) -> list[Finding]:
    return sorted(findings, key=lambda f: (SEVERITY_ORDER[f.severity], f.pointer, f.code))


def lint(model: Any, wire_json: Any) -> list[Finding]:
    """All lint findings for a validated document."""
    if isinstance(model, FittingDocument):
        found = lint_fitting_document(model)
    elif isinstance(model, DeliveryTrajectory):
        found = lint_delivery_trajectory(model)
    elif isinstance(model, FittingReport):
        found = lint_fitting_report(model)
    else:
        raise TypeError(f"no lint for {type(model).__name__}")
    return sort_findings(found + lint_text(wire_json))
