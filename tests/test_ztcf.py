"""ZTCF in its four constructions and ZVCF (interchange/counterfactual/ztcf.py), against what
DEFINITIONS.md says they must share and where they may differ:

* pointwise at a state = a_d(x), against MuJoCo's own forward dynamics at that state;
* the stitched trace = the pointwise sample at each of its times;
* forward from the top = branched at t_b = 0 (a forward trajectory from an achieved state);
  its first acceleration = the pointwise a_d at its start, to the step's order;
* the stitched trace is *not* the forward trajectory's acceleration once the two states part;
* ZVCF = a_d at zero velocity: equal to the pointwise ZTCF where the swing is at rest (the top),
  far from it at speed (the velocity-product terms).

The forward ZTCF against an independent integration lives in tests/test_control_affine.py.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from interchange.counterfactual import ztcf
from interchange.counterfactual.affine import control_affine
from interchange.counterfactual.drift import state_at_impact
from interchange.errors import ModelError
from interchange.swing.rig import GOLFER_COORDINATES
from interchange.swing.simulate import top_of_backswing_start
from tests.conftest import require_module
from tests.swing_cases import example_case


def _case():
    return example_case("mujoco")


@functools.cache
def _stitched():
    return ztcf.stitched(_case())


#: MuJoCo's forward dynamics and the project's M⁻¹(−b) are two factorisations of one linear
#: system: they agree to round-off of its conditioning (measured 1.3e-11 of the largest
#: acceleration at impact).
DRIFT_RTOL = 1e-9


def _independent_drift(q, v):
    """a_d at (q, v) from MuJoCo's own forward dynamics (``mj_forward``'s ``qacc`` with no input
    and no load: its own mass-matrix factorisation and passive forces), not from the project's
    control-affine code, which solves M⁻¹(−b) from the adapter's readings."""
    mujoco = require_module("mujoco")
    plant = _case().plant()
    try:
        tp = plant.tree_plant
        tp.set_state(q, v)
        engine = tp.engine
        # The continuous-time acceleration: under the declared discrete integrator MuJoCo's
        # qacc carries its step's implicit terms (1e-5 of it), under RK4 it does not.
        engine._mj.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        mujoco.mj_forward(engine._mj, engine._data)
        return engine._data.qacc[engine._dofs].copy()
    finally:
        plant.tree_plant.close()


def _assert_drift(got, expected):
    np.testing.assert_allclose(got, expected, rtol=0,
                               atol=DRIFT_RTOL * np.abs(expected).max())


