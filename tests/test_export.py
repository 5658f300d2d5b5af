"""Model export (docs/export.md): each file loads through its engine's own parser and the loaded
model reproduces the adapter-built plant — total mass and CG, the mass matrix at the reference
pose, the springs, and the first bending and torsion frequencies of the club.

Every (format, engine) pair the issue names, on the three rigs: MJCF in MuJoCo; URDF in
PyBullet, Drake and DART; SDF in Drake; .osim in OpenSim. The reference is the same engine's
adapter building the same tree (backends/), so the comparison isolates the file. Frequencies
come from the generalised eigenproblem K v = ω² M v over the club's spring joints (the golfer's
joints and a free grip held), with M and K as each side holds them: the native K is the
engine's own (MuJoCo's jnt_stiffness, Drake's RevoluteSpring of SDF, OpenSim's
SpringGeneralizedForce) or, for URDF, which has none, the sidecar's.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from interchange import wire
from interchange.backends.base import declared_settings, get_backend
from interchange.backends.plant import TreePlant
from interchange.cli import main
from interchange.export.formats import FORMATS, model_files, write_model
from interchange.export.source import export_source
from interchange.multibody.tree import GIMBAL_XYZ, MultibodyTree
from interchange.swing.api import default_player
from interchange.wire.examples import __file__ as _examples_init
from tests import native_models
from tests.conftest import require_module

#: Its module fixtures are computed once: on one xdist worker (docs/testing.md).
pytestmark = pytest.mark.xdist_group("export")

EXAMPLES = Path(_examples_init).parent
DOC = EXAMPLES / "fitting-document.json"
PLAYER = EXAMPLES / "player.json"
SEGMENTS = 4
RIGS = ("cantilever", "free", "swing")
#: (format, engine, module the engine needs, loader)
PAIRS = {
    "mjcf-mujoco": ("mjcf", "mujoco", "mujoco", native_models.mujoco_mjcf),
    "urdf-pybullet": ("urdf", "pybullet", "pybullet", None),
    "urdf-drake": ("urdf", "drake", "pydrake", native_models.drake_model),
    "urdf-dart": ("urdf", "dart", "dartpy", native_models.dart_urdf),
    "sdf-drake": ("sdf", "drake", "pydrake", native_models.drake_model),
    "osim-opensim": ("osim", "opensim", "opensim", native_models.opensim_osim),
}


@functools.cache
def _source(rig: str):
    doc = wire.load(DOC)
    player = default_player() if rig == "swing" else None
    return export_source(doc, DOC, rig, SEGMENTS, player, PLAYER if player else None)


def q_test(tree: MultibodyTree) -> np.ndarray:
    """Test coordinates far from the reference pose (up to 0.7 rad on every axis), where a
    gimbal's axes are no longer orthogonal in the world and any error in the rotation order,
    an axis sign or an Euler or roll-pitch-yaw conversion changes the mass matrix."""
    return np.random.default_rng(17).uniform(-0.7, 0.7, tree.coordinate_count)


@functools.cache
def _adapter(engine: str, rig: str) -> dict:
    """The adapter-built plant at the reference pose (mass matrix, CG) and at
    :func:`q_test` (mass matrix)."""
    tree = _source(rig).tree
    backend = get_backend(engine)
    plant = TreePlant(backend.build(tree, declared_settings(backend, tree)))
    try:
        plant.reset()
        poses = [plant.body_pose(b.name) for b in tree.bodies]
        masses = np.array([b.inertial.mass_kg for b in tree.bodies])
        coms = np.array([pose.apply_point(b.inertial.com_in_body_m)
                         for pose, b in zip(poses, tree.bodies, strict=True)])
        at_reference = plant.mass_matrix()
        plant.set_state(q_test(tree), np.zeros(tree.coordinate_count))
        return {"mass_matrix": at_reference, "mass_matrix_at_test": plant.mass_matrix(),
                "com": (masses[:, None] * coms).sum(axis=0) / masses.sum()}
    finally:
        plant.close()


def club_modes(tree: MultibodyTree, mass_matrix: np.ndarray,
               stiffness: np.ndarray) -> dict[str, float]:
    """First bending and torsion frequencies (Hz) over the spring (gimbal) joints' coordinates,
    everything else held; a mode is torsion when most of its shape is in the z (shaft-axis)
    coordinates."""
    names = [c.name for c in tree.coordinates()]
    gimbals = {j.name for j in tree.joints if j.kind == GIMBAL_XYZ}
    rows = [i for i, c in enumerate(tree.coordinates()) if c.joint in gimbals]
    m = mass_matrix[np.ix_(rows, rows)]
    k = np.diag(stiffness[rows])
    eigenvalues, vectors = scipy.linalg.eigh(k, m)
    twist = np.array([names[i].endswith("_z") for i in rows])
    out: dict[str, float] = {}
    for value, vector in zip(eigenvalues, vectors.T, strict=True):
        share = float((vector[twist] ** 2).sum() / (vector ** 2).sum())
        kind = "torsion" if share > 0.5 else "bending"
        out.setdefault(kind, math.sqrt(value) / (2 * math.pi))
    return out


def _native(pair: str, rig: str, tmp: Path) -> native_models.NativeModel:
    fmt, engine, _module, loader = PAIRS[pair]
    source = _source(rig)
    out = tmp / f"club_{rig}{FORMATS[fmt].suffixes[0]}"
    write_model(source, FORMATS[fmt], out)
    names = [c.name for c in source.tree.coordinates()]
    at = dict(zip(names, q_test(source.tree).tolist(), strict=True))
    if engine == "pybullet":
        return native_models.pybullet_urdf(out, fixed_base=rig != "free", q_test=at)
    return loader(out, q_test=at)


@pytest.mark.parametrize("rig", RIGS)
@pytest.mark.parametrize("pair", PAIRS)
def test_native_load_reproduces_the_adapter_plant(pair, rig, tmp_path):
    fmt, engine, module, _loader = PAIRS[pair]
    require_module(module)
    tree = _source(rig).tree
    native = _native(pair, rig, tmp_path)
    reference = _adapter(engine, rig)
    names = [c.name for c in tree.coordinates()]
    # Total mass to 1e-9 (relative), and the CG.
    assert native.mass_kg == pytest.approx(tree.total_mass_kg, rel=1e-9, abs=0)
    com_tolerance = 1e-6 if engine == "pybullet" else 1e-9  # PyBullet: float32 link frames
    assert np.abs(native.com_in_world_m - reference["com"]).max() < com_tolerance
    # The mass matrix at the reference pose, to 1e-9 of its scale, and at the test coordinates.
    m_native, m_ref = native.mass_matrix_of(names), reference["mass_matrix"]
    assert np.abs(m_native - m_ref).max() <= 1e-9 * np.abs(m_ref).max()
    m_test = native.mass_matrix_of(names, at_test=True)
    m_ref_test = reference["mass_matrix_at_test"]
    assert np.abs(m_test - m_ref_test).max() <= 1e-9 * np.abs(m_ref_test).max()
    # The springs and dampers, as the engine (or URDF's sidecar) holds them: the tree's.
    k_native = np.array([native.stiffness_nm_rad.get(n, 0.0) for n in names])
    np.testing.assert_array_equal(k_native, tree.stiffness_nm_rad())
    if native.damping_nms_rad is not None:
        c_native = np.array([native.damping_nms_rad.get(n, 0.0) for n in names])
        np.testing.assert_allclose(c_native, tree.damping_nms_rad(), rtol=1e-15, atol=0)
    # The first bending and torsion frequencies, to 1e-6 of the adapter's.
    modes_native = club_modes(tree, m_native, k_native)
    modes_ref = club_modes(tree, m_ref, tree.stiffness_nm_rad())
    assert set(modes_ref) == {"bending", "torsion"}
    for kind, hz in modes_ref.items():
        assert modes_native[kind] == pytest.approx(hz, rel=1e-6)


def test_exported_frequencies_against_the_finite_element_oracle(tmp_path):
    """The exported cantilever, loaded by MuJoCo's parser, rings at the club's frequencies: the
    120-element FE oracle's (interchange.oracles.beam_fe), within the lumped model's own
    discretisation error at N = 4 (measured: bending 1.6 % low, torsion 0.12 % low; allowed
    2x that). A wrong stiffness or inertia in the file would move them by its square root."""
    require_module("mujoco")
    from interchange.club.rigs import FREQUENCY_CLAMP_M
    from interchange.oracles.club_answers import fe_modal

    tree = _source("cantilever").tree
    native = _native("mjcf-mujoco", "cantilever", tmp_path)
    names = [c.name for c in tree.coordinates()]
    k = np.array([native.stiffness_nm_rad[n] for n in names])
    modes = club_modes(tree, native.mass_matrix_of(names), k)
    oracle = fe_modal(wire.load(DOC), FREQUENCY_CLAMP_M)
    bending = min(oracle.bending_x_hz[0], oracle.bending_y_hz[0])
    assert modes["bending"] == pytest.approx(bending, rel=0.032)
    assert modes["torsion"] == pytest.approx(oracle.torsion_hz[0], rel=0.0025)


def test_export_command_writes_provenance_and_sidecar(tmp_path, capsys):
    out = tmp_path / "club.urdf"
    assert main(["export", str(DOC), "--segments", "3", "-o", str(out), "--format",
                 "json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    sidecar = tmp_path / "club.springs.json"
    assert summary["files"] == [str(out), str(sidecar)]
    text = out.read_text()
    digest = __import__("hashlib").sha256(DOC.read_bytes()).hexdigest()
    assert f"document_sha256={digest}" in text and "project_version=" in text
    rows = json.loads(sidecar.read_text())["joints"]
    assert len(rows) == 3 * 4 and rows[0]["joint"] == "node_0_x"
    assert summary["not_held"] and "sidecar" in summary["not_held"][0]


def test_export_is_deterministic(tmp_path):
    for fmt in FORMATS:
        a, b = tmp_path / f"a.{fmt}", tmp_path / f"b.{fmt}"
        for out in (a, b):
            assert main(["export", str(DOC), "--player", str(PLAYER), "--segments", "3",
                         "--to", fmt, "-o", str(out)]) == 0
        assert a.read_bytes() == b.read_bytes()


@pytest.mark.parametrize("argv, code, words", [
    (["--to", "fbx"], 2, "invalid choice"),
    (["-o", "club.obj"], 1, "unknown model format"),
    (["--rig", "swing"], 2, "needs --player"),
    (["--segments", "0"], 1, "segments"),
])
def test_export_refuses_bad_requests(argv, code, words, tmp_path, capsys):
    args = ["export", str(DOC), *argv]
    if "-o" not in argv:
        args += ["-o", str(tmp_path / "club.xml")]
    try:
        status = main(args)
    except SystemExit as exc:  # argparse's own refusals
        status = exc.code
    assert status == code
    assert words in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_export_refuses_a_bad_document(tmp_path, capsys):
    bad = tmp_path / "doc.json"
    bad.write_text('{"wire_version": "golf-club/fitting-document/v1"}')
    assert main(["export", str(bad), "-o", str(tmp_path / "club.osim")]) == 1
    err = capsys.readouterr().err
    assert str(bad) in err and "required" in err
    assert not (tmp_path / "club.osim").exists()


@pytest.mark.parametrize("defect", ["stiffness", "mass", "axis", "origin", "order"])
def test_the_native_checks_catch_a_planted_defect(defect, tmp_path):
    """A check that cannot fail proves nothing: an MJCF file with one thing wrong — a spring
    2 % stiff, a segment 1 % heavy, an axis sign flipped, a joint 1 mm out, a gimbal's hinges
    in the order z, y, x — fails the comparison that should catch it (the order only away from
    the reference pose, where the hinges' axes are orthogonal)."""
    require_module("mujoco")
    import re

    tree = _source("cantilever").tree
    out = tmp_path / "club.xml"
    text = model_files(_source("cantilever"), FORMATS["mjcf"], out)[0][1].decode()
    if defect == "stiffness":
        value = re.search(r'name="node_1_y" [^>]*stiffness="([^"]+)"', text).group(1)
        text = text.replace(f'stiffness="{value}"', f'stiffness="{float(value) * 1.02!r}"', 1)
    elif defect == "mass":
        value = re.search(r'<body name="segment_2".*?mass="([^"]+)"', text, re.S).group(1)
        text = text.replace(f'mass="{value}"', f'mass="{float(value) * 1.01!r}"', 1)
    elif defect == "axis":
        text = text.replace('name="node_2_x" type="hinge" axis="1 0 0"',
                            'name="node_2_x" type="hinge" axis="-1 0 0"', 1)
    elif defect == "order":
        lines = text.split("\n")
        rows = [i for i, line in enumerate(lines) if re.search(r'name="node_2_[xz]"', line)]
        lines[rows[0]], lines[rows[1]] = lines[rows[1]], lines[rows[0]]
        text = "\n".join(lines)
    else:
        pos = re.search(r'<body name="segment_3" pos="0 0 ([^"]+)"', text).group(1)
        text = text.replace(f'<body name="segment_3" pos="0 0 {pos}"',
                            f'<body name="segment_3" pos="0 0 {float(pos) + 1e-3!r}"', 1)
    out.write_text(text)
    names = [c.name for c in tree.coordinates()]
    native = native_models.mujoco_mjcf(out, dict(zip(names, q_test(tree).tolist())))
    reference = _adapter("mujoco", "cantilever")
    m_native = native.mass_matrix_of(names)
    k_native = np.array([native.stiffness_nm_rad[n] for n in names])
    mass_ok = native.mass_kg == pytest.approx(tree.total_mass_kg, rel=1e-9, abs=0)
    matrix_ok = (np.abs(m_native - reference["mass_matrix"]).max()
                 <= 1e-9 * np.abs(reference["mass_matrix"]).max())
    m_test, m_ref_test = native.mass_matrix_of(names, True), reference["mass_matrix_at_test"]
    test_ok = np.abs(m_test - m_ref_test).max() <= 1e-9 * np.abs(m_ref_test).max()
    springs_ok = np.array_equal(k_native, tree.stiffness_nm_rad())
    modes_native = club_modes(tree, m_native, k_native)
    modes_ref = club_modes(tree, reference["mass_matrix"], tree.stiffness_nm_rad())
    modes_ok = all(modes_native[k] == pytest.approx(v, rel=1e-6) for k, v in modes_ref.items())
    caught = {"stiffness": not springs_ok and not modes_ok, "mass": not mass_ok and not matrix_ok,
              "axis": not matrix_ok, "origin": not matrix_ok,
              "order": matrix_ok and not test_ok}
    assert caught[defect]


@pytest.fixture(scope="module")
def driver_head(tmp_path_factory) -> Path:
    """The bundled parametric driver head's meshes and parts manifest."""
    folder = tmp_path_factory.mktemp("head")
    assert main(["driver-head", str(folder / "head")]) == 0
    return folder / "head" / "manifest.json"


def test_head_mesh_is_placed_at_the_hosel_in_the_head_frame(driver_head, tmp_path):
    """The head's OBJ is the manifest's envelope moved rigidly onto the head body: its hosel
    point at the shaft tip (the body's origin), its face normal and up along the head frame's
    x and z — so every vertex keeps its distance from the hosel and its projections on the
    face normal and up (all three are properties of the mesh, not of the code)."""
    from interchange.head.manifest import load_manifest
    from interchange.head.mesh_io import read_mesh

    doc = wire.load(DOC)
    source = export_source(doc, DOC, "cantilever", 3, head_mesh=driver_head)
    (visual,) = source.visuals
    assert visual.body == "head" and visual.relative_path == "meshes/head_envelope.obj"
    lines = visual.data.decode().splitlines()
    v_body = np.array([[float(x) for x in line.split()[1:]] for line in lines
                       if line.startswith("v ")])
    manifest = load_manifest(driver_head)
    p_mesh, _faces = read_mesh(manifest.envelope_path)
    p_mesh = np.asarray(p_mesh, float) * manifest.metres_per_unit - manifest.frame.hosel_point_m
    np.testing.assert_allclose(np.linalg.norm(v_body, axis=1), np.linalg.norm(p_mesh, axis=1),
                               rtol=0, atol=1e-15)
    head_axes = source.tree.frame("head_cg").pose_in_body.rotation
    for column, axis in ((0, manifest.frame.face_normal), (2, manifest.frame.up)):
        np.testing.assert_allclose(v_body @ head_axes[:, column], p_mesh @ axis, atol=1e-15)


def test_every_engine_loads_the_head_mesh(driver_head, tmp_path):
    """The mesh file is referenced by a path relative to the model file and found by each
    engine's own loader (MuJoCo refuses to compile a model whose mesh it cannot read)."""
    outputs = {}
    for fmt in FORMATS:
        out = tmp_path / f"club{FORMATS[fmt].suffixes[0]}"
        assert main(["export", str(DOC), "--segments", "3", "--head-mesh", str(driver_head),
                     "-o", str(out)]) == 0
        outputs[fmt] = out
    mesh_file = tmp_path / "club_meshes" / "head_envelope.obj"
    assert mesh_file.is_file() and 'file="club_meshes/head_envelope.obj"' in \
        outputs["mjcf"].read_text()
    if importlib.util.find_spec("mujoco"):
        import mujoco

        model = mujoco.MjModel.from_xml_path(str(outputs["mjcf"]))
        assert model.nmesh == 1 and model.ngeom == 1
    if importlib.util.find_spec("pydrake"):
        from pydrake.geometry import Role
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
        from pydrake.systems.framework import DiagramBuilder

        for fmt in ("urdf", "sdf"):
            builder = DiagramBuilder()
            plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
            Parser(plant).AddModels(str(outputs[fmt]))
            plant.Finalize()
            assert scene_graph.model_inspector().NumGeometriesWithRole(Role.kIllustration) == 1
    if importlib.util.find_spec("pybullet"):
        import pybullet as p

        client = p.connect(p.DIRECT)
        try:
            body = p.loadURDF(str(outputs["urdf"]), useFixedBase=True, physicsClientId=client)
            shapes = p.getVisualShapeData(body, physicsClientId=client)
            assert [s[4].decode() for s in shapes] == [str(mesh_file.relative_to(tmp_path))] \
                or [Path(s[4].decode()).name for s in shapes] == ["head_envelope.obj"]
        finally:
            p.disconnect(client)
    if importlib.util.find_spec("opensim"):
        import opensim as osim

        model = osim.Model(str(outputs["osim"]))
        geometry = model.getBodySet().get("head").get_attached_geometry(0)
        assert osim.Mesh.safeDownCast(geometry).get_mesh_file() == "club_meshes/head_envelope.obj"


def test_a_head_of_the_other_hand_is_refused(driver_head, tmp_path, capsys):
    left = tmp_path / "left"
    assert main(["driver-head", "--hand", "left", str(left)]) == 0
    assert main(["export", str(DOC), "--head-mesh", str(left / "manifest.json"), "-o",
                 str(tmp_path / "club.xml")]) == 1
    assert "left-handed head" in capsys.readouterr().err
    assert not (tmp_path / "club.xml").exists()


@pytest.mark.parametrize("rig", ["cantilever", "swing"])
def test_the_mjcf_runs_stably_at_the_settings_it_states(rig, tmp_path):
    """The MJCF states the adapter's integrator and step (MuJoCo's defaults, explicit Euler at
    2 ms, blow up a lumped shaft within milliseconds), and MuJoCo stepping the file alone — no
    adapter — rings the bent cantilever down, or swings the golfer under gravity, without a
    non-finite number."""
    mujoco = require_module("mujoco")
    from interchange.backends.mujoco_backend import BACKEND
    from interchange.export.mjcf import TIME_STEP_S
    from interchange.swing.simulate import SWING_MAX_STEP_S

    expected = BACKEND.default_settings.time_step_s if rig != "swing" else SWING_MAX_STEP_S
    assert TIME_STEP_S[rig] == expected and BACKEND.default_settings.integrator == "mjINT_DISCRETE"
    doc = wire.load(DOC)
    player = default_player() if rig == "swing" else None
    source = export_source(doc, DOC, rig, None, player, PLAYER if player else None)
    out = tmp_path / "club.xml"
    write_model(source, FORMATS["mjcf"], out)
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_DISCRETE
    assert model.opt.timestep == expected
    data = mujoco.MjData(model)
    bend = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "node_1_x")
    data.qpos[model.jnt_qposadr[bend]] = 0.02
    mujoco.mj_forward(model, data)
    start = abs(float(data.qpos[model.jnt_qposadr[bend]]))
    steps = int(round(0.05 / model.opt.timestep))
    mujoco.mj_step(model, data, nstep=steps)
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
    if rig == "cantilever":  # released from a bend: bounded by its start (damped)
        assert np.abs(data.qpos).max() <= start


