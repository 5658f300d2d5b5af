"""``interchange compare``: two identical runs pass; a perturbed document, a changed step and a
planted defect are flagged, each for the reason it should be; the regression budgets refuse
budgets that cannot fail; bad input exits 2 with the file named."""

from __future__ import annotations

import json
import math
from xml.etree import ElementTree as ET

import pytest

from interchange.cli import main
from interchange.conformance.record import read_run
from interchange.conformance.regression import compare_runs, load_regression_budgets
from tests.conftest import require_module
from tests.small_runs import small_run, variant_scenarios

#: Its module fixtures are computed once: on one xdist worker (docs/testing.md).
pytestmark = pytest.mark.xdist_group("compare")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A base run, an identical rerun at another revision, and four variants."""
    require_module("mujoco")
    tmp = tmp_path_factory.mktemp("compare")
    made = {"base": small_run(tmp, "base", "a" * 40)[0],
            "again": small_run(tmp, "again", "b" * 40)[0],
            "same_doc": small_run(tmp, "same_doc", "c" * 40,
                                  variant_scenarios(tmp / "same"))[0],
            "roundoff": small_run(tmp, "roundoff", "d" * 40,
                                  variant_scenarios(tmp / "roundoff", 1.0 + 1e-12))[0],
            "heavy": small_run(tmp, "heavy", "e" * 40,
                               variant_scenarios(tmp / "heavy", 1.01))[0],
            "step": small_run(tmp, "step", "f" * 40,
                              variant_scenarios(tmp / "step", fixed_step_s=2e-5))[0],
            "defect": small_run(tmp, "defect", "0" * 40,
                                defects=["torsion_stiffness_minus_5pct@mujoco"])[0]}
    return tmp, made


def _compare(runs, base: str, new: str):
    _tmp, made = runs
    return compare_runs(read_run(made[base]), read_run(made[new]))


def test_identical_runs_pass_with_nothing_moved(runs, capsys):
    """Two runs of the same inputs: only the revision differs, every comparison keeps its
    error, every quantity and trajectory channel is bit-identical, exit 0."""
    result = _compare(runs, "base", "again")
    assert not result.regressed and result.regressions == []
    assert [c.what for c in result.inputs] == ["git revision"]
    assert all(c.status == "passing" for c in result.verdicts)
    assert result.drifts and all(d.passed and d.move == 0.0 for d in result.drifts)
    channels = {d.quantity for d in result.drifts if d.quantity.startswith("trajectory/")}
    assert "trajectory/twist_rad" in channels and "trajectory/position_m" in channels
    _tmp, made = runs
    assert main(["compare", str(made["base"]), str(made["again"])]) == 0
    out = capsys.readouterr().out
    assert "git revision: " + "a" * 40 + " -> " + "b" * 40 in out
    assert out.rstrip().endswith("no regression")


def test_the_same_club_from_another_file_is_not_a_regression(runs):
    """The scenario files (and so their SHA-256) differ; the physics does not."""
    result = _compare(runs, "base", "same_doc")
    assert not result.regressed
    assert any(c.what.startswith("input scenario:modes") for c in result.inputs)
    assert all(d.move == 0.0 for d in result.drifts)


def test_a_round_off_sized_change_stays_within_the_regression_budgets(runs):
    """Head mass × (1 + 1e-12): the results move, by far less than the budgets allow (the
    budgets' lower side: a different CPU or BLAS must not cry wolf)."""
    result = _compare(runs, "base", "roundoff")
    assert not result.regressed, result.regressions
    moved = [d for d in result.drifts if d.move]
    assert moved, "a 1e-12 change of the head mass moves nothing: the check cannot see it"
    assert max(d.move / d.scale for d in moved) < 1e-10


def test_a_perturbed_document_is_flagged_though_every_verdict_still_passes(runs):
    """Head mass +1 %: the oracle moves with the engine, so every conformance verdict still
    passes; the drift sees the club change. The cantilever's first bending frequency falls
    (a heavier tip mass), by less than half the mass change (f ∝ m^-1/2 at most)."""
    result = _compare(runs, "base", "heavy")
    assert result.regressed
    assert all(c.status == "passing" for c in result.verdicts)
    assert any(c.what.startswith("input document:") for c in result.inputs)
    drift = {(d.scenario, d.quantity): d for d in result.drifts}
    bending = drift[("modes", "bending_x_1")]
    assert not bending.passed
    base = read_run(runs[1]["base"]).values["modes/mujoco"]["bending_x_1"]
    heavy = read_run(runs[1]["heavy"]).values["modes/mujoco"]["bending_x_1"]
    assert heavy < base
    assert bending.move == pytest.approx(base - heavy, rel=1e-12)
    assert 0.0 < bending.move / base < 0.5 * 0.01
    assert not drift[("driven_torque", "trajectory/position_m")].passed


def test_a_changed_step_is_flagged_and_shown_as_a_setting_change(runs):
    """The driven scenario at 2e-5 s instead of 1e-5 s: its trajectories move (first-order
    step error), the modal results (no stepping) do not, and the setting is reported."""
    result = _compare(runs, "base", "step")
    assert result.regressed
    changes = {c.what: (c.base, c.new) for c in result.inputs}
    assert changes["run driven_torque/mujoco setting time_step_s"] == (1e-5, 2e-5)
    moved = {d.quantity for d in result.drifts if not d.passed}
    assert "trajectory/twist_rad" in moved
    assert all(d.passed for d in result.drifts if d.scenario == "modes")


def test_a_planted_defect_is_a_regressed_verdict_in_text_json_and_junit(runs, tmp_path,
                                                                       capsys):
    """GJ −5 %: torsion_1 passed in BASE and fails in NEW (status regressed), the torsion
    frequency moved, the defect is listed first among the input changes; exit 1; JUnit fails
    exactly the regressed verdicts and moved quantities."""
    _tmp, made = runs
    junit = tmp_path / "compare.xml"
    assert main(["compare", str(made["base"]), str(made["defect"]), "--format", "json",
                 "--junit", str(junit)]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["regressed"] is True
    changes = {c["what"]: c["new"] for c in out["input_changes"]}
    assert changes["engine mujoco planted defect"] == "torsion_stiffness_minus_5pct"
    regressed = [(c["scenario"], c["quantity"]) for c in out["verdicts"] if c["regression"]]
    assert regressed == [("modes", "torsion_1")]
    torsion = next(c for c in out["verdicts"] if c["quantity"] == "torsion_1")
    assert torsion["status"] == "regressed" and torsion["margin"]["new"] < 0
    assert torsion["error_over_budget"]["new"] > 1 > torsion["error_over_budget"]["base"]
    moved = {(d["scenario"], d["quantity"]) for d in out["drift"] if not d["pass"]}
    drift = {(d["scenario"], d["quantity"]): d for d in out["drift"]}
    # f ∝ √GJ: the torsion frequency falls by 1 − √0.95 = 2.53 % (the head's inertia
    # dominates); bending feels it only through the head CG's offset from the shaft axis
    torsion_move = drift[("modes", "torsion_1")]
    assert torsion_move["move"] / torsion_move["scale"] == pytest.approx(1 - math.sqrt(0.95),
                                                                         rel=0.05)
    bending = drift[("modes", "bending_x_1")]
    assert bending["move"] / bending["scale"] < 1e-6
    root = ET.parse(junit).getroot()
    suites = {s.get("name"): s for s in root}
    assert suites["verdicts"].get("failures") == "1"
    assert int(suites["drift"].get("failures")) == len(moved)
    assert int(root.get("failures")) == 1 + len(moved)
    assert main(["compare", str(made["base"]), str(made["defect"])]) == 1
    text = capsys.readouterr().out
    assert "REGRESSED" in text and "REGRESSION:" in text


def test_a_removed_run_is_a_regression_unless_expected(runs, tmp_path, capsys):
    """A run that only NEW has is new (not a regression); one that only BASE has is a removal,
    a regression unless --allow-removed says it is expected."""
    _tmp, made = runs
    only_modes = small_run(tmp_path, "modes", "a" * 40, ["modes"])[0]
    result = compare_runs(read_run(made["base"]), read_run(only_modes))
    assert result.runs_removed == ["driven_torque/mujoco"] and result.runs_new == []
    assert result.regressions == ["driven_torque/mujoco: BASE finished it and NEW does not "
                                  "hold it (a removal; --allow-removed if it is expected)"]
    assert {c.status for c in result.verdicts if c.key[0] == "driven_torque"} == {"removed"}
    allowed = compare_runs(read_run(made["base"]), read_run(only_modes), allow_removed=True)
    assert not allowed.regressed and allowed.runs_removed == ["driven_torque/mujoco"]
    back = compare_runs(read_run(only_modes), read_run(made["base"]))
    assert back.runs_new == ["driven_torque/mujoco"] and not back.regressed
    junit = tmp_path / "removed.xml"
    assert main(["compare", str(made["base"]), str(only_modes), "--junit", str(junit)]) == 1
    assert "removed runs (a regression): driven_torque/mujoco" in capsys.readouterr().out
    root = ET.fromstring(junit.read_bytes())
    runs_suite = next(s for s in root if s.get("name") == "runs")
    assert runs_suite.get("failures") == "1" and len(runs_suite) == 2
    assert main(["compare", str(made["base"]), str(only_modes), "--allow-removed"]) == 0
    assert "removed runs (expected: --allow-removed)" in capsys.readouterr().out


def test_a_run_that_failed_in_new_is_a_regression_and_is_archived(runs, tmp_path, capsys):
    """Every run of NEW failed (an engine that raises on every run): their '(run)' verdicts are
    in the archive, the runs are not 'removed', and compare says each one failed, exit 1
    (--allow-removed changes nothing: a failure is never expected)."""
    from interchange.conformance.defects import Defect
    from interchange.conformance.suite import plan_suite, run_planned
    from interchange.errors import SimulationError

    def raises(_model):
        raise SimulationError("planted: this engine raises")

    _tmp, made = runs
    plan = plan_suite(["mujoco"], scenarios=["modes", "driven_torque"])
    plan.defects = {"mujoco": Defect("always_raises", "every run raises", (), model=raises)}
    broken = tmp_path / "broken.mcap"
    assert not run_planned(plan, archive_path=broken, revision="a" * 40).passed
    record = read_run(broken)
    assert {v["quantity"] for v in record.verdicts if not v["pass"]} >= {"(run)"}
    assert sorted(record.runs) == ["driven_torque/mujoco", "modes/mujoco"]
    result = compare_runs(read_run(made["base"]), record, allow_removed=True)
    assert result.runs_removed == []
    failed = [line for line in result.regressions if "the run failed in NEW" in line]
    assert len(failed) == 2 and all("planted: this engine raises" in line for line in failed)
    assert main(["compare", str(made["base"]), str(broken), "--allow-removed"]) == 1
    assert "REGRESSION" in capsys.readouterr().out


def test_an_incomplete_new_run_is_a_regression(runs, tmp_path):
    from interchange.conformance.archive import ArchiveWriter
    path = tmp_path / "stopped.mcap"
    ArchiveWriter(path, "a" * 40).close(False, "interrupted (Ctrl-C)")
    result = compare_runs(read_run(runs[1]["base"]), read_run(path))
    assert result.regressions[0] == "NEW did not finish: interrupted (Ctrl-C)"
    assert set(result.runs_removed) == {"modes/mujoco", "driven_torque/mujoco"}


def test_a_quantity_no_longer_measured_is_a_regression():
    from interchange.conformance.record import RunRecord

    def record(value):
        return RunRecord("x", "0", "r", True, "", {}, {}, [], {"modes/e": {"f": value}},
                         ["modes/e"], [])
    result = compare_runs(record(3.0), record({"unavailable": "no crossing"}))
    assert result.regressions == ["modes/e: f moved: no longer measured: no crossing"]
    assert not compare_runs(record({"unavailable": "x"}), record(3.0)).regressed


def test_the_move_is_the_max_abs_difference_over_the_larger_magnitude():
    """Known answer: series [1, -4] → [1.5, -4]: move 0.5 of magnitude 4; a quaternion series
    and its negative are the same rotations (move 0)."""
    from interchange.conformance.record import RunRecord

    def record(value, name="f"):
        return RunRecord("x", "0", "r", True, "", {}, {}, [], {"s/e": {name: value}}, ["s/e"],
                         [])
    d = compare_runs(record([1.0, -4.0]), record([1.5, -4.0])).drifts[0]
    assert (d.move, d.scale, d.passed) == (0.5, 4.0, False)
    q = [[0.5, 0.5, 0.5, 0.5], [1.0, 0.0, 0.0, 0.0]]
    flipped = [[-x for x in row] for row in q]
    d = compare_runs(record(q, "trajectory/orientation_wxyz"),
                     record(flipped, "trajectory/orientation_wxyz")).drifts[0]
    assert (d.move, d.scale, d.passed) == (0.0, 1.0, True)


def _budgets(tmp_path, body: str):
    path = tmp_path / "regression.toml"
    path.write_text('regression_budgets_version = "interchange/conformance-regression-budgets'
                    '/v1"\n' + body, encoding="utf-8")
    return path


@pytest.mark.parametrize("body, pointer, fragment", [
    ('[[budget]]\nscenario="*"\nquantity="*"\nrel=1e-9\nmeasured=1e-8\nreason="ten chars!!"\n',
     "/budget/0/measured", "fails its own measurement"),
    ('[[budget]]\nscenario="*"\nquantity="*"\nabs=1e-9\nmeasured=0\nreason="ten chars!!"\n',
     "/budget/0/abs", "needs one quantity"),
    ('[[budget]]\nscenario="*"\nquantity="*"\nrel=1.0\nmeasured=0\nreason="ten chars!!"\n',
     "/budget/0/rel", "must be < 1"),
    ('[[budget]]\nscenario="*"\nquantity="*"\nmeasured=0\nreason="ten chars!!"\n',
     "/budget/0", "exactly one of rel and abs"),
    ('[[budget]]\nscenario="*"\nquantity="*"\nrel=nan\nmeasured=0\nreason="ten chars!!"\n',
     "/budget/0/rel", "finite"),   # nan compares false: it would pass and fail nothing
    ('[[budget]]\nscenario="*"\nquantity="*"\nrel=1e-9\nmeasured=-inf\nreason="ten chars"\n',
     "/budget/0/measured", "finite"),
    ('[[budget]]\nscenario="*"\nquantity="f"\nrel=1e-9\nmeasured=0\nreason="ten chars!!"\n'
     '[[budget]]\nscenario="*"\nquantity="f"\nrel=1e-8\nmeasured=0\nreason="ten chars!!"\n',
     "/budget/1", "duplicates /budget/0"),
])
def test_regression_budgets_that_cannot_fail_are_refused(tmp_path, capsys, runs, body,
                                                         pointer, fragment):
    path = _budgets(tmp_path, body)
    with pytest.raises(Exception) as caught:
        load_regression_budgets(path)
    assert pointer in str(caught.value) and fragment in str(caught.value)
    _tmp, made = runs
    assert main(["compare", str(made["base"]), str(made["again"]), "--budgets",
                 str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and pointer in err and "Traceback" not in err


def test_the_most_specific_regression_budget_applies(tmp_path):
    path = _budgets(tmp_path, "".join(
        f'[[budget]]\nscenario="{s}"\nquantity="{q}"\nbackend="{b}"\nrel={r}\nmeasured=0\n'
        f'reason="ten chars!!"\n' for s, q, b, r in [
            ("*", "*", "*", 1e-9), ("modes", "*", "*", 1e-8), ("modes", "*", "mujoco", 1e-7),
            ("modes", "torsion_1", "*", 1e-6)]))
    budgets = load_regression_budgets(path)
    def value(*key):
        return budgets.find(*key).budget.value
    assert value("swing", "x", "drake") == 1e-9
    assert value("modes", "x", "drake") == 1e-8
    assert value("modes", "x", "mujoco") == 1e-7
    assert value("modes", "torsion_1", "drake") == 1e-6
    assert value("modes", "torsion_1", "mujoco") == 1e-7   # a named backend beats a quantity


def test_the_bundled_regression_budgets_load_and_every_entry_has_its_evidence():
    budgets = load_regression_budgets()
    assert budgets.entries
    for e in budgets.entries:
        b = e.budget
        assert b.value > b.measured >= 0 and math.isfinite(b.value)
        assert "measured" in b.reason
        # the file's rule: 10x the measurement, rounded up to one significant figure
        assert 10 * b.measured <= b.value < 20 * b.measured, e


@pytest.mark.parametrize("content, fragment", [
    (b"", "not a readable MCAP archive"),
    (b"\x89MCAP0\r\n garbage", "not a readable MCAP archive"),
])
def test_unreadable_archives_exit_2_naming_the_file(runs, tmp_path, capsys, content, fragment):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(content)
    _tmp, made = runs
    assert main(["compare", str(made["base"]), str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and fragment in err and "Traceback" not in err
    assert main(["compare", str(tmp_path / "missing.mcap"), str(made["base"])]) == 2
    assert "no such archive" in capsys.readouterr().err


def test_a_truncated_archive_is_a_run_that_did_not_finish(runs, tmp_path, capsys):
    """An archive cut short (a journal left by a killed run, a partial copy) is read up to the
    cut: as NEW it is a run that did not finish, a regression (exit 1) naming the file."""
    _tmp, made = runs
    data = made["base"].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    assert main(["compare", str(made["base"]), str(cut)]) == 1
    out = capsys.readouterr().out
    assert "NEW did not finish: not finished" in out and str(cut) in out


def test_a_trajectory_only_archive_is_not_a_conformance_run(runs, tmp_path, capsys):
    """An MCAP without the conformance metadata (e.g. one another tool wrote) is refused."""
    from mcap.writer import Writer
    path = tmp_path / "other.mcap"
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        writer.finish()
    assert main(["compare", str(runs[1]["base"]), str(path)]) == 2
    assert "not a conformance archive" in capsys.readouterr().err


def test_same_inputs_same_comparison_bytes(runs, capsys):
    _tmp, made = runs
    outs = []
    for _ in range(2):
        assert main(["compare", str(made["base"]), str(made["heavy"]), "--format", "json"]) == 1
        outs.append(capsys.readouterr().out)
    assert outs[0] == outs[1]


def test_an_archived_message_that_breaks_its_schema_is_named(runs, tmp_path, capsys):
    """A comparison message without its verdict fields (hand-made, or another tool's) is
    refused with the topic and the JSON pointer, exit 2, no traceback."""
    from interchange.conformance.archive import ArchiveWriter
    path = tmp_path / "odd.mcap"
    writer = ArchiveWriter(path, "a" * 40)
    writer.add_message("/conformance/comparisons", "comparison", 0.0, {"scenario": "modes"})
    writer.close(True)
    assert main(["compare", str(runs[1]["base"]), str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:/conformance/comparisons" in err and "/pass" in err
    assert "Traceback" not in err
