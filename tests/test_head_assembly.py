"""Manifests, superposition, cavities, ballast, target-mass solving and the head frame."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from interchange.errors import DocumentError, InterchangeError
from interchange.head.assembly import evaluate
from interchange.head.document import head_fields
from interchange.head.manifest import load_manifest
from interchange.head.mesh_inertia import inertia_about_point, mesh_mass_properties
from interchange.head.mesh_io import write_obj
from tests.meshes import box, box_inertia

TI, W = 4430.0, 19300.0


def _manifest(tmp_path: Path, parts: list[dict], meshes: dict[str, tuple], **top) -> Path:
    for name, (v, f) in meshes.items():
        write_obj(tmp_path / name, v, f)
    data = {"manifest_version": "interchange/head-manifest/v1", "units": "mm", "parts": parts}
    data.update(top)
    path = tmp_path / "head.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def _hollow_box(tmp_path: Path, **top) -> Path:
    # 120 × 100 × 60 mm shell with 1.5 mm walls, as outer mesh + cavity (both outward wound).
    return _manifest(tmp_path, [{"name": "shell", "mesh": "outer.obj", "material": "titanium"},
                                {"name": "air", "mesh": "inner.obj", "cavity_of": "shell"}],
                     {"outer.obj": box(120, 100, 60), "inner.obj": box(117, 97, 57)}, **top)


def test_hollow_box_by_cavity_matches_closed_form(tmp_path):
    result = evaluate(load_manifest(_hollow_box(tmp_path)))
    m_out, m_in = TI * 0.12 * 0.1 * 0.06, TI * 0.117 * 0.097 * 0.057
    assert result.totals.mass_kg == pytest.approx(m_out - m_in, rel=1e-12)
    expected = box_inertia(m_out, 0.12, 0.1, 0.06) - box_inertia(m_in, 0.117, 0.097, 0.057)
    np.testing.assert_allclose(result.totals.inertia_cg_kg_m2, expected, rtol=1e-11, atol=1e-18)
    shell, air = result.parts
    assert shell.properties.mass_kg == pytest.approx(m_out, rel=1e-12)
    assert air.properties.mass_kg == pytest.approx(-m_in, rel=1e-12)
    assert air.density_kg_m3 == TI
    # Head volume: the shell's outer volume (the cavity is enclosed air).
    assert result.displaced_volume_m3 == pytest.approx(0.12 * 0.1 * 0.06, rel=1e-12)


def test_superposition_equals_integrating_the_union(tmp_path):
    a, b = box(40, 30, 20), box(10, 10, 10)
    b = (b[0] + [60, 5, -3], b[1])
    path = _manifest(tmp_path, [{"name": "a", "mesh": "a.obj", "density_kg_m3": 2000.0},
                                {"name": "b", "mesh": "b.obj", "density_kg_m3": 2000.0}],
                     {"a.obj": a, "b.obj": b})
    result = evaluate(load_manifest(path))
    union = mesh_mass_properties(np.vstack([a[0], b[0]]) * 1e-3,
                                 np.vstack([a[1], b[1] + len(a[0])]), 2000.0)
    assert result.totals.mass_kg == pytest.approx(union.mass_kg, rel=1e-13)
    np.testing.assert_allclose(result.totals.cg_m, union.cg_m, atol=1e-16)
    np.testing.assert_allclose(result.totals.inertia_cg_kg_m2, union.inertia_cg_kg_m2,
                               rtol=1e-12)


def test_point_ballast_parallel_axis(tmp_path):
    path = _manifest(tmp_path, [{"name": "body", "mesh": "b.obj", "material": "steel"},
                                {"name": "plug", "point_mass_g": 10.0, "position": [-50, 0, 0]}],
                     {"b.obj": box(100, 80, 40)})
    result = evaluate(load_manifest(path))
    m_body = 7850.0 * 0.1 * 0.08 * 0.04
    total = m_body + 0.010
    cg = np.array([-0.05 * 0.010 / total, 0, 0])
    expected = (inertia_about_point(m_body, box_inertia(m_body, 0.1, 0.08, 0.04), np.zeros(3), cg)
                + inertia_about_point(0.010, np.zeros((3, 3)), [-0.05, 0, 0], cg))
    assert result.totals.mass_kg == pytest.approx(total, rel=1e-13)
    np.testing.assert_allclose(result.totals.cg_m, cg, atol=1e-16)
    np.testing.assert_allclose(result.totals.inertia_cg_kg_m2, expected, rtol=1e-12,
                               atol=1e-15 * expected.max())


def test_target_mass_solves_the_free_density_including_its_cavity(tmp_path):
    path = _manifest(tmp_path, [{"name": "shell", "mesh": "outer.obj", "free": True},
                                {"name": "air", "mesh": "inner.obj", "cavity_of": "shell"},
                                {"name": "weight", "mesh": "w.obj", "material": "tungsten"}],
                     {"outer.obj": box(120, 100, 60), "inner.obj": box(117, 97, 57),
                      "w.obj": (box(10, 10, 10)[0] + [-40, 0, -20], box(10, 10, 10)[1])})
    result = evaluate(load_manifest(path), target_mass_kg=0.200)
    w = W * 1e-6
    rho = (0.200 - w) / (0.12 * 0.1 * 0.06 - 0.117 * 0.097 * 0.057)
    assert result.solved["part"] == "shell" and result.solved["quantity"] == "density_kg_m3"
    assert result.solved["value"] == pytest.approx(rho, rel=1e-12)
    assert result.totals.mass_kg == pytest.approx(0.200, rel=1e-13)


def test_target_mass_solves_a_free_point_mass(tmp_path):
    path = _manifest(tmp_path, [{"name": "body", "mesh": "b.obj", "material": "titanium"},
                                {"name": "plug", "free": True, "position": [0, 0, -10]}],
                     {"b.obj": box(100, 80, 40)})
    body = TI * 0.1 * 0.08 * 0.04
    result = evaluate(load_manifest(path), target_mass_kg=body + 0.0125)
    assert result.solved == {"part": "plug", "quantity": "point_mass_g",
                             "value": pytest.approx(12.5, rel=1e-9)}
    with pytest.raises(InterchangeError, match="already at or above the target"):
        evaluate(load_manifest(path), target_mass_kg=body - 0.001)
    with pytest.raises(InterchangeError, match="is free; give --target-mass-g"):
        evaluate(load_manifest(path))


def test_target_mass_needs_a_free_part(tmp_path):
    with pytest.raises(InterchangeError, match="needs one part marked free"):
        evaluate(load_manifest(_hollow_box(tmp_path)), target_mass_kg=0.2)


@pytest.mark.parametrize("edit, pointer, fragment", [
    (lambda d: d["parts"][0].update(material="unobtainium"), "/parts/0/material",
     "built-in material"),
    (lambda d: d["parts"][0].update(position=[0, 0, 0]), "/parts/0/position", "not both"),
    (lambda d: d["parts"][1].update(name="shell"), "/parts/1/name", "unique"),
    (lambda d: d["parts"][1].update(cavity_of="hull"), "/parts/1/cavity_of", "mesh part"),
    (lambda d: d["parts"][0].update(density_kg_m3=10.0), "/parts/0/density_kg_m3", "give one of"),
    (lambda d: d.pop("units"), "/units", "required"),
    (lambda d: d.update(units="cm"), "/units", "one of"),
    (lambda d: d.update(up=[1, 0, 1]), "/up", "perpendicular"),
    (lambda d: d["parts"].append({"name": "p", "point_mass_g": 5}), "/parts/2",
     "mesh or position"),
    (lambda d: d["parts"].append({"name": "p", "position": [0, 0, 0], "material": "steel"}),
     "/parts/2/material", "point_mass_g and position only"),
    (lambda d: d["parts"][0].update(extra=1), "/parts/0/extra", "unknown field"),
])
def test_manifest_errors_name_the_pointer(tmp_path, edit, pointer, fragment):
    path = _hollow_box(tmp_path)
    data = json.loads(path.read_text())
    edit(data)
    path.write_text(json.dumps(data))
    with pytest.raises(DocumentError) as info:
        load_manifest(path)
    assert info.value.pointer == pointer
    assert fragment in str(info.value) and str(path) in str(info.value)


def test_toml_manifest_equals_json(tmp_path):
    json_result = evaluate(load_manifest(_hollow_box(tmp_path)))
    (tmp_path / "head.toml").write_text(
        'manifest_version = "interchange/head-manifest/v1"\nunits = "mm"\n'
        '[[parts]]\nname = "shell"\nmesh = "outer.obj"\nmaterial = "titanium"\n'
        '[[parts]]\nname = "air"\nmesh = "inner.obj"\ncavity_of = "shell"\n', encoding="utf-8")
    toml_result = evaluate(load_manifest(tmp_path / "head.toml"))
    assert toml_result.totals.mass_kg == json_result.totals.mass_kg
    np.testing.assert_array_equal(toml_result.totals.inertia_cg_kg_m2,
                                  json_result.totals.inertia_cg_kg_m2)
    (tmp_path / "bad.toml").write_text("units = \n", encoding="utf-8")
    with pytest.raises(InterchangeError, match="bad.toml: malformed TOML"):
        load_manifest(tmp_path / "bad.toml")


def _offset_box_fields(tmp_path: Path, vertices_map, hand: str, **axes) -> dict:
    # A 100 × 80 × 40 mm steel block whose CG is 30 mm behind, 20 mm toeward of and 10 mm
    # below the hosel point, built in head axes H of the given hand, then mapped to mesh axes.
    v, f = box(100, 80, 40)
    toe_h = -1.0 if hand == "right" else 1.0  # toe direction along y_H
    hosel_h = np.array([30.0, -20.0 * toe_h, 10.0])
    v_mesh, f_mesh, hosel_mesh = vertices_map(v, f, hosel_h)
    sub = tmp_path / f"{hand}-{len(axes)}"
    sub.mkdir()
    path = _manifest(sub, [{"name": "b", "mesh": "b.obj", "material": "steel"}],
                     {"b.obj": (v_mesh, f_mesh)}, hand=hand, hosel_point=list(hosel_mesh),
                     **axes)
    return head_fields(evaluate(load_manifest(path)))


def test_document_fields_signs_and_frame_independence(tmp_path):
    same = _offset_box_fields(tmp_path, lambda v, f, h: (v, f, h), "right")
    c = same["cg_offset_hosel_mm"]
    assert (c["x_face_normal"], c["y_heel_toe"], c["z_sole_crown"]) == (30.0, 20.0, -10.0)
    # The same block modelled with face normal along mesh +y and up along mesh −x.
    r = np.array([[0.0, 0, -1], [1, 0, 0], [0, -1, 0]])  # columns: x_H, y_H, z_H in mesh axes
    rotated = _offset_box_fields(tmp_path, lambda v, f, h: (v @ r.T, f, r @ h), "right",
                                 face_normal="+y", up="-x")
    assert rotated == same
    m = 7850.0 * 0.1 * 0.08 * 0.04
    i = same["inertia_tensor_cg_g_cm2"]
    assert i["Izz_face_normal"] == pytest.approx(m / 12 * (0.1**2 + 0.08**2) * 1e7, abs=0.01)


def test_left_handed_mirror_gives_the_same_document_fields(tmp_path):
    # Document components are the same for both hands (y toward the toe), so a mirrored head
    # evaluated as left-handed must give the right-handed head's fields exactly.
    v, f = box(60, 50, 30)
    lump, lf = box(10, 10, 10)
    verts = np.vstack([v, lump + [40, -20, 5]])  # a separate lump: products of inertia ≠ 0
    faces = np.vstack([f, lf + len(v)])
    right_dir, left_dir = tmp_path / "r", tmp_path / "l"
    right_dir.mkdir(), left_dir.mkdir()
    hosel = [20.0, 10.0, 12.0]
    mirrored = verts * [1, -1, 1]
    right = _manifest(right_dir, [{"name": "b", "mesh": "b.obj", "density_kg_m3": 5000.0}],
                      {"b.obj": (verts, faces)}, hand="right", hosel_point=hosel)
    left = _manifest(left_dir, [{"name": "b", "mesh": "b.obj", "density_kg_m3": 5000.0}],
                     {"b.obj": (mirrored, faces[:, ::-1])}, hand="left",
                     hosel_point=[hosel[0], -hosel[1], hosel[2]])
    fr, fl = head_fields(evaluate(load_manifest(right))), head_fields(evaluate(load_manifest(left)))
    assert fr == fl
    assert fr["inertia_tensor_cg_g_cm2"]["Ixy"] != 0.0


def test_units_are_applied_and_implausible_extents_warned(tmp_path):
    path = _hollow_box(tmp_path)
    mm = evaluate(load_manifest(path))
    assert mm.warnings == ()
    data = json.loads(path.read_text())
    data["units"] = "m"
    path.write_text(json.dumps(data))
    metres = evaluate(load_manifest(path))
    assert metres.totals.mass_kg == pytest.approx(mm.totals.mass_kg * 1e9, rel=1e-12)
    assert "did you mean --units mm?" in metres.warnings[0]
