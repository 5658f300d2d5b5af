"""The fitting session: its document, the shots' CSV import, the vectorised impact, the Monte
Carlo's statistics against closed forms, the calibration's recovery of a planted player, and
the report (validated, byte-identical across processes, gradients' signs, the page in a real
browser). Every expected value is derived here, not read from the code's output."""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import norm

from interchange import wire
from interchange.ball.contact_data import default_contact_data
from interchange.ball.head_state import head_from_delivery
from interchange.ball.impact import solve_impact
from interchange.ball.impact_batch import solve_impacts
from interchange.errors import DocumentError, InterchangeError
from interchange.fitting.dispersion import (
    deviations,
    half_width_95,
    probability_greater,
    quantile_standard_error,
    sample_heads,
)
from interchange.fitting.shots_csv import import_shots
from tests.conftest import example_json, set_at

FS = "golf-club/fitting-session/v1"
DOC = wire.load_example("golf-club/fitting-document/v1")
REPO = Path(__file__).resolve().parents[1]


# --- the session document -------------------------------------------------------------------

@pytest.mark.parametrize("pointer, value", [
    ("/shots", []),                                             # fewer than three shots
    ("/shots/0/clubhead_speed_mps", 0),                         # speed > 0
    ("/shots/1/impact_location_face_mm/horizontal_toe_heel", 55),  # off the face
    ("/objective/kind", "total"),                               # no roll-out model
    ("/candidates/0/changes", {}),                              # a change must be declared
    ("/candidates/1/changes/head_mass_delta_g", 80),            # beyond ±50 g
    ("/seed", -1),
    ("/dispersion/shots", 10),
    ("/player/handicap", 60),
    ("/candidates/0/club_config_ref", "own_driver_D2"),         # not unique (a rule)
])
def test_invalid_session_is_reported_at_its_pointer(pointer, value):
    doc = set_at(example_json(FS), pointer, value)
    with pytest.raises(DocumentError) as info:
        wire.from_json(doc, "session.json")
    assert any(v.pointer.startswith(pointer) for v in info.value.violations), info.value


def test_session_references_resolve_relative_to_the_file_and_name_the_pointer(tmp_path):
    from interchange.fitting.session import load_session
    data = example_json(FS)
    (tmp_path / "club.json").write_bytes(wire.dump_bytes(DOC))
    data["baseline"]["document"] = "club.json"
    data["candidates"][1]["changes"] = {"shaft_from": "missing.json"}
    path = tmp_path / "s.json"
    path.write_text(json.dumps(data))
    with pytest.raises(InterchangeError) as info:
        load_session(path)
    assert "/candidates/1/changes/shaft_from" in str(info.value)
    assert "missing.json" in str(info.value)
    data["candidates"][1]["changes"] = {"shaft_from": "club.json", "length_delta_mm": 25.4}
    path.write_text(json.dumps(data))
    resolved = load_session(path)
    shaft = resolved.candidates[1].doc.shaft
    assert shaft.total_length_m == pytest.approx(DOC.shaft.total_length_m + 0.0254, abs=1e-12)
    # the mass scales with the length; the balance point follows the butt piece (module doc)
    m, length, b, d = 62.1, 1143.0, 592.0, 25.4
    lam = m / length
    assert shaft.cut_mass_kg * 1e3 == pytest.approx(m + lam * d, rel=1e-12)
    assert shaft.balance_point_from_butt_m * 1e3 == pytest.approx(
        (m * (b + d) + lam * d * d / 2) / (m + lam * d), rel=1e-12)
    assert set(resolved.inputs_sha256) >= {"session", "club.json", "bundled:player.json"}


# --- shots from a CSV -----------------------------------------------------------------------

