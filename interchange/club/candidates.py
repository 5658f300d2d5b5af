"""Candidate clubs made from a baseline fitting document by declared changes, each validated
as a fitting document again (the counterfactual and its conformance scenario use them; the
fitting session will add more kinds of change).

* :func:`with_head_mass` adds mass at the head's CG: a tungsten weight at the CG leaves the CG
  and the inertia tensor about it unchanged (the point mass's own inertia is neglected).
* :func:`with_tip_stiffness` scales the bending stiffness EI of the profile's stations at or
  beyond a declared distance from the butt (a stiffer tip section; GJ and the mass unchanged).
"""

from __future__ import annotations

import copy
from typing import Any

from interchange import wire
from interchange.errors import ModelError
from interchange.wire.models.fitting_document import FittingDocument

__all__ = ["with_head_mass", "with_tip_stiffness"]


def _reloaded(data: dict[str, Any], what: str) -> FittingDocument:
    return wire.from_json(data, f"<{what}>")


def with_head_mass(doc: FittingDocument, delta_g: float) -> FittingDocument:
    """``doc`` with ``delta_g`` grams added at the head's CG (module docstring)."""
    data = copy.deepcopy(wire.to_json(doc))
    data["head"]["mass_grams"] = data["head"]["mass_grams"] + float(delta_g)
    return _reloaded(data, f"head mass {delta_g:+g} g")


def with_tip_stiffness(doc: FittingDocument, scale: float, from_butt_mm: float) -> FittingDocument:
    """``doc`` with EI × ``scale`` at every profile station at least ``from_butt_mm`` from the
    butt (module docstring)."""
    data = copy.deepcopy(wire.to_json(doc))
    stations = [s for s in data["shaft"]["ei_profile_samples"]
                if s["station_from_butt_mm"] >= from_butt_mm]
    if not stations:
        raise ModelError(f"no EI station at or beyond {from_butt_mm:g} mm from the butt")
    for station in stations:
        station["ei_nm2"] = station["ei_nm2"] * float(scale)
    return _reloaded(data, f"tip EI x {scale:g} from {from_butt_mm:g} mm")
