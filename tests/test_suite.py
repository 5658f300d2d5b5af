"""The conformance suite as a library call: the CLI's JSON is the library's result, formatted."""

from __future__ import annotations

import json

import pytest

from interchange.cli import main
from interchange.conformance.suite import plan_suite, run_conformance, run_planned
from interchange.errors import UsageError
from tests.conftest import require_module


def test_a_request_that_cannot_run_is_refused_before_anything_runs():
    with pytest.raises(UsageError, match="unknown backend"):
        plan_suite(["nope"])
    with pytest.raises(UsageError, match="more than once"):
        plan_suite(["mujoco", "mujoco"])
    with pytest.raises(UsageError, match="NAME@BACKEND"):
        plan_suite(["mujoco"], defects=["flat_line"])
    with pytest.raises(UsageError, match="not in this run"):
        plan_suite(["mujoco"], defects=["flat_line@dart"])


def test_the_cli_prints_the_librarys_result(capsys, tmp_path):
    require_module("mujoco")
    result = run_conformance(["mujoco"], scenarios=["static_tip_load"])
    assert result.complete and result.passed
    assert len(result.verdicts) == 5 and {v.quantity for v in result.verdicts} == {
        "tip_displacement", "tip_rotation", "lead_lag", "droop", "twist"}
    junit = tmp_path / "j.xml"
    assert main(["conform", "--backends", "mujoco", "--scenarios", "static_tip_load",
                 "--format", "json", "--junit", str(junit)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(json.dumps(result.to_json()))
    again = run_planned(plan_suite(["mujoco"], scenarios=["static_tip_load"]))
    assert [v.error for v in again.verdicts] == [v.error for v in result.verdicts]  # determinism
    assert junit.read_text().count("<testcase") == 5
