"""The generalised coordinates a swing trajectory carries (interchange/trajectories/
coordinates.py): what `interchange swing -o` writes is the run's own state, checked against
things the code did not compute — the tree's engine-free kinematics and the player document's
torque schedule — and every tampering is refused at its JSON pointer."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from interchange import wire
from interchange.errors import DocumentError
from interchange.multibody.kinematics import body_poses, frame_poses
from interchange.swing.api import default_player, swing
from interchange.trajectories.coordinates import POINTER, read_coordinates
from interchange.wire.examples import __file__ as _examples
from tests.conftest import require_module

#: Its module fixtures are computed once: on one xdist worker (docs/testing.md).
pytestmark = pytest.mark.xdist_group("trajectory_coordinates")

DOC = __import__("pathlib").Path(_examples).parent / "fitting-document.json"


@pytest.fixture(scope="module")
def trajectory_json():
    require_module("mujoco")
    result = swing(wire.load(DOC), default_player(), "mujoco", segments=4)
    return json.loads(wire.dump_bytes(result.trajectory))


def test_the_coordinates_are_the_runs_state(trajectory_json):
    traj = wire.from_json(trajectory_json, "<swing>")
    coords = read_coordinates(traj, "<swing>")
    assert coords.sample_count == len(traj.samples) > 100
    assert coords.names[:5] == ("torso_rotation", "shoulder_swing", "shoulder_lift",
                                "forearm_roll", "wrist_cock")
    assert len(coords.names) == 5 + 3 * 5  # five golfer joints, five shaft nodes
    # The tree's own kinematics at the recorded coordinates put the head CG where the engine
    # did (every grid sample; the last one, at impact, interpolates both linearly).
    for k in range(coords.sample_count - 1):
        poses = body_poses(coords.tree, coords.positions_rad[k])
        cg = frame_poses(coords.tree, poses, ["head_cg"])["head_cg"].translation
        np.testing.assert_allclose(cg, traj.samples[k].cg_position_in_world_m, atol=1e-12)


def test_the_held_inputs_are_the_players_schedule(trajectory_json):
    """Row k is the torque held from sample k to k + 1: the player's u(t) at the interval's
    middle (docs/swing.md), on the grid counted from the top of the backswing."""
    traj = wire.from_json(trajectory_json, "<swing>")
    coords = read_coordinates(traj, "<swing>")
    ext = trajectory_json["extensions"]["interchange"]
    dt, t_impact = ext["sample_s"], ext["impact_time_from_top_s"]
    player = default_player()
    for k in (0, 100, coords.sample_count - 2):
        t_top = traj.samples[k].time_s + t_impact
        expected = player.controls.values(round(t_top / dt) * dt + 0.5 * dt)
        np.testing.assert_allclose(coords.inputs_held_nm[k],
                                   [expected[n] for n in coords.input_names], atol=1e-12)
    assert coords.inputs_held_nm.shape == (coords.sample_count - 1, 5)


def test_the_block_survives_the_canonical_round_trip(trajectory_json):
    once = wire.from_json(trajectory_json, "<a>")
    twice = wire.loads(wire.dump_text(once), "<b>")
    a, b = read_coordinates(once, "<a>"), read_coordinates(twice, "<b>")
    np.testing.assert_array_equal(a.positions_rad, b.positions_rad)
    np.testing.assert_array_equal(a.inputs_held_nm, b.inputs_held_nm)


def _tampered(data, edit):
    data = copy.deepcopy(data)
    edit(data["extensions"]["interchange"]["generalised_coordinates"])
    return wire.from_json(data, "traj.json")


@pytest.mark.parametrize("edit, pointer", [
    (lambda b: b["model"].update(segments=5), "/model/tree_sha256"),
    (lambda b: b["model"]["fitting_document"]["shaft"].update(model_name="renamed"), None),
    (lambda b: b.update(names=b["names"][::-1]), "/names"),
    (lambda b: b["positions_rad"].pop(), "/positions_rad"),
    (lambda b: b["inputs_held_nm"].append(b["inputs_held_nm"][-1]), "/inputs_held_nm"),
    (lambda b: b.update(input_names=["elbow"]), "/input_names"),
    (lambda b: b.update(input_names=["wrist_cock"] * 5), "/input_names"),
    (lambda b: b["model"].update(rig="cantilever"), "/model/rig"),
])
def test_a_trajectory_for_another_model_is_refused(trajectory_json, edit, pointer):
    traj = _tampered(trajectory_json, edit)
    if pointer is None:  # an edit that changes no number of the model is not refused
        read_coordinates(traj, "traj.json")
        return
    with pytest.raises(DocumentError) as caught:
        read_coordinates(traj, "traj.json")
    assert caught.value.pointer == POINTER + pointer
    assert "traj.json" in str(caught.value)


def test_a_changed_stiffness_is_another_model(trajectory_json):
    def stiffer(block):
        block["model"]["fitting_document"]["shaft"]["ei_profile_samples"][0]["ei_nm2"] *= 1.01
    with pytest.raises(DocumentError) as caught:
        read_coordinates(_tampered(trajectory_json, stiffer), "traj.json")
    assert caught.value.pointer == POINTER + "/model/tree_sha256"


def test_a_trajectory_without_coordinates_says_where_they_would_be():
    traj = wire.load_example("swing-sim/delivery-trajectory/v1")
    with pytest.raises(DocumentError) as caught:
        read_coordinates(traj, "example.json")
    assert caught.value.pointer == POINTER
    assert "interchange swing" in str(caught.value)
