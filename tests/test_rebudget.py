"""``python -m interchange.conformance.rebudget``: budgets re-sized from a measured run keep
everything but the numbers, round up, refuse what cannot be sized, and load."""

from __future__ import annotations

import json

import pytest

from interchange.conformance.budgets import load_budgets
from interchange.conformance.rebudget import main, markdown_table, resize, round_up
from interchange.errors import InterchangeError

FILE = '''# a comment that must survive
budgets_version = "interchange/conformance-budgets/v1"
max_factor = 10

[[budget]]
scenario = "*"
quantity = "*"
against = "backend"
rel = 5.6e-6
measured = 1.843e-6
reason = "first entry, whose reason is kept"

# a section comment
[[budget]]
scenario = "driven_torque"
quantity = "linear_momentum"
against = "oracle"
abs = 3e-5
measured = 9.82e-6
reason = "second entry, absolute"
'''


def _usage(worst_rel=2.0e-6, worst_abs=2.196e-5, comparisons=(3, 5)):
    return [{"entry": "/budget/0", "selects": "*/*/*/backend", "kind": "rel", "budget": 5.6e-6,
             "measured": 1.843e-6, "comparisons": comparisons[0], "worst": worst_rel,
             "worst_comparison": "a", "budget_over_worst": 2.8},
            {"entry": "/budget/1", "selects": "driven_torque/linear_momentum/*/oracle",
             "kind": "abs", "budget": 3e-5, "measured": 9.82e-6, "comparisons": comparisons[1],
             "worst": worst_abs, "worst_comparison": "b", "budget_over_worst": 1.4}]


@pytest.mark.parametrize("x, expected", [(3.01e-3, 3.1e-3), (3e-3, 3e-3), (9.99e-4, 1e-3),
                                         (0.1468, 0.15), (6.588e-5, 6.6e-5)])
def test_round_up_keeps_two_figures_and_never_rounds_down(x, expected):
    assert round_up(x) == pytest.approx(expected, rel=1e-12)
    assert round_up(x) >= x


def test_resize_rewrites_only_the_numbers(tmp_path):
    text, notes = resize(FILE, _usage())
    assert "# a comment that must survive" in text and "# a section comment" in text
    assert 'reason = "first entry, whose reason is kept"' in text
    assert "rel = 6.0e-6" in text and "measured = 2.000e-6" in text
    assert "abs = 6.6e-5" in text and "measured = 2.196e-5" in text   # 3 × 2.196e-5 rounded up
    assert [n.split()[0] for n in notes] == ["/budget/1"]              # moved by > 10 %
    path = tmp_path / "b.toml"
    path.write_text(text, encoding="utf-8")
    loaded = load_budgets(path)
    assert [e.budget.value for e in loaded.entries] == pytest.approx([6e-6, 6.6e-5])


@pytest.mark.parametrize("usage, fragment", [
    (_usage(comparisons=(0, 5)), "judged nothing"),
    (_usage(worst_rel=0.0), "only exact agreement"),
    (_usage()[:1], "this file has 2"),
])
def test_what_cannot_be_sized_is_refused(usage, fragment):
    with pytest.raises(InterchangeError, match=fragment):
        resize(FILE, usage)


def test_the_command_writes_a_file_that_loads_and_prints_the_table(tmp_path, capsys):
    budgets, run = tmp_path / "b.toml", tmp_path / "run.json"
    budgets.write_text(FILE, encoding="utf-8")
    run.write_text(json.dumps({"budget_usage": _usage()}), encoding="utf-8")
    out = tmp_path / "new.toml"
    assert main([str(run), "--budgets", str(budgets), "-o", str(out)]) == 0
    assert load_budgets(out).entries[1].budget.measured == pytest.approx(2.196e-5)
    assert main([str(run), "--table"]) == 0
    table = capsys.readouterr().out
    assert table.splitlines()[2].startswith("| /budget/0 | `*/*/*/backend` | rel | 5.60e-06")
    assert markdown_table(_usage()).count("\n") == 4
    assert main([str(run), "--budgets", str(budgets), "--factor", "20"]) == 1
