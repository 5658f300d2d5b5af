"""Regression pins: numbers measured once and pinned so that a change shows, not derived.

Each pin says what it was measured with and why it is not an oracle test; a pin that moves is a
question (what changed?), not necessarily an error. Oracle tests, with derived answers, are in
tests/test_backends.py, tests/test_oracles_independent.py and the conformance budgets.
"""

from __future__ import annotations

import numpy as np
import pytest

from interchange import wire
from interchange.backends import base
from interchange.club.model import build_club_model
from interchange.club.plant import build_plant
from interchange.club.rigs import DrivenRig
from interchange.head.assembly import evaluate
from interchange.head.document import head_fields
from interchange.head.driver import write_driver_head
from interchange.head.manifest import load_manifest
from tests.conftest import example_json, require_module


def test_pin_the_parametric_driver_heads_numbers(tmp_path):
    """Pinned: 197.223 g, 458.957 cc, 4465.1 g·cm² (docs/mesh-inertia.md, README). The head's
    shells are meshed ellipsoid pieces, whose volumes have no closed form; the closed-form
    checks of the integration are in tests/test_mesh_inertia.py."""
    fields = head_fields(evaluate(load_manifest(write_driver_head(tmp_path))))
    assert fields["mass_grams"] == pytest.approx(197.223, abs=0.002)
    assert fields["volume_cc"] == pytest.approx(458.957, abs=0.002)
    assert fields["inertia_tensor_cg_g_cm2"]["Izz_face_normal"] == pytest.approx(4465.1, abs=0.1)


@pytest.mark.parametrize("name, module, lead_lag_mm, twist_rad", [
    # MuJoCo at its declared 1e-4 s: first order in dt (−6.585, −6.642, −6.675, −6.694 mm at
    # 1e-4 … 1.25e-5 s, docs/club-model.md); OpenSim's error-controlled answer is the limit.
    ("mujoco", "mujoco", -6.585, 0.0202064),
    ("opensim", "opensim", -6.714, 0.0202013),
])
def test_pin_the_driven_clubs_deflection(name, module, lead_lag_mm, twist_rad):
    """Pinned: a step grip torque (0.1, 0, 0.2) N·m on the free example club, after 0.2 s. The
    step sets the shaft vibrating, so no quasi-static formula gives these; the derived twist of
    a spinning club is tests/test_backends.py::test_a_spinning_club_twists_by_the_quasi_static_
    integral."""
    require_module(module)
    doc = wire.from_json(example_json("golf-club/fitting-document/v1"))
    model = build_club_model(doc, segments=20, root_m=doc.grip.length_m)
    plant = build_plant(base.get_backend(name), model, DrivenRig(doc.grip.length_m))
    plant.set_grip_load(np.zeros(3), np.array([0.1, 0.0, 0.2]))
    plant.advance_to(0.2)
    d = plant.shaft_deflection()
    assert d.lead_lag_m * 1e3 == pytest.approx(lead_lag_mm, abs=2e-3)
    assert d.twist_rad == pytest.approx(twist_rad, rel=2e-4)
