"""The finite-element cantilever of a whole club, built from a fitting document.

Convention (docs/lint.md and docs/club-model.md): the butt is clamped over ``clamp_m``
(127 mm, the 5 in frequency-analyser clamp, by default), the grip's mass is spread uniformly
over its length from the butt (its stiffness is neglected), and the head is the rigid tip body
with its mass, CG offset and full inertia tensor, placed by the lie and hosel-adapter rotation
of :func:`interchange.spatial.head_in_tip_frame`. Gravity is not modelled (it does not change
the linear frequencies of a cantilever).
"""

from __future__ import annotations

from interchange.club.head_body import head_tip_body
from interchange.club.rigs import FREQUENCY_CLAMP_M
from interchange.club.shaft_profile import ShaftProfile, club_linear_mass
from interchange.oracles.beam_fe import BeamModel, TipBody
from interchange.wire.models.fitting_document import FittingDocument

__all__ = ["club_beam_model", "tip_body"]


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
        tip=tip_body(doc) if include_head else None,
        breakpoints_m=breakpoints,
    )


def tip_body(doc: FittingDocument) -> TipBody:
    """The FE model's rigid tip body: the club model's head (:func:`head_tip_body`)."""
    head = head_tip_body(doc)
    return TipBody(head.mass_kg, head.cg_from_tip_in_butt_m, head.inertia_cg_in_butt_kg_m2)
