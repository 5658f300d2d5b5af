"""The clubhead as a rigid body at the shaft tip: mass, CG and inertia from a fitting document.

The club model (:mod:`interchange.club.model`) and the finite-element oracle
(:mod:`interchange.oracles.club_beam`) both place the head with :func:`head_tip_body`, so the
two sides of every comparison see the same head, and the model never imports from the oracle.
Coordinates are the butt frame B (= the undeformed tip frame): the CG offset is from the shaft
tip point, the inertia is about the CG (docs/club-model.md, docs/conventions.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from interchange.spatial import cg_offset_in_head, document_inertia_to_head, head_in_tip_frame
from interchange.wire.models.fitting_document import FittingDocument

__all__ = ["HeadBody", "head_tip_body"]


@dataclass(frozen=True, eq=False)
class HeadBody:
    """The head: mass (kg), CG offset from the tip point and inertia about the CG, both in
    butt-frame coordinates (m, kg·m²)."""

    mass_kg: float
    cg_from_tip_in_butt_m: np.ndarray
    inertia_cg_in_butt_kg_m2: np.ndarray


def head_tip_body(doc: FittingDocument) -> HeadBody:
    """The head of ``doc`` placed by lie, handedness and hosel adapter, butt-frame axes."""
    head, hand, adapter = doc.head, doc.metadata.handedness, doc.hosel_adapter
    r_th = head_in_tip_frame(hand, head.nominal_lie_rad, adapter.loft_delta_rad,
                             adapter.lie_delta_rad, adapter.face_angle_delta_rad)
    cg = head.cg_offset_from_hosel
    r_h = cg_offset_in_head(cg.depth_rearward_m, cg.toeward_m, cg.up_m, hand)
    i_h = document_inertia_to_head(head.inertia_cg.matrix_in_document_frame(), hand)
    return HeadBody(mass_kg=head.mass_kg, cg_from_tip_in_butt_m=r_th @ r_h,
                    inertia_cg_in_butt_kg_m2=r_th @ i_h @ r_th.T)
