"""``interchange modal``, ``static`` and ``backends``: JSON contract, oracle defaults, errors."""

from __future__ import annotations

import json
from importlib import resources

import pytest

from interchange.cli import main
from tests.conftest import require_module

EXAMPLE = str(resources.files("interchange.wire.examples").joinpath("fitting-document.json"))


def _json(capsys, *argv: str):
    assert main([*argv, "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_modal_without_backend_is_the_oracle(capsys):
    out = _json(capsys, "modal", EXAMPLE)
    assert out["backend"] is None and out["source"].startswith("finite elements")
    assert len(out["bending_hz"]["x"]) == 2 and len(out["bending_hz"]["y"]) == 2
    # The lint reads the same oracle: its FREQUENCY finding quotes this number (docs/lint.md;
    # the value itself is pinned in tests/test_regression_pins.py).
    from interchange import wire
    from interchange.wire.lint.fitting_document import lint_fitting_document

    stated = next(f for f in lint_fitting_document(wire.load(EXAMPLE)) if f.code == "FREQUENCY")
    assert f"{out['bending_cpm']['y'][0]:.1f} cpm" in stated.message
    assert out["bending_cpm"]["x"][0] > out["bending_cpm"]["y"][0]  # stiffer toward the face
    assert out["torsion_cpm"][0] == pytest.approx(60 * out["torsion_hz"][0], rel=1e-15)


def test_modal_clamp_zero_is_clamped_at_the_butt(capsys):
    out = _json(capsys, "modal", EXAMPLE, "--clamp-mm", "0")
    assert out["bending_cpm"]["y"][0] == pytest.approx(177.6, abs=0.1)


def test_modal_with_a_backend_reports_settings_and_the_oracle(capsys):
    require_module("mujoco")
    out = _json(capsys, "modal", EXAMPLE, "--backend", "mujoco", "--segments", "10")
    assert out["backend"] == "mujoco" and out["segments"] == 10
    assert out["settings"]["integrator"] == "mjINT_DISCRETE"
    assert out["bending_hz"]["x"][0] == pytest.approx(out["oracle"]["bending_hz"]["x"][0],
                                                      rel=0.02)
    assert out["damping_ratio"]["torsion"][0] == pytest.approx(
        1e-4 * 3.141592653589793 * out["torsion_hz"][0], rel=1e-12)


def test_static_json_contract(capsys):
    require_module("mujoco")
    out = _json(capsys, "static", EXAMPLE, "--backend", "mujoco", "--tip-force-n", "0,1,0")
    assert len(out["tip_displacement_mm"]) == 3 and len(out["tip_rotation_deg"]) == 3
    assert set(out["deflection"]) == {"lead_lag_mm", "droop_mm", "twist_deg"}
    # +y_B is toe-up for a right-handed club: positive droop (docs/conventions.md).
    assert out["deflection"]["droop_mm"] == pytest.approx(out["tip_displacement_mm"][1])
    assert out["tip_displacement_mm"][1] == pytest.approx(
        out["oracle"]["tip_displacement_mm"][1], rel=0.02)


def test_static_newton_and_stepping_give_one_answer_and_absurd_loads_are_refused(capsys):
    require_module("mujoco")
    newton = _json(capsys, "static", EXAMPLE, "--backend", "mujoco", "--segments", "8",
                   "--tip-force-n", "5,0,0")
    stepped = _json(capsys, "static", EXAMPLE, "--backend", "mujoco", "--segments", "8",
                    "--tip-force-n", "5,0,0", "--solve", "stepping")
    assert newton["solve"] == "Newton on its forces and kinematics"
    assert stepped["solve"] == "stepped to rest"
    assert newton["tip_displacement_mm"][0] == pytest.approx(stepped["tip_displacement_mm"][0],
                                                             rel=1e-9)
    assert main(["static", EXAMPLE, "--tip-force-n", "1e300,0,0"]) == 2
    err = capsys.readouterr().err
    assert "--tip-force-n: a component of 1e+300 N is beyond 10000 N" in err
    assert "Traceback" not in err


def test_static_oracle_torque(capsys):
    out = _json(capsys, "static", EXAMPLE, "--tip-torque-nm", "0,0,0.1")
    assert out["backend"] is None
    # Closing is positive twist; a positive rotation about z_B opens a right-handed face.
    assert out["deflection"]["twist_deg"] == pytest.approx(-out["tip_rotation_deg"][2])


def test_backends_lists_each_with_status(capsys):
    rows = _json(capsys, "backends")
    assert {r["name"] for r in rows} >= {"mujoco", "drake"}
    for r in rows:
        assert set(r) >= {"name", "installed", "version", "capabilities", "install", "reason"}
    assert {r["name"] for r in rows} == {"mujoco", "drake", "dart", "pybullet", "opensim"}
    for r in rows:
        assert r["install"] == f'pip install "interchange-golf[{r["name"]}]"'
        assert r["installed"] == (r["reason"] is None) == (r["version"] is not None)
    pybullet = next(r for r in rows if r["name"] == "pybullet")
    if pybullet["installed"]:  # a free base declares a smaller step (backends/pybullet_backend.py)
        assert pybullet["free_base_settings"]["time_step_s"] == 1e-6
        assert pybullet["settings"]["time_step_s"] == 2e-6


@pytest.mark.parametrize("argv, status, fragment", [
    (["modal", EXAMPLE, "--clamp-mm", "-1"], 2, "--clamp-mm must be in"),
    (["modal", EXAMPLE, "--segments", "0"], 2, "--segments must be in [1, 200]"),
    (["static", EXAMPLE, "--tip-force-n", "1,2"], 2, "three numbers"),
    (["modal", EXAMPLE, "--backend", "nope"], 2, "installed:"),  # a name: usage, as in conform
    (["static", EXAMPLE], 2, "give --tip-force-n"),
])
def test_bad_options(capsys, argv, status, fragment):
    assert main(argv) == status
    assert fragment in capsys.readouterr().err
