"""Tolerance budgets: a versioned, schema-checked TOML file of (scenario, quantity, backend,
against) → (abs, rel, reason). The bundled file is ``conformance/budgets.toml``.

An error e against a reference of magnitude s passes when e ≤ abs + rel · s. The most specific
entry applies: an exact scenario beats '*', then the number of backends named (a pairwise entry
may name both engines of the pair, ``backend`` and ``versus``), then an exact quantity; a comparison
with no matching entry fails, with "no budget" as the reason, so nothing passes by omission.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from interchange.errors import DocumentError, Violation
from interchange.jsonio import read_toml_file
from interchange.validation import schema_violations

__all__ = ["Budget", "Budgets", "load_budgets", "default_budgets_path", "BUDGETS_VERSION"]

BUDGETS_VERSION = "interchange/conformance-budgets/v1"


@dataclass(frozen=True)
class Budget:
    abs: float
    rel: float
    reason: str
    pointer: str

    def limit(self, scale: float) -> float:
        return self.abs + self.rel * scale


@dataclass(frozen=True)
class _Entry:
    scenario: str
    quantity: str
    backend: str
    against: str
    versus: str
    budget: Budget


class Budgets:
    """Lookup of the budget that applies to one comparison."""

    def __init__(self, entries: list[_Entry], source: str) -> None:
        self._entries, self.source = entries, source

    def find(self, scenario: str, quantity: str, backends: tuple[str, ...],
             against: str) -> Budget | None:
        best, best_rank = None, -1
        for e in self._entries:
            if e.against != against:
                continue
            if e.scenario not in ("*", scenario) or e.quantity not in ("*", quantity):
                continue
            named = [b for b in (e.backend, e.versus) if b != "*"]
            if any(b not in backends for b in named):
                continue
            rank = 8 * (e.scenario != "*") + 2 * len(named) + (e.quantity != "*")
            if rank > best_rank:
                best, best_rank = e.budget, rank
        return best


def default_budgets_path() -> Path:
    return Path(str(resources.files("conformance").joinpath("budgets.toml")))


def load_budgets(path: str | Path | None = None) -> Budgets:
    path = Path(path) if path is not None else default_budgets_path()
    data = read_toml_file(path, "budgets")
    problems = schema_violations(data, BUDGETS_VERSION)
    if problems:
        raise DocumentError(str(path), problems)
    entries = []
    seen: dict[tuple, int] = {}
    for i, item in enumerate(data["budget"]):
        versus = item.get("versus", "*")
        if versus != "*" and (item["against"] != "backend"
                              or item.get("backend", "*") in ("*", versus)):
            raise DocumentError(str(path), [Violation(
                f"/budget/{i}/versus", "'versus' names the second engine of a pair: it needs "
                "against = \"backend\" and a different, named backend", versus)])
        key = (item["scenario"], item["quantity"], item.get("backend", "*"), item["against"],
               versus)
        if key in seen:
            raise DocumentError(str(path), [Violation(
                f"/budget/{i}", f"duplicates /budget/{seen[key]} (same scenario, quantity, "
                                "backend, against, versus)", list(key))])
        seen[key] = i
        entries.append(_Entry(*key, Budget(float(item["abs"]), float(item["rel"]),
                                           item["reason"], f"/budget/{i}")))
    return Budgets(entries, str(path))
