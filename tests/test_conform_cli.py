"""``interchange conform`` end to end: exit codes, JSON, JUnit, and the MCAP archive read back
with the ``mcap`` reader (independently of the writer) and validated against the schemas."""

from __future__ import annotations

import hashlib
import json
from importlib import resources
from pathlib import Path

import jsonschema
import pytest

from interchange import wire
from interchange.backends import base
from interchange.cli import main
from tests.conftest import require_module

#: Its module fixtures are computed once: on one xdist worker (docs/testing.md).
pytestmark = pytest.mark.xdist_group("conform_cli")

SCHEMAS = Path(__file__).resolve().parent.parent / "schemas"
EXAMPLE = resources.files("interchange.wire.examples").joinpath("fitting-document.json")


def _schema(name: str) -> dict:
    return json.loads((SCHEMAS / name).read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def mujoco_run(tmp_path_factory):
    """One run on MuJoCo (all bundled scenarios), archived, with JSON and JUnit output."""
    require_module("mujoco")
    out = tmp_path_factory.mktemp("run")
    archive, junit = out / "run.mcap", out / "run.xml"
    import contextlib
    import io
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        status = main(["conform", "--backends", "mujoco", "--archive", str(archive),
                       "--junit", str(junit), "--format", "json"])
    return status, json.loads(buffer.getvalue()), archive, junit


def test_exit_0_and_json_contract(mujoco_run):
    status, out, _, _ = mujoco_run
    assert status == 0 and out["passed"] is True
    assert out["backends"] == ["mujoco"]
    assert len(out["scenarios"]) == 7
    v = out["verdicts"][0]
    assert set(v) >= {"scenario", "backend", "reference", "quantity", "error", "budget", "pass"}
    assert all(x["reference"].startswith("oracle:") for x in out["verdicts"])  # one backend


def test_junit_lists_every_comparison(mujoco_run):
    from xml.etree import ElementTree as ET
    _, out, _, junit = mujoco_run
    root = ET.parse(junit).getroot()
    assert len(root.findall(".//testcase")) == len(out["verdicts"])
    assert root.get("failures") == "0"


def test_archive_reads_back_and_every_message_validates(mujoco_run):
    from mcap.reader import make_reader

    _, out, archive, _ = mujoco_run
    validators = {"swing-sim/delivery-trajectory/v1":
                  jsonschema.Draft202012Validator(_schema("delivery-trajectory.v1.schema.json")),
                  "foxglove.FrameTransforms":
                  jsonschema.Draft202012Validator(_schema("foxglove-frame-transforms.schema.json")),
                  "interchange/conformance-comparison/v1":
                  jsonschema.Draft202012Validator(_schema("conformance-comparison.v1.schema.json")),
                  "interchange/conformance-result/v1":
                  jsonschema.Draft202012Validator(_schema("conformance-result.v1.schema.json"))}
    counts: dict[str, int] = {}
    frames: set[int] = set()
    with archive.open("rb") as stream:
        reader = make_reader(stream)
        for schema, channel, message in reader.iter_messages():
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            assert json.loads(schema.data) == json.loads(json.dumps(json.loads(schema.data)))
            data = json.loads(message.data)
            validators[schema.name].validate(data)
            counts[schema.name] = counts.get(schema.name, 0) + 1
            if schema.name == "foxglove.FrameTransforms":
                frames.add(len(data["transforms"]))
            if schema.name == "swing-sim/delivery-trajectory/v1":
                wire.from_json(data)  # also the project's own cross-field rules
    with archive.open("rb") as stream:
        reader = make_reader(stream)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = {a.name: a.data for a in reader.iter_attachments()}
    assert counts["swing-sim/delivery-trajectory/v1"] == 5  # the five dynamic scenarios
    assert counts["interchange/conformance-comparison/v1"] == len(out["verdicts"])
    assert counts["foxglove.FrameTransforms"] == 1000 + 500 + 200  # one per sample
    assert frames == {21}  # the head and 20 segments in each
    digest = hashlib.sha256(EXAMPLE.read_bytes()).hexdigest()
    assert metadata["inputs"]["document:example:fitting-document.json"] == digest
    assert attachments["example:fitting-document.json"] == EXAMPLE.read_bytes()
    assert metadata["status"]["complete"] == "true"
    assert json.loads(metadata["engine/mujoco"]["settings"])["integrator"] == "mjINT_DISCRETE"
    assert metadata["interchange"]["version"]


def test_archive_info_and_export(mujoco_run, tmp_path, capsys):
    _, _, archive, _ = mujoco_run
    assert main(["archive", "info", str(archive), "--format", "json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["complete"] is True and len(info["finished"]) == 7
    target = tmp_path / "traj.json"
    assert main(["archive", "export", str(archive), "--scenario", "free_vibration",
                 "--backend", "mujoco", "-o", str(target)]) == 0
    doc = wire.load(target)
    assert len(doc.samples) == 1000
    assert doc.engine_metadata.integrator == "mjINT_DISCRETE"
    assert target.read_bytes() == wire.dump_bytes(doc)  # canonical
    assert main(["archive", "export", str(archive), "--scenario", "modes",
                 "--backend", "mujoco"]) == 1
    assert "no trajectory" in capsys.readouterr().err


def _oracle_budget(tmp_path, rel: float, measured: float, reason: str):
    """A budgets file of one relative entry for every comparison against the oracle."""
    path = tmp_path / "budgets.toml"
    path.write_text('budgets_version = "interchange/conformance-budgets/v1"\nmax_factor = 10\n'
                    '[[budget]]\nscenario = "*"\nquantity = "*"\nagainst = "oracle"\n'
                    f'rel = {rel!r}\nmeasured = {measured!r}\nreason = "{reason}"\n',
                    encoding="utf-8")
    return path


def test_exit_1_with_an_impossible_budget(tmp_path, capsys):
    require_module("mujoco")
    budgets = _oracle_budget(tmp_path, 1e-9, 1e-9, "impossible on purpose (test)")
    assert main(["conform", "--backends", "mujoco", "--scenarios", "modes",
                 "--budgets", str(budgets)]) == 1
    text = capsys.readouterr().out
    assert "OVER BUDGET" in text and "impossible on purpose" in text


@pytest.mark.parametrize("argv, status, fragment", [
    # names and option values the command line gets wrong: usage errors, 2
    (["--backends", "nope"], 2, "unknown backend 'nope'"),
    (["--backends", "mujoco,mujoco"], 2, "names mujoco more than once"),
    (["--backends", ""], 2, "--backends is empty"),
    (["--scenarios", "nope"], 2, "unknown scenario 'nope'"),
    (["--scenarios", "modes,modes"], 2, "named more than once"),
    (["--archive", "/nonexistent/dir/run.mcap"], 2, "does not exist"),
    (["--plant-defect", "nope@mujoco", "--backends", "mujoco"], 2, "unknown planted defect"),
    (["--plant-defect", "flat_line", "--backends", "mujoco"], 2, "give NAME@BACKEND"),
    (["--plant-defect", "flat_line@drake", "--backends", "mujoco"], 2, "not in this run"),
    (["--require-backends", "nope"], 2, "unknown backend 'nope'"),
    (["--backends", "mujoco", "--require-backends", "dart"], 2, "leaves out"),
    # files the command reads that are missing or bad: input errors, 1
    (["--budgets", "/nonexistent/b.toml"], 1, "cannot read budgets"),
    (["--scenarios", "/nonexistent/s.toml"], 1, "no such scenario file"),
])
def test_setup_errors_exit_by_the_one_rule(capsys, argv, status, fragment):
    require_module("mujoco")
    assert main(["conform", *argv]) == status
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err


def test_a_required_backend_that_is_missing_exits_2(capsys, monkeypatch):
    require_module("mujoco")
    monkeypatch.setitem(base.REGISTRY, "absent",
                        ("interchange.backends.absent_engine_backend", "absent"))
    assert main(["conform", "--scenarios", "modes", "--require-backends", "mujoco,absent"]) == 2
    err = capsys.readouterr().err
    assert "backend 'absent' is not installed" in err
    assert 'pip install "interchange-golf[absent]"' in err
    # 'all' means every backend interchange knows, so a missing one fails the same way
    assert main(["conform", "--scenarios", "modes", "--require-backends", "all"]) == 2


def test_any_exception_in_a_run_is_a_failed_verdict(monkeypatch, capsys):
    require_module("mujoco")
    import interchange.conformance.runner as runner

    def broken(*args, **kwargs):
        raise ValueError("an engine's own exception type")

    monkeypatch.setattr(runner, "static_response", broken)
    # --jobs 1: the monkeypatch reaches this process only, not a worker
    assert main(["conform", "--jobs", "1", "--backends", "mujoco", "--scenarios",
                 "static_tip_load,modes", "--format", "json"]) == 1
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    out = json.loads(captured.out)
    failed = [v for v in out["verdicts"] if not v["pass"]]
    assert [(v["scenario"], v["quantity"]) for v in failed] == [("static_tip_load", "(run)")]
    assert "unexpected ValueError: an engine's own exception type" in failed[0]["reason"]
    assert all(v["pass"] for v in out["verdicts"] if v["scenario"] == "modes")


def test_a_quantity_that_cannot_be_measured_fails_alone(monkeypatch, capsys):
    # An overdamped ring-down has no zero crossings: the ring-down quantities fail with the
    # reason, the trajectory comparisons are still judged.
    require_module("mujoco")
    import interchange.conformance.runner as runner
    from interchange.errors import AnalysisError

    def flat(times_s, signal):
        raise AnalysisError("fewer than two upward zero crossings (test)")

    monkeypatch.setattr(runner, "zero_crossing_frequency_hz", flat)
    assert main(["conform", "--jobs", "1", "--backends", "mujoco", "--scenarios",
                 "torsion_ring", "--format", "json"]) == 1
    out = json.loads(capsys.readouterr().out)
    failed = {v["quantity"]: v for v in out["verdicts"] if not v["pass"]}
    assert set(failed) == {"ring_torsion", "ring_torsion_damping"}
    assert "mujoco could not produce it: fewer than two upward zero crossings (test)" \
        in failed["ring_torsion"]["reason"]
    assert failed["ring_torsion"]["error"] is None


def test_a_planted_defect_fails_the_run_and_is_recorded(tmp_path, capsys):
    require_module("mujoco")
    archive = tmp_path / "broken.mcap"
    assert main(["conform", "--backends", "mujoco", "--scenarios", "modes",
                 "--plant-defect", "torsion_stiffness_minus_5pct@mujoco",
                 "--archive", str(archive), "--format", "json"]) == 1
    captured = capsys.readouterr()
    assert "planted defect torsion_stiffness_minus_5pct in mujoco" in captured.err
    out = json.loads(captured.out)
    assert out["planted_defects"] == {"mujoco": "torsion_stiffness_minus_5pct"}
    failed = {v["quantity"] for v in out["verdicts"] if not v["pass"]}
    assert failed == {"torsion_1"}  # GJ −5 %: torsion −2.5 %, bending untouched
    assert main(["archive", "info", str(archive)]) == 0
    assert "[planted defect: torsion_stiffness_minus_5pct]" in capsys.readouterr().out


def test_an_interrupted_run_leaves_a_readable_archive(tmp_path, monkeypatch, capsys):
    require_module("mujoco")
    import interchange.conformance.runner as runner

    real, calls = runner.run_one, []

    def flaky(scenario, backend, **kwargs):
        calls.append(scenario.name)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(scenario, backend, **kwargs)

    monkeypatch.setattr(runner, "run_one", flaky)
    archive = tmp_path / "cut.mcap"
    assert main(["conform", "--jobs", "1", "--backends", "mujoco", "--scenarios",
                 "modes,static_tip_load", "--archive", str(archive)]) == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and "readable archive of what finished: modes/mujoco" in err
    assert main(["archive", "info", str(archive), "--format", "json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["complete"] is False and info["finished"] == ["modes/mujoco"]
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("content, fragment", [
    (b"", "not a readable MCAP archive"),
    (b"not an mcap file at all", "not a readable MCAP archive"),
    (b"\x89MCAP0\r\n" + b"\xff" * 64, "not a readable MCAP archive"),
])
def test_damaged_archives_are_refused_cleanly(tmp_path, capsys, content, fragment):
    path = tmp_path / "bad.mcap"
    path.write_bytes(content)
    for argv in (["archive", "info", str(path)],
                 ["archive", "export", str(path), "--scenario", "modes", "--backend", "mujoco"]):
        assert main(argv) == 1
        err = capsys.readouterr().err
        assert fragment in err and str(path) in err and "Traceback" not in err


def test_a_truncated_archive_gives_its_whole_runs_and_says_it_is_cut(mujoco_run, tmp_path,
                                                                      capsys):
    """An archive cut short anywhere (a partial download, a full disk) is read up to the cut:
    the runs whose blocks are whole are there, the rest is reported missing, and the status
    says the file is not finished; never a traceback."""
    _, _, archive, _ = mujoco_run
    data = archive.read_bytes()
    assert main(["archive", "info", str(archive), "--format", "json"]) == 0
    runs = json.loads(capsys.readouterr().out)["finished"]
    for cut in (len(data) * 9 // 10, len(data) - 40, 100):
        path = tmp_path / f"cut{cut}.mcap"
        path.write_bytes(data[:cut])
        assert main(["archive", "info", str(path), "--format", "json"]) == 0
        info = json.loads(capsys.readouterr().out)
        assert info["file_finished"] is False
        if cut == len(data) - 40:  # within the index after the data: every run is there
            assert info["complete"] is True and info["finished"] == runs
            continue
        assert info["complete"] is False and "not finished" in info["reason"]
        assert info["finished"] == runs[:len(info["finished"])]  # a prefix of the whole
        if cut == 100:
            assert info["finished"] == []
        missing = next(r for r in runs if r not in info["finished"])
        scenario, backend = missing.split("/")
        assert main(["archive", "export", str(path), "--scenario", scenario,
                     "--backend", backend]) == 1
        err = capsys.readouterr().err
        assert "no trajectory" in err and "not complete" in err and "Traceback" not in err
    half = tmp_path / f"cut{len(data) * 9 // 10}.mcap"
    assert main(["archive", "info", str(half), "--format", "json"]) == 0
    kept = [t.split("/")[2:4] for t in json.loads(capsys.readouterr().out)["topics"]
            if t.endswith("/trajectory")]
    assert kept  # the first 90 % holds whole runs with their trajectories
    for scenario, backend in kept:
        assert main(["archive", "export", str(half), "--scenario", scenario,
                     "--backend", backend]) == 0
        assert json.loads(capsys.readouterr().out)["trajectory_samples"]
    assert main(["archive", "info", str(tmp_path)]) == 1  # a directory
    assert "no such archive" in capsys.readouterr().err


def test_outputs_follow_the_umask(tmp_path):
    require_module("mujoco")
    import os

    old = os.umask(0o027)
    try:
        assert main(["conform", "--backends", "mujoco", "--scenarios", "modes", "--archive",
                     str(tmp_path / "run.mcap"), "--junit", str(tmp_path / "run.xml")]) == 0
    finally:
        os.umask(old)
    for name in ("run.mcap", "run.xml"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o640, name


def test_same_run_same_archive_bytes(tmp_path):
    require_module("mujoco")
    paths = [tmp_path / "a.mcap", tmp_path / "b.mcap"]
    for p in paths:
        assert main(["conform", "--backends", "mujoco", "--scenarios", "modes,driven_torque",
                     "--archive", str(p), "--format", "json"]) == 0
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_two_backends_are_compared_pairwise(capsys):
    require_module("mujoco")
    require_module("dartpy")
    assert main(["conform", "--backends", "mujoco,dart", "--scenarios", "modes,driven_torque",
                 "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    pairwise = [v for v in out["verdicts"] if v["reference"] == "mujoco"]
    assert {v["backend"] for v in pairwise} == {"dart"}
    assert len(pairwise) == 5 + 10 and all(v["pass"] for v in pairwise)


def test_all_skips_unavailable_backends_with_the_reason(capsys, monkeypatch):
    require_module("mujoco")
    # An engine that does not import here: a registry entry whose module is missing.
    monkeypatch.setitem(base.REGISTRY, "absent",
                        ("interchange.backends.absent_engine_backend", "absent"))
    assert main(["conform", "--scenarios", "modes", "--format", "json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    skipped = {s["name"]: s for s in out["skipped_backends"]}
    assert set(skipped) == {"absent"} | (set(base.REGISTRY) - set(base.available_backends()))
    assert skipped["absent"]["install"] == 'pip install "interchange-golf[absent]"'
    assert "skipping backend absent: not installed (No module named" in captured.err
    assert set(out["backends"]).isdisjoint(skipped)
    assert main(["conform", "--backends", "absent"]) == 2
    err = capsys.readouterr().err
    assert "not installed" in err and 'pip install "interchange-golf[absent]"' in err


def test_conform_help_lists_the_scenarios_and_defects(capsys):
    from interchange.conformance.defects import DEFECTS
    from interchange.conformance.scenario import scenario_names

    with pytest.raises(SystemExit):
        main(["conform", "--help"])
    text = capsys.readouterr().out
    assert "bundled scenarios: " + ", ".join(scenario_names()) in text
    assert all(name in text for name in DEFECTS)


def test_an_unbounded_ratio_is_null_in_json_not_a_traceback(tmp_path, capsys):
    # A relative budget on a quantity whose oracle is 0 (a pure torque's linear momentum):
    # every nonzero error is infinitely over it, and JSON has no infinity.
    require_module("mujoco")
    budgets = _oracle_budget(tmp_path, 0.5, 0.1, "relative on purpose (test)")
    assert main(["conform", "--backends", "mujoco", "--scenarios", "driven_torque",
                 "--budgets", str(budgets), "--format", "json"]) == 1
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    out = json.loads(captured.out)
    assert [v["quantity"] for v in out["verdicts"] if not v["pass"]] == ["linear_momentum"]
    assert out["budget_usage"][0]["worst"] is None


def test_a_defect_that_needs_fixed_steps_is_refused_on_a_variable_step_engine(capsys):
    require_module("opensim")
    assert main(["conform", "--backends", "opensim", "--plant-defect",
                 "stale_readings@opensim"]) == 2
    assert "needs a fixed-step backend" in capsys.readouterr().err


def test_outputs_that_name_a_directory_are_refused_before_the_run(tmp_path, capsys):
    require_module("mujoco")
    for option in ("--junit", "--archive"):
        assert main(["conform", "--backends", "mujoco", "--scenarios", "modes", option,
                     str(tmp_path)]) == 2
        assert "names a directory" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_scenario_no_backend_can_run_fails(monkeypatch, capsys):
    require_module("mujoco")
    import dataclasses
    import importlib

    backend = base.get_backend("mujoco")
    monkeypatch.setattr(importlib.import_module("interchange.backends.mujoco_backend"), "BACKEND",
                        dataclasses.replace(backend, capabilities=frozenset({"static"})))
    assert main(["conform", "--backends", "mujoco", "--scenarios", "modes",
                 "--format", "json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert [v["quantity"] for v in out["verdicts"]] == ["(run)"]
    assert "no backend of this run declares the 'modal' capability" in out["verdicts"][0]["reason"]
