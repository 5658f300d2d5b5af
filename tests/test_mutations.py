"""The harness's test of its own power: each planted defect (conformance/defects.py) makes
`interchange conform` fail, with the comparisons it is expected to break failing.

* **Fast tier**: every defect planted in MuJoCo beside a clean DART, on the scenarios its
  expectations name (the defect must be caught there; the clean runs are shared).
* **Full tier** (``--full``): the whole matrix of docs/conformance.md — every defect in MuJoCo
  (beside DART) and in DART (beside MuJoCo) on every scenario, and in OpenSim (beside PyBullet)
  on the scenarios its expectations name (``EXPECTED_ONLY``: OpenSim's column on every scenario
  costs half an hour of CPU; the documented table's generator runs it) — checking that the
  expected comparisons fail and that nothing fails that does not involve the defective engine
  (the partner stays clean).

The documented table's margins are pinned against the full matrix in
tests/test_regression_pins.py. Every run goes through the session's cache of mutation rows
(tests/shared_runs.py), so a row is computed once per worker whatever the selection (``-k``)
and whichever test asks first (the fast tier's expected-scenarios row and the full matrix's
every-scenario row of a defect in MuJoCo are two rows; they share the clean runs).
"""

from __future__ import annotations

import pytest

from interchange.conformance.defects import DEFECTS
from interchange.conformance.mutations import DEFAULT_PAIRS
from tests.conftest import ENGINE_MODULES, require_module
from tests.shared_runs import (
    documented_mutation_rows,
    matrix_groups,
    matrix_row,
    mutation_row,
)


def _caught(result, name: str, planted: str) -> None:
    assert result.caught, f"{name} in {planted}: these passed: {result.missing}"
    for expected in DEFECTS[name].expected:
        verdict = result.found(expected)
        assert not verdict.passed and planted in (verdict.backend, verdict.reference)


@pytest.mark.parametrize("name", list(DEFECTS))
def test_every_planted_defect_is_caught_in_mujoco_where_it_must_fail(name):
    """Planted in MuJoCo, beside a clean DART, on the scenarios its expectations name."""
    for module in ("mujoco", "dartpy"):
        require_module(module)
    result = mutation_row(name, "mujoco", "dart", expected_only=True)
    assert result.applicable  # MuJoCo takes fixed steps: every defect can be planted
    _caught(result, name, "mujoco")
    assert all("mujoco" in (v.backend, v.reference) for v in result.all_failing)


@pytest.mark.full
@pytest.mark.parametrize("name, planted, partner", [
    pytest.param(*row, marks=pytest.mark.xdist_group(group), id=f"{row[0]}-{row[1]}")
    for group, rows in matrix_groups().items() for row in rows])
def test_every_planted_defect_is_caught_in_the_whole_matrix(name, planted, partner):
    for backend in (planted, partner):
        require_module(ENGINE_MODULES[backend])
    result = matrix_row(name, planted, partner)
    if not result.applicable:
        assert DEFECTS[name].fixed_step_only
        pytest.skip(f"{name} needs a fixed-step backend; {planted} chooses its own steps")
    _caught(result, name, planted)
    # the clean partner stays clean: nothing fails that does not involve the defective backend
    assert result.all_failing and all(planted in (v.backend, v.reference)
                                      for v in result.all_failing)


def test_the_documented_table_lists_every_defect_and_pair():
    rows = documented_mutation_rows()
    assert set(rows) == {(d, p) for d in DEFECTS for p, _q in DEFAULT_PAIRS}
    for (name, planted), (_, caught) in rows.items():
        assert caught == ("n/a" if DEFECTS[name].fixed_step_only and planted == "opensim"
                          else "yes"), (name, planted)


@pytest.mark.full
@pytest.mark.xdist_group("mutations-main-command")
@pytest.mark.parametrize("name", ["arm_mass_plus_2pct", "wrist_axis_tilted_1deg"])
def test_the_main_commands_engines_catch_the_golfer_defects(name):
    """The README's command compares MuJoCo with Drake, across the classes; the golfer defects
    show only against another engine, so they are what the swing scenario's 2.5e-6 s step was
    chosen for: planted in Drake beside a clean MuJoCo they must fail (at 1e-5 s one passed;
    docs/conformance.md, "The main command's own power")."""
    require_module("pydrake")
    require_module("mujoco")
    result = mutation_row(name, "drake", "mujoco", expected_only=True)
    _caught(result, name, "drake")
    assert all("drake" in (v.backend, v.reference) for v in result.all_failing)
