"""The harness's test of its own power: each planted defect (conformance/defects.py) makes
`interchange conform` fail, with the comparisons it is expected to break failing, in MuJoCo and
in DART (each planted beside the other, clean) and in OpenSim (beside PyBullet). The table of
docs/conformance.md is this run, margins included."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from interchange.conformance.budgets import load_budgets
from interchange.conformance.defects import DEFECTS
from interchange.conformance.mutations import DEFAULT_PAIRS, run_mutation
from interchange.conformance.scenario import default_scenarios
from tests.conftest import require_module

ENGINE_MODULES = {"mujoco": "mujoco", "dart": "dartpy", "opensim": "opensim",
                  "pybullet": "pybullet"}
DOCS = Path(__file__).resolve().parent.parent / "docs" / "conformance.md"
#: What the parametrised test measured, for the documented table's margins.
RESULTS: dict = {}


@pytest.fixture(scope="module")
def harness():
    for module in ENGINE_MODULES.values():
        require_module(module)
    return default_scenarios(), load_budgets(), {}


@pytest.mark.slow
@pytest.mark.parametrize("planted, partner", DEFAULT_PAIRS)
@pytest.mark.parametrize("name", list(DEFECTS))
def test_every_planted_defect_is_caught(harness, name, planted, partner):
    scenarios, budgets, clean = harness
    result = run_mutation(DEFECTS[name], planted, partner, scenarios, budgets, clean)
    RESULTS[(name, planted)] = result
    if not result.applicable:
        assert DEFECTS[name].fixed_step_only
        pytest.skip(f"{name} needs a fixed-step backend; {planted} chooses its own steps")
    assert result.caught, f"{name} in {planted}: these passed: {result.missing}"
    for expected in DEFECTS[name].expected:
        verdict = result.found(expected)
        assert not verdict.passed and planted in (verdict.backend, verdict.reference)
    # the clean partner stays clean: nothing fails that does not involve the defective backend
    assert result.all_failing and all(planted in (v.backend, v.reference)
                                      for v in result.all_failing)


def _documented_rows() -> dict[tuple[str, str], tuple[str, str]]:
    text = DOCS.read_text(encoding="utf-8")
    rows = re.findall(r"^\| `(\w+)` \| (\w+) \((\w+)\) \| (.*?) \| [-\d]+ \| (yes|n/a) \|$",
                      text, re.M)
    return {(d, p): (middle, caught) for d, p, _q, middle, caught in rows}


def test_the_documented_table_lists_every_defect_and_pair():
    rows = _documented_rows()
    assert set(rows) == {(d, p) for d in DEFECTS for p, _q in DEFAULT_PAIRS}
    for (name, planted), (_, caught) in rows.items():
        assert caught == ("n/a" if DEFECTS[name].fixed_step_only and planted == "opensim"
                          else "yes"), (name, planted)


@pytest.mark.slow
def test_the_documented_margins_are_this_runs(harness):
    """Runs after the parametrised test (same module): each documented error/budget is the
    measured one to 2 % (the table is regenerated with python -m
    interchange.conformance.mutations)."""
    if not RESULTS:
        pytest.skip("needs the parametrised test's runs (run the whole module)")
    rows = _documented_rows()
    checked = 0
    for (name, planted), result in RESULTS.items():
        if not result.applicable:
            continue
        documented = [float(x) for x in re.findall(r": ([\d.e+]+)×", rows[(name, planted)][0])]
        measured = [result.found(e).error / result.found(e).budget for e in result.defect.expected
                    if result.found(e).budget]
        assert documented == pytest.approx(measured, rel=0.02), (name, planted)
        checked += 1
    assert checked == len(RESULTS) - sum(not r.applicable for r in RESULTS.values())
