"""Spatial algebra: property-based checks of the identities the conventions rely on."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from interchange import spatial as sp

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(finite, finite, finite).map(np.array)
quat = (st.tuples(finite, finite, finite, finite)
        .filter(lambda q: math.sqrt(sum(c * c for c in q)) > 1e-3).map(np.array))
angle = st.floats(-math.pi, math.pi, allow_nan=False)
transform = st.tuples(quat, vec3).map(lambda a: sp.RigidTransform(sp.quat_to_matrix(a[0]), a[1]))
hand = st.sampled_from(["right", "left"])


def test_errata_1_twist_shift_example():
    # departure D1: ω = (0, 0, 1) rad/s, r_{B/A} = (1, 0, 0) m must give v_B − v_A = (0, 1, 0) m/s.
    v_b = sp.shift_twist((0, 0, 1), (0, 0, 0), (1, 0, 0))
    np.testing.assert_array_equal(v_b, [0.0, 1.0, 0.0])
    np.testing.assert_allclose(sp.twist_shift_matrix((1, 0, 0)) @ [0, 0, 1, 0, 0, 0],
                               [0, 0, 1, 0, 1, 0])


@given(vec3, vec3, vec3, vec3)
def test_twist_shift_matrix_matches_velocity_field_and_composes(w, v, r1, r2):
    xi = np.concatenate([w, v])
    np.testing.assert_allclose((sp.twist_shift_matrix(r1) @ xi)[3:], sp.shift_twist(w, v, r1),
                               atol=1e-12)
    # A → B → C equals A → C (the velocity field of a rigid body is consistent).
    np.testing.assert_allclose(sp.twist_shift_matrix(r2) @ sp.twist_shift_matrix(r1),
                               sp.twist_shift_matrix(r1 + r2), atol=1e-12)


@given(transform, transform)
def test_adjoint_of_composition_is_product_of_adjoints(a, b):
    np.testing.assert_allclose((a @ b).adjoint(), a.adjoint() @ b.adjoint(), atol=1e-9)


@given(transform)
def test_adjoint_of_inverse_is_inverse_of_adjoint(a):
    np.testing.assert_allclose(a.inverse().adjoint(), np.linalg.inv(a.adjoint()), atol=1e-9)
    np.testing.assert_allclose((a @ a.inverse()).as_matrix(), np.eye(4), atol=1e-12)


@given(transform, vec3, vec3)
def test_adjoint_maps_rigid_body_velocities(t, w_b, v_b):
    # A body twist given in B (at B's origin) maps to A (at A's origin) exactly as the
    # velocity of the material point at A's origin.
    xi_a = t.adjoint() @ np.concatenate([w_b, v_b])
    w_a = t.rotation @ w_b
    v_origin_b_in_a = t.rotation @ v_b
    v_a = sp.shift_twist(w_a, v_origin_b_in_a, -t.translation)
    np.testing.assert_allclose(xi_a, np.concatenate([w_a, v_a]), atol=1e-9)


@given(quat)
def test_quaternion_round_trip_is_canonical(q):
    r = sp.quat_to_matrix(q)
    back = sp.matrix_to_quat(r)
    expected = sp.canonical_quat(q)
    if abs(expected[0]) < 1e-9:  # on the hemisphere boundary the sign is rounding-decided
        assert np.allclose(back, expected, atol=1e-9) or np.allclose(back, -expected, atol=1e-9)
    else:
        np.testing.assert_allclose(back, expected, atol=1e-9)
    assert back[0] >= 0.0
    np.testing.assert_allclose(sp.quat_to_matrix(-q), r, atol=1e-12)  # q and −q: one rotation
    assert math.isclose(np.linalg.det(r), 1.0, abs_tol=1e-12)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)


@given(quat, quat)
def test_hamilton_product_is_matrix_product(a, b):
    np.testing.assert_allclose(sp.quat_to_matrix(sp.quat_multiply(sp.canonical_quat(a),
                                                                  sp.canonical_quat(b))),
                               sp.quat_to_matrix(a) @ sp.quat_to_matrix(b), atol=1e-9)


def test_quaternion_layouts_and_known_rotation():
    q = sp.matrix_to_quat(sp.rot_z(math.pi / 2))
    np.testing.assert_allclose(q, [math.sqrt(0.5), 0, 0, math.sqrt(0.5)], atol=1e-15)
    np.testing.assert_array_equal(sp.quat_xyzw_to_wxyz(sp.quat_wxyz_to_xyzw(q)), q)
    # Half turn: w = 0, canonical sign from the first non-zero component.
    np.testing.assert_allclose(sp.matrix_to_quat(sp.rot_x(math.pi)), [0, 1, 0, 0], atol=1e-15)


@given(vec3, angle)
def test_rotation_vector_and_twist_angle(axis, theta):
    if np.linalg.norm(axis) < 1e-3 or abs(theta) > math.pi - 1e-6:
        return
    r = sp.rotation_about_axis(axis, theta)
    np.testing.assert_allclose(sp.rotation_vector(r), axis / np.linalg.norm(axis) * theta,
                               atol=1e-9)
    assert math.isclose(sp.twist_angle_about(sp.rot_z(theta), (0, 0, 1)), theta, abs_tol=1e-12)


@given(vec3, quat, st.tuples(*[finite] * 6))
def test_mirror_is_an_involution(v, q, products):
    r = sp.quat_to_matrix(q)
    np.testing.assert_array_equal(sp.mirror_vector(sp.mirror_vector(v)), v)
    np.testing.assert_array_equal(sp.mirror_pseudovector(sp.mirror_pseudovector(v)), v)
    np.testing.assert_allclose(sp.mirror_rotation(sp.mirror_rotation(r)), r, atol=1e-15)
    assert math.isclose(np.linalg.det(sp.mirror_rotation(r)), 1.0, abs_tol=1e-12)
    a, b, c, d, e, f = products
    i = np.array([[a, d, e], [d, b, f], [e, f, c]])
    m = sp.mirror_inertia(i)
    np.testing.assert_array_equal(sp.mirror_inertia(m), i)
    # Mirroring flips Ixy and Iyz, keeps Ixz and the moments (departure D5).
    np.testing.assert_array_equal(m, [[a, -d, e], [-d, b, -f], [e, -f, c]])


@given(vec3, vec3)
def test_mirror_maps_cross_products_as_pseudovectors(a, b):
    np.testing.assert_allclose(np.cross(sp.mirror_vector(a), sp.mirror_vector(b)),
                               sp.mirror_pseudovector(np.cross(a, b)), atol=1e-9)


@given(hand, st.floats(0.1, 1.5))
def test_head_and_butt_frames_are_right_handed(h, lie):
    for r in (sp.head_frame_at_address(), sp.butt_frame_in_head(h, lie),
              sp.head_in_tip_frame(h, lie, 0.01, -0.02, 0.03)):
        assert math.isclose(np.linalg.det(r), 1.0, abs_tol=1e-12)
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)


@given(st.floats(0.1, 1.5), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2))
def test_left_handed_frames_are_mirror_images_of_right_handed(lie, d_loft, d_lie, d_face):
    np.testing.assert_allclose(sp.butt_frame_in_head("left", lie),
                               sp.mirror_rotation(sp.butt_frame_in_head("right", lie)), atol=1e-12)
    np.testing.assert_allclose(
        sp.head_in_tip_frame("left", lie, d_loft, d_lie, d_face),
        sp.mirror_rotation(sp.head_in_tip_frame("right", lie, d_loft, d_lie, d_face)), atol=1e-12)


@pytest.mark.parametrize("h", ["right", "left"])
def test_document_components_map_toe_and_depth(h):
    toe_in_world = np.array([1.0, 0, 0]) if h == "right" else np.array([-1.0, 0, 0])
    r_wh = sp.head_frame_at_address()
    # A CG 10 mm toeward, 20 mm behind and 5 mm above the reference point, at address:
    r = r_wh @ sp.cg_offset_in_head(0.020, 0.010, 0.005, h)
    np.testing.assert_allclose(r, 0.010 * toe_in_world + [0, -0.020, 0.005], atol=1e-15)


@pytest.mark.parametrize("h", ["right", "left"])
def test_adapter_sign_conventions(h):
    toe = np.array([0.0, sp.toe_sign(h), 0.0])
    small = math.radians(2.0)
    assert (sp.hosel_adapter_rotation(0, small, 0, h) @ toe)[2] > 0  # more upright: toe up
    assert (sp.hosel_adapter_rotation(small, 0, 0, h) @ [1, 0, 0])[2] > 0  # more loft
    assert (sp.hosel_adapter_rotation(0, 0, small, h) @ [1, 0, 0]) @ toe > 0  # open: to toe


@pytest.mark.parametrize("h", ["right", "left"])
def test_deflection_signs_in_the_world(h):
    """Lead toward the target, droop negative toe-down, twist positive face closing."""
    lie = math.radians(57.0)
    r_wh = sp.head_frame_at_address()
    r_wb = r_wh @ sp.butt_frame_in_head(h, lie)
    tip = np.array([0, 0, 1.0])
    to_butt = r_wb.T
    lead = sp.shaft_deflection(tip + 0.01 * to_butt @ [0, 1.0, 0], np.eye(3), 1.0, h)
    assert lead.lead_lag_m == pytest.approx(0.01) and lead.droop_m == pytest.approx(0.0)
    down = to_butt @ [0, 0, -1.0]
    down -= down[2] * np.array([0, 0, 1.0])  # the part perpendicular to the shaft
    droop = sp.shaft_deflection(tip + 0.01 * down, np.eye(3), 1.0, h)
    assert droop.droop_m < 0 and droop.lead_lag_m == pytest.approx(0.0, abs=1e-15)
    # A twist that turns the face normal toward the player's left (RH) / right (LH): closing.
    closing_world = np.array([-1.0, 0, 0]) if h == "right" else np.array([1.0, 0, 0])
    for phi in (0.1, -0.1):
        face = r_wb @ sp.rot_z(phi) @ [1.0, 0, 0]
        d = sp.shaft_deflection(tip, sp.rot_z(phi), 1.0, h)
        assert (d.twist_rad > 0) == (face @ closing_world > 0)
        assert abs(d.twist_rad) == pytest.approx(0.1)


@settings(max_examples=50)
@given(vec3, st.floats(-1.0, 1.0), hand)
def test_deflection_mirrors_with_handedness(disp, phi, h):
    """The mirror image of a deflected tip has the same lead, droop and twist."""
    tip = np.array([0, 0, 1.0]) + 0.01 * disp
    other = "left" if h == "right" else "right"
    a = sp.shaft_deflection(tip, sp.rot_z(phi), 1.0, h)
    b = sp.shaft_deflection(sp.mirror_vector(tip), sp.mirror_rotation(sp.rot_z(phi)), 1.0, other)
    assert a.lead_lag_m == pytest.approx(b.lead_lag_m)
    assert a.droop_m == pytest.approx(b.droop_m)
    assert a.twist_rad == pytest.approx(b.twist_rad)


@settings(max_examples=30)
@given(st.lists(st.tuples(*[st.floats(-1, 1)] * 4).filter(lambda q: sum(c * c for c in q) > 1e-3),
                min_size=1, max_size=8))
def test_vectorised_matrix_to_quat_matches_the_scalar_one(quats):
    rotations = np.array([sp.quat_to_matrix(q) for q in quats])
    expected = np.array([sp.matrix_to_quat(r) for r in rotations])
    np.testing.assert_allclose(sp.matrices_to_quats(rotations), expected, atol=1e-15)
    np.testing.assert_allclose(sp.matrices_to_quats(np.eye(3)), [1.0, 0.0, 0.0, 0.0])


@given(st.tuples(*[st.floats(-1e3, 1e3)] * 3), st.tuples(*[st.floats(-1e3, 1e3)] * 3))
def test_cross3_is_the_cross_product(a, b):
    np.testing.assert_allclose(sp.cross3(a, b), np.cross(a, b), rtol=1e-12, atol=1e-9)
