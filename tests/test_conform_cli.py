"""``interchange conform`` end to end: exit codes, JSON, JUnit, and the MCAP archive read back
with the ``mcap`` reader (independently of the writer) and validated against the schemas."""

from __future__ import annotations

import hashlib
import json
from importlib import resources
from pathlib import Path

import jsonschema
import pytest

from backends import base
from interchange import wire
from interchange.cli import main
from tests.conftest import require_module

SCHEMAS = Path(__file__).resolve().parent.parent / "schemas"
EXAMPLE = resources.files("interchange.examples").joinpath("fitting-document.json")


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
    assert len(out["scenarios"]) == 5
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
                  "foxglove.FrameTransform":
                  jsonschema.Draft202012Validator(_schema("foxglove-frame-transform.schema.json")),
                  "interchange/conformance-comparison/v1":
                  jsonschema.Draft202012Validator(_schema("conformance-comparison.v1.schema.json")),
                  "interchange/conformance-result/v1":
                  jsonschema.Draft202012Validator(_schema("conformance-result.v1.schema.json"))}
    counts: dict[str, int] = {}
    with archive.open("rb") as stream:
        reader = make_reader(stream)
        for schema, channel, message in reader.iter_messages():
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            assert json.loads(schema.data) == json.loads(json.dumps(json.loads(schema.data)))
            data = json.loads(message.data)
            validators[schema.name].validate(data)
            counts[schema.name] = counts.get(schema.name, 0) + 1
            if schema.name == "swing-sim/delivery-trajectory/v1":
                wire.from_json(data)  # also the project's own cross-field rules
    with archive.open("rb") as stream:
        reader = make_reader(stream)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = {a.name: a.data for a in reader.iter_attachments()}
    assert counts["swing-sim/delivery-trajectory/v1"] == 3  # the three dynamic scenarios
    assert counts["interchange/conformance-comparison/v1"] == len(out["verdicts"])
    assert counts["foxglove.FrameTransform"] == 21 * (1000 + 500 + 200)  # head + 20 segments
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
    assert info["complete"] is True and len(info["finished"]) == 5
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


def test_exit_1_with_an_impossible_budget(tmp_path, capsys):
    require_module("mujoco")
    budgets = tmp_path / "zero.toml"
    budgets.write_text('budgets_version = "interchange/conformance-budgets/v1"\n[[budget]]\n'
                       'scenario = "*"\nquantity = "*"\nagainst = "oracle"\nabs = 0.0\n'
                       'rel = 0.0\nreason = "impossible on purpose (test)"\n', encoding="utf-8")
    assert main(["conform", "--backends", "mujoco", "--scenarios", "modes",
                 "--budgets", str(budgets)]) == 1
    text = capsys.readouterr().out
    assert "OVER BUDGET" in text and "impossible on purpose" in text


@pytest.mark.parametrize("argv, fragment", [
    (["--backends", "nope"], "unknown backend 'nope'"),
    (["--scenarios", "nope"], "unknown scenario 'nope'"),
    (["--budgets", "/nonexistent/b.toml"], "cannot read budgets"),
    (["--archive", "/nonexistent/dir/run.mcap"], "does not exist"),
])
def test_exit_2_on_setup_errors(capsys, argv, fragment):
    assert main(["conform", *argv]) == 2
    assert fragment in capsys.readouterr().err


def test_an_interrupted_run_leaves_a_readable_archive(tmp_path, monkeypatch, capsys):
    require_module("mujoco")
    import conformance.runner as runner

    real, calls = runner.run_one, []

    def flaky(scenario, backend, **kwargs):
        calls.append(scenario.name)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(scenario, backend, **kwargs)

    monkeypatch.setattr(runner, "run_one", flaky)
    archive = tmp_path / "cut.mcap"
    assert main(["conform", "--backends", "mujoco", "--scenarios", "modes,static_tip_load",
                 "--archive", str(archive)]) == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and "readable archive of what finished: modes/mujoco" in err
    assert main(["archive", "info", str(archive), "--format", "json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["complete"] is False and info["finished"] == ["modes/mujoco"]
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_same_run_same_archive_bytes(tmp_path):
    require_module("mujoco")
    paths = [tmp_path / "a.mcap", tmp_path / "b.mcap"]
    for p in paths:
        assert main(["conform", "--backends", "mujoco", "--scenarios", "modes,driven_torque",
                     "--archive", str(p), "--format", "json"]) == 0
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_two_backends_are_compared_pairwise(capsys):
    require_module("mujoco")
    require_module("pydrake")
    assert main(["conform", "--backends", "mujoco,drake", "--scenarios", "modes,driven_torque",
                 "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    pairwise = [v for v in out["verdicts"] if v["reference"] == "mujoco"]
    assert {v["backend"] for v in pairwise} == {"drake"}
    assert len(pairwise) == 5 + 10 and all(v["pass"] for v in pairwise)


def test_all_skips_unavailable_backends_with_the_reason(capsys, monkeypatch):
    require_module("mujoco")
    # An engine that does not import here: a registry entry whose module is missing.
    monkeypatch.setitem(base.REGISTRY, "absent", ("backends.absent_engine_backend", "absent"))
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
