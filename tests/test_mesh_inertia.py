"""Exact mesh integration against closed forms (box, tetrahedron, hollow box, transforms)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from interchange.mesh_inertia import inertia_about_point, mesh_mass_properties
from interchange.spatial import quat_to_matrix


def box(lx: float, ly: float, lz: float, inward: bool = False):
    """Axis-aligned box centred at the origin, 12 outward-wound triangles."""
    x, y, z = lx / 2, ly / 2, lz / 2
    v = np.array([[-x, -y, -z], [x, -y, -z], [x, y, -z], [-x, y, -z],
                  [-x, -y, z], [x, -y, z], [x, y, z], [-x, y, z]])
    f = np.array([[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                  [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]])
    return v, (f[:, ::-1] if inward else f)


def box_inertia(m, lx, ly, lz):
    return m / 12.0 * np.diag([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])


def test_box_closed_form():
    # ERRATA 2/3: a 1 × 2 × 3 box has volume 6 (not 12) and its centre where it is.
    v, f = box(1.0, 2.0, 3.0)
    p = mesh_mass_properties(v + [0.5, 1.0, 1.5], f, density_kg_m3=2.0)
    assert p.volume_m3 == pytest.approx(6.0, rel=1e-15)
    np.testing.assert_allclose(p.cg_m, [0.5, 1.0, 1.5], rtol=1e-15)
    np.testing.assert_allclose(p.inertia_cg_kg_m2, box_inertia(12.0, 1.0, 2.0, 3.0), rtol=1e-14,
                               atol=1e-14)


def test_tetrahedron_closed_form():
    # Unit right tetrahedron: V = 1/6, CG = (1/4, 1/4, 1/4); about the origin
    # ∫x² dV = 1/60 and ∫xy dV = 1/120 (Tonon 2004), so I_O = ρ [[1/30, −1/120, …], …].
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    p = mesh_mass_properties(v, f)
    assert p.volume_m3 == pytest.approx(1 / 6, rel=1e-15)
    np.testing.assert_allclose(p.cg_m, [0.25, 0.25, 0.25], rtol=1e-15)
    i_o = inertia_about_point(p.mass_kg, p.inertia_cg_kg_m2, p.cg_m, np.zeros(3))
    expected = np.full((3, 3), -1 / 120) + np.eye(3) * (1 / 30 + 1 / 120)
    np.testing.assert_allclose(i_o, expected, rtol=1e-14)


def test_hollow_box_is_outer_minus_inner():
    outer, inner = box(0.1, 0.08, 0.06), box(0.09, 0.07, 0.05, inward=True)
    v = np.vstack([outer[0], inner[0]])
    f = np.vstack([outer[1], inner[1] + len(outer[0])])
    p = mesh_mass_properties(v, f, density_kg_m3=4430.0)
    m_out, m_in = 4430.0 * 0.1 * 0.08 * 0.06, 4430.0 * 0.09 * 0.07 * 0.05
    assert p.mass_kg == pytest.approx(m_out - m_in, rel=1e-12)
    expected = box_inertia(m_out, 0.1, 0.08, 0.06) - box_inertia(m_in, 0.09, 0.07, 0.05)
    np.testing.assert_allclose(p.inertia_cg_kg_m2, expected, rtol=1e-11, atol=1e-18)


def test_inward_winding_gives_negative_volume():
    v, f = box(1.0, 1.0, 1.0, inward=True)
    assert mesh_mass_properties(v, f).volume_m3 == pytest.approx(-1.0)


@settings(max_examples=40)
@given(st.tuples(*[st.floats(-1, 1)] * 4).filter(lambda q: sum(c * c for c in q) > 1e-3),
       st.tuples(*[st.floats(-1e4, 1e4)] * 3))
def test_rotated_and_far_translated_mesh_gives_transformed_tensor(q, t):
    """Translation up to 10 km changes nothing but the CG; rotation gives R I Rᵀ (≤ 1e-9)."""
    r = quat_to_matrix(q)
    v, f = box(0.12, 0.10, 0.06)
    base = mesh_mass_properties(v, f, 1000.0)
    moved = mesh_mass_properties(v @ r.T + np.array(t), f, 1000.0)
    assert moved.volume_m3 == pytest.approx(base.volume_m3, rel=1e-9)
    np.testing.assert_allclose(moved.cg_m, np.array(t), atol=1e-9 * (1 + np.abs(t).max()))
    scale = np.abs(base.inertia_cg_kg_m2).max()
    np.testing.assert_allclose(moved.inertia_cg_kg_m2, r @ base.inertia_cg_kg_m2 @ r.T,
                               atol=1e-9 * scale)
