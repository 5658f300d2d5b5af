"""What moved between two conformance runs (``interchange compare BASE.mcap NEW.mcap``).

Two runs of the suite — two revisions of the project, two versions of an engine, two club
documents — are matched by scenario, backend and quantity, and three things are reported:

1. **What changed in the inputs**, first: the project's version and git revision, the SHA-256 of
   every input document, scenario and budgets file, each engine's version, settings and planted
   defect, and whether each run finished.
2. **The verdicts**: for every comparison (against an oracle or between engines) its error,
   margin and error/budget ratio in both runs and their change; a comparison that passed and now
   fails, or a new one that fails, is a regression.
3. **The drift**: each engine's own results (scalars, and the trajectories channel by channel)
   between the two runs, against *regression budgets* (:func:`load_regression_budgets`): how much
   a quantity may move between runs that should agree. A move beyond its budget is a
   regression, even when both runs are within their conformance budgets: an engine upgrade that
   shifts a frequency by half its tolerance is news.

New, removed and skipped runs are listed. A run that BASE finished and that NEW lacks, or
that failed in NEW (a ``(run)`` verdict: a blow-up, an engine error, a worker that died), is a
regression, unless removals are declared expected (``allow_removed``: then a run that is missing
is only reported; one that failed still is a regression). Comparisons that disappear from a run
both hold are reported, not judged. A NEW run that did not finish is a regression. The
comparison is a pure function of the two records.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from interchange.conformance.budgets import Budget
from interchange.conformance.record import CHANNEL_UNITS, RunRecord
from interchange.errors import DocumentError, Violation
from interchange.wire.jsonio import read_toml_file
from interchange.wire.validation import schema_violations

__all__ = ["RegressionBudget", "RegressionBudgets", "load_regression_budgets",
           "default_regression_budgets_path", "Drift", "VerdictChange", "InputChange",
           "RunComparison", "compare_runs", "REGRESSION_BUDGETS_VERSION", "verdict_key"]

REGRESSION_BUDGETS_VERSION = "interchange/conformance-regression-budgets/v1"


@dataclass(frozen=True)
class RegressionBudget:
    """How far one quantity of one engine may move between runs (a relative or absolute
    :class:`~interchange.conformance.budgets.Budget` with its measurement and reason)."""

    scenario: str
    quantity: str
    backend: str
    budget: Budget


class RegressionBudgets:
    """The entries of a regression budgets file and the lookup of the one that applies."""

    def __init__(self, entries: list[RegressionBudget], source: str) -> None:
        self.entries, self.source = entries, source

    def find(self, scenario: str, quantity: str, backend: str) -> RegressionBudget | None:
        """The most specific entry: exact scenario, then a named backend, then exact quantity
        (two entries equally specific cannot both match: the loader refuses duplicates)."""
        best, best_rank = None, -1
        for e in self.entries:
            if e.scenario not in ("*", scenario) or e.quantity not in ("*", quantity) \
                    or e.backend not in ("*", backend):
                continue
            rank = 4 * (e.scenario != "*") + 2 * (e.backend != "*") + (e.quantity != "*")
            if rank > best_rank:
                best, best_rank = e, rank
        return best


def default_regression_budgets_path() -> Path:
    return Path(str(resources.files("interchange.conformance")
                    .joinpath("regression_budgets.toml")))


def load_regression_budgets(path: str | Path | None = None) -> RegressionBudgets:
    """Read and check a regression budgets file (schema, one of rel/abs, measured within the
    budget, abs only for one quantity, no duplicates); problems name their JSON pointers."""
    path = Path(path) if path is not None else default_regression_budgets_path()
    data = read_toml_file(path, "regression budgets")
    problems = schema_violations(data, REGRESSION_BUDGETS_VERSION)
    if problems:
        raise DocumentError(str(path), problems)
    entries, seen = [], {}
    for i, item in enumerate(data["budget"]):
        at = f"/budget/{i}"
        if ("rel" in item) == ("abs" in item):
            problems.append(Violation(at, "give exactly one of rel and abs",
                                      sorted(k for k in ("rel", "abs") if k in item)))
            continue
        kind = "rel" if "rel" in item else "abs"
        value, measured = float(item[kind]), float(item["measured"])
        if kind == "abs" and item["quantity"] == "*":
            problems.append(Violation(f"{at}/abs", "an absolute budget needs one quantity (its "
                                      "unit); quantity = \"*\" spans several units", value))
        if measured > value:
            problems.append(Violation(f"{at}/measured", f"exceeds the budget's {kind} = "
                                      f"{value:g}: the entry fails its own measurement",
                                      measured))
        key = (item["scenario"], item["quantity"], item.get("backend", "*"))
        if key in seen:
            problems.append(Violation(at, f"duplicates /budget/{seen[key]} (same scenario, "
                                      "quantity and backend)", list(key)))
        seen[key] = i
        entries.append(RegressionBudget(*key, Budget(kind, value, measured, item["reason"], at)))
    if problems:
        raise DocumentError(str(path), problems)
    return RegressionBudgets(entries, str(path))


def verdict_key(v: dict[str, Any]) -> tuple[str, str, str, str]:
    return (v["scenario"], v["backend"], v["reference"], v["quantity"])


def _ratio(v: dict[str, Any] | None) -> float | None:
    if v is None or v.get("error") is None or not v.get("budget"):
        return None
    return v["error"] / v["budget"]


def _difference(new: Any, base: Any) -> float | None:
    if new is None or base is None:
        return None
    return new - base


@dataclass(frozen=True)
class VerdictChange:
    """One comparison in the two runs. ``status``: passing, fixed, failing (in both),
    regressed (passed, now fails), new, new-failing, removed."""

    key: tuple[str, str, str, str]
    unit: str
    base: dict[str, Any] | None
    new: dict[str, Any] | None

    @property
    def status(self) -> str:
        if self.base is None:
            return "new" if self.new["pass"] else "new-failing"
        if self.new is None:
            return "removed"
        return {(True, True): "passing", (False, True): "fixed", (False, False): "failing",
                (True, False): "regressed"}[(self.base["pass"], self.new["pass"])]

    @property
    def regression(self) -> bool:
        return self.status in ("regressed", "new-failing")

    def to_json(self) -> dict[str, Any]:
        scenario, backend, reference, quantity = self.key

        def get(v: dict[str, Any] | None, k: str) -> Any:
            return None if v is None else v.get(k)
        return {"scenario": scenario, "backend": backend, "reference": reference,
                "quantity": quantity, "unit": self.unit, "status": self.status,
                "regression": self.regression,
                "error": {"base": get(self.base, "error"), "new": get(self.new, "error"),
                          "change": _difference(get(self.new, "error"),
                                                get(self.base, "error"))},
                "margin": {"base": get(self.base, "margin"), "new": get(self.new, "margin"),
                           "change": _difference(get(self.new, "margin"),
                                                 get(self.base, "margin"))},
                "error_over_budget": {"base": _ratio(self.base), "new": _ratio(self.new)},
                "reason": get(self.new if self.new is not None else self.base, "reason")}


@dataclass(frozen=True)
class Drift:
    """How far one engine's quantity moved between the runs, against its regression budget."""

    scenario: str
    backend: str
    quantity: str
    unit: str
    move: float | None
    scale: float | None
    budget: float | None
    passed: bool
    reason: str
    budget_entry: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {"scenario": self.scenario, "backend": self.backend, "quantity": self.quantity,
                "unit": self.unit, "move": self.move, "scale": self.scale,
                "budget": self.budget, "pass": self.passed, "reason": self.reason,
                "budget_entry": self.budget_entry}


