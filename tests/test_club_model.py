"""The engine-neutral lumped club: mass, stiffness lumping, and the chain's own static answer."""

from __future__ import annotations

import numpy as np
import pytest

from interchange import wire
from interchange.club.model import build_club_model
from interchange.club.shaft_profile import ShaftProfile
from interchange.errors import ModelError
from tests.conftest import crafted_club, example_json


def _uniform(**kw):
    return wire.from_json(crafted_club(**kw))


def test_mass_is_conserved_on_the_example():
    doc = wire.from_json(example_json("golf-club/fitting-document/v1"))
    model = build_club_model(doc, segments=20, root_m=0.127)
    shaft = ShaftProfile.from_shaft(doc.shaft).mass_kg()
    lumped = model.root.mass_kg + sum(s.mass_kg for s in model.segments)
    assert lumped == pytest.approx(shaft + doc.grip.mass_kg, rel=1e-12)
    assert model.total_mass_kg == pytest.approx(lumped + doc.head.mass_kg, rel=1e-15)


@pytest.mark.parametrize("n", [1, 5, 20])
def test_uniform_joint_stiffness_is_the_half_segment_convention(n):
    model = build_club_model(_uniform(ei_nm2=30.0, gj_nm2=12.0), segments=n)
    ds = 1.0 / n
    k = np.array([j.stiffness_nm_rad for j in model.joints])
    expected = np.tile([30.0 / ds, 30.0 / ds, 12.0 / ds], (n + 1, 1))
    expected[[0, -1]] *= 2.0  # half segments at the root and the tip
    np.testing.assert_allclose(k, expected, rtol=1e-12)
    np.testing.assert_allclose([j.s_m for j in model.joints], np.linspace(0, 1, n + 1))


def test_joint_compliances_sum_to_the_shaft_compliance():
    doc = wire.from_json(example_json("golf-club/fitting-document/v1"))
    model = build_club_model(doc, segments=20, root_m=0.127)
    profile = ShaftProfile.from_shaft(doc.shaft)
    s = np.linspace(0.127, doc.shaft.total_length_m, 200001)
    exact = np.trapezoid(1.0 / profile.ei_nm2(s), s)
    lumped = sum(1.0 / j.stiffness_nm_rad[0] for j in model.joints)
    assert lumped == pytest.approx(exact, rel=1e-8)


def test_uniform_segment_mass_properties():
    model = build_club_model(_uniform(lam_g_m=(50.0, 50.0)), segments=4)
    seg = model.segments[1]
    assert seg.mass_kg == pytest.approx(0.05 * 0.25, rel=1e-12)
    assert seg.cg_in_butt_m[2] == pytest.approx(0.375, rel=1e-12)
    rod = seg.mass_kg * 0.25**2 / 12.0
    polar = seg.inertia_cg_in_butt_kg_m2[2, 2]
    assert seg.inertia_cg_in_butt_kg_m2[0, 0] == pytest.approx(rod + 0.5 * polar, rel=1e-12)


@pytest.mark.parametrize("n", [5, 10, 20, 40])
def test_chain_static_tip_force_is_the_trapezoid_rule(n):
    # Small-deflection tip deflection of the spring chain, Σ F a_j² / k_j with a_j = L − s_j,
    # exceeds P L³/3EI by exactly 1/(2N²) for a uniform shaft (docs/club-model.md).
    model = build_club_model(_uniform(ei_nm2=30.0), segments=n)
    chain = sum((1.0 - j.s_m) ** 2 / j.stiffness_nm_rad[1] for j in model.joints)
    assert chain / (1.0 / 90.0) - 1.0 == pytest.approx(1.0 / (2 * n * n), rel=1e-9)


def test_bad_discretisations_are_refused():
    doc = _uniform()
    with pytest.raises(ModelError, match="segments"):
        build_club_model(doc, segments=0)
    with pytest.raises(ModelError, match=r"segments must be in \[1, 200\]"):
        build_club_model(doc, segments=10**6)
    with pytest.raises(ModelError, match="clamp"):
        build_club_model(doc, root_m=1.0)
