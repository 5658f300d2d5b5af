"""The static Newton solve (backends/statics.py): the same equilibrium as stepping to rest, the
closed form of a chain of springs, and the cases it refuses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from interchange.backends.base import get_backend
from interchange.club.model import build_club_model
from interchange.club.plant import build_plant, declared_club_settings
from interchange.club.rigs import CantileverRig, DrivenRig
from interchange.errors import ModelError
from interchange.swing.api import load_fitting_document
from tests.conftest import require_module

DOC = load_fitting_document(Path(__file__).parents[1] / "interchange/wire/examples"
                            / "fitting-document.json")
FORCE_N, TORQUE_NM = np.array([10.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.5])


def _plant(backend: str, segments: int, rig=None):
    rig = rig or CantileverRig(0.127)
    model = build_club_model(DOC, segments=segments, root_m=rig.root_m)
    b = get_backend(backend)
    return build_plant(b, model, rig, declared_club_settings(b, model, rig)), model


def _settled(backend: str, segments: int, method: str):
    plant, model = _plant(backend, segments)
    plant.reset()
    plant.set_tip_load(FORCE_N, TORQUE_NM)
    plant.tree_plant.settle(1e-12, 30.0, method=method)
    return plant, model


def test_newton_gives_one_equilibrium_in_three_engines_and_stepping_agrees():
    require_module("mujoco")
    require_module("dartpy")
    require_module("pydrake")
    newton = {b: _settled(b, 10, "newton")[0] for b in ("mujoco", "dart", "drake")}
    q = {b: p.joint_angles_rad() for b, p in newton.items()}
    scale = np.abs(q["mujoco"]).max()
    for b in ("dart", "drake"):  # the same model, three engines' forces and kinematics
        assert np.abs(q[b] - q["mujoco"]).max() < 1e-10 * scale, b
    for plant in newton.values():
        assert np.abs(plant.tree_plant.velocities()).max() == 0.0  # left at rest
    # Stepping stops when no angle moves 1e-12 rad in 0.05 s (MuJoCo, DART: that close to
    # rest); Drake's SAP also needs a relative part (settle_relative) and stops 1e-6 away.
    for b, limit in (("mujoco", 2e-10), ("dart", 2e-10), ("drake", 5e-6)):
        stepped = _settled(b, 10, "stepping")[0].joint_angles_rad()
        assert np.abs(stepped - q[b]).max() < limit * scale, b


def test_a_small_load_bends_each_spring_by_its_moment_over_its_stiffness():
    # Linear statics, derived: a tip force F along x at the tip (s = L from the butt) puts the
    # moment F (L − s_j) about y on the joint at s_j, so its y angle is F (L − s_j) / k_y,j and
    # nothing turns about x or z. A load 1e-6 of the scenario's makes the geometric
    # nonlinearity (∝ load²) negligible.
    require_module("mujoco")
    plant, model = _plant("mujoco", 8)
    tiny = 1e-6 * FORCE_N
    plant.reset()
    plant.set_tip_load(tiny, np.zeros(3))
    plant.tree_plant.settle(1e-15, 30.0, method="newton")
    q = plant.joint_angles_rad()
    expected = [tiny[0] * (model.length_m - j.s_m) / j.stiffness_nm_rad[1] for j in model.joints]
    np.testing.assert_allclose(q[:, 1], expected, rtol=1e-5)
    assert np.abs(q[:, [0, 2]]).max() < 1e-9 * np.abs(q[:, 1]).max()


def test_the_newton_solve_refuses_a_free_base():
    require_module("mujoco")
    plant, _ = _plant("mujoco", 4, DrivenRig(DOC.grip.length_m))
    plant.reset()
    with pytest.raises(ModelError, match="needs a fixed base"):
        plant.tree_plant.settle(1e-12, 1.0, method="newton")
    with pytest.raises(ModelError, match="unknown settling method"):
        plant.tree_plant.settle(1e-12, 1.0, method="relax")