def test_trackman_style_csv_with_a_units_row_in_imperial_units(tmp_path):
    csv_file = tmp_path / "tm.csv"
    csv_file.write_text("Date,Club Speed,Attack Angle,Club Path,Face Angle,Dyn. Loft,"
                        "Impact Offset,Impact Height,Ball Speed,Spin Rate,Smash Factor\n"
                        ",[mph],[deg],[deg],[deg],[deg],[in],[in],[mph],[rpm],[]\n"
                        "2026-12-18,100,1.5,-2,0.5,13,0.25,-0.1,148,2500,1.48\n"
                        "2026-12-18,104,0.5,-1,1.5,12,,,150,2400,1.44\n", encoding="utf-8")
    with pytest.raises(InterchangeError) as info:   # the second shot lacks its impact point
        import_shots(csv_file)
    assert "row 2 (line 4), column 7 ('Impact Offset')" in str(info.value)
    lines = csv_file.read_text().splitlines()
    csv_file.write_text("\n".join(lines[:3]) + "\n", encoding="utf-8")
    got = import_shots(csv_file)
    shot = got.shots[0]
    assert shot["clubhead_speed_mps"] == pytest.approx(100 * 0.44704, rel=1e-15)
    assert shot["impact_location_face_mm"]["horizontal_toe_heel"] == pytest.approx(6.35)
    assert shot["ball_speed_mps"] == pytest.approx(148 * 0.44704)
    assert shot["spin_rate_rpm"] == 2500
    assert got.ignored == ["Date", "Smash Factor"]


def test_metric_units_in_the_header_and_a_user_column_map(tmp_path):
    csv_file = tmp_path / "fs.csv"
    csv_file.write_text("Club Speed (m/s),AOA (deg),Swing Dir (deg),Face to Target (deg),"
                        "Dynamic Loft (deg),Impact Horizontal (mm),Impact Vertical (mm)\n"
                        "45,2,1,0,14,-5,3\n", encoding="utf-8")
    with pytest.raises(InterchangeError) as info:
        import_shots(csv_file)
    assert "no column for club_path_deg" in str(info.value)
    extra = tmp_path / "map.toml"
    extra.write_text('[fields.club_path_deg]\nheaders = ["Swing Dir"]\n', encoding="utf-8")
    shot = import_shots(csv_file, user_map=extra).shots[0]
    assert shot["club_path_deg"] == 1.0 and shot["clubhead_speed_mps"] == 45.0
    bad = tmp_path / "bad.csv"
    bad.write_text("Club Speed (furlongs),AOA,Club Path,Face Angle,Dyn. Loft,Impact Offset,"
                   "Impact Height\n1,2,3,4,5,6,7\n", encoding="utf-8")
    with pytest.raises(InterchangeError, match="unit 'furlongs' is not a speed unit"):
        import_shots(bad, units="metric")


def test_shots_import_command_writes_a_valid_session(tmp_path, capsys):
    from interchange.cli import main
    csv_file = tmp_path / "m.csv"
    rows = ["Club Speed,Attack Angle,Club Path,Face Angle,Dyn. Loft,Impact Offset,Impact Height"]
    rows += [f"{100 + i},{i * 0.5},-1,0.5,13,{i * 0.1:.1f},-0.2" for i in range(4)]   # inches
    csv_file.write_text("\n".join(rows) + "\n", encoding="utf-8")
    session = tmp_path / "s.json"
    session.write_text(json.dumps(example_json(FS)))
    out = tmp_path / "new.json"
    assert main(["shots", "import", str(csv_file), "--units", "imperial", "--into",
                 str(session), "-o", str(out)]) == 0
    model = wire.load(out)
    assert len(model.shots) == 4
    assert model.shots[3].clubhead_speed_m_s == pytest.approx(103 * 0.44704)
    assert main(["shots", "import", str(csv_file)]) == 1   # no units anywhere
    assert "give --units" in capsys.readouterr().err


# --- the vectorised impact ------------------------------------------------------------------

def test_batch_impact_is_the_scalar_solver():
    rng = np.random.default_rng(3)
    contact = default_contact_data()
    heads, toes, highs = [], [], []
    for _ in range(40):
        h = head_from_delivery(DOC, 45 + 2 * rng.normal(), math.radians(3 * rng.normal()),
                               math.radians(3 * rng.normal()),
                               math.radians(13 + 4 * rng.normal()),
                               math.radians(3 * rng.normal()))
        heads.append(replace(h, omega_in_world_rad_s=30 * rng.normal(size=3)))
        toes.append(0.012 * rng.normal())
        highs.append(0.008 * rng.normal())
    batch = solve_impacts(heads[0], np.array([h.rotation_in_world for h in heads]),
                          np.array([h.v_cg_in_world_m_s for h in heads]),
                          np.array([h.omega_in_world_rad_s for h in heads]), np.array(toes),
                          np.array(highs), contact)
    assert not batch.scalar.any() and not batch.miss.any()
    for i, h in enumerate(heads):
        one = solve_impact(h, toes[i], highs[i], contact)
        v, w = one.ball_velocity_m_s, one.ball_spin_rad_s
        assert np.abs(batch.ball_velocity_m_s[i] - v).max() <= 1e-6 * np.linalg.norm(v)
        assert np.abs(batch.ball_spin_rad_s[i] - w).max() <= 1e-6 * np.linalg.norm(w)