def test_drake_reads_the_sdf_frames_and_actuators(tmp_path):
    """SDFormat has no actuator element: Drake actuates a joint whose effort is not limited to
    0, so the file leaves the inputs' joints unlimited and the passive ones at 0 — Drake then
    builds one actuator per input (5 for the golfer, none for a club) — and its frames are the
    tree's."""
    require_module("pydrake")
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    for rig, inputs in (("swing", 5), ("cantilever", 0)):
        source = _source(rig)
        out = tmp_path / f"{rig}.sdf"
        write_model(source, FORMATS["sdf"], out)
        plant = MultibodyPlant(0.0)
        Parser(plant).AddModels(str(out))
        plant.Finalize()
        assert plant.num_actuators() == inputs
        context = plant.CreateDefaultContext()
        frame = plant.GetFrameByName("head_cg")
        expected = source.tree.frame("head_cg").pose_in_body
        got = frame.CalcPose(context, plant.GetBodyByName("head").body_frame())
        np.testing.assert_allclose(got.translation(), expected.translation, atol=1e-15)
        np.testing.assert_allclose(got.rotation().matrix(), expected.rotation, atol=1e-15)


def test_without_a_hosel_point_the_mesh_cg_sits_at_the_documents(driver_head, tmp_path):
    """A manifest without a hosel point: the mesh is moved rigidly so that its own CG (the
    parts' densities, `interchange inertia`) is the document's CG, so every vertex keeps its
    distance from that CG."""
    from interchange.head.assembly import evaluate
    from interchange.head.manifest import load_manifest
    from interchange.head.mesh_io import read_mesh

    data = json.loads(driver_head.read_text())
    del data["hosel_point"]
    manifest_path = driver_head.with_name("no_hosel.json")
    manifest_path.write_text(json.dumps(data))
    source = export_source(wire.load(DOC), DOC, "cantilever", 3, head_mesh=manifest_path)
    (visual,) = source.visuals
    v_body = np.array([[float(x) for x in line.split()[1:]]
                       for line in visual.data.decode().splitlines() if line.startswith("v ")])
    manifest = load_manifest(manifest_path)
    cg_mesh = evaluate(manifest).totals.cg_m
    p_mesh = np.asarray(read_mesh(manifest.envelope_path)[0], float) * manifest.metres_per_unit
    cg_body = source.tree.frame("head_cg").pose_in_body.translation
    np.testing.assert_allclose(np.linalg.norm(v_body - cg_body, axis=1),
                               np.linalg.norm(p_mesh - cg_mesh, axis=1), rtol=0, atol=1e-15)
    assert "interchange" in visual.data.decode().splitlines()[0]
