"""Engine-free reference answers for the club rigs: finite elements and closed forms.

* :func:`fe_modal`, :func:`fe_static` — the finite-element model of the tapered shaft with the
  document's EI(s), GJ(s), λ(s), the grip's mass and the head as a rigid tip body
  (:mod:`interchange.oracles.beam_fe`: cubic Hermite bending and linear torsion elements,
  Przemieniecki,
  *Theory of Matrix Structural Analysis*, 1968, ch. 5 and 11), converged to < 1e-6 in
  frequency at the element count used here (docs/lint.md).
* :func:`uniform_tip_force`, :func:`uniform_tip_moment`, :func:`uniform_torsion` — static
  closed forms of a uniform cantilever: δ = P L³ / 3EI, θ = P L² / 2EI; δ = M L² / 2EI,
  θ = M L / EI; φ = T L / GJ (Timoshenko & Gere, *Mechanics of Materials*).
* :func:`uniform_bending_hz` — roots of the exact frequency equation of a uniform cantilever
  with a tip point mass, 1 + cos β cosh β + μ β (cos β sinh β − sin β cosh β) = 0,
  μ = M / (λ L) (Blevins, *Formulas for Natural Frequency and Mode Shape*, 1979, table 8-1).
* :func:`uniform_torsion_hz` — β tan β = (j L) / J_tip for a uniform shaft with a rigid tip
  inertia (Blevins, table 5-2).

Loads and results are in the butt frame B (z along the shaft, x toward the face normal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from interchange.oracles import closed_form as cf
from interchange.oracles.beam_fe import modes, static_tip_load
from interchange.oracles.club_beam import club_beam_model
from interchange.spatial import ShaftDeflection, rotation_about_axis, shaft_deflection
from interchange.wire.models.fitting_document import FittingDocument

__all__ = ["ModalAnswer", "StaticAnswer", "fe_modal", "fe_static", "uniform_tip_force",
           "uniform_tip_moment", "uniform_torsion", "uniform_bending_hz", "uniform_torsion_hz",
           "FE_ELEMENTS"]

#: FE elements used by the oracle (converged to < 1e-6 in the lowest frequencies).
FE_ELEMENTS = 120


@dataclass(frozen=True)
class ModalAnswer:
    """Lowest frequencies (Hz): bending toward the face normal (x), in the toe plane (y) and
    torsion."""

    bending_x_hz: tuple[float, ...]
    bending_y_hz: tuple[float, ...]
    torsion_hz: tuple[float, ...]
    source: str


@dataclass(frozen=True)
class StaticAnswer:
    """Tip-point displacement (m) and small rotation (rad), butt-frame components."""

    tip_displacement_m: np.ndarray
    tip_rotation_rad: np.ndarray
    source: str

    def deflection(self, length_m: float, handedness: str) -> ShaftDeflection:
        """Lead/lag, droop and twist of this answer (the rotation vector taken exactly)."""
        angle = float(np.linalg.norm(self.tip_rotation_rad))
        rotation = (rotation_about_axis(self.tip_rotation_rad, angle) if angle > 0.0
                    else np.eye(3))
        return shaft_deflection(self.tip_displacement_m + [0.0, 0.0, length_m], rotation,
                                length_m, handedness)


def fe_modal(doc: FittingDocument, clamp_m: float, per_kind: int = 2) -> ModalAnswer:
    """FE frequencies of the assembled club clamped over ``clamp_m`` from the butt."""
    found: dict[str, list[float]] = {"bending_x": [], "bending_y": [], "torsion": []}
    for mode in modes(club_beam_model(doc, clamp_m=clamp_m), FE_ELEMENTS, count=12):
        if len(found[mode.kind]) < per_kind:
            found[mode.kind].append(mode.frequency_hz)
    return ModalAnswer(tuple(found["bending_x"]), tuple(found["bending_y"]),
                       tuple(found["torsion"][:1]),
                       f"finite elements ({FE_ELEMENTS} elements, interchange.oracles.beam_fe)")


def fe_static(doc: FittingDocument, clamp_m: float, force_in_butt_n=(0.0, 0.0, 0.0),
              torque_in_butt_nm=(0.0, 0.0, 0.0)) -> StaticAnswer:
    """Small-deflection FE response to a force and torque at the shaft tip point.

    The transverse displacement and the rotation are linear; the axial component is the
    second-order shortening ½∫|w'|² ds of that linear shape (an inextensible shaft's tip moves
    back by this much), so that a large-rotation equilibrium is compared like with like.
    """
    r = static_tip_load(club_beam_model(doc, clamp_m=clamp_m), FE_ELEMENTS,
                        force_in_butt_n, torque_in_butt_nm)
    displacement = r.tip_displacement_m - [0.0, 0.0, r.tip_axial_shortening_m]
    return StaticAnswer(displacement, r.tip_rotation_rad,
                        f"finite elements ({FE_ELEMENTS} elements, interchange.oracles.beam_fe), "
                        "with the second-order axial shortening of the tip")


def uniform_tip_force(force_n: float, length_m: float, ei_nm2: float) -> tuple[float, float]:
    """(deflection m, slope rad) of a uniform cantilever under a tip force."""
    return (cf.tip_force_deflection(force_n, length_m, ei_nm2),
            cf.tip_force_slope(force_n, length_m, ei_nm2))


def uniform_tip_moment(moment_nm: float, length_m: float, ei_nm2: float) -> tuple[float, float]:
    """(deflection m, slope rad) of a uniform cantilever under a tip moment."""
    return (cf.tip_moment_deflection(moment_nm, length_m, ei_nm2),
            cf.tip_moment_slope(moment_nm, length_m, ei_nm2))


def uniform_torsion(torque_nm: float, length_m: float, gj_nm2: float) -> float:
    """Tip twist (rad) of a uniform shaft under a tip torque."""
    return cf.torsion_angle(torque_nm, length_m, gj_nm2)


def uniform_bending_hz(length_m: float, ei_nm2: float, linear_mass_kg_m: float,
                       tip_mass_kg: float, count: int = 2) -> list[float]:
    """Bending frequencies (Hz) of a uniform cantilever with a tip point mass."""
    return cf.bending_frequencies_tip_mass_hz(length_m, ei_nm2, linear_mass_kg_m, tip_mass_kg,
                                              count)


def uniform_torsion_hz(length_m: float, gj_nm2: float, polar_mass_kg_m: float,
                       tip_inertia_kg_m2: float) -> float:
    """First torsional frequency (Hz) of a uniform shaft with a rigid tip inertia."""
    return cf.torsion_frequencies_tip_inertia_hz(length_m, gj_nm2, polar_mass_kg_m,
                                                 tip_inertia_kg_m2, 1)[0]