@dataclass(frozen=True)
class InputChange:
    """One input that differs between the runs (None: absent in that run)."""

    what: str
    base: Any
    new: Any

    def to_json(self) -> dict[str, Any]:
        return {"what": self.what, "base": self.base, "new": self.new}


@dataclass
class RunComparison:
    """Everything :func:`compare_runs` found, in the order it is reported."""

    base: str
    new: str
    budgets: str
    inputs: list[InputChange]
    runs_new: list[str]
    runs_removed: list[str]
    skipped: dict[str, list[str]]
    verdicts: list[VerdictChange]
    drifts: list[Drift]
    incomplete: list[str] = field(default_factory=list)
    #: Runs BASE finished that NEW lacks are expected (only reported, not regressions).
    removals_allowed: bool = False

    @property
    def regressions(self) -> list[str]:
        """One line per regression, for the report's summary and the exit status."""
        lines = list(self.incomplete)
        if not self.removals_allowed:
            lines += [f"{run}: BASE finished it and NEW does not hold it (a removal; "
                      "--allow-removed if it is expected)" for run in self.runs_removed]
        for c in self.verdicts:
            if c.regression and c.key[3] == "(run)":
                lines.append(f"{'/'.join(c.key[:2])}: the run failed in NEW: "
                             f"{(c.new or {}).get('reason', '')}")
            elif c.regression:
                lines.append(f"{'/'.join(c.key[:2])} vs {c.key[2]}: {c.key[3]} {c.status}")
        for d in self.drifts:
            if not d.passed:
                lines.append(f"{d.scenario}/{d.backend}: {d.quantity} moved: {d.reason}")
        return lines

    @property
    def regressed(self) -> bool:
        return bool(self.regressions)

    def to_json(self) -> dict[str, Any]:
        return {"base": self.base, "new": self.new, "regression_budgets": self.budgets,
                "regressed": self.regressed, "regressions": self.regressions,
                "removals_allowed": self.removals_allowed,
                "input_changes": [c.to_json() for c in self.inputs],
                "runs": {"new": self.runs_new, "removed": self.runs_removed,
                         "skipped": self.skipped},
                "verdicts": [c.to_json() for c in self.verdicts],
                "drift": [d.to_json() for d in self.drifts]}


