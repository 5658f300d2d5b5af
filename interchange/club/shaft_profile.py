"""Shaft profiles from station samples: the declared interpolation and its exact integrals.

Interpolation (docs/club-model.md): EI(s), GJ(s) and λ(s) are piecewise linear between
stations and held constant beyond the first and last stations (no extrapolation of slopes,
which could turn a stiffness negative). Integrals of piecewise-linear data are computed exactly
(trapezoid rule on the union of stations and integration limits).

The polar mass moment per unit length j(s), needed for torsional inertia, is not in the
document; it is derived from λ(s) for a thin-walled tube of outer diameter tapering linearly
from ``BUTT_OUTER_DIAMETER_M`` to ``TIP_OUTER_DIAMETER_M`` (j = λ r², an upper bound). For the
example club, the whole shaft's polar inertia is under 1 % of the head's about the shaft axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from interchange.wire.models.fitting_document import Shaft

__all__ = ["ShaftProfile", "BUTT_OUTER_DIAMETER_M", "TIP_OUTER_DIAMETER_M",
           "club_linear_mass"]

BUTT_OUTER_DIAMETER_M = 0.0155  # 0.610 in, a common driver-shaft butt diameter
TIP_OUTER_DIAMETER_M = 0.00851  # 0.335 in, the standard wood tip diameter


@dataclass(frozen=True, eq=False)
class ShaftProfile:
    """Interpolated EI, GJ and λ of one shaft, stations in metres from the butt."""

    length_m: float
    station_m: np.ndarray
    ei_samples_nm2: np.ndarray
    gj_samples_nm2: np.ndarray
    lambda_samples_kg_m: np.ndarray

    @staticmethod
    def from_shaft(shaft: Shaft) -> ShaftProfile:
        a = shaft.profile_arrays()
        return ShaftProfile(shaft.total_length_m, a["station_m"], a["ei_nm2"], a["gj_nm2"],
                            a["linear_mass_kg_m"])

    def _interp(self, values: np.ndarray, s) -> np.ndarray:
        return np.interp(np.asarray(s, float), self.station_m, values)  # holds end values

    def ei_nm2(self, s) -> np.ndarray:
        return self._interp(self.ei_samples_nm2, s)

    def gj_nm2(self, s) -> np.ndarray:
        return self._interp(self.gj_samples_nm2, s)

    def linear_mass_kg_m(self, s) -> np.ndarray:
        return self._interp(self.lambda_samples_kg_m, s)

    def outer_radius_m(self, s) -> np.ndarray:
        frac = np.clip(np.asarray(s, float) / self.length_m, 0.0, 1.0)
        return 0.5 * (BUTT_OUTER_DIAMETER_M + frac * (TIP_OUTER_DIAMETER_M - BUTT_OUTER_DIAMETER_M))

    def polar_mass_kg_m(self, s) -> np.ndarray:
        return self.linear_mass_kg_m(s) * self.outer_radius_m(s) ** 2

    @property
    def breakpoints_m(self) -> tuple[float, ...]:
        return tuple(float(x) for x in self.station_m)

    def _grid(self, a: float, b: float) -> np.ndarray:
        inner = self.station_m[(self.station_m > a) & (self.station_m < b)]
        return np.concatenate([[a], inner, [b]])

    def mass_kg(self, a: float = 0.0, b: float | None = None) -> float:
        """∫_a^b λ ds, exact for the declared interpolation."""
        s = self._grid(a, self.length_m if b is None else b)
        return float(np.trapezoid(self.linear_mass_kg_m(s), s))

    def centroid_m(self) -> float:
        """∫ s λ ds / ∫ λ ds over [0, L]: the balance point the profile implies (exact)."""
        s = self._grid(0.0, self.length_m)
        lam = self.linear_mass_kg_m(s)
        # Exact integral of s·λ(s) for linear λ on each interval (Simpson is exact for
        # the quadratic integrand).
        mid = 0.5 * (s[:-1] + s[1:])
        h = np.diff(s)
        f0, f1 = s[:-1] * lam[:-1], s[1:] * lam[1:]
        fm = mid * self.linear_mass_kg_m(mid)
        moment = float(np.sum(h / 6.0 * (f0 + 4.0 * fm + f1)))
        return moment / self.mass_kg()


def club_linear_mass(profile: ShaftProfile, grip_length_m: float, grip_mass_kg: float):
    """λ(s) of the assembled shaft (kg/m): the shaft's plus the grip's mass spread uniformly
    over [0, grip_length_m) from the butt (its stiffness and polar inertia neglected), and the
    breakpoints where it kinks or jumps. The one definition the lumped club and the FE oracle
    share (an independent check is in tests/test_oracles_independent.py)."""
    grip_lambda = grip_mass_kg / grip_length_m if grip_mass_kg > 0.0 else 0.0

    def linear_mass(s):
        s = np.asarray(s, float)
        return profile.linear_mass_kg_m(s) + np.where(s < grip_length_m, grip_lambda, 0.0)

    return linear_mass, profile.breakpoints_m + (grip_length_m,)
