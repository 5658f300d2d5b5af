"""The finite-element cantilever of a whole club, built from a fitting document.

Convention (docs/lint.md and docs/club-model.md): the butt is clamped over ``clamp_m``
(127 mm, the 5 in frequency-analyser clamp, by default), the grip's mass is spread uniformly
over its length from the butt (its stiffness is neglected), and the head is the rigid tip body
with its mass, CG offset and full inertia tensor, placed by the lie and hosel-adapter rotation
of :func:`interchange.spatial.head_in_tip_frame`. Gravity is not modelled (it does not change
the linear frequencies of a cantilever).
"""

from __future__ import annotations

from interchange.beam_fe import BeamModel, TipBody
from interchange.models.fitting_document import FittingDocument
from interchange.shaft_profile import ShaftProfile, club_linear_mass
from interchange.spatial import cg_offset_in_head, document_inertia_to_head, head_in_tip_frame

__all__ = ["FREQUENCY_CLAMP_M", "head_tip_body", "club_beam_model"]

FREQUENCY_CLAMP_M = 0.127  # 5 in butt clamp of shaft frequency analysers


def head_tip_body(doc: FittingDocument) -> TipBody:
    """The head as a rigid body at the shaft tip, in butt-frame (= tip-frame) coordinates."""
    head, hand, adapter = doc.head, doc.metadata.handedness, doc.hosel_adapter
    r_th = head_in_tip_frame(hand, head.nominal_lie_rad, adapter.loft_delta_rad,
                             adapter.lie_delta_rad, adapter.face_angle_delta_rad)
    cg = head.cg_offset_from_hosel
    r_h = cg_offset_in_head(cg.depth_rearward_m, cg.toeward_m, cg.up_m, hand)
    i_h = document_inertia_to_head(head.inertia_cg.matrix_in_document_frame(), hand)
    return TipBody(mass_kg=head.mass_kg, cg_from_tip_in_butt_m=r_th @ r_h,
                   inertia_cg_in_butt_kg_m2=r_th @ i_h @ r_th.T)


def club_beam_model(doc: FittingDocument, clamp_m: float = FREQUENCY_CLAMP_M,
                    include_grip: bool = True, include_head: bool = True) -> BeamModel:
    """FE model of the assembled club (shaft, grip mass, head) clamped at the butt."""
    profile = ShaftProfile.from_shaft(doc.shaft)
    linear_mass, breakpoints = club_linear_mass(profile, doc.grip.length_m,
                                                doc.grip.mass_kg if include_grip else 0.0)
    return BeamModel(
        length_m=doc.shaft.total_length_m, clamp_m=clamp_m, ei_nm2=profile.ei_nm2,
        gj_nm2=profile.gj_nm2, linear_mass_kg_m=linear_mass,
        polar_mass_kg_m=profile.polar_mass_kg_m,
        tip=head_tip_body(doc) if include_head else None,
        breakpoints_m=breakpoints,
    )
