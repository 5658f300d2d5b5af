"""The bundled parametric driver head: watertight parts, realistic numbers, exact round trip."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from interchange.errors import ModelError
from interchange.head.assembly import evaluate
from interchange.head.document import head_fields
from interchange.head.driver import (
    DriverHeadParams,
    driver_head_meshes,
    piecewise_ellipsoid_level,
    write_driver_head,
)
from interchange.head.manifest import load_manifest
from interchange.head.mesh_check import check_mesh
from interchange.head.mesh_inertia import mesh_mass_properties


@pytest.fixture(scope="module")
def default_head(tmp_path_factory):
    path = write_driver_head(tmp_path_factory.mktemp("driver"))
    return path, evaluate(load_manifest(path))


def test_parts_are_closed_outward_solids_and_the_weight_is_inside_the_cavity():
    meshes = driver_head_meshes()
    for name in ("body", "crown", "weight", "envelope"):
        v, f = getattr(meshes, name)
        checked = check_mesh(v, f, name)
        assert not checked.flipped and len(checked.vertices) == len(v)
    inner = meshes.params.inner_semi_axes()
    assert (piecewise_ellipsoid_level(inner, meshes.weight[0]) < 1.0).all()


def test_numbers_are_those_of_a_460cc_driver(default_head):
    _, result = default_head
    fields = head_fields(result)
    assert 190.0 <= fields["mass_grams"] <= 205.0
    assert 440.0 <= fields["volume_cc"] <= 460.0
    assert 4000.0 <= fields["inertia_tensor_cg_g_cm2"]["Izz_face_normal"] <= 5900.0
    # The exact numbers of the defaults are regression pins: tests/test_regression_pins.py.
    masses = {p.spec.name: p.properties.mass_kg * 1e3 for p in result.parts}
    assert masses["weight"] == pytest.approx(19300 * np.pi * 7.0**2 * 10.0 * 1e-9 * 1e3
                                             * np.sin(2 * np.pi / 128) / (2 * np.pi / 128),
                                             rel=1e-12)


def test_envelope_volume_converges_to_the_piecewise_ellipsoid(default_head):
    _, result = default_head
    p = DriverHeadParams()
    exact = np.pi / 6 * (p.front_mm + p.back_mm) * (p.heel_mm + p.toe_mm) * (p.up_mm + p.down_mm)
    coarse = result.displaced_volume_m3 * 1e9
    assert 0 < 1 - coarse / exact < 1.5e-3  # inscribed polyhedron: slightly smaller
    fine_params = dataclasses.replace(p, azimuth_steps=256, polar_steps=64)
    v, f = driver_head_meshes(fine_params).envelope
    fine = mesh_mass_properties(v, f).volume_m3
    assert 0 < 1 - fine / exact < (1 - coarse / exact) / 3.5  # second order in the step


def test_written_files_integrate_to_the_same_bits(default_head):
    path, result = default_head
    meshes = driver_head_meshes()
    # evaluate() integrates at unit density and scales: do the same with the in-memory mesh.
    body = mesh_mass_properties(meshes.body[0] * 1e-3, meshes.body[1], 1.0)
    from_file = result.parts[0].properties
    assert from_file.mass_kg == 4430.0 * body.volume_m3
    np.testing.assert_array_equal(from_file.inertia_cg_kg_m2, 4430.0 * body.inertia_cg_kg_m2)
    assert path.name == "manifest.json"


def test_left_handed_head_has_the_same_document_fields(tmp_path, default_head):
    _, right = default_head
    left = evaluate(load_manifest(write_driver_head(tmp_path, DriverHeadParams(hand="left"))))
    assert head_fields(left) == head_fields(right)
    assert left.totals.cg_m[1] == pytest.approx(-right.totals.cg_m[1], rel=1e-12)


def test_parameters_that_do_not_fit_are_refused():
    with pytest.raises(ModelError, match="does not fit inside the cavity"):
        driver_head_meshes(DriverHeadParams(weight_radius_mm=30.0))
    with pytest.raises(ModelError, match="crown_line_mm"):
        driver_head_meshes(DriverHeadParams(crown_line_mm=40.0))
