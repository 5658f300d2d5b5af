"""Conformance building blocks: scenarios and budgets as data, error metrics, resampling,
normalisation to delivery trajectories, JUnit."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from interchange.conformance.budgets import load_budgets
from interchange.conformance.junit import junit_xml
from interchange.conformance.quantities import error_and_scale
from interchange.conformance.runner import Verdict
from interchange.conformance.scenario import default_scenarios, load_scenario, scenario_names
from interchange.conformance.trajectory import Recording, resample, slerp, to_delivery_trajectory
from interchange.errors import AnalysisError, DocumentError, InterchangeError
from interchange.spatial import matrix_to_quat, quat_to_matrix, rot_z


def test_bundled_scenarios_load_and_cover_the_required_cases():
    scenarios = default_scenarios()
    assert [s.name for s in scenarios] == scenario_names()
    procedures = {s.procedure for s in scenarios}
    assert procedures == {"static", "modal", "free_vibration", "driven", "swing", "counterfactual"}
    for s in scenarios:
        assert s.document.metadata.model_name  # the bundled example club
        assert (s.player is not None) == (s.procedure in ("swing", "counterfactual"))
        assert (s.candidate is not None) == (s.procedure == "counterfactual")
        if s.procedure in ("free_vibration", "driven", "swing"):
            assert len(s.sample_times_s()) == round(s.duration_s / s.sample_interval_s)


@pytest.mark.parametrize("edit, pointer", [
    ('procedure = "driven"\n', "/rig"),
    ('quantities = ["nonsense"]\n', "/quantities/0"),
    ('quantities = ["position"]\n', "/quantities/0"),
    ('oracle = "momentum"\n', "/oracle"),
    ('segments = 0\n', "/segments"),
    ('rig = "swing"\n', "/rig"),
])
def test_scenario_errors_name_the_pointer(tmp_path, edit, pointer):
    source = (default_scenarios(["static_tip_load"])[0].source)
    lines = [ln for ln in open(source, encoding="utf-8").read().splitlines(keepends=True)
             if not ln.startswith(edit.split(" = ")[0] + " =")]
    path = tmp_path / "bad.toml"
    path.write_text("".join(lines).replace('document = "example:', edit + 'document = "example:'),
                    encoding="utf-8")
    with pytest.raises(DocumentError) as info:
        load_scenario(path)
    assert info.value.pointer == pointer


def test_unknown_scenario_lists_the_bundled_ones():
    with pytest.raises(InterchangeError, match="bundled: static_tip_load"):
        default_scenarios(["nope"])


HEADER = 'budgets_version = "interchange/conformance-budgets/v1"\nmax_factor = 10\n'


def _entry(scenario="*", quantity="*", against="backend", backend=None, versus=None,
           kind="rel", value=1e-3, measured=None, reason="entry written for the test"):
    lines = ["[[budget]]", f'scenario = "{scenario}"', f'quantity = "{quantity}"']
    lines += [f'backend = "{backend}"'] if backend else []
    lines += [f'versus = "{versus}"'] if versus else []
    lines += [f'against = "{against}"', f"{kind} = {value!r}",
              f"measured = {measured if measured is not None else value / 3!r}",
              f'reason = "{reason}"']
    return "\n".join(lines) + "\n"


def _budgets(tmp_path, *entries, header=HEADER):
    path = tmp_path / "b.toml"
    path.write_text(header + "".join(entries), encoding="utf-8")
    return load_budgets(path)


def test_budget_lookup_prefers_the_most_specific_entry(tmp_path):
    budgets = _budgets(tmp_path, _entry(value=1e-3), _entry("modes", value=1e-4),
                       _entry("modes", "torsion_1", backend="drake", kind="abs", value=1.0))
    assert budgets.find("static_tip_load", "twist", ("mujoco", "drake"), "backend").rel == 1e-3
    assert budgets.find("modes", "bending_x_1", ("mujoco", "drake"), "backend").rel == 1e-4
    assert budgets.find("modes", "torsion_1", ("mujoco", "drake"), "backend").abs == 1.0
    assert budgets.find("modes", "torsion_1", ("mujoco",), "backend").rel == 1e-4
    assert budgets.find("modes", "torsion_1", ("mujoco",), "oracle") is None


def test_a_pair_entry_beats_single_backend_entries_of_the_same_scenario(tmp_path):
    budgets = _budgets(tmp_path, _entry("ring", backend="pybullet", value=0.5),
                       _entry("ring", "twist", backend="opensim", value=0.4),
                       _entry("ring", backend="opensim", versus="pybullet", value=1e-4),
                       _entry(backend="opensim", versus="mujoco", value=1e-5))
    assert budgets.find("ring", "twist", ("pybullet", "opensim"), "backend").rel == 1e-4
    assert budgets.find("ring", "twist", ("opensim", "pybullet"), "backend").rel == 1e-4
    assert budgets.find("ring", "twist", ("opensim", "drake"), "backend").rel == 0.4
    assert budgets.find("ring", "omega", ("pybullet", "drake"), "backend").rel == 0.5
    # An exact scenario still beats a pair named for every scenario.
    assert budgets.find("ring", "twist", ("opensim", "mujoco"), "backend").rel == 0.4
    assert budgets.find("ring", "omega", ("opensim", "mujoco"), "backend").rel == 1e-5
    assert budgets.find("other", "omega", ("mujoco", "opensim"), "backend").rel == 1e-5
    with pytest.raises(DocumentError) as info:
        _budgets(tmp_path, _entry(versus="pybullet"))
    assert info.value.pointer == "/budget/0/versus"
    with pytest.raises(DocumentError, match="not the same engine twice"):
        _budgets(tmp_path, _entry(backend="opensim", versus="opensim"))


CLASSES = ('[classes]\n"first-order" = ["mujoco", "dart"]\n'
           'resolving = ["drake", "pybullet", "opensim"]\n')


def test_a_class_stands_for_any_of_its_engines_and_ranks_below_a_named_one(tmp_path):
    """A slot naming a class matches any member (weight 1, an engine 2): a cross-class entry
    judges every pair across the classes, a pair within one class falls through, an engine
    named beside a class beats the class alone, and a named pair beats both."""
    budgets = _budgets(tmp_path,
                       _entry(value=1e-6),
                       _entry("ring", backend="resolving", versus="first-order", value=0.1),
                       _entry("ring", "damping", backend="resolving", versus="first-order",
                              value=2e-5),
                       _entry("ring", "damping", backend="drake", versus="first-order",
                              value=5e-3),
                       _entry("ring", backend="drake", versus="resolving", value=2e-3),
                       _entry("ring", backend="opensim", versus="pybullet", value=4e-4),
                       _entry("ring", "momentum", against="oracle", backend="drake",
                              kind="abs", value=2e-5),
                       _entry("ring", "momentum", against="oracle", kind="abs", value=1e-5),
                       header=HEADER + CLASSES)
    find = budgets.find
    for pair in (("mujoco", "opensim"), ("drake", "dart"), ("pybullet", "mujoco")):
        assert find("ring", "twist", pair, "backend").rel == 0.1
    assert find("ring", "twist", ("mujoco", "dart"), "backend").rel == 1e-6  # one class
    assert find("ring", "damping", ("opensim", "dart"), "backend").rel == 2e-5
    assert find("ring", "damping", ("mujoco", "drake"), "backend").rel == 5e-3
    assert find("ring", "twist", ("drake", "opensim"), "backend").rel == 2e-3
    assert find("ring", "twist", ("pybullet", "drake"), "backend").rel == 2e-3
    assert find("ring", "twist", ("pybullet", "opensim"), "backend").rel == 4e-4
    assert find("ring", "momentum", ("drake",), "oracle").abs == 2e-5
    assert find("ring", "momentum", ("mujoco",), "oracle").abs == 1e-5
    assert budgets.classes["resolving"] == ("drake", "pybullet", "opensim")


@pytest.mark.parametrize("classes, entry, pointer, fragment", [
    ('[classes]\nmujoco = ["dart"]\n', _entry(), "/classes/mujoco", "named like a backend"),
    ('[classes]\na = ["dart"]\nb = ["dart", "drake"]\n', _entry(), "/classes/b/0",
     "already in class 'a'"),
    ('[classes]\na = ["dart"]\nb = ["a"]\n', _entry(), "/classes/b/0", "not other classes"),
    ("", _entry(backend="bullet"), "/budget/0/backend", "names no backend"),
    ('[classes]\na = ["dart", "mujoco"]\n', _entry(backend="mujoco", versus="a2"),
     "/budget/0/versus", "and no class (a)"),
])
def test_a_bad_class_or_an_unknown_slot_is_refused_with_its_pointer(tmp_path, classes, entry,
                                                                      pointer, fragment):
    with pytest.raises(DocumentError) as info:
        _budgets(tmp_path, entry, header=HEADER + classes)
    assert any(v.pointer == pointer and fragment in v.constraint
               for v in info.value.violations), \
        info.value


def test_the_bundled_classes_are_the_engines_numerical_characters():
    """The budgets' classes are not a wish: 'first-order' is exactly the engines that declare a
    first-order implicit step (numerical damping ω·dt/2), 'resolving' every other one, and
    every backend is in one of them."""
    from interchange.backends.base import FIRST_ORDER_IMPLICIT, REGISTRY, _load

    classes = load_budgets().classes
    assert sorted(classes["first-order"] + classes["resolving"]) == sorted(REGISTRY)
    for name in REGISTRY:
        backend, _why = _load(name)
        if backend is None:
            continue
        first_order = backend.default_settings.numerical_damping == FIRST_ORDER_IMPLICIT
        assert (name in classes["first-order"]) == first_order, name


def test_bundled_budgets_are_valid_and_every_entry_has_a_reason():
    budgets = load_budgets()
    assert all(len(e.budget.reason) > 40 for e in budgets.entries)


@pytest.mark.parametrize("entry, pointer, fragment", [
    (_entry(kind="abs", value=-1.0), "/budget/0/abs", "> 0"),
    (_entry(value=1.0, measured=0.5), "/budget/0/rel", "< 1"),  # a zero signal would pass
    (_entry(value=1e-3, measured=1e-5), "/budget/0/rel", "at most max_factor = 10"),
    (_entry(value=1e-3, measured=2e-3), "/budget/0/measured", "fails its own measurement"),
    (_entry(kind="abs", value=1e-3), "/budget/0/abs", "spans quantities of different units"),
    (_entry().replace("measured = ", "#"), "/budget/0/measured", "required"),
    (_entry() + 'abs = 1.0\n', "/budget/0", "exactly one of rel"),
    (_entry().replace("rel = ", "#"), "/budget/0", "exactly one of rel"),
])
def test_budget_file_errors(tmp_path, entry, pointer, fragment):
    with pytest.raises(DocumentError) as info:
        _budgets(tmp_path, entry)
    assert info.value.pointer == pointer
    assert fragment in str(info.value)


def test_max_factor_is_at_most_ten(tmp_path):
    with pytest.raises(DocumentError) as info:
        _budgets(tmp_path, _entry(), header=HEADER.replace("max_factor = 10", "max_factor = 11"))
    assert info.value.pointer == "/max_factor"


def test_error_metrics():
    assert error_and_scale("scalar", 1.1, 1.0) == pytest.approx((0.1, 0.1, 1.0))
    e, rms, scale = error_and_scale("vector_series", [[0, 0, 0], [3, 4, 0]], [[0, 0, 0], [0, 0, 0]])
    assert (e, rms, scale) == pytest.approx((5.0, np.sqrt(12.5), 0.0))
    rot_a = np.array([np.eye(3), rot_z(1e-7)])
    e, _, scale = error_and_scale("rotation_series", rot_a, np.array([np.eye(3)] * 2))
    assert e == pytest.approx(1e-7, rel=1e-6) and scale == 0.0  # atan2: exact near zero


def _recording(times, angle_rate=2.0):
    n = len(times)
    rot = np.array([rot_z(angle_rate * t) for t in times])
    lin = np.outer(times, [1.0, 2.0, 3.0])
    return Recording(time_s=np.asarray(times, float), position=lin, rotation=rot, omega=lin,
                     velocity_cg=lin, velocity_face_centre=lin, lead_lag=np.asarray(times) * 2,
                     droop=np.zeros(n), twist=np.zeros(n), linear_momentum=lin,
                     angular_momentum=lin, segment_positions=lin[:, None, :],
                     segment_rotations=rot[:, None])


def test_resample_identity_linear_and_slerp():
    rec = _recording(np.linspace(0.0, 1.0, 11))
    assert resample(rec, rec.time_s) is rec
    target = np.array([0.05, 0.5, 0.95])
    out = resample(rec, target)
    np.testing.assert_allclose(out.position, np.outer(target, [1, 2, 3]), rtol=1e-14)
    np.testing.assert_allclose(out.lead_lag, 2 * target, rtol=1e-14)
    for t, r in zip(target, out.rotation, strict=True):  # constant-rate rotation: slerp exact
        np.testing.assert_allclose(r, rot_z(2.0 * t), atol=1e-14)
    np.testing.assert_allclose(out.segment_rotations[:, 0], out.rotation, atol=1e-15)
    with pytest.raises(AnalysisError, match="no extrapolation"):
        resample(rec, np.array([1.5]))


def test_slerp_takes_the_shorter_arc():
    q0 = matrix_to_quat(rot_z(0.1))
    q1 = -matrix_to_quat(rot_z(0.3))  # same rotation, other hemisphere
    np.testing.assert_allclose(quat_to_matrix(slerp(q0, q1, 0.5)), rot_z(0.2), atol=1e-15)


def test_normalised_trajectory_is_a_valid_document_in_wire_units():
    rec = _recording(np.linspace(0.01, 0.1, 10))
    doc = to_delivery_trajectory(rec, "mujoco", "4.0.1", "mjINT_DISCRETE", 1e-4, ["drake"],
                                 "free_vibration")
    assert doc.engine_metadata.source_backend == "mujoco 4.0.1"
    assert doc.engine_metadata.time_step_s == 1e-4
    assert doc.samples[3].shaft_deflection.lead_lag_m == pytest.approx(rec.lead_lag[3])
    assert doc.extensions["interchange"]["scenario"] == "free_vibration"


def test_junit_has_one_case_per_verdict_and_failures_with_reasons():
    ok = Verdict("modes", "mujoco", "oracle:fe_modal", "torsion_1", "Hz", 1e-3, 1e-3, 21.5,
                 4e-2, True, "fine")
    bad = dataclasses.replace(ok, quantity="bending_x_1", error=1.0, passed=False,
                              reason="too far")
    root = ET.fromstring(junit_xml([ok, bad, Verdict.failed_run("modes", "drake", "blew up")]))
    cases = root.findall(".//testcase")
    assert len(cases) == 3 and root.get("failures") == "2"
    failure = cases[1].find("failure")
    assert "1 Hz > budget 0.04 Hz" in failure.get("message") and failure.text == "too far"


def test_equally_specific_entries_are_ambiguous_not_decided_by_file_order(tmp_path):
    from interchange.conformance.budgets import AmbiguousBudgetError

    budgets = _budgets(tmp_path, _entry("ring", backend="pybullet", value=0.5),
                       _entry("ring", backend="opensim", value=0.4))
    assert budgets.find("ring", "twist", ("pybullet", "mujoco"), "backend").rel == 0.5
    with pytest.raises(AmbiguousBudgetError, match="/budget/0 and /budget/1 both apply"):
        budgets.find("ring", "twist", ("pybullet", "opensim"), "backend")


def test_a_pairwise_verdict_does_not_depend_on_the_order_of_the_backends(tmp_path):
    """Between two backends the relative budget's scale is the larger magnitude of the two."""
    from interchange.backends.base import NumericalSettings
    from interchange.conformance.runner import RunOutput, compare
    from interchange.spatial import RigidTransform

    scenario = default_scenarios(["modes"])[0]
    settings = NumericalSettings("x", 1e-4, "x", "x")

    def output(name, f):
        values = {q: f for q in scenario.quantities}
        return RunOutput("modes", name, "1", settings, values, None, RigidTransform.identity(),
                         0.0, 0.0)

    budgets = _budgets(tmp_path, _entry(value=0.1), _entry(against="oracle", value=0.9))
    a, b = output("a", 10.0), output("b", 11.05)  # differ by 10.5 % of a, 9.5 % of b
    forward = [v for v in compare(scenario, [a, b], budgets) if v.reference == "a"]
    backward = [v for v in compare(scenario, [b, a], budgets) if v.reference == "b"]
    assert [v.passed for v in forward] == [v.passed for v in backward] == [True] * 5
    assert [v.budget for v in forward] == pytest.approx([v.budget for v in backward])
    assert forward[0].scale == pytest.approx(11.05)


