"""Candidate clubs made from a baseline fitting document by declared changes, each validated
as a fitting document again (the counterfactual and its conformance scenario use them; the
fitting session will add more kinds of change).

* :func:`with_head_mass` adds mass at the head's CG: a tungsten weight at the CG leaves the CG
  and the inertia tensor about it unchanged (the point mass's own inertia is neglected).
* :func:`with_tip_stiffness` scales the bending stiffness EI of the profile's stations at or
  beyond a declared distance from the butt (a stiffer tip section; GJ and the mass unchanged);
  :func:`with_ei_scale` scales the whole profile; :func:`with_ei_section_scale` the stations of a
  section [from, to] from the butt.
* :func:`with_hosel_setting` replaces the hosel adapter's setting (loft, lie and face deltas).
* :func:`with_shaft_from` swaps in another document's shaft (profile, masses, balance point,
  length, name, frequency).
* :func:`with_length_delta` lengthens or shortens the shaft at the butt: the profile keeps its
  stations from the tip (every station moves by Δ from the new butt; stations cut off are
  dropped), the cut mass scales with the length, and the balance point follows from a butt piece
  of the shaft's mean line density, added or removed: with λ = m/L,
  b' = (m (b + Δ) + λ Δ²/2) / (m + λ Δ) for either sign of Δ.
"""

from __future__ import annotations

import copy
from typing import Any

from interchange import wire
from interchange.errors import ModelError
from interchange.wire.models.fitting_document import FittingDocument

__all__ = ["with_head_mass", "with_tip_stiffness", "with_ei_scale", "with_ei_section_scale",
           "with_hosel_setting",
           "with_shaft_from", "with_length_delta"]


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
    return with_ei_section_scale(doc, scale, from_butt_mm)


def with_ei_section_scale(doc: FittingDocument, scale: float, from_butt_mm: float,
                          to_butt_mm: float | None = None) -> FittingDocument:
    """``doc`` with EI × ``scale`` at every profile station from ``from_butt_mm`` to
    ``to_butt_mm`` (both included; None: to the tip) from the butt."""
    data = copy.deepcopy(wire.to_json(doc))
    end = float("inf") if to_butt_mm is None else float(to_butt_mm)
    stations = [s for s in data["shaft"]["ei_profile_samples"]
                if from_butt_mm <= s["station_from_butt_mm"] <= end]
    section = f"from {from_butt_mm:g} mm" + ("" if to_butt_mm is None else f" to {end:g} mm")
    if not stations:
        raise ModelError(f"no EI station {section} from the butt")
    for station in stations:
        station["ei_nm2"] = station["ei_nm2"] * float(scale)
    return _reloaded(data, f"EI x {scale:g} {section}")


def with_ei_scale(doc: FittingDocument, scale: float) -> FittingDocument:
    """``doc`` with the whole EI profile × ``scale`` (GJ and the mass unchanged)."""
    return with_tip_stiffness(doc, scale, 0.0)


def with_hosel_setting(doc: FittingDocument, setting_id: str, loft_delta_deg: float,
                       lie_delta_deg: float, face_angle_delta_deg: float) -> FittingDocument:
    """``doc`` with its hosel adapter set to the given setting (degrees, the wire's signs)."""
    data = copy.deepcopy(wire.to_json(doc))
    data["hosel_adapter"] = {"setting_id": setting_id, "loft_delta_deg": float(loft_delta_deg),
                             "lie_delta_deg": float(lie_delta_deg),
                             "face_angle_delta_deg": float(face_angle_delta_deg)}
    return _reloaded(data, f"hosel setting {setting_id}")


def with_shaft_from(doc: FittingDocument, other: FittingDocument) -> FittingDocument:
    """``doc`` with ``other``'s shaft."""
    data = copy.deepcopy(wire.to_json(doc))
    data["shaft"] = copy.deepcopy(wire.to_json(other)["shaft"])
    return _reloaded(data, f"shaft {other.shaft.model_name}")


def with_length_delta(doc: FittingDocument, delta_mm: float) -> FittingDocument:
    """``doc`` with the shaft ``delta_mm`` longer at the butt (module docstring)."""
    data = copy.deepcopy(wire.to_json(doc))
    shaft = data["shaft"]
    length, delta = float(shaft["total_length_mm"]), float(delta_mm)
    stations = [dict(st, station_from_butt_mm=st["station_from_butt_mm"] + delta)
                for st in shaft["ei_profile_samples"] if st["station_from_butt_mm"] + delta >= 0]
    if len(stations) < 2:
        raise ModelError(f"a shaft {-delta:g} mm shorter keeps fewer than two profile stations")
    mass, balance = float(shaft["cut_mass_grams"]), float(shaft["balance_point_from_butt_mm"])
    density = mass / length
    shaft["ei_profile_samples"] = stations
    shaft["total_length_mm"] = length + delta
    shaft["cut_mass_grams"] = mass + density * delta
    shaft["raw_mass_grams"] = max(float(shaft["raw_mass_grams"]), shaft["cut_mass_grams"])
    shaft["balance_point_from_butt_mm"] = ((mass * (balance + delta) + 0.5 * density * delta ** 2)
                                           / (mass + density * delta))
    return _reloaded(data, f"length {delta:+g} mm")