def _input_changes(base: RunRecord, new: RunRecord) -> list[InputChange]:
    changes = []

    def note(what: str, a: Any, b: Any) -> None:
        if a != b:
            changes.append(InputChange(what, a, b))

    note("interchange version", base.version, new.version)
    note("git revision", base.revision, new.revision)
    for name in sorted(set(base.inputs) | set(new.inputs)):
        note(f"input {name} (SHA-256)", base.inputs.get(name), new.inputs.get(name))
    for name in sorted(set(base.engines) | set(new.engines)):
        a, b = base.engines.get(name, {}), new.engines.get(name, {})
        note(f"engine {name} version", a.get("version"), b.get("version"))
        for key in sorted(set(a.get("settings", {})) | set(b.get("settings", {}))):
            note(f"engine {name} setting {key}", a.get("settings", {}).get(key),
                 b.get("settings", {}).get(key))
        note(f"engine {name} planted defect", a.get("planted_defect"), b.get("planted_defect"))
    for run in [r for r in new.settings if r in base.settings]:
        a, b = base.settings[run], new.settings[run]
        for key in sorted(set(a) | set(b)):
            note(f"run {run} setting {key}", a.get(key), b.get(key))
    note("run complete", base.complete, new.complete)
    return changes


def _verdict_changes(base: RunRecord, new: RunRecord) -> list[VerdictChange]:
    a = {verdict_key(v): v for v in base.verdicts}
    b = {verdict_key(v): v for v in new.verdicts}
    keys = list(dict.fromkeys(list(b) + list(a)))   # NEW's order, then what only BASE had
    return [VerdictChange(k, (b.get(k) or a.get(k)).get("unit", ""), a.get(k), b.get(k))
            for k in keys]


def _move(new: Any, base: Any, quantity: str) -> tuple[float, float]:
    """Largest absolute difference and the larger magnitude of two values or series
    (quaternion series compared with the sign that brings them closest: q and −q are one
    rotation)."""
    a, b = np.asarray(base, float), np.asarray(new, float)
    if quantity == "trajectory/orientation_wxyz" and a.ndim == 2:
        sign = np.where(np.sum(a * b, axis=1) < 0.0, -1.0, 1.0)
        b = b * sign[:, None]
    move = float(np.max(np.abs(a - b))) if a.size else 0.0
    scale = float(max(np.max(np.abs(a)), np.max(np.abs(b)))) if a.size else 0.0
    return move, scale


