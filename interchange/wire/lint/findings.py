"""Lint findings as data: code, severity, pointer, message, and measured/expected/unit."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from interchange.errors import Violation

__all__ = ["Finding", "Severity", "Category", "from_violation", "SEVERITY_ORDER"]

Severity = Literal["error", "warning", "info"]
Category = Literal["schema", "physics", "rule", "text"]
SEVERITY_ORDER = {"error": 0, "warning": 1, "info": 2}


@dataclass(frozen=True)
class Finding:
    """One lint result. ``pointer`` is the JSON pointer of the field it concerns."""

    code: str
    severity: Severity
    pointer: str
    message: str
    category: Category = "physics"
    measured: float | None = None
    expected: float | None = None
    unit: str | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"code": self.code, "severity": self.severity,
                               "pointer": self.pointer, "message": self.message,
                               "category": self.category}
        for key in ("measured", "expected", "unit"):
            value = getattr(self, key)
            if value is not None:
                out[key] = value
        return out


def from_violation(v: Violation, code: str = "SCHEMA") -> Finding:
    """A schema or cross-field violation as an error finding."""
    return Finding(code=code, severity="error", pointer=v.pointer,
                   message=f"{v.constraint} (found {v.value!r})", category="schema")
