"""Every bundled scenario on all five engines, judged by the bundled budgets (slow: ~3 min):
every verdict within budget, and every budget entry able to fail — used, within max_factor of
the worst error it judged, its recorded `measured` still what it measures (within 3×), and
tighter than the reference's own magnitude (so a signal stuck at zero fails it)."""

from __future__ import annotations

import contextlib
import io
import json
import math

import pytest

from interchange.backends.base import REGISTRY
from interchange.cli import main
from interchange.conformance.budgets import load_budgets
from tests.conftest import ENGINE_MODULES, require_module

#: The whole module is in the full tier (docs/testing.md).
pytestmark = [pytest.mark.full, pytest.mark.xdist_group("conform_all")]

#: Quantities whose true value is zero (a pure torque's linear momentum): their references are
#: integration residues, so a zero signal is the right answer, not a defect to catch.
ZERO_TRUTH = {("driven_torque", "linear_momentum")}


@pytest.fixture(scope="module")
def full_run():
    assert set(ENGINE_MODULES) == set(REGISTRY)
    for module in ENGINE_MODULES.values():
        require_module(module)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(["conform", "--require-backends", "all", "--format", "json"])
    return status, json.loads(out.getvalue())


def test_every_verdict_is_within_budget(full_run):
    status, out = full_run
    failed = [v for v in out["verdicts"] if not v["pass"]]
    assert status == 0 and not failed, failed[:5]
    assert out["backends"] == list(REGISTRY) and out["skipped_backends"] == []


def test_every_budget_entry_is_exercised_and_sized_from_its_error(full_run):
    _, out = full_run
    budgets = load_budgets()
    uses = {u["entry"]: u for u in out["budget_usage"]}
    assert len(uses) == len(budgets.entries)
    for entry in budgets.entries:
        use = uses[entry.budget.pointer]
        where = f"{entry.budget.pointer} ({entry.describe()})"
        assert use["comparisons"] > 0, f"{where} judges nothing"
        assert use["worst"] <= entry.budget.value, where
        assert use["budget_over_worst"] <= budgets.max_factor, \
            f"{where}: budget {entry.budget.value:g} is {use['budget_over_worst']:.3g} × the " \
            f"worst error it judged ({use['worst']:.3g})"
        ratio = use["worst"] / entry.budget.measured
        assert 1 / 3 <= ratio <= 3, f"{where}: measured {entry.budget.measured:g} is stale " \
                                    f"(this run: {use['worst']:.4g})"


def test_no_budget_passes_a_signal_stuck_at_zero(full_run):
    _, out = full_run
    for v in out["verdicts"]:
        if (v["scenario"], v["quantity"]) in ZERO_TRUTH:
            continue
        assert v["scale"] > 0 and v["budget"] < v["scale"], v
        assert math.isfinite(v["budget"])
