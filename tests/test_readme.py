"""The README says what the code does: its figures are computed, its commands run in the order
given, and its test command is the one CI runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

from interchange.conformance.runner import planned_comparisons
from interchange.conformance.scenario import default_scenarios
from interchange.head.driver import write_driver_head

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")
ENGINES = {"one": 1, "two": 2, "three": 3, "five": 5}


def _code_blocks() -> list[str]:
    return re.findall(r"```(?:sh|python)?\n(.*?)```", README, re.S)


def test_comparison_counts_are_those_the_runner_makes():
    scenarios = default_scenarios()
    claims = re.findall(r"\b(\w+) engines: (\d+) comparisons", README, re.I)
    assert len(claims) >= 3
    for word, count in claims:
        assert int(count) == planned_comparisons(scenarios, ENGINES[word.lower()]), word
    # the excerpt of a two-engine run
    line = re.search(r"^(\d+) comparison\(s\): (\d+) within budget", README, re.M)
    assert int(line.group(1)) == int(line.group(2)) == planned_comparisons(scenarios, 2)


def test_commands_use_examples_only_after_the_step_that_creates_them():
    text = "\n".join(_code_blocks())
    created = text.index("interchange examples --copy examples")
    first_use = min(m.start() for m in re.finditer(r"examples/", text))
    assert first_use > created


def test_the_test_command_is_the_one_ci_runs():
    """The README gives the fast tier's command (plain ``python -m pytest``) and the full
    tier's (``--full``), and CI's last line is the full tier's, exactly."""
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").strip().splitlines()[-1]
    assert ci in README and ci.endswith("&& python -m pytest --full")
    assert ci.removesuffix(" --full") + "\n```" in README  # the fast tier: the same, plain
    assert "INTERCHANGE_REQUIRE=trimesh,mujoco,pydrake,dartpy,pybullet,opensim" in README


def test_the_driver_head_is_three_parts_and_an_envelope(tmp_path):
    assert "3 OBJ parts, an envelope, a manifest" in README
    manifest = json.loads(write_driver_head(tmp_path).read_text(encoding="utf-8"))
    assert [p["name"] for p in manifest["parts"]] == ["body", "crown", "weight"]
    assert (tmp_path / manifest["envelope"]).is_file()
    assert sorted(p.name for p in tmp_path.glob("*.obj")) == ["body.obj", "crown.obj",
                                                              "envelope.obj", "weight.obj"]


def test_the_project_metadata_is_complete():
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert (ROOT / "LICENSE").read_text(encoding="utf-8").lstrip().startswith("Apache License")
    assert project["license"] == "Apache-2.0" and project["license-files"] == ["LICENSE"]
    assert project["urls"]
    ignored = (ROOT / ".gitignore").read_text(encoding="utf-8").splitlines()
    assert "MUJOCO_LOG.TXT" in ignored and "opensim.log" in ignored


def test_no_engine_log_is_tracked():
    import shutil
    import subprocess

    import pytest

    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    tracked = subprocess.run(["git", "-C", str(ROOT), "ls-files", "MUJOCO_LOG.TXT",
                              "opensim.log"], capture_output=True, text=True, check=True).stdout
    assert tracked == "", "an engine's log is tracked (OpenSim rewrites its own at every run)"
