"""The fitting document's mass-property ``head`` fields from a :class:`HeadResult`.

Wire units and axes are those of ``golf-club/fitting-document/v1`` (docs/conventions.md): mass
in g, head volume in cc, CG offset from the hosel reference point in mm (depth positive
rearward, toeward, up) and the inertia tensor about the CG in g·cm² in document axes (x face
normal, y toe, z up, ``Ixy`` the tensor element −∫xy dm). Values are rounded to a resolution far
below what any scale or CAD model resolves (:data:`WIRE_RESOLUTION`), so the document does not
carry 17 meaningless digits; the JSON output of ``interchange inertia`` keeps full precision.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from interchange import wire
from interchange.atomic_io import atomic_write_bytes
from interchange.errors import InterchangeError
from interchange.head.assembly import HeadResult, document_rotation_from_mesh
from interchange.units import CC, G_CM2, MM, G
from interchange.wire.models.fitting_document import CgOffset, FittingDocument, HeadInertia

__all__ = ["WIRE_RESOLUTION", "head_fields", "update_document", "head_in_document_axes"]

#: Rounding of each written field, in its wire unit.
WIRE_RESOLUTION = {"mass_grams": 1e-3, "volume_cc": 1e-3, "cg_offset_hosel_mm": 1e-3,
                   "inertia_tensor_cg_g_cm2": 1e-2}


def _round(value: float, step: float) -> float:
    digits = int(round(-np.log10(step)))
    rounded = round(float(value), digits)
    return 0.0 if rounded == 0.0 else rounded  # no "-0"


def head_in_document_axes(result: HeadResult) -> dict[str, Any]:
    """SI: inertia about the CG in document axes and, with a hosel point, the CG offset."""
    r = document_rotation_from_mesh(result.frame)
    out: dict[str, Any] = {"inertia_cg_kg_m2": r @ result.totals.inertia_cg_kg_m2 @ r.T}
    if result.frame.hosel_point_m is not None:
        d = r @ (result.totals.cg_m - result.frame.hosel_point_m)
        out["cg_offset_m"] = {"depth_rearward_m": -d[0], "toeward_m": d[1], "up_m": d[2]}
    return out


def head_fields(result: HeadResult) -> dict[str, Any]:
    """The document's head mass-property fields, in wire units (rounded)."""
    si = head_in_document_axes(result)
    i = si["inertia_cg_kg_m2"]
    step = WIRE_RESOLUTION
    fields: dict[str, Any] = {
        "mass_grams": _round(G.to_wire(result.totals.mass_kg), step["mass_grams"]),
        "volume_cc": _round(CC.to_wire(result.displaced_volume_m3), step["volume_cc"]),
    }
    if "cg_offset_m" in si:
        c = si["cg_offset_m"]
        s = step["cg_offset_hosel_mm"]
        fields["cg_offset_hosel_mm"] = {
            "x_face_normal": _round(MM.to_wire(c["depth_rearward_m"]), s),
            "y_heel_toe": _round(MM.to_wire(c["toeward_m"]), s),
            "z_sole_crown": _round(MM.to_wire(c["up_m"]), s)}
    s = step["inertia_tensor_cg_g_cm2"]
    names = (("Ixx_sole_crown", 0, 0), ("Iyy_heel_toe", 1, 1), ("Izz_face_normal", 2, 2),
             ("Ixy", 0, 1), ("Ixz", 0, 2), ("Iyz", 1, 2))
    fields["inertia_tensor_cg_g_cm2"] = {n: _round(G_CM2.to_wire(i[a, b]), s) for n, a, b in names}
    return fields


def update_document(path: str | Path, result: HeadResult) -> FittingDocument:
    """Rewrite the head mass properties of the fitting document at ``path``, atomically.

    Every other field keeps its value, so the rest of the canonical form is byte-identical.
    The document's handedness must match the head frame's.
    """
    model = wire.load(path)
    if not isinstance(model, FittingDocument):
        raise InterchangeError(f"{path}: --update needs a golf-club/fitting-document/v1 "
                               f"document, not {model.wire_version}")
    if model.metadata.handedness != result.frame.hand:
        raise InterchangeError(f"{path}: at /metadata/handedness: the document is "
                               f"{model.metadata.handedness}-handed but the head was evaluated "
                               f"as {result.frame.hand}-handed (--hand or the manifest's hand)")
    fields = head_fields(result)
    if "cg_offset_hosel_mm" not in fields:
        raise InterchangeError(f"{result.source}: --update needs the hosel reference point "
                               "(--hosel X,Y,Z or hosel_point in the manifest) for "
                               "cg_offset_hosel_mm")
    c, i = fields["cg_offset_hosel_mm"], fields["inertia_tensor_cg_g_cm2"]
    head = replace(
        model.head,
        mass_kg=G.to_si(fields["mass_grams"]),
        volume_m3=CC.to_si(fields["volume_cc"]),
        cg_offset_from_hosel=CgOffset(depth_rearward_m=MM.to_si(c["x_face_normal"]),
                                      toeward_m=MM.to_si(c["y_heel_toe"]),
                                      up_m=MM.to_si(c["z_sole_crown"])),
        inertia_cg=HeadInertia(ixx_kg_m2=G_CM2.to_si(i["Ixx_sole_crown"]),
                               iyy_kg_m2=G_CM2.to_si(i["Iyy_heel_toe"]),
                               izz_kg_m2=G_CM2.to_si(i["Izz_face_normal"]),
                               ixy_kg_m2=G_CM2.to_si(i["Ixy"]), ixz_kg_m2=G_CM2.to_si(i["Ixz"]),
                               iyz_kg_m2=G_CM2.to_si(i["Iyz"])))
    updated = replace(model, head=head)
    data = wire.dump_bytes(updated)
    wire.loads(data.decode("utf-8"), str(path))  # the result must itself be a valid document
    atomic_write_bytes(path, data)
    return updated
