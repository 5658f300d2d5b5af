"""The harness's test of its own power: plant each defect of
:mod:`interchange.conformance.defects` in one backend, run the scenarios beside a clean partner
backend, and record which comparisons fail.

A defect is *caught* when every comparison it lists as expected fails (against the oracle, or
against the clean partner), each with its error/budget ratio as the margin. ``python -m
interchange.conformance.mutations [--pairs mujoco:dart,dart:mujoco]`` prints the table of
docs/conformance.md; ``tests/test_mutations.py`` asserts it for every defect and pair.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

from interchange.backends.base import get_backend
from interchange.conformance.budgets import Budgets, load_budgets
from interchange.conformance.defects import DEFECTS, Defect, Expectation
from interchange.conformance.runner import RunOutput, Verdict, compare, run_safely
from interchange.conformance.scenario import Scenario, default_scenarios

__all__ = ["MutationResult", "run_mutation", "mutation_table", "DEFAULT_PAIRS", "main"]

#: (planted in, clean partner): the two fastest engines, each checked by the other, and OpenSim
#: beside PyBullet (the two that resolve time; OpenSim is the faster of them).
DEFAULT_PAIRS = (("mujoco", "dart"), ("dart", "mujoco"), ("opensim", "pybullet"))


@dataclass(frozen=True)
class MutationResult:
    defect: Defect
    backend: str
    partner: str
    #: Every failed verdict of the run (those of the clean partner alone included: there must
    #: be none).
    all_failing: tuple[Verdict, ...]
    #: False when the defect cannot be planted in this backend (stale readings need fixed steps).
    applicable: bool = True

    @property
    def failing(self) -> tuple[Verdict, ...]:
        """Failed verdicts that involve the defective backend (against the oracle or partner)."""
        return tuple(v for v in self.all_failing if _involves(v, self.backend))

    def _matches(self, v: Verdict, expected: Expectation) -> bool:
        scenario, quantity, against = expected
        kind = "oracle" if v.reference.startswith("oracle:") else "backend"
        return v.scenario == scenario and v.quantity == quantity and kind == against

    def found(self, expected: Expectation) -> Verdict | None:
        return next((v for v in self.failing if self._matches(v, expected)), None)

    @property
    def missing(self) -> tuple[Expectation, ...]:
        return tuple(e for e in self.defect.expected if self.found(e) is None)

    @property
    def caught(self) -> bool:
        return self.applicable and not self.missing


def _involves(v: Verdict, backend: str) -> bool:
    return backend in (v.backend, v.reference)


def _reaches(defect: Defect, scenario: Scenario) -> bool:
    """Whether ``defect`` changes ``scenario``'s run (:meth:`Defect.reaches`): where it does
    not, the planted engine's run is its clean one, taken from the cache."""
    return defect.reaches(scenario.procedure)


def run_mutation(defect: Defect, backend: str, partner: str, scenarios: list[Scenario],
                 budgets: Budgets, clean: dict[tuple[str, str], RunOutput | Verdict] | None = None
                 ) -> MutationResult:
    """Plant ``defect`` in ``backend``, compare with a clean ``partner`` (its runs cached in
    ``clean`` by (scenario, backend) when given) and the oracles."""
    if not defect.applies_to(get_backend(backend).default_settings):
        return MutationResult(defect, backend, partner, (), applicable=False)
    clean = {} if clean is None else clean
    failing: list[Verdict] = []
    for scenario in scenarios:
        key = (scenario.name, partner)
        if key not in clean:
            clean[key] = run_safely(scenario, partner)
        outputs = []
        if _reaches(defect, scenario):
            planted = run_safely(scenario, backend, defect=defect)
        else:  # the defect cannot reach this scenario's plant: its run is the clean one
            own = (scenario.name, backend)
            if own not in clean:
                clean[own] = run_safely(scenario, backend)
            planted = clean[own]
        for run in (planted, clean[key]):
            if isinstance(run, Verdict):
                failing.append(run)
            else:
                outputs.append(run)
        failing += [v for v in compare(scenario, outputs, budgets) if not v.passed]
    return MutationResult(defect, backend, partner, tuple(failing))


def mutation_table(defects: list[Defect] | None = None,
                   pairs: tuple[tuple[str, str], ...] = DEFAULT_PAIRS,
                   budgets: Budgets | None = None) -> list[MutationResult]:
    """Every defect planted in every pair's first backend."""
    scenarios = default_scenarios()
    budgets = budgets or load_budgets()
    clean: dict[tuple[str, str], RunOutput | Verdict] = {}
    return [run_mutation(d, backend, partner, scenarios, budgets, clean)
            for d in (defects or list(DEFECTS.values())) for backend, partner in pairs]


def _ratio(v: Verdict) -> str:
    if v.error is None or v.budget is None:
        return "run failed" if v.quantity == "(run)" else "not measurable"
    return "∞" if v.budget == 0 else f"{v.error / v.budget:.3g}×"


def markdown(results: list[MutationResult]) -> str:
    """The table of docs/conformance.md: expected failures with error/budget, and the count
    of every failing comparison."""
    lines = ["| defect | planted in (partner) | expected to fail: error/budget | failing "
             "comparisons | caught |", "|---|---|---|---|---|"]
    for r in results:
        if not r.applicable:
            lines.append(f"| `{r.defect.name}` | {r.backend} ({r.partner}) | not applicable: "
                         f"{r.backend} chooses its own steps | - | n/a |")
            continue
        expected = []
        for e in r.defect.expected:
            v = r.found(e)
            where = "the oracle" if e[2] == "oracle" else r.partner
            expected.append(f"{e[0]}/{e[1]} vs {where}: " + (_ratio(v) if v else "PASSED"))
        lines.append(f"| `{r.defect.name}` | {r.backend} ({r.partner}) | "
                     f"{'; '.join(expected)} | {len(r.failing)} | "
                     f"{'yes' if r.caught else 'NO'} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m interchange.conformance.mutations",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--pairs", default=",".join(f"{a}:{b}" for a, b in DEFAULT_PAIRS),
                        help="PLANTED:PARTNER pairs, comma-separated (default: %(default)s)")
    parser.add_argument("--defects", help="comma-separated defect names (default: all)")
    args = parser.parse_args(argv)
    pairs = tuple(tuple(p.split(":", 1)) for p in args.pairs.split(","))
    defects = ([DEFECTS[n] for n in args.defects.split(",")] if args.defects else None)
    results = mutation_table(defects, pairs)  # type: ignore[arg-type]
    sys.stdout.write(markdown(results))
    return 0 if all(r.caught or not r.applicable for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
