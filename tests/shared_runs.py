"""Expensive results computed once per test session and shared, keyed by their inputs.

Each function here is memoised for the life of the test process (one pytest session, or one
xdist worker, so a result is computed once per worker that asks for it): the clean conformance
runs of a (scenario, backend), which every planted-defect row uses; the planted-defect rows of
the matrix, which the matrix test and the documented-margins pin share; the bundled budgets and
scenarios. (The CLI tests and the regression tools' tests run the commands themselves, on
small scenario sets, once per module: what they test is the command.) A result is a pure
function of its arguments and of the bundled inputs, so sharing it changes nothing but the
time a session takes.
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

from interchange.backends.base import get_backend
from interchange.conformance.budgets import Budgets, load_budgets
from interchange.conformance.defects import DEFECTS
from interchange.conformance.mutations import MutationResult, run_mutation
from interchange.conformance.runner import RunOutput, Verdict, run_safely
from interchange.conformance.scenario import Scenario, default_scenarios

__all__ = ["scenarios", "budgets", "clean_run", "mutation_row", "documented_mutation_rows",
           "matrix_groups", "matrix_row", "EXPECTED_ONLY", "CONFORMANCE_DOC"]

CONFORMANCE_DOC = Path(__file__).resolve().parent.parent / "docs" / "conformance.md"


@functools.cache
def scenarios() -> tuple[Scenario, ...]:
    """The bundled scenarios, in their order."""
    return tuple(default_scenarios())


@functools.cache
def budgets() -> Budgets:
    return load_budgets()


@functools.cache
def clean_run(scenario: str, backend: str) -> RunOutput | Verdict:
    """One bundled scenario on one backend, no defect, no segment poses (as the mutation suite
    runs them)."""
    chosen = next(s for s in scenarios() if s.name == scenario)
    return run_safely(chosen, backend)


@functools.cache
def mutation_row(name: str, planted: str, partner: str,
                 expected_only: bool = False) -> MutationResult:
    """Defect ``name`` planted in ``planted`` beside a clean ``partner``, on every bundled
    scenario (``expected_only``: on the scenarios its expectations name)."""
    defect = DEFECTS[name]
    chosen = list(scenarios())
    if expected_only:
        named = {scenario for scenario, _q, _against in defect.expected}
        chosen = [s for s in chosen if s.name in named]
    clean: dict[tuple[str, str], RunOutput | Verdict] = {}
    if defect.applies_to(get_backend(planted).default_settings):
        for s in chosen:  # the partner's runs, and the planted engine's the defect cannot reach
            clean[(s.name, partner)] = clean_run(s.name, partner)
            if not defect.reaches(s.procedure):
                clean[(s.name, planted)] = clean_run(s.name, planted)
    return run_mutation(defect, planted, partner, chosen, budgets(), clean)


def documented_mutation_rows() -> dict[tuple[str, str], tuple[str, str]]:
    """(defect, planted) → (the expected failures' text, caught) of docs/conformance.md's
    table."""
    text = CONFORMANCE_DOC.read_text(encoding="utf-8")
    rows = re.findall(r"^\| `(\w+)` \| (\w+) \((\w+)\) \| (.*?) \| [-\d]+ \| (yes|n/a) \|$",
                      text, re.M)
    return {(d, p): (middle, caught) for d, p, _q, middle, caught in rows}


def matrix_groups() -> dict[str, list[tuple[str, str, str]]]:
    """The planted-defect matrix's rows, (defect, planted, partner), in the xdist groups that
    compute them: one group per pair. A group's rows are computed on one worker, so its clean
    partner runs are computed once per group; the matrix test and the documented-margins pin
    use the same groups and :func:`matrix_row`, so the pin reads the rows the matrix computed."""
    from interchange.conformance.mutations import DEFAULT_PAIRS

    groups: dict[str, list[tuple[str, str, str]]] = {}
    for planted, partner in DEFAULT_PAIRS:
        for name in DEFECTS:
            groups.setdefault(f"mutations-{planted}", []).append((name, planted, partner))
    return groups


#: Planted engines whose column of the test matrix runs each defect only on the scenarios its
#: expectations name: OpenSim's swings restart at every torque sample, and its column on every
#: scenario costs 30 min of CPU (docs/testing.md); ``python -m interchange.conformance.mutations``
#: still runs it on every scenario for the documented table.
EXPECTED_ONLY = frozenset({"opensim"})


def matrix_row(name: str, planted: str, partner: str) -> MutationResult:
    """The full tier's row of the matrix: every scenario, or only the expected ones where the
    planted engine is in :data:`EXPECTED_ONLY`."""
    return mutation_row(name, planted, partner, expected_only=planted in EXPECTED_ONLY)