def test_a_swing_scenario_needs_a_player(tmp_path):
    text = (Path(__file__).resolve().parent.parent / "conformance" / "scenarios"
            / "swing.toml").read_text(encoding="utf-8")
    text = "\n".join(line for line in text.splitlines() if not line.startswith("player ="))
    path = tmp_path / "swing.toml"
    path.write_text(text.replace('document = "example:fitting-document.json"',
                                 'document = "example:fitting-document.json"\n'), "utf-8")
    with pytest.raises(DocumentError) as info:
        load_scenario(path)
    assert "/player" in str(info.value)


def _counterfactual_scenario_text() -> str:
    return (Path(__file__).resolve().parent.parent / "conformance" / "scenarios"
            / "counterfactual.toml").read_text(encoding="utf-8")


@pytest.mark.parametrize("edit, pointer", [
    (("candidate = {", "# candidate = {"), "/candidate"),  # required by the procedure
    (("candidate = { head_mass_delta_g = 10.0, ", "candidate = { "), None),  # tip only: fine
    (("tip_ei_scale = 1.5, ", ""), "/candidate"),  # tip_from_butt_mm without its scale
    (("head_mass_delta_g = 10.0", "head_mass_delta_g = -500.0"), "/candidate/head_mass_delta_g"),
    (('release = "top"', 'release = "impact"'), "/release"),
    (("tip_from_butt_mm = 900.0", "tip_from_butt_mm = 5000.0"), "/candidate"),  # no station
])
def test_counterfactual_scenario_errors_name_the_pointer(tmp_path, edit, pointer):
    text = _counterfactual_scenario_text()
    assert edit[0] in text
    path = tmp_path / "counterfactual.toml"
    path.write_text(text.replace(edit[0], edit[1], 1), "utf-8")
    if pointer is None:
        assert load_scenario(path).candidate is not None
        return
    with pytest.raises(DocumentError) as info:
        load_scenario(path)
    assert info.value.pointer == pointer, str(info.value)