def test_batch_impact_hands_a_frictionless_contact_to_the_scalar_solver():
    contact = replace(default_contact_data(), friction=0.0)
    h = head_from_delivery(DOC, 45.0, 0.0, 0.0, math.radians(12.0), 0.0)
    batch = solve_impacts(h, h.rotation_in_world[None], h.v_cg_in_world_m_s[None],
                          h.omega_in_world_rad_s[None], np.zeros(1), np.zeros(1), contact)
    one = solve_impact(h, 0.0, 0.0, contact)
    assert batch.scalar.all()
    np.testing.assert_array_equal(batch.ball_velocity_m_s[0], one.ball_velocity_m_s)


def test_a_zero_deviation_is_the_nominal_head():
    h = replace(head_from_delivery(DOC, 45.0, math.radians(1.0), math.radians(-2.0),
                                   math.radians(13.0), math.radians(1.5)),
                omega_in_world_rad_s=np.array([5.0, -20.0, 30.0]))
    v_fc = h.face_centre_velocity_m_s
    speed = float(np.linalg.norm(v_fc))
    nominal = np.array([speed, math.asin(v_fc[2] / speed), math.atan2(v_fc[0], v_fc[1]), 0.0,
                        0.0, 0.004, -0.002])
    rot, v_cg, omega, toe, high = sample_heads(h, nominal, np.zeros((1, 7)))
    np.testing.assert_allclose(rot[0], h.rotation_in_world, atol=1e-15)
    np.testing.assert_allclose(omega[0], h.omega_in_world_rad_s, rtol=1e-14)
    np.testing.assert_allclose(v_cg[0], h.v_cg_in_world_m_s, rtol=1e-12, atol=1e-12)
    # one degree of sampled loft raises the face normal's elevation by exactly one degree
    delta = np.zeros((1, 7))
    delta[0, 4], delta[0, 3] = math.radians(1.0), math.radians(2.0)
    rot, *_ = sample_heads(h, nominal, delta)
    n0, n1 = h.rotation_in_world @ h.face.normal_in_head, rot[0] @ h.face.normal_in_head
    assert math.degrees(math.asin(n1[2]) - math.asin(n0[2])) == pytest.approx(1.0, abs=1e-9)
    assert math.degrees(math.atan2(n1[0], n1[1]) - math.atan2(n0[0], n0[1])) == pytest.approx(
        2.0, abs=1e-9)


# --- the Monte Carlo's statistics -----------------------------------------------------------

def test_the_95_interval_of_a_linear_case_is_its_closed_form():
    """For y = a·δ with δ ~ N(0, Σ), the central 95 % half-width is 1.959964 √(aᵀΣa); the
    Monte Carlo's estimate lies within three of its stated sampling errors."""
    rng = np.random.default_rng(0)
    m = rng.normal(size=(7, 7))
    cov = m @ m.T * 0.1
    a = rng.normal(size=7)
    y = deviations(cov, 10_000, seed=11) @ a
    exact = norm.ppf(0.975) * math.sqrt(a @ cov @ a)
    se = 0.5 * math.hypot(quantile_standard_error(y, 0.025), quantile_standard_error(y, 0.975))
    # the asymptotic standard error of a normal quantile: √(p(1−p)/n) / φ(z_p) × σ
    sigma = math.sqrt(a @ cov @ a)
    asymptotic = math.sqrt(0.025 * 0.975 / 10_000) / norm.pdf(norm.ppf(0.975)) * sigma
    assert se == pytest.approx(asymptotic / math.sqrt(2.0), rel=0.15)
    assert abs(half_width_95(y) - exact) < 3.0 * se
    np.testing.assert_allclose(np.cov(deviations(cov, 200_000, seed=2), rowvar=False), cov,
                               atol=0.02 * np.abs(cov).max())


