"""Physical-consistency lint: findings beyond the schema, with thresholds as data.

:func:`lint` takes a typed model and its wire JSON and returns the findings sorted by
severity, then pointer, then code (a stable order for output and tests).
"""

from __future__ import annotations

from typing import Any

from interchange.wire.formats import format_of_model
from interchange.wire.lint.findings import SEVERITY_ORDER, Finding
from interchange.wire.lint.other_formats import lint_text

__all__ = ["lint", "Finding", "sort_findings"]


def sort_findings(findings: list[Finding]) -> list[Finding]:
    return sorted(findings, key=lambda f: (SEVERITY_ORDER[f.severity], f.pointer, f.code))


def lint(model: Any, wire_json: Any) -> list[Finding]:
    """All lint findings for a validated document: its format's lint (the registry's record)
    and the text checks every format shares."""
    return sort_findings(format_of_model(model).lint_findings(model) + lint_text(wire_json))
