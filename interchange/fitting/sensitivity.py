"""Sensitivity gradients by central differences through the whole pipeline: the club changed
both ways, each changed club's counterfactual swing (the calibrated player's torques held),
its impact and its flight (docs/fitting.md, "Sensitivity gradients").

| gradient | change | step (default) | unit |
|---|---|---|---|
| dCarry_dHeadMass_m_per_g | mass at the head's CG | ± 2 g | m of nominal carry per g |
| dCarry_dShaftEI_m_per_pct | the whole EI(s) × (1 + κ) | κ = ± 5 % | m per 1 % of EI |
| dCarry_dShaftEI_m_per_unit | the same | | m per unit of κ (= 100 × per_pct) |
| dSpin_dLoft_rpm_per_deg | the hosel adapter's loft delta | ± 0.5° | rpm per degree |
| dLaunch_dLoft_deg_per_deg | the same | | degree per degree |

The carry is the nominal shot's (the swing's own head at impact), not the ensemble's mean, so
the gradient carries no sampling error.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from interchange.club import candidates as change
from interchange.wire.models.fitting_document import FittingDocument

__all__ = ["gradients", "gradient_clubs", "DEFAULT_STEPS"]

DEFAULT_STEPS = {"head_mass_step_g": 2.0, "ei_scale_step": 0.05, "loft_step_deg": 0.5}


def _hosel_loft(doc: FittingDocument, delta_deg: float) -> FittingDocument:
    a = doc.hosel_adapter
    return change.with_hosel_setting(doc, f"{a.setting_id} {delta_deg:+g}° loft",
                                     math.degrees(a.loft_delta_rad) + delta_deg,
                                     math.degrees(a.lie_delta_rad),
                                     math.degrees(a.face_angle_delta_rad))


def gradient_clubs(doc: FittingDocument, steps: dict[str, float]) -> list[FittingDocument]:
    """The six changed clubs the central differences of ``doc`` shoot, in order: head mass
    ± h, EI × (1 ± κ), hosel loft ± δ."""
    h_m, h_k, h_l = steps["head_mass_step_g"], steps["ei_scale_step"], steps["loft_step_deg"]
    return [change.with_head_mass(doc, h_m), change.with_head_mass(doc, -h_m),
            change.with_ei_scale(doc, 1.0 + h_k), change.with_ei_scale(doc, 1.0 - h_k),
            _hosel_loft(doc, h_l), _hosel_loft(doc, -h_l)]


def gradients(doc: FittingDocument,
              shoot: Callable[[list[FittingDocument]], list[dict[str, float]]],
              steps: dict[str, float]) -> dict[str, Any]:
    """The gradients of ``doc`` (module docstring); ``shoot(docs)`` gives the nominal
    ``carry_m``, ``spin_rpm`` and ``launch_deg`` of each club (all six at once, so that their
    flights are flown as one batch)."""
    h_m, h_k, h_l = steps["head_mass_step_g"], steps["ei_scale_step"], steps["loft_step_deg"]
    mass_plus, mass_minus, ei_plus, ei_minus, loft_plus, loft_minus = shoot(
        gradient_clubs(doc, steps))
    d_mass = (mass_plus["carry_m"] - mass_minus["carry_m"]) / (2.0 * h_m)
    d_ei = (ei_plus["carry_m"] - ei_minus["carry_m"]) / (2.0 * h_k)
    d_spin = (loft_plus["spin_rpm"] - loft_minus["spin_rpm"]) / (2.0 * h_l)
    d_launch = (loft_plus["launch_deg"] - loft_minus["launch_deg"]) / (2.0 * h_l)
    return {"report": {"dCarry_dHeadMass_m_per_g": d_mass, "dCarry_dShaftEI_m_per_unit": d_ei,
                       "dCarry_dShaftEI_m_per_pct": d_ei / 100.0,
                       "dSpin_dLoft_rpm_per_deg": d_spin, "dLaunch_dLoft_deg_per_deg": d_launch},
            "steps": {"head_mass_g": h_m, "ei_scale": h_k, "hosel_loft_deg": h_l},
            "method": "central differences through the counterfactual swing, the impact and "
                      "the nominal flight"}