def test_probability_of_out_carrying_is_the_normal_closed_form():
    rng = np.random.default_rng(5)
    x, y = rng.normal(3.0, 4.0, 20_000), rng.normal(1.0, 3.0, 20_000)
    exact = norm.cdf(2.0 / 5.0)
    assert probability_greater(x, y) == pytest.approx(exact, abs=0.01)
    assert probability_greater(y, y) == pytest.approx(0.5, abs=1e-12)


def test_deviations_are_seeded():
    cov = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    np.testing.assert_array_equal(deviations(cov, 50, 9), deviations(cov, 50, 9))
    assert not np.array_equal(deviations(cov, 50, 9), deviations(cov, 50, 10))


# --- the calibration ------------------------------------------------------------------------

def test_calibration_recovers_a_planted_player():
    """Shots from the bundled player with known parameters (plus seeded scatter): the fit
    finds each parameter within three of the standard errors it reports, and reports them
    identified."""
    from interchange.fitting.calibration import apply_parameters, calibrate, parameters_of
    from interchange.fitting.evaluate import delivery_vector
    from interchange.fitting.shots import ShotTable
    from interchange.swing.api import default_player, swing
    pytest.importorskip("mujoco")
    player = wire.to_json(default_player())
    params = parameters_of(None)
    truth = np.array([1.03, -3.0, 6.0, 4.0, -50.0, 4.0])

    def simulated(p):
        return delivery_vector(swing(DOC, p, "mujoco", 4).run)
    centre = simulated(apply_parameters(player, params, truth))
    sigma = np.array([0.8, math.radians(1.0), math.radians(1.2), math.radians(1.0),
                      math.radians(1.0), 0.008, 0.006])
    shots = centre + np.random.default_rng(7).standard_normal((10, 7)) * sigma
    cal = calibrate(simulated, player, ShotTable(shots, np.full((10, 5), np.nan)))
    z = (cal.values - truth) / cal.standard_errors
    assert np.all(np.abs(z) < 3.0), dict(zip([p.name for p in params], z, strict=True))
    assert cal.identified()[0]                       # the drive scale, at least
    assert abs(cal.residuals).max() < 0.2            # the six-parameter fit of seven means


# --- the report -----------------------------------------------------------------------------

