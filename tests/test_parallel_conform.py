"""``conform --jobs N``: the runs in worker processes give the same verdicts, errors and archive
bytes as one job (conformance/parallel.py), planted defects still fail, bad values are usage
errors."""

from __future__ import annotations

import json

import pytest

from interchange.cli import main
from interchange.conformance.parallel import default_jobs
from interchange.conformance.suite import plan_suite, run_planned
from tests.conftest import require_module


@pytest.fixture(autouse=True)
def engines():
    """Every run here is MuJoCo and DART (skipped, not a collection error, without them)."""
    require_module("mujoco")
    require_module("dartpy")

#: Cheap scenarios of all three kinds the club rigs run: a static, a modal, a driven one.
SCENARIOS = ["static_tip_load", "modes", "driven_torque"]


def _run(tmp_path, jobs: int, defects=None):
    archive = tmp_path / f"jobs{jobs}.mcap"
    plan = plan_suite(["mujoco", "dart"], scenarios=SCENARIOS, defects=defects)
    result = run_planned(plan, archive_path=archive, revision="test", jobs=jobs)
    verdicts = json.dumps([v.to_json() for v in result.verdicts], sort_keys=True)
    return result, verdicts, archive.read_bytes()


def test_two_jobs_give_the_same_verdicts_and_archive_bytes_as_one(tmp_path):
    one, verdicts_1, archive_1 = _run(tmp_path, 1)
    two, verdicts_2, archive_2 = _run(tmp_path, 2)
    assert one.passed and two.passed
    # every comparison of the plan was made, in the plan's order
    assert len(one.verdicts) == len(two.verdicts) > 20
    assert verdicts_1 == verdicts_2
    assert archive_1 == archive_2
    assert [(o.scenario, o.backend) for o in two.outputs] == [
        (s, b) for s in SCENARIOS for b in ("mujoco", "dart")]


def test_a_planted_defect_fails_the_same_verdicts_in_a_worker(tmp_path):
    one, verdicts_1, _ = _run(tmp_path, 1, ["torsion_stiffness_minus_5pct@dart"])
    two, verdicts_2, _ = _run(tmp_path, 2, ["torsion_stiffness_minus_5pct@dart"])
    assert not two.passed and verdicts_1 == verdicts_2
    failed = {(v.scenario, v.backend, v.quantity) for v in two.verdicts if not v.passed}
    assert ("modes", "dart", "torsion_1") in failed
    assert all(backend == "dart" for _, backend, _ in failed)
    assert next(o for o in two.outputs if o.backend == "dart").defect == (
        "torsion_stiffness_minus_5pct")


def test_the_command_with_jobs_prints_the_same_json(tmp_path, capsys):
    texts = []
    for jobs in ("1", "2"):
        code = main(["conform", "--backends", "mujoco", "--scenarios", "modes,static_tip_load",
                     "--jobs", jobs, "--format", "json"])
        texts.append(capsys.readouterr().out)
        assert code == 0
    assert texts[0] == texts[1] and json.loads(texts[0])["passed"] is True


@pytest.mark.parametrize("value", ["0", "-2", "two"])
def test_jobs_must_be_a_whole_number_of_at_least_one(value, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["conform", "--backends", "mujoco", "--jobs", value])
    assert stop.value.code == 2
    assert "--jobs" in capsys.readouterr().err


def test_the_default_is_the_cores_this_process_may_use():
    import os

    assert default_jobs() == len(os.sched_getaffinity(0)) >= 1


def _crash(plant):
    """A planted defect that kills the worker process building the plant (an engine crash)."""
    import os

    os._exit(3)


def test_a_worker_that_dies_fails_its_own_runs_only(tmp_path):
    from interchange.conformance.defects import Defect
    from interchange.conformance.runner import run_suite
    from interchange.conformance.scenario import default_scenarios

    crash = Defect("worker_crash", "the worker dies", (), plant=_crash)
    plan = plan_suite(["mujoco", "dart"], scenarios=["static_tip_load", "modes"])
    suite = run_suite(plan.scenarios, plan.backends, plan.budgets, defects={"dart": crash},
                      jobs=2)
    died = [v for v in suite.verdicts if v.quantity == "(run)"]
    assert [(v.scenario, v.backend) for v in died] == [("static_tip_load", "dart"),
                                                       ("modes", "dart")]
    assert all("the worker process running it died" in v.reason for v in died)
    # MuJoCo's runs, in flight when the pool broke, were run again and judged
    assert [(o.scenario, o.backend) for o in suite.outputs] == [("static_tip_load", "mujoco"),
                                                                ("modes", "mujoco")]
    assert all(v.passed for v in suite.verdicts if v.backend == "mujoco")
    assert default_scenarios  # the bundled scenarios, as the plan read them
