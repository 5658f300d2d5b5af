"""Closed-form results for a uniform cantilever, used to check the finite-element oracle.

Sources:

* Static deflection and slope under a tip force or moment: any strength-of-materials text,
  e.g. Timoshenko & Gere, *Mechanics of Materials* (1972), Table G-1: δ = PL³/(3EI),
  θ = PL²/(2EI); under a tip moment δ = ML²/(2EI), θ = ML/EI; torsion φ = TL/GJ.
* Bending frequencies of a uniform Euler–Bernoulli cantilever with a tip point mass
  (Blevins, *Formulas for Natural Frequency and Mode Shape*, 1979, Table 8-8, case 4;
  Laura, Pombo & Susemihl, J. Sound Vib. 37 (1974) 161–168):
  ``1 + cos β cosh β + μ β (cos β sinh β − sin β cosh β) = 0``, μ = M_tip/(λL), and
  ``ω = β² √(EI / (λ L⁴))``.
* Torsional frequencies of a uniform shaft, clamped at one end, with a rigid tip inertia J_t
  (Timoshenko, Young & Weaver, *Vibration Problems in Engineering*, 4th ed., 1974, §5.4):
  ``β tan β = j L / J_t`` with β = ω L √(j / GJ), j the polar mass moment per unit length.
"""

from __future__ import annotations

import math
from collections.abc import Callable

__all__ = ["tip_force_deflection", "tip_force_slope", "tip_moment_deflection", "tip_moment_slope",
           "torsion_angle", "bending_frequencies_tip_mass_hz", "torsion_frequencies_tip_inertia_hz"]


def tip_force_deflection(force_n: float, length_m: float, ei_nm2: float) -> float:
    return force_n * length_m**3 / (3.0 * ei_nm2)


def tip_force_slope(force_n: float, length_m: float, ei_nm2: float) -> float:
    return force_n * length_m**2 / (2.0 * ei_nm2)


def tip_moment_deflection(moment_nm: float, length_m: float, ei_nm2: float) -> float:
    return moment_nm * length_m**2 / (2.0 * ei_nm2)


def tip_moment_slope(moment_nm: float, length_m: float, ei_nm2: float) -> float:
    return moment_nm * length_m / ei_nm2


def torsion_angle(torque_nm: float, length_m: float, gj_nm2: float) -> float:
    return torque_nm * length_m / gj_nm2


def _roots(f: Callable[[float], float], count: int, start: float, step: float) -> list[float]:
    """The first ``count`` sign-change roots of ``f`` above ``start`` (scan, then bisection)."""
    roots: list[float] = []
    a, fa = start, f(start)
    while len(roots) < count:
        b = a + step
        fb = f(b)
        if fa == 0.0:
            roots.append(a)
        elif fa * fb < 0.0 and math.isfinite(fa) and math.isfinite(fb):
            lo, hi, flo = a, b, fa
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                fm = f(mid)
                if (fm < 0.0) == (flo < 0.0):
                    lo, flo = mid, fm
                else:
                    hi = mid
            root = 0.5 * (lo + hi)
            if abs(f(root)) < 1e-6 * (1.0 + abs(fa) + abs(fb)):  # reject poles of tan
                roots.append(root)
        a, fa = b, fb
    return roots


def bending_frequencies_tip_mass_hz(length_m: float, ei_nm2: float, linear_mass_kg_m: float,
                                    tip_mass_kg: float, count: int = 2) -> list[float]:
    """First ``count`` bending frequencies (Hz) of a cantilever with a tip point mass."""
    mu = tip_mass_kg / (linear_mass_kg_m * length_m)

    def equation(beta: float) -> float:
        # Divided by cosh β to stay finite for large β.
        return (1.0 / math.cosh(beta) + math.cos(beta)
                + mu * beta * (math.cos(beta) * math.tanh(beta) - math.sin(beta)))

    betas = _roots(equation, count, 1e-6, 0.01)
    scale = math.sqrt(ei_nm2 / (linear_mass_kg_m * length_m**4))
    return [b * b * scale / (2.0 * math.pi) for b in betas]


def torsion_frequencies_tip_inertia_hz(length_m: float, gj_nm2: float,
                                       polar_mass_kg_m: float, tip_inertia_kg_m2: float,
                                       count: int = 1) -> list[float]:
    """First ``count`` torsional frequencies (Hz) of a clamped shaft with a rigid tip inertia."""
    ratio = polar_mass_kg_m * length_m / tip_inertia_kg_m2

    def equation(beta: float) -> float:
        return beta * math.sin(beta) - ratio * math.cos(beta)

    betas = _roots(equation, count, 1e-9, 1e-3)
    return [b / length_m * math.sqrt(gj_nm2 / polar_mass_kg_m) / (2.0 * math.pi) for b in betas]
