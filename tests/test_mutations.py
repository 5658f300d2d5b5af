"""The harness's test of its own power: each planted defect (conformance/defects.py) makes
`interchange conform` fail, with the comparisons it is expected to break failing, in MuJoCo and
in DART (each planted beside the other, clean). The table of docs/conformance.md is this run."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from conformance.budgets import load_budgets
from conformance.defects import DEFECTS
from conformance.mutations import DEFAULT_PAIRS, run_mutation
from conformance.scenario import default_scenarios
from tests.conftest import require_module

ENGINE_MODULES = {"mujoco": "mujoco", "dart": "dartpy"}
DOCS = Path(__file__).resolve().parent.parent / "docs" / "conformance.md"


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
    assert result.caught, f"{name} in {planted}: these passed: {result.missing}"
    for expected in DEFECTS[name].expected:
        verdict = result.found(expected)
        assert not verdict.passed and planted in (verdict.backend, verdict.reference)
    # the clean partner is clean: nothing fails that does not involve the defective backend
    assert all(planted in (v.backend, v.reference) for v in result.failing)


def test_the_documented_table_lists_every_defect_and_pair_as_caught():
    text = DOCS.read_text(encoding="utf-8")
    rows = re.findall(r"^\| `(\w+)` \| (\w+) \((\w+)\) \|.*\| (yes|NO) \|$", text, re.M)
    assert {(d, p, q) for d, p, q, _ in rows} == {(d, p, q) for d in DEFECTS
                                                  for p, q in DEFAULT_PAIRS}
    assert all(caught == "yes" for *_, caught in rows)
