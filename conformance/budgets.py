"""Tolerance budgets: a versioned, schema-checked TOML file of (scenario, quantity, backend,
versus, against) → a relative *or* an absolute tolerance, the error measured when it was set,
and the reason. The bundled file is ``conformance/budgets.toml``.

An error e against a reference of magnitude s passes when e ≤ rel · s (a relative entry) or
e ≤ abs (an absolute entry, in the quantity's SI unit). A backend slot (``backend``, and
``versus`` for the other engine of a pair) names an engine, a *class* of engines declared in the
file's ``classes`` table (any of its members: the first-order implicit steppers, the engines
that resolve the dynamics in time), or ``*``. The most specific entry applies: an exact scenario
beats '*', then the backend slots (an engine counts 2, a class 1), then an exact quantity; a
comparison with no matching entry fails, with "no budget" as the reason, so nothing passes by
omission.

Budgets that can fail (checked when the file is loaded, with the entry's JSON pointer):

* every entry records ``measured``, the worst error of the comparisons it covers when it was
  set, in its own terms (error/scale for a relative entry, the error for an absolute one), and
  the budget lies between ``measured`` and ``max_factor`` × ``measured`` (``max_factor`` ≤ 10,
  stated in the file): a budget is sized from a measurement, not from a wish;
* a relative budget is < 1, so a signal stuck at zero (error = scale) always fails it;
* an absolute budget names one quantity: ``quantity = "*"`` spans quantities of different
  units, which one absolute number cannot bound.

:func:`budget_usage` reports, after a run, the worst error each entry actually judged, so that a
stale ``measured`` or an entry nothing exercises is visible (``interchange conform
--budget-report``; ``tests/test_conform_all.py`` asserts it for the bundled file).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from interchange.errors import DocumentError, InterchangeError, Violation
from interchange.wire.jsonio import read_toml_file
from interchange.wire.validation import schema_violations

if TYPE_CHECKING:
    from interchange.conformance.runner import Verdict

__all__ = ["Budget", "BudgetEntry", "Budgets", "EntryUse", "AmbiguousBudgetError", "load_budgets",
           "default_budgets_path", "budget_usage", "BUDGETS_VERSION"]

BUDGETS_VERSION = "interchange/conformance-budgets/v1"


@dataclass(frozen=True)
class Budget:
    """A relative (``kind == "rel"``) or absolute (``"abs"``) tolerance and its evidence."""

    kind: str
    value: float
    measured: float
    reason: str
    pointer: str

    def limit(self, scale: float) -> float:
        return self.value if self.kind == "abs" else self.value * scale

    @property
    def rel(self) -> float:
        return self.value if self.kind == "rel" else 0.0

    @property
    def abs(self) -> float:
        return self.value if self.kind == "abs" else 0.0


@dataclass(frozen=True)
class BudgetEntry:
    scenario: str
    quantity: str
    backend: str
    against: str
    versus: str
    budget: Budget

    def describe(self) -> str:
        pair = self.backend if self.versus == "*" else f"{self.backend}~{self.versus}"
        return f"{self.scenario}/{self.quantity}/{pair}/{self.against}"


class AmbiguousBudgetError(InterchangeError):
    """Two budget entries apply to one comparison with the same specificity."""


class Budgets:
    """Lookup of the budget that applies to one comparison."""

    def __init__(self, entries: list[BudgetEntry], source: str, max_factor: float,
                 classes: dict[str, tuple[str, ...]] | None = None) -> None:
        self.entries, self.source, self.max_factor = entries, source, max_factor
        #: class name → its backends (the file's ``classes`` table)
        self.classes: dict[str, tuple[str, ...]] = dict(classes or {})

    def _slot(self, name: str, backend: str) -> bool:
        return name in ("*", backend) or backend in self.classes.get(name, ())

    def _weight(self, name: str) -> int:
        return 0 if name == "*" else 1 if name in self.classes else 2

    def _matches(self, e: BudgetEntry, backends: tuple[str, ...]) -> bool:
        if e.versus == "*":
            return any(self._slot(e.backend, b) for b in backends)
        return len(backends) == 2 and any(
            self._slot(e.backend, x) and self._slot(e.versus, y)
            for x, y in (backends, backends[::-1]))

    def find(self, scenario: str, quantity: str, backends: tuple[str, ...],
             against: str) -> Budget | None:
        """The most specific matching entry's budget, None when none matches; two different
        entries equally specific (e.g. one naming each engine of a pair) are ambiguous and
        raise :class:`AmbiguousBudgetError` rather than let file order decide."""
        best, best_rank, tied = None, -1, None
        for e in self.entries:
            if e.against != against:
                continue
            if e.scenario not in ("*", scenario) or e.quantity not in ("*", quantity):
                continue
            if not self._matches(e, backends):
                continue
            rank = (8 * (e.scenario != "*") + self._weight(e.backend) + self._weight(e.versus)
                    + (e.quantity != "*"))
            if rank > best_rank:
                best, best_rank, tied = e.budget, rank, None
            elif rank == best_rank:
                tied = e.budget
        if tied is not None:
            raise AmbiguousBudgetError(f"{self.source}: {best.pointer} and {tied.pointer} both "
                                       "apply, equally specific; add an entry for the pair "
                                       "(backend and versus) or make one more specific")
        return best


def default_budgets_path() -> Path:
    return Path(str(resources.files("interchange.conformance").joinpath("budgets.toml")))


def _kind(item: dict[str, Any]) -> str | None:
    """'rel' or 'abs', or None when the entry gives both or neither."""
    if ("rel" in item) == ("abs" in item):
        return None
    return "rel" if "rel" in item else "abs"


def _class_problems(classes: dict[str, list[str]]) -> list[Violation]:
    """A class may not be named like a backend, and a backend is in at most one class."""
    from interchange.backends.base import REGISTRY

    problems, owner = [], {}
    for name, members in classes.items():
        if name in REGISTRY or name == "*":
            problems.append(Violation(f"/classes/{name}", "a class may not be named like a "
                                      "backend", name))
        for j, member in enumerate(members):
            if member in classes:
                problems.append(Violation(f"/classes/{name}/{j}", "a class lists backends, not "
                                          "other classes", member))
            elif member in owner:
                problems.append(Violation(f"/classes/{name}/{j}", f"is already in class "
                                          f"{owner[member]!r}: a backend belongs to one class",
                                          member))
            owner.setdefault(member, name)
    return problems


def _entry_problems(i: int, item: dict[str, Any], max_factor: float,
                    classes: dict[str, list[str]]) -> list[Violation]:
    at = f"/budget/{i}"
    problems = []
    versus = item.get("versus", "*")
    backend = item.get("backend", "*")
    if versus != "*" and (item["against"] != "backend" or backend == "*"
                          or (backend == versus and backend not in classes)):
        problems.append(Violation(f"{at}/versus", "'versus' names the second engine (or class) "
                                  "of a pair: it needs against = \"backend\" and a named "
                                  "backend or class, not the same engine twice", versus))
    from interchange.backends.base import REGISTRY

    for slot, name in (("backend", backend), ("versus", versus)):
        if name != "*" and name not in REGISTRY and name not in classes:
            problems.append(Violation(f"{at}/{slot}", f"names no backend ({', '.join(REGISTRY)})"
                                      f" and no class ({', '.join(classes) or 'none declared'})",
                                      name))
    kind = _kind(item)
    if kind is None:
        return problems + [Violation(at, "give exactly one of rel (a relative budget) and abs "
                                     "(an absolute one, in the quantity's unit)",
                                     sorted(k for k in ("rel", "abs") if k in item))]
    value, measured = float(item[kind]), float(item["measured"])
    if kind == "abs" and item["quantity"] == "*":
        problems.append(Violation(f"{at}/abs", "an absolute budget needs one quantity (its "
                                  "unit); quantity = \"*\" spans quantities of different units",
                                  value))
    if measured > value:
        problems.append(Violation(f"{at}/measured", f"exceeds the budget's {kind} = {value:g}: "
                                  "the entry fails its own measurement", measured))
    elif value > max_factor * measured:
        problems.append(Violation(f"{at}/{kind}", f"is {value / measured:.3g} × the measured "
                                  f"error {measured:g}; at most max_factor = {max_factor:g} ×",
                                  value))
    return problems


def load_budgets(path: str | Path | None = None) -> Budgets:
    path = Path(path) if path is not None else default_budgets_path()
    data = read_toml_file(path, "budgets")
    problems = schema_violations(data, BUDGETS_VERSION)
    if problems:
        raise DocumentError(str(path), problems)
    max_factor = float(data["max_factor"])
    classes = {name: list(members) for name, members in data.get("classes", {}).items()}
    problems.extend(_class_problems(classes))
    entries = []
    seen: dict[tuple, int] = {}
    for i, item in enumerate(data["budget"]):
        problems.extend(_entry_problems(i, item, max_factor, classes))
        versus = item.get("versus", "*")
        key = (item["scenario"], item["quantity"], item.get("backend", "*"), item["against"],
               versus)
        if key in seen:
            problems.append(Violation(f"/budget/{i}", f"duplicates /budget/{seen[key]} (same "
                                      "scenario, quantity, backend, against, versus)", list(key)))
        seen[key] = i
        kind = _kind(item)
        if kind is None:
            continue  # reported above
        entries.append(BudgetEntry(*key, Budget(kind, float(item[kind]), float(item["measured"]),
                                                item["reason"], f"/budget/{i}")))
    if problems:
        raise DocumentError(str(path), problems)
    return Budgets(entries, str(path), max_factor,
                   {name: tuple(members) for name, members in classes.items()})


@dataclass(frozen=True)
class EntryUse:
    """What one budget entry judged in a run: how many comparisons, and the worst error in
    the entry's own terms (error/scale for a relative entry, the error for an absolute one)."""

    entry: BudgetEntry
    comparisons: int
    worst: float | None
    worst_comparison: str | None

    @property
    def factor(self) -> float | None:
        """Budget over the worst error judged (None when unused; inf when nothing was off)."""
        if self.worst is None:
            return None
        return math.inf if self.worst == 0.0 else self.entry.budget.value / self.worst


def budget_usage(budgets: Budgets, verdicts: list[Verdict]) -> list[EntryUse]:
    """Every entry of ``budgets``, in file order, with what it judged among ``verdicts``."""
    by_pointer: dict[str, list[Verdict]] = {}
    for v in verdicts:
        if v.budget_entry is not None and v.error is not None:
            by_pointer.setdefault(v.budget_entry, []).append(v)
    uses = []
    for e in budgets.entries:
        judged = by_pointer.get(e.budget.pointer, [])
        worst, label = None, None
        for v in judged:
            if e.budget.kind == "abs":
                x = v.error
            else:
                x = v.error / v.scale if v.scale else (0.0 if v.error == 0.0 else math.inf)
            if worst is None or x > worst:
                worst = x
                label = f"{v.scenario}/{v.quantity}: {v.backend} vs {v.reference}"
        uses.append(EntryUse(e, len(judged), worst, label))
    return uses