def test_the_state_at_impact_is_interpolated_between_the_bracketing_samples():
    run = _case().run
    q, v = state_at_impact(run)
    i = int(np.flatnonzero(run.time_s < run.impact_time_s)[-1])
    w = (run.impact_time_s - run.time_s[i]) / (run.time_s[i + 1] - run.time_s[i])
    assert 0.0 < w < 1.0
    np.testing.assert_allclose(q, run.positions[i] + w * (run.positions[i + 1] - run.positions[i]),
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(v, run.velocities[i] + w * (run.velocities[i + 1]
                                                          - run.velocities[i]), rtol=1e-14,
                               atol=1e-12)


def test_pointwise_ztcf_is_the_drift_at_the_state():
    run = _case().run
    at_impact = ztcf.pointwise(_case())
    assert at_impact["construction"] == "pointwise"
    assert at_impact["time_s"] == run.impact_time_s
    _assert_drift(at_impact["drift_acceleration_rad_s2"],
                  _independent_drift(*state_at_impact(run)))
    k = 700
    sample = ztcf.pointwise(_case(), float(run.time_s[k]))
    _assert_drift(sample["drift_acceleration_rad_s2"],
                  _independent_drift(run.positions[k], run.velocities[k]))
    # and the control-affine split is exactly what pointwise reports (same code path)
    plant = _case().plant()
    try:
        split = control_affine(plant.tree_plant, run.positions[k], run.velocities[k],
                               GOLFER_COORDINATES)
    finally:
        plant.tree_plant.close()
    np.testing.assert_array_equal(sample["drift_acceleration_rad_s2"], split.drift_rad_s2)


def test_the_stitched_trace_is_pointwise_samples_joined():
    series, run = _stitched(), _case().run
    assert series["construction"] == "stitched"
    assert "not a dynamically integrated trajectory" in series["construction_definition"]
    for j in (0, 37, 120):
        t = series["time_s"][j]
        point = ztcf.pointwise(_case(), t)
        assert point["time_s"] == t
        assert series["drift_acceleration_rad_s2"][j] == point["drift_acceleration_rad_s2"]
    # Every 5th sample before impact, then the state at impact.
    assert series["time_s"][1] == pytest.approx(5 * run.options.sample_s)
    assert series["time_s"][-1] == run.impact_time_s


def test_forward_from_the_top_is_branched_at_zero():
    forward, branched = ztcf.forward(_case()), ztcf.branched(_case(), 0.0)
    assert forward["construction"] == "forward" and branched["construction"] == "branched"
    for key in ("time_s", "head_cg_speed_mps", "head_cg_in_world_m", "lead_lag_mm",
                "golfer_angles_deg"):
        assert forward[key] == branched[key], key
    # The branch's achieved future is the swing itself.
    speed = np.linalg.norm(_case().run.v_cg, axis=1)
    np.testing.assert_array_equal(branched["achieved"]["head_cg_speed_mps"],
                                  speed[:len(branched["time_s"])])


def test_the_forward_trajectory_starts_with_the_pointwise_acceleration():
    """The forward ZTCF's acceleration at its start, (−3 v₀ + 4 v₁ − v₂)/(2Δ) (second order in
    the 0.2 ms sample Δ), against a_d there: the golfer's coordinates agree to 0.7 % of the
    largest (measured: the first-order 1e-5 s step and the shaft's fast modes within Δ)."""
    case = _case()
    run = ztcf.ztcf_run(case, top_of_backswing_start)
    v, dt = run.velocities, run.time_s[1] - run.time_s[0]
    first = (-3.0 * v[0] + 4.0 * v[1] - v[2]) / (2.0 * dt)
    a_d = _stitched()["drift_acceleration_rad_s2"][0]
    golfer = slice(0, len(GOLFER_COORDINATES))
    scale = np.abs(a_d[golfer]).max()
    assert np.abs(first[golfer] - np.asarray(a_d)[golfer]).max() < 0.02 * scale


def test_the_stitched_trace_is_not_the_forward_trajectorys_acceleration():
    """Past the start the forward trajectory's state leaves the achieved one, and so does its
    acceleration: at 0.2 s they differ by more than half."""
    case = _case()
    run = ztcf.ztcf_run(case, top_of_backswing_start)
    k = int(np.argmin(np.abs(run.time_s - 0.2)))
    forward_acc = (run.velocities[k + 1] - run.velocities[k - 1]) / (
        run.time_s[k + 1] - run.time_s[k - 1])
    series = _stitched()
    j = int(np.argmin(np.abs(np.asarray(series["time_s"]) - run.time_s[k])))
    stitched = np.asarray(series["drift_acceleration_rad_s2"][j])
    golfer = slice(0, len(GOLFER_COORDINATES))
    assert np.linalg.norm(forward_acc[golfer] - stitched[golfer]) > 0.5 * np.linalg.norm(
        stitched[golfer])


def test_zvcf_is_the_drift_at_zero_velocity():
    zv, series, run = ztcf.zvcf(_case()), _stitched(), _case().run
    assert zv["construction"] == "zvcf"
    assert "not a trajectory" in zv["construction_definition"]
    # At the top the swing is at rest: ZVCF and ZTCF are the same acceleration.
    assert zv["drift_acceleration_rad_s2"][0] == series["drift_acceleration_rad_s2"][0]
    q, _v = state_at_impact(run)
    _assert_drift(zv["drift_acceleration_rad_s2"][-1], _independent_drift(q, np.zeros_like(q)))
    # At impact the velocity-product terms dominate: the two differ by far more than either.
    a, b = zv["drift_at_head_cg_linear_m_s2"][-1], series[
        "drift_at_head_cg_linear_m_s2"][-1]
    assert np.linalg.norm(np.subtract(a, b)) > 0.5 * np.linalg.norm(b)


def test_the_last_usable_states_before_impact():
    """A branch needs a step before the horizon: asked at impact's doorstep it starts from the
    sample before the last one before impact; a pointwise sample takes the last one."""
    run = _case().run
    last = int(np.flatnonzero(run.time_s < run.impact_time_s)[-1])
    just_before = run.impact_time_s - 1e-9
    assert ztcf.pointwise(_case(), just_before)["time_s"] == run.time_s[last]
    branch = ztcf.branched(_case(), just_before)
    assert branch["branch"]["sample"] == last - 1 and len(branch["time_s"]) == 2


def test_a_time_outside_the_downswing_is_refused():
    for t in (-0.1, 0.5, float("nan"), float("inf")):
        with pytest.raises(ModelError, match="within the downswing"):
            ztcf.pointwise(_case(), t)
        with pytest.raises(ModelError, match="within the downswing"):
            ztcf.branched(_case(), t)