def _drift(scenario: str, backend: str, quantity: str, unit: str, new: Any, base: Any,
           budgets: RegressionBudgets) -> Drift:
    def failed(reason: str) -> Drift:
        return Drift(scenario, backend, quantity, unit, None, None, None, False, reason)

    if isinstance(base, dict) or isinstance(new, dict):   # {"unavailable": why}
        if isinstance(new, dict) and not isinstance(base, dict):
            return failed(f"no longer measured: {new.get('unavailable')}")
        if isinstance(base, dict) and not isinstance(new, dict):
            return Drift(scenario, backend, quantity, unit, None, None, None, True,
                         f"measured again (BASE could not: {base.get('unavailable')})")
        return Drift(scenario, backend, quantity, unit, None, None, None, True,
                     "measured in neither run")
    if np.shape(new) != np.shape(base):
        return failed(f"shape changed from {list(np.shape(base))} to {list(np.shape(new))}"
                      + (" (the sample grid changed)" if quantity.startswith("trajectory/")
                         else ""))
    move, scale = _move(new, base, quantity)
    found = budgets.find(scenario, quantity, backend)
    if found is None:
        return Drift(scenario, backend, quantity, unit, move, scale, None, False,
                     f"no regression budget in {budgets.source} for this quantity")
    entry = found.budget
    limit = entry.limit(scale)
    passed = bool(move <= limit)
    why = entry.reason if passed else (f"moved {move:.3g} {unit} (of {scale:.3g}), more than "
                                       f"the regression budget {limit:.3g} "
                                       f"({entry.kind} {entry.value:g}, {entry.pointer})")
    return Drift(scenario, backend, quantity, unit, move, scale, limit, passed, why.strip(),
                 entry.pointer)


def _units(record: RunRecord) -> dict[tuple[str, str], str]:
    return {(v["scenario"], v["quantity"]): v.get("unit", "") for v in record.verdicts}


def _drifts(base: RunRecord, new: RunRecord, budgets: RegressionBudgets) -> list[Drift]:
    units = {**_units(base), **_units(new)}
    drifts = []
    for run in new.runs:
        if run not in base.values or run not in new.values:
            continue
        scenario, backend = run.split("/", 1)
        a, b = base.values[run], new.values[run]
        for q in list(dict.fromkeys(list(b) + list(a))):
            unit = units.get((scenario, q), "")
            if q not in b:
                drifts.append(Drift(scenario, backend, q, unit, None, None, None, False,
                                    "no longer in the results"))
            elif q in a:
                drifts.append(_drift(scenario, backend, q, unit, b[q], a[q], budgets))
        ta, tb = base.trajectories.get(run), new.trajectories.get(run)
        if ta is None or tb is None:
            if ta is not None and base.trajectories and new.trajectories:
                drifts.append(Drift(scenario, backend, "trajectory", "", None, None, None,
                                    False, "the trajectory is no longer archived"))
            continue
        for channel, unit in CHANNEL_UNITS.items():
            drifts.append(_drift(scenario, backend, f"trajectory/{channel}", unit,
                                 tb[channel], ta[channel], budgets))
    return drifts


def compare_runs(base: RunRecord, new: RunRecord, budgets: RegressionBudgets | None = None,
                 allow_removed: bool = False) -> RunComparison:
    """What moved from ``base`` to ``new`` (trajectories are compared when both records hold
    them), judged against ``budgets`` (default: the bundled regression budgets).
    ``allow_removed``: runs of ``base`` that ``new`` lacks are expected (module docstring)."""
    budgets = budgets or load_regression_budgets()
    base_runs, new_runs = base.runs, new.runs
    incomplete = [] if new.complete else [f"NEW did not finish: {new.reason or 'incomplete'}"]
    return RunComparison(
        base.source, new.source, budgets.source, _input_changes(base, new),
        [r for r in new_runs if r not in base_runs], [r for r in base_runs if r not in new_runs],
        {"base": base.skipped, "new": new.skipped}, _verdict_changes(base, new),
        _drifts(base, new, budgets), incomplete, allow_removed)
