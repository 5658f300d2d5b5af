"""Mesh checks: each defect refused with its name, a count and examples; --flip repairs winding."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from interchange.head.mesh_check import MeshError, check_mesh, merge_identical_vertices
from tests.meshes import box


def _refused(v, f, defect: str, *fragments: str, **kw) -> MeshError:
    with pytest.raises(MeshError) as info:
        check_mesh(v, f, "head.stl", **kw)
    err = info.value
    assert err.defect == defect
    assert str(err).startswith(f"head.stl: {defect}: ")
    for fragment in fragments:
        assert fragment in str(err)
    return err


def test_a_closed_box_passes():
    v, f = box(1, 2, 3)
    checked = check_mesh(v, f)
    assert checked.face_count == 12 and not checked.flipped and checked.warnings == ()


def test_stl_style_unshared_corners_are_merged():
    v, f = box(1, 2, 3)
    soup = v[f.reshape(-1)]  # 36 corners, as STL stores them
    merged_v, merged_f = merge_identical_vertices(soup, np.arange(36).reshape(12, 3))
    assert len(merged_v) == 8
    np.testing.assert_array_equal(merged_v[merged_f], soup.reshape(12, 3, 3))
    assert check_mesh(soup, np.arange(36).reshape(12, 3)).face_count == 12


def test_empty_mesh():
    _refused(np.empty((0, 3)), np.empty((0, 3), int), "empty mesh", "0 vertices, 0 faces")


def test_non_finite_vertices():
    v, f = box(1, 1, 1)
    v[[2, 5]] = np.nan
    _refused(v, f, "non-finite vertices", "2 vertex(es)", "vertex 2, 5")


def test_index_out_of_range():
    v, f = box(1, 1, 1)
    f[3, 1] = 99
    _refused(v, f, "face index out of range", "1 face(s)", "face 3")


def test_degenerate_faces():
    v, f = box(1, 1, 1)
    f = np.vstack([f, [[0, 0, 1]], [[0, 1, 1]]])
    _refused(v, f, "degenerate faces", "2 face(s)", "face 12, 13")


def test_zero_area_collinear_face():
    v, f = box(1, 1, 1)
    v = np.vstack([v, [[0.5, 0.5, 0.0]]])  # midpoint of the edge 2–6: a sliver of zero area
    f = np.vstack([f, [[2, 8, 6]]])
    _refused(v, f, "degenerate faces", "1 face(s)", "face 12")


def test_open_mesh_is_not_watertight():
    v, f = box(1, 1, 1)
    _refused(v, f[:-1], "not watertight", "3 of 18 edges", "3 open, 0 shared by three or more")


def test_edge_shared_by_three_faces_is_not_watertight():
    v, f = box(1, 1, 1)
    v = np.vstack([v, [[0.0, 0.0, 2.0]]])
    f = np.vstack([f, [[4, 5, 8]]])  # a fin on the edge 4–5
    _refused(v, f, "not watertight", "1 shared by three or more")


def test_inconsistent_winding():
    v, f = box(1, 1, 1)
    f[0] = f[0, ::-1]
    _refused(v, f, "inconsistent winding", "3 edge(s)")


def test_inward_normals_refused_unless_flipped():
    v, f = box(1, 2, 3, inward=True)
    _refused(v, f, "inward normals", "-6", "--flip")
    checked = check_mesh(v, f, "head.stl", flip=True)
    assert checked.flipped
    assert "reversed all 12" in checked.warnings[0]
    np.testing.assert_array_equal(checked.faces, f[:, ::-1])


def test_an_edge_in_four_faces_is_not_watertight():
    # Two closed tetrahedra glued along one edge: every edge is traversed once each way, but
    # the shared one (0, 1) is in four faces: a paired count must not be mistaken for two.
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, -1]], float)
    tet_a = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    tet_b = [[0, 1, 4], [0, 5, 1], [0, 4, 5], [1, 5, 4]]
    _refused(v, np.array(tet_a + tet_b), "not watertight", "1 of 11 edges",
             "0 open, 1 shared by three or more", "edge (0, 1)")


def _merged_by_rows(vertices, faces):
    """The reference: numpy's row-wise unique (sorts a structured view), first-seen order."""
    unique, first, inverse = np.unique(vertices, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return unique[order], rank[inverse.reshape(-1)][faces]


@given(st.integers(1, 40).flatmap(lambda n: st.tuples(
    st.lists(st.tuples(*[st.sampled_from([-1.5, -0.0, 0.0, 1e-300, 2.0])] * 3),
             min_size=n, max_size=n),
    st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=1, max_size=20))))
def test_merging_agrees_with_row_wise_unique(case):
    rows, faces = np.array(case[0], dtype=np.float64), np.array(case[1])
    merged, remapped = merge_identical_vertices(rows, faces)
    expected_v, expected_f = _merged_by_rows(rows, faces)
    np.testing.assert_array_equal(merged, expected_v)
    np.testing.assert_array_equal(remapped, expected_f)
    np.testing.assert_array_equal(merged[remapped], rows[faces])  # the same corners


def test_merging_survives_rows_that_share_a_mix(monkeypatch):
    # Every row on one mix (a hash collision, forced): the exact fallback must still merge.
    import interchange.head.mesh_check as mesh_check

    monkeypatch.setattr(mesh_check, "_mix", lambda bits: np.zeros(len(bits), dtype=np.uint64))
    rows = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [1.0, 2.0, 3.0], [-0.0, 5.0, 6.0],
                     [0.0, 5.0, 6.0]])
    merged, faces = merge_identical_vertices(rows, np.array([[0, 1, 2], [2, 3, 4]]))
    np.testing.assert_array_equal(merged, [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [0.0, 5.0, 6.0]])
    np.testing.assert_array_equal(faces, [[0, 1, 0], [0, 2, 2]])
