"""Exact mesh integration against closed forms (box, tetrahedron, hollow box, transforms)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from interchange.head.mesh_inertia import inertia_about_point, mesh_mass_properties
from interchange.spatial import quat_to_matrix
from tests.conftest import require_module
from tests.meshes import box, box_inertia, icosphere, prism, prism_inertia, tetrahedron


def test_box_closed_form():
    # departures D2/D3: a 1 × 2 × 3 box has volume 6 (not 12) and its centre where it is.
    v, f = box(1.0, 2.0, 3.0)
    p = mesh_mass_properties(v + [0.5, 1.0, 1.5], f, density_kg_m3=2.0)
    assert p.volume_m3 == pytest.approx(6.0, rel=1e-15)
    np.testing.assert_allclose(p.cg_m, [0.5, 1.0, 1.5], rtol=1e-15)
    np.testing.assert_allclose(p.inertia_cg_kg_m2, box_inertia(12.0, 1.0, 2.0, 3.0), rtol=1e-14,
                               atol=1e-14)


def test_tetrahedron_closed_form():
    # Unit right tetrahedron: V = 1/6, CG = (1/4, 1/4, 1/4); about the origin
    # ∫x² dV = 1/60 and ∫xy dV = 1/120 (Tonon 2004), so I_O = ρ [[1/30, −1/120, …], …].
    p = mesh_mass_properties(*tetrahedron())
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


def test_regular_prism_closed_form():
    # A 64-gon prism ("cylinder") is integrated exactly: compare with the n-gon closed form.
    n, r, h, rho = 64, 0.02, 0.05, 7850.0
    p = mesh_mass_properties(*prism(n, r, h), density_kg_m3=rho)
    area = n / 2 * r**2 * np.sin(2 * np.pi / n)
    assert p.volume_m3 == pytest.approx(area * h, rel=1e-13)
    np.testing.assert_allclose(p.cg_m, 0.0, atol=1e-17)
    np.testing.assert_allclose(p.inertia_cg_kg_m2, prism_inertia(rho * area * h, n, r, h),
                               rtol=1e-12, atol=1e-20)


def test_cylinder_limit_of_prisms():
    # The discretisation error of an inscribed n-gon is exactly 1 − sin(2π/n)/(2π/n) in
    # volume: 1.61e-3 at n = 64, 1.004e-4 at n = 256.
    r, h = 0.02, 0.05
    for n, stated in ((64, 1.61e-3), (256, 1.01e-4)):
        p = mesh_mass_properties(*prism(n, r, h))
        error = 1 - p.volume_m3 / (np.pi * r**2 * h)
        assert error == pytest.approx(1 - np.sin(2 * np.pi / n) / (2 * np.pi / n), rel=1e-9)
        assert 0 < error < stated


def test_icosphere_is_bracketed_and_converges():
    """Refined icospheres: the polyhedron lies between its inscribed sphere and the sphere, so
    its volume and (positive-density) moments are bracketed; the error falls 4× per level."""
    errors = []
    for level in (3, 4, 5):
        v, f = icosphere(level, radius=0.05)
        p = mesh_mass_properties(v, f, 1.0)
        normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        r_in = float(np.min(np.einsum("ij,ij->i", normals, v[f[:, 0]])))
        sphere_v = 4 / 3 * np.pi * 0.05**3
        sphere_i = 8 * np.pi / 15 * 0.05**5
        assert 4 / 3 * np.pi * r_in**3 <= p.volume_m3 <= sphere_v
        assert 8 * np.pi / 15 * r_in**5 <= p.inertia_cg_kg_m2[0, 0] <= sphere_i
        np.testing.assert_allclose(p.cg_m, 0.0, atol=1e-15)
        errors.append(1 - p.volume_m3 / sphere_v)
    # Stated discretisation error (volume): 8.6e-3, 2.2e-3 and 5.4e-4 at levels 3, 4, 5
    # (1 280, 5 120 and 20 480 faces).
    assert errors[0] < 8.7e-3 and errors[1] < 2.2e-3 and errors[2] < 5.5e-4
    assert 3.9 < errors[0] / errors[1] < 4.1 and 3.9 < errors[1] / errors[2] < 4.1


def _lumpy_mesh(seed: int = 1):
    """A non-convex, asymmetric closed mesh with float32-exact vertices (engines store float32)."""
    v, f = icosphere(3, radius=0.05)
    rng = np.random.default_rng(seed)
    v = v * (1 + 0.1 * rng.standard_normal(len(v)))[:, None] * [1.0, 0.8, 0.6]
    v = v + [0.01, -0.02, 0.005]
    return v.astype(np.float32).astype(np.float64), f


def test_block_size_does_not_change_the_result(monkeypatch):
    import interchange.head.mesh_inertia as mi
    v, f = _lumpy_mesh()
    whole = mesh_mass_properties(v, f, 4430.0)
    monkeypatch.setattr(mi, "CHUNK_FACES", 7)
    blocks = mi.mesh_mass_properties(v, f, 4430.0)
    assert blocks.mass_kg == pytest.approx(whole.mass_kg, rel=1e-14)
    np.testing.assert_allclose(blocks.inertia_cg_kg_m2, whole.inertia_cg_kg_m2, rtol=1e-13)


def test_agrees_with_trimesh():
    trimesh = require_module("trimesh")
    v, f = _lumpy_mesh()
    ours = mesh_mass_properties(v, f, 4430.0)
    mesh = trimesh.Trimesh(v, f, process=False)
    mesh.density = 4430.0
    theirs = mesh.mass_properties
    assert ours.mass_kg == pytest.approx(theirs.mass, rel=1e-12)
    np.testing.assert_allclose(ours.cg_m, theirs.center_mass, rtol=0, atol=1e-15)
    np.testing.assert_allclose(ours.inertia_cg_kg_m2, theirs.inertia, rtol=0,
                               atol=1e-12 * np.abs(theirs.inertia).max())


def test_agrees_with_mujoco_exact_mesh_inertia():
    """MuJoCo's compiler with ``inertia="exact"``: mass, CG and principal moments to 1e-12;
    the full tensor to 1e-9, limited by MuJoCo's iterative principal-axis quaternion (measured
    5e-10), not by the integration."""
    mujoco = require_module("mujoco")
    v, f = _lumpy_mesh()
    ours = mesh_mass_properties(v, f, 4430.0)
    spec = mujoco.MjSpec()
    mesh = spec.add_mesh()
    mesh.name = "lumpy"
    mesh.uservert = v.ravel().tolist()
    mesh.userface = f.ravel().tolist()
    mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_EXACT
    body = spec.worldbody.add_body()
    body.name = "head"
    geom = body.add_geom()
    geom.type = mujoco.mjtGeom.mjGEOM_MESH
    geom.meshname = "lumpy"
    geom.density = 4430.0
    model = spec.compile()
    assert model.body_mass[1] == pytest.approx(ours.mass_kg, rel=1e-12)
    np.testing.assert_allclose(model.body_ipos[1], ours.cg_m, rtol=0, atol=1e-15)
    principal = np.linalg.eigvalsh(ours.inertia_cg_kg_m2)
    np.testing.assert_allclose(np.sort(model.body_inertia[1]), principal, rtol=1e-12)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[1])
    rot = rot.reshape(3, 3)
    full = rot @ np.diag(model.body_inertia[1]) @ rot.T
    np.testing.assert_allclose(full, ours.inertia_cg_kg_m2, rtol=0, atol=1e-9 * principal.max())


def test_agrees_with_drake_calc_spatial_inertia():
    require_module("pydrake")
    from pydrake.geometry import SurfaceTriangle, TriangleSurfaceMesh
    from pydrake.multibody.tree import CalcSpatialInertia

    v, f = _lumpy_mesh()
    ours = mesh_mass_properties(v, f, 4430.0)
    mesh = TriangleSurfaceMesh([SurfaceTriangle(*map(int, t)) for t in f],
                               [np.array(p) for p in v])
    spatial = CalcSpatialInertia(mesh, 4430.0)
    com = spatial.get_com()
    central = spatial.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
    assert spatial.get_mass() == pytest.approx(ours.mass_kg, rel=1e-12)
    np.testing.assert_allclose(com, ours.cg_m, rtol=0, atol=1e-15)
    np.testing.assert_allclose(central, ours.inertia_cg_kg_m2, rtol=0,
                               atol=1e-12 * np.abs(central).max())
