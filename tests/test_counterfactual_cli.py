"""The counterfactual commands as a user runs them: ``interchange counterfactual``, ``ztcf``,
``zvcf`` and ``dcr`` (JSON names, labels, files written, plots), and their refusals of bad
input (exit 1 with the file and pointer for a bad document, exit 2 for a bad option, nothing
written)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from interchange.swing.api import default_player
from interchange.wire.models._mapping import to_wire
from tests.conftest import example_json, require_module

FITTING = "golf-club/fitting-document/v1"
EXAMPLE = "interchange/wire/examples/fitting-document.json"
#: Four shaft segments keep each command to ~2 s.
FAST = ("--segments", "4")


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "interchange", *args], capture_output=True,
                          text=True)


@pytest.fixture
def candidate(tmp_path):
    data = example_json(FITTING)
    data["head"]["mass_grams"] += 10.0
    path = tmp_path / "heavy.json"
    path.write_text(json.dumps(data))
    return path


def test_counterfactual_reports_every_declared_name(tmp_path, candidate):
    require_module("mujoco")
    out = tmp_path / "cf.json"
    result = _cli("counterfactual", "--baseline", EXAMPLE, "--candidate", str(candidate),
                  *FAST, "--format", "json", "-o", str(out))
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert json.loads(out.read_text()) == data
    assert data["construction"] == "forward twist counterfactual"
    assert data["release"]["event"] == "top"
    assert set(data["state_mapping"]) == {"golfer", "shaft"}
    for key in ("delta_twist_cg", "delta_twist_face"):
        assert set(data[key]) == {"angular_velocity_rad_s", "linear_velocity_m_s"}
    swing = json.loads(_cli("swing", EXAMPLE, *FAST, "--format", "json").stdout)
    names = set(swing["delivery"]) - {"shaft_deflection"}
    assert set(data["delta_delivery"]) == names
    assert set(data["delta_shaft_deflection"]) == {"lead_lag_mm", "droop_mm", "twist_deg",
                                                   "lead_slope_deg"}
    # The baseline side is the swing command's own run of the baseline.
    assert data["baseline"]["delivery"]["clubhead_speed_mps"] == \
        swing["delivery"]["clubhead_speed_mps"]
    assert data["delta_impact_time_s"] > 0.0 and data["delta_delivery"][
        "clubhead_speed_mps"] < 0.0
    text = _cli("counterfactual", "--baseline", EXAMPLE, "--candidate", str(candidate), *FAST)
    assert "delta clubhead speed" in text.stdout and "release: top" in text.stdout


def test_a_candidate_that_is_not_a_fitting_document_is_refused(tmp_path):
    data = example_json(FITTING)
    data["head"]["mass_grams"] = -5.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    out = tmp_path / "cf.json"
    result = _cli("counterfactual", "--baseline", EXAMPLE, "--candidate", str(bad), "-o",
                  str(out))
    assert result.returncode == 1
    assert "bad.json" in result.stderr and "/head/mass_grams" in result.stderr
    assert "Traceback" not in result.stderr and not out.exists()
    player = tmp_path / "player.json"
    player.write_text(json.dumps(example_json("swing-sim/player/v1")))
    result = _cli("counterfactual", "--baseline", EXAMPLE, "--candidate", str(player))
    assert result.returncode == 1 and "golf-club/fitting-document/v1" in result.stderr


@pytest.mark.parametrize("command", ["counterfactual", "ztcf", "zvcf", "dcr"])
def test_a_player_whose_torque_limits_are_not_positive_is_refused(tmp_path, command, candidate):
    data = to_wire(default_player())
    data["admissible_controls"]["box"]["wrist_cock"]["max_nm"] = 0.0
    bad = tmp_path / "flat-player.json"
    bad.write_text(json.dumps(data))
    where = (["--baseline", EXAMPLE, "--candidate", str(candidate)]
             if command == "counterfactual" else [EXAMPLE])
    result = _cli(command, *where, "--player", str(bad))
    assert result.returncode == 1
    assert "/admissible_controls/box/wrist_cock/max_nm" in result.stderr
    assert "must be > 0" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("construction", ["pointwise", "stitched", "forward", "branched"])
def test_ztcf_names_its_construction_and_its_series_are_the_constructions(tmp_path, capsys,
                                                                          construction):
    """Each construction, run as the command (in this process), writes the JSON it prints, is
    labelled with its construction, and its numbers are that construction's: the zero-torque
    swing from the top starts at rest and stays far slower than the real swing (no torque, only
    gravity and the springs), and a branch from the uncocking starts at the real swing's state."""
    from interchange.cli import main

    require_module("mujoco")
    out = tmp_path / "series.json"
    assert main(["ztcf", EXAMPLE, "--construction", construction, *FAST, "-o", str(out),
                 "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert json.loads(out.read_text()) == data
    assert data["construction"] == construction
    assert data["control"].startswith("u: the player's five joint torques")
    if construction == "forward":
        # DEFINITIONS.md: the forward ZTCF from the top is the branched one at t_b = 0, which
        # also carries the achieved swing: with no torque the head stays far slower.
        assert main(["ztcf", EXAMPLE, "--construction", "branched", "--branch-s", "0", *FAST,
                     "--format", "json"]) == 0
        branched = json.loads(capsys.readouterr().out)
        assert branched["head_cg_speed_mps"] == pytest.approx(data["head_cg_speed_mps"],
                                                              rel=1e-12, abs=1e-12)
        assert max(data["head_cg_speed_mps"]) < 0.3 * max(
            branched["achieved"]["head_cg_speed_mps"])
    if construction == "branched":  # default branch: the wrist's final uncocking, from there
        speed, achieved = data["head_cg_speed_mps"], data["achieved"]["head_cg_speed_mps"]
        assert 0.05 < data["branch"]["time_s"] < data["baseline_impact_time_s"]
        assert len(achieved) == len(data["time_s"]) == len(speed)
        assert speed[0] == pytest.approx(achieved[0], rel=1e-9)
    if construction == "pointwise":
        assert main(["ztcf", EXAMPLE, "--construction", construction, *FAST]) == 0
        assert f"{construction} (" in capsys.readouterr().out


def test_zvcf_and_dcr_report_their_series(tmp_path, capsys):
    from interchange.cli import main

    require_module("mujoco")
    assert main(["zvcf", EXAMPLE, *FAST, "--format", "json"]) == 0
    zvcf = json.loads(capsys.readouterr().out)
    assert zvcf["construction"] == "zvcf" and len(zvcf["time_s"]) > 50
    assert main(["dcr", EXAMPLE, *FAST, "--format", "json"]) == 0
    dcr = json.loads(capsys.readouterr().out)
    assert set(dcr["summary"]) == {"at_impact", "maximum", "time_of_maximum_s"}
    assert dcr["projection"]["kind"] == "spatial" and dcr["admissible_set"]["kind"] == "box"
    assert len(dcr["dcr"]) == len(dcr["time_s"]) == len(dcr["realized_drift_to_input_ratio"])
    assert all(x >= 0.0 for x in dcr["dcr"])
    assert main(["dcr", EXAMPLE, *FAST, "--projection", "linear"]) == 0
    text = capsys.readouterr().out
    assert "DCR at impact" in text and "linear acceleration" in text


def test_the_plots_are_png_and_self_contained_html_and_deterministic(tmp_path, candidate):
    require_module("mujoco")
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")
    from interchange.cli import main

    pages = {}
    for name in ("a.png", "a.html", "b.html"):  # in this process: no interpreter start-up
        path = tmp_path / name
        assert main(["counterfactual", "--baseline", EXAMPLE, "--candidate", str(candidate),
                     *FAST, "--plot", str(path)]) == 0
        pages[name] = path.read_bytes()
    assert pages["a.png"].startswith(b"\x89PNG\r\n\x1a\n")
    assert pages["a.html"] == pages["b.html"]
    html = pages["a.html"].decode("utf-8")
    assert "<script src=\"http" not in html and "plotly" in html.lower()
    for label in ("clubhead (CG) speed", "lead", "droop", "twist", "DCR"):
        assert label in html
    ztcf = tmp_path / "ztcf.png"
    assert main(["ztcf", EXAMPLE, "--construction", "forward", *FAST, "--plot", str(ztcf)]) == 0
    assert ztcf.read_bytes().startswith(b"\x89PNG")
    dcr = tmp_path / "dcr.html"
    assert main(["dcr", EXAMPLE, *FAST, "--plot", str(dcr)]) == 0
    assert "DCR" in dcr.read_text("utf-8")


@pytest.mark.parametrize("args, phrase", [
    (["dcr", EXAMPLE, "--epsilon", "nan"], "--epsilon must be finite and > 0"),
    (["dcr", EXAMPLE, "--epsilon", "0"], "--epsilon must be finite and > 0"),
    (["dcr", EXAMPLE, "--epsilon", "1e300"], "--epsilon must be finite and > 0"),
    (["dcr", EXAMPLE, "--angular-length-mm", "inf"], "--angular-length-mm must be finite"),
    (["dcr", EXAMPLE, "--angular-length-mm", "5e4"], "--angular-length-mm must be finite"),
    (["zvcf", EXAMPLE, "--stride", "0"], "--stride must be in [1, 1000]"),
    (["ztcf", EXAMPLE, "--sample-ms", "1e308"], "--sample-ms must be in (0, 5]"),
    (["ztcf", EXAMPLE, "--segments", "0"], "--segments must be in [1,"),
    (["ztcf", EXAMPLE, "--plot", "x.svg", "--construction", "forward"], "writes .png or .html"),
    (["ztcf", EXAMPLE, "--plot", "x.png"], "use it with --construction forward or branched"),
    (["dcr", EXAMPLE, "-o", "/nonexistent-dir/x.json"], "does not exist"),
    (["counterfactual", "--baseline", EXAMPLE], "required: --candidate"),
])
def test_bad_options_are_usage_errors(args, phrase):
    result = _cli(*args)
    assert result.returncode == 2, result.stderr
    assert phrase in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("construction, option", [("pointwise", "--at-s"),
                                                   ("branched", "--branch-s")])
def test_a_time_outside_the_downswing_is_a_usage_error(construction, option):
    require_module("mujoco")
    result = _cli("ztcf", EXAMPLE, "--construction", construction, option, "3", *FAST)
    assert result.returncode == 2 and f"{option}: the time must be within the downswing" \
        in result.stderr
    assert "Traceback" not in result.stderr