def _small_session(tmp_path: Path) -> Path:
    data = example_json(FS)
    data["candidates"] = [{"club_config_ref": "loft_plus1",
                           "changes": {"hosel_setting": {"setting_id": "D3",
                                                         "loft_delta_deg": 1.75,
                                                         "lie_delta_deg": 1.5,
                                                         "face_angle_delta_deg": 0.5}}}]
    data["simulation"] = {"backend": "mujoco", "segments": 4}
    data["dispersion"] = {"shots": 2000}
    data["calibration"] = {"parameters": [
        {"name": "drive_scale", "unit": "1", "initial": 1.0, "lower": 0.8, "upper": 1.2,
         "step": 0.01, "targets": [{"pointer": "/controls/torso_rotation/level_nm",
                                    "mode": "scale"},
                                   {"pointer": "/controls/shoulder_swing/level_nm",
                                    "mode": "scale"}]},
        {"name": "ball_forward_mm", "unit": "mm", "initial": 0.0, "lower": -200,
         "upper": 200, "step": 10, "targets": [{"pointer": "/ball/centre_mm/1",
                                                "mode": "offset"}]}]}
    path = tmp_path / "small-session.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def small_report(tmp_path_factory):
    pytest.importorskip("mujoco")
    tmp = tmp_path_factory.mktemp("report")
    session = _small_session(tmp)
    outputs = []
    for i in range(2):   # two processes
        out = tmp / f"report{i}.json"
        args = [sys.executable, "-m", "interchange", "report", str(session), "-o", str(out)]
        if i == 0:
            args += ["--html", str(tmp / "report.html")]
        done = subprocess.run(args, capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, done.stderr
        outputs.append(out.read_bytes())
    return tmp, outputs


def test_report_validates_and_two_processes_give_the_same_bytes(small_report):
    tmp, (first, second) = small_report
    assert first == second
    model = wire.loads(first.decode("utf-8"), "report")
    assert [c.club_config_ref for c in model.candidates] == ["own_driver_D2", "loft_plus1"]
    ext = json.loads(first)["extensions"]["interchange"]
    prov = ext["provenance"]
    assert prov["seed"] == 20261218 and prov["backend"] == "mujoco"
    assert set(prov["inputs_sha256"]) == {"session", "bundled:player.json",
                                          "bundled:fitting-document.json"}
    import hashlib
    assert prov["inputs_sha256"]["session"] == hashlib.sha256(
        (tmp / "small-session.json").read_bytes()).hexdigest()
    assert 0.0 < model.recommendation.confidence_level < 1.0


def test_gradient_signs_are_the_physics(small_report):
    """More loft: more spin and a higher launch (the face's normal tilts up; spin loft grows),
    for every club. The launch rises by less than the loft (the ball leaves between the face
    normal and the path)."""
    _, (first, _) = small_report
    for c in json.loads(first)["candidate_comparison"]:
        g = c["sensitivity_gradients"]
        assert g["dSpin_dLoft_rpm_per_deg"] > 0
        assert 0 < g["dLaunch_dLoft_deg_per_deg"] < 1
        assert g["dCarry_dShaftEI_m_per_unit"] == pytest.approx(
            100 * g["dCarry_dShaftEI_m_per_pct"], rel=1e-12)
    # the loft candidate's delivery has more dynamic loft than the baseline's (+1° at the hosel)
    base, loft = json.loads(first)["candidate_comparison"]
    change = (loft["delivery_at_impact"]["dynamic_loft_deg"]
              - base["delivery_at_impact"]["dynamic_loft_deg"])
    assert 0.7 < change < 1.3


def test_heavier_head_slows_the_counterfactual_swing():
    """Under the bundled player's torques (a drive through impact), +10 g at the CG arrives
    later and slower (docs/swing.md), so dCarry/dHeadMass's speed part is negative."""
    pytest.importorskip("mujoco")
    from interchange.club.candidates import with_head_mass
    from interchange.counterfactual.case import swing_case
    from interchange.fitting.evaluate import counterfactual_run
    case = swing_case(DOC, None, "mujoco", 4)
    heavier = counterfactual_run(case, with_head_mass(DOC, 10.0))
    assert heavier.delivery.clubhead_speed_m_s < case.run.delivery.clubhead_speed_m_s
    assert heavier.impact_time_s > case.run.impact_time_s


def test_report_page_draws_in_a_headless_browser(small_report):
    tmp, _ = small_report
    page = tmp / "report.html"
    text = page.read_text(encoding="utf-8")
    assert "<script src=" not in text and "<link " not in text   # self-contained
    browser = shutil.which("chromium")
    if browser is None:
        if "chromium" in os.environ.get("INTERCHANGE_REQUIRE", ""):
            pytest.fail("chromium is required in this run (INTERCHANGE_REQUIRE)")
        pytest.skip("chromium is not installed")
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp / 'profile'}", "--virtual-time-budget=10000"]
    dom = subprocess.run([browser, *flags, "--enable-logging=stderr", "--v=0", "--dump-dom",
                          page.as_uri()], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert 'class="main-svg"' in dom.stdout          # Plotly drew the landing chart
    assert "scatterlayer" in dom.stdout or "gl-container" in dom.stdout
    console_errors = [line for line in dom.stderr.splitlines()
                      if "CONSOLE" in line and ("Error" in line or "error" in line)]
    assert not console_errors, console_errors
    shot = tmp / "report.png"
    done = subprocess.run([browser, *flags, f"--screenshot={shot}", "--window-size=1200,1400",
                           page.as_uri()], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and shot.stat().st_size > 20_000


def test_report_of_a_bad_session_exits_1_and_writes_nothing(tmp_path, capsys):
    from interchange.cli import main
    data = copy.deepcopy(example_json(FS))
    data["player"]["document"] = "nope.json"
    session = tmp_path / "s.json"
    session.write_text(json.dumps(data))
    out = tmp_path / "r.json"
    assert main(["report", str(session), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "/player/document" in err and "nope.json" in err
    assert not out.exists()
    assert main(["dispersion", "--shots", "5", str(session)]) == 2