def test_a_candidate_or_release_outside_the_counterfactual_is_refused(tmp_path):
    swing = (Path(__file__).resolve().parent.parent / "conformance" / "scenarios"
             / "swing.toml").read_text(encoding="utf-8")
    for extra, pointer in (("candidate = { head_mass_delta_g = 1.0 }", "/candidate"),
                           ('release = "top"', "/release")):
        path = tmp_path / "swing.toml"
        path.write_text(swing.replace('rig = "swing"', f'{extra}\nrig = "swing"'), "utf-8")
        with pytest.raises(DocumentError) as info:
            load_scenario(path)
        assert info.value.pointer == pointer


def test_the_counterfactual_scenario_builds_its_candidate():
    scenario = default_scenarios(["counterfactual"])[0]
    base, cand = scenario.document, scenario.candidate
    assert cand.head.mass_kg == pytest.approx(base.head.mass_kg + 0.010, abs=1e-12)
    tip = [(a.ei_nm2, b.ei_nm2) for a, b in zip(base.shaft.profile, cand.shaft.profile)]
    stations = [s.station_from_butt_m for s in base.shaft.profile]
    for (ei0, ei1), station in zip(tip, stations):
        assert ei1 == pytest.approx(ei0 * (1.5 if station >= 0.9 - 1e-12 else 1.0), rel=1e-12)
