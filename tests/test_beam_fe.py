"""The finite-element shaft oracle against closed forms for the uniform cantilever."""

from __future__ import annotations

import numpy as np
import pytest

from interchange import wire
from interchange.oracles import closed_form as cf
from interchange.oracles.beam_fe import BeamModel, TipBody, modes, static_tip_load
from interchange.oracles.club_beam import club_beam_model
from interchange.spatial import mirror_pseudovector, mirror_vector
from tests.conftest import example_json

L, EI, GJ, LAM, JP, M_TIP, J_TIP = 1.143, 30.0, 12.0, 0.054, 2e-6, 0.2, 3e-4


def const(v):
    return lambda s: np.full_like(np.asarray(s, float), v)


def uniform(tip: TipBody | None = None, clamp: float = 0.0) -> BeamModel:
    return BeamModel(L, clamp, const(EI), const(GJ), const(LAM), const(JP), tip)


POINT_TIP = TipBody(M_TIP, np.zeros(3), np.diag([0.0, 0.0, J_TIP]))


@pytest.mark.parametrize("n", [1, 5, 20])
def test_static_tip_loads_are_exact(n):
    """Hermite elements reproduce PL³/3EI, PL²/2EI, ML²/2EI, ML/EI and TL/GJ exactly."""
    r = static_tip_load(uniform(), n, force_in_butt_n=(2.0, -1.0, 50.0))
    np.testing.assert_allclose(r.tip_displacement_m,
                               [cf.tip_force_deflection(2.0, L, EI),
                                cf.tip_force_deflection(-1.0, L, EI), 0.0], rtol=1e-9)
    np.testing.assert_allclose(r.tip_rotation_rad,
                               [-cf.tip_force_slope(-1.0, L, EI), cf.tip_force_slope(2.0, L, EI),
                                0.0], rtol=1e-9, atol=1e-15)
    r = static_tip_load(uniform(), n, torque_in_butt_nm=(0.0, 0.5, 0.25))
    assert r.tip_displacement_m[0] == pytest.approx(cf.tip_moment_deflection(0.5, L, EI), rel=1e-9)
    assert r.tip_rotation_rad[1] == pytest.approx(cf.tip_moment_slope(0.5, L, EI), rel=1e-9)
    assert r.tip_rotation_rad[2] == pytest.approx(cf.torsion_angle(0.25, L, GJ), rel=1e-12)


def test_bending_frequencies_converge_to_the_tip_mass_equation():
    exact = cf.bending_frequencies_tip_mass_hz(L, EI, LAM, M_TIP, 2)
    errors = []
    for n in (2, 5, 10, 20):
        bending = [m.frequency_hz for m in modes(uniform(POINT_TIP), n, 8)
                   if m.kind == "bending_x"]
        errors.append(abs(bending[1] - exact[1]) / exact[1])
        assert bending[0] == pytest.approx(exact[0], rel=1e-5)
    assert errors == sorted(errors, reverse=True)  # monotone convergence of the second mode
    assert errors[-1] < 1e-5


def test_torsion_frequency_matches_tip_inertia_equation():
    exact = cf.torsion_frequencies_tip_inertia_hz(L, GJ, JP, J_TIP, 1)[0]
    torsion = [m for m in modes(uniform(POINT_TIP), 20, 8) if m.kind == "torsion"][0]
    assert torsion.frequency_hz == pytest.approx(exact, rel=1e-6)
    assert torsion.energy_fractions["torsion"] == pytest.approx(1.0)


def test_closed_form_limits():
    # No tip mass: β₁L = 1.8751041 (Blevins Table 8-1).
    f = cf.bending_frequencies_tip_mass_hz(1.0, 1.0, 1.0, 0.0, 1)[0]
    assert f == pytest.approx(1.8751040687**2 / (2 * np.pi), rel=1e-9)
    # Massless shaft: ω = √(3EI / (m L³)); the equation's limit μ → ∞.
    f = cf.bending_frequencies_tip_mass_hz(1.0, 3.0, 1e-9, 1.0, 1)[0]
    assert f == pytest.approx(np.sqrt(9.0) / (2 * np.pi), rel=1e-6)


def test_tip_body_mass_matrix_is_symmetric_positive_semidefinite():
    body = TipBody(0.2, np.array([-0.038, 0.005, 0.019]), np.diag([4.8e-4, 3.1e-4, 5.4e-4]))
    m = body.mass_matrix_at_tip()
    np.testing.assert_allclose(m, m.T)
    assert np.linalg.eigvalsh(m).min() > -1e-15


def test_clamp_shortens_the_free_length():
    exact = cf.bending_frequencies_tip_mass_hz(L - 0.127, EI, LAM, M_TIP, 1)[0]
    first = modes(uniform(POINT_TIP, clamp=0.127), 20, 1)[0]
    assert first.frequency_hz == pytest.approx(exact, rel=1e-6)


def test_right_and_left_handed_clubs_deflect_as_mirror_images():
    doc = example_json("golf-club/fitting-document/v1")
    right = club_beam_model(wire.from_json(doc))
    doc["metadata"]["handedness"] = "left"
    left = club_beam_model(wire.from_json(doc))
    force, torque = np.array([3.0, -2.0, 0.0]), np.array([0.1, 0.2, 0.3])
    a = static_tip_load(right, 20, force, torque)
    b = static_tip_load(left, 20, mirror_vector(force), mirror_pseudovector(torque))
    np.testing.assert_allclose(b.tip_displacement_m, mirror_vector(a.tip_displacement_m),
                               atol=1e-14)
    np.testing.assert_allclose(b.tip_rotation_rad, mirror_pseudovector(a.tip_rotation_rad),
                               atol=1e-14)
    fr = [m.frequency_hz for m in modes(right, 20, 6)]
    fl = [m.frequency_hz for m in modes(left, 20, 6)]
    np.testing.assert_allclose(fl, fr, rtol=1e-10)


def test_example_club_modes_converge_and_stay_accurate_at_high_n():
    """Near-equal bending pairs must not be mis-split by round-off as N grows (flexibility form)."""
    model = club_beam_model(wire.from_json(example_json("golf-club/fitting-document/v1")))
    f80 = [m.frequency_hz for m in modes(model, 80, 3)]
    f320 = [m.frequency_hz for m in modes(model, 320, 3)]
    np.testing.assert_allclose(f320[:2], f80[:2], rtol=1e-6)
    assert abs(f320[2] - f80[2]) / f80[2] < 2e-5  # torsion (linear elements) converges as 1/N²


def test_second_order_axial_shortening_of_a_uniform_cantilever():
    # ½∫w'² ds of the tip-loaded cantilever w = P x²(3L − x)/6EI is (3/5) δ²/L exactly.
    from interchange.oracles.beam_fe import BeamModel, static_tip_load

    def const(value):
        return lambda s: value + 0.0 * np.asarray(s, float)
    model = BeamModel(length_m=1.0, clamp_m=0.0, ei_nm2=const(30.0), gj_nm2=const(12.0),
                      linear_mass_kg_m=const(0.05), polar_mass_kg_m=const(1e-6), tip=None,
                      breakpoints_m=())
    r = static_tip_load(model, 20, (0.6, 0.8, 0.0))
    delta = float(np.linalg.norm(r.tip_displacement_m))
    assert r.tip_axial_shortening_m == pytest.approx(0.6 * delta**2, rel=1e-12)
