"""``interchange inertia`` and ``driver-head`` from the command line: formats, errors, --update."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from interchange import wire
from interchange.cli import main
from interchange.head.mesh_io import write_obj
from tests.conftest import require_module
from tests.meshes import box, box_inertia

HEAD_MASS_FIELDS = ("mass_grams", "volume_cc", "cg_offset_hosel_mm", "inertia_tensor_cg_g_cm2")


def _run_json(capsys, *argv: str) -> dict:
    assert main(["inertia", *argv, "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture
def block_obj(tmp_path) -> Path:
    path = tmp_path / "block.obj"
    write_obj(path, *box(100, 80, 40))
    return path


def test_json_contract_for_a_single_mesh(capsys, block_obj):
    out = _run_json(capsys, str(block_obj), "--units", "mm", "--density", "7850",
                    "--hosel", "30,20,10")
    m = 7850 * 0.1 * 0.08 * 0.04
    assert out["mass_kg"] == pytest.approx(m, rel=1e-13)
    assert out["volume_m3"] == pytest.approx(0.1 * 0.08 * 0.04, rel=1e-13)
    assert len(out["cg_m"]) == 3 and np.allclose(out["cg_m"], 0, atol=1e-17)
    np.testing.assert_allclose(out["inertia_cg_kg_m2"], box_inertia(m, 0.1, 0.08, 0.04),
                               rtol=1e-12, atol=1e-18)
    assert out["watertight"] is True and len(out["parts"]) == 1
    head = out["head"]
    assert set(head) == set(HEAD_MASS_FIELDS)
    # Right-handed, mesh axes = head frame: hosel 30 mm ahead, 20 mm heelward (+y_H), 10 mm up.
    assert head["cg_offset_hosel_mm"] == {"x_face_normal": 30.0, "y_heel_toe": 20.0,
                                          "z_sole_crown": -10.0}
    assert head["mass_grams"] == pytest.approx(m * 1e3, abs=1e-3)


@pytest.mark.parametrize("file_type, suffix", [("stl", ".stl"), ("stl_ascii", ".stl"),
                                               ("obj", ".obj"), ("ply", ".ply")])
def test_stl_ascii_binary_obj_and_ply_read_alike(capsys, tmp_path, file_type, suffix):
    trimesh = require_module("trimesh")
    path = tmp_path / f"block{suffix}"
    trimesh.Trimesh(*box(100, 80, 40), process=False).export(path, file_type=file_type)
    out = _run_json(capsys, str(path), "--units", "mm", "--material", "titanium")
    assert out["mass_kg"] == pytest.approx(4430 * 0.1 * 0.08 * 0.04, rel=1e-13)


def test_same_inputs_same_bytes(capsys, block_obj):
    args = ["inertia", str(block_obj), "--units", "mm", "--density", "1000", "--format", "json"]
    assert main(args) == 0
    first = capsys.readouterr().out
    assert main(args) == 0
    assert capsys.readouterr().out == first
    # and it is the block's mass, not two empty outputs
    assert json.loads(first)["mass_kg"] == pytest.approx(1000 * 0.1 * 0.08 * 0.04, rel=1e-13)


@pytest.mark.parametrize("argv, status, fragment", [
    (["--density", "1000"], 2, "--units mm|m|in"),
    (["--units", "mm"], 2, "give the density"),
    (["--units", "mm", "--density", "1000", "--material", "steel"], 2, "not both"),
    (["--units", "mm", "--density", "-3"], 2, "between 10 and 25000 kg/m³"),
    (["--units", "mm", "--density", "inf"], 2, "between 10 and 25000 kg/m³"),
    (["--units", "mm", "--density", "nan"], 2, "between 10 and 25000 kg/m³"),
    (["--units", "mm", "--density", "1e-300"], 2, "between 10 and 25000 kg/m³"),
    (["--units", "mm", "--target-mass-g", "inf"], 2, "--target-mass-g must be in (0, 1000] g"),
    (["--units", "mm", "--target-mass-g", "1e308"], 2, "--target-mass-g must be in (0, 1000] g"),
    (["--units", "mm", "--target-mass-g", "-5"], 2, "--target-mass-g must be in (0, 1000] g"),
    (["--units", "mm", "--density", "1000", "--hosel", "1,2"], 2, "three numbers"),
    (["--units", "mm", "--density", "1000", "--face-normal", "+x", "--up", "+x"], 2,
     "perpendicular"),
    (["--units", "mm", "--density", "1000", "--target-mass-g", "100"], 2, "drop --density"),
])
def test_usage_errors(capsys, block_obj, argv, status, fragment):
    assert main(["inertia", str(block_obj), *argv]) == status
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err


def test_bad_meshes_exit_1_with_the_defect(capsys, tmp_path):
    v, f = box(100, 80, 40)
    write_obj(tmp_path / "open.obj", v, f[:-2])
    write_obj(tmp_path / "inward.obj", v, f[:, ::-1])
    assert main(["inertia", str(tmp_path / "open.obj"), "--units", "mm", "--density", "1000"]) == 1
    assert "open.obj: not watertight: " in capsys.readouterr().err
    assert main(["inertia", str(tmp_path / "inward.obj"), "--units", "mm",
                 "--density", "1000"]) == 1
    assert "inward normals" in capsys.readouterr().err
    out = _run_json(capsys, str(tmp_path / "inward.obj"), "--units", "mm", "--density", "1000",
                    "--flip")
    assert out["volume_m3"] > 0 and out["parts"][0]["flipped"] is True
    assert main(["inertia", str(tmp_path / "missing.stl"), "--units", "mm",
                 "--density", "1000"]) == 1
    assert "no such mesh file" in capsys.readouterr().err
    (tmp_path / "head.step").write_text("x")
    assert main(["inertia", str(tmp_path / "head.step"), "--units", "mm"]) == 2


def test_implausible_unit_warns_on_stderr(capsys, block_obj):
    assert main(["inertia", str(block_obj), "--units", "m", "--density", "1000"]) == 0
    assert "did you mean --units mm?" in capsys.readouterr().err


def _canonical_without_head_mass(path: Path) -> dict:
    data = json.loads(wire.dump_text(wire.load(path)))
    for key in HEAD_MASS_FIELDS:
        data["head"].pop(key)
    return data


def test_update_rewrites_only_the_head_mass_properties(capsys, tmp_path):
    main(["examples", "--copy", str(tmp_path)])
    main(["driver-head", str(tmp_path / "head")])
    capsys.readouterr()
    doc = tmp_path / "fitting-document.json"
    before = _canonical_without_head_mass(doc)
    out = _run_json(capsys, str(tmp_path / "head" / "manifest.json"), "--update", str(doc))
    assert out["updated"] == str(doc)
    after = wire.load(doc)
    assert _canonical_without_head_mass(doc) == before
    written = json.loads(doc.read_text())["head"]
    for key in HEAD_MASS_FIELDS:
        assert written[key] == out["head"][key]
    assert doc.read_bytes() == wire.dump_bytes(after)  # canonical form
    assert main(["validate", str(doc)]) == 0


def test_update_failures_leave_the_document_untouched(capsys, tmp_path, block_obj):
    main(["examples", "--copy", str(tmp_path)])
    doc = tmp_path / "fitting-document.json"
    original = doc.read_bytes()
    # No hosel point: cg_offset_hosel_mm cannot be computed.
    assert main(["inertia", str(block_obj), "--units", "mm", "--density", "1000",
                 "--update", str(doc)]) == 1
    assert "needs the hosel reference point" in capsys.readouterr().err
    # Handedness disagrees with the document's.
    assert main(["inertia", str(block_obj), "--units", "mm", "--density", "1000",
                 "--hosel", "0,0,0", "--hand", "left", "--update", str(doc)]) == 1
    assert "/metadata/handedness" in capsys.readouterr().err
    assert doc.read_bytes() == original
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_driver_head_refuses_to_overwrite(capsys, tmp_path):
    assert main(["driver-head", str(tmp_path)]) == 0
    assert main(["driver-head", str(tmp_path)]) == 2
    assert "use --force" in capsys.readouterr().err
    assert main(["driver-head", str(tmp_path), "--force"]) == 0


def test_no_traceback_from_a_subprocess(tmp_path):
    v, f = box(100, 80, 40)
    write_obj(tmp_path / "open.obj", v, f[:-1])
    proc = subprocess.run([sys.executable, "-m", "interchange", "inertia",
                           str(tmp_path / "open.obj"), "--units", "mm", "--density", "1000"],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "not watertight" in proc.stderr
