"""Unit conversions between the wire formats' units and SI, with exact round trips.

The wire formats use mm, g, g·cm², degrees, inches, cc, cpm and rpm; everything inside the
project is SI. A :class:`Unit` converts a wire value to SI by one multiplication, and back to the
*shortest* decimal whose conversion gives the same SI float. For every SI value that came from
a wire value, ``to_si(to_wire(x)) == x`` holds bit for bit, so load → dump → load is the
identity; an arbitrary SI float (a simulation result) round-trips to within one ulp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Unit", "SI", "MM", "G", "G_CM2", "DEG", "CC", "INCH", "G_PER_M", "CPM", "RPM",
           "PCT", "M_PER_G", "RPM_PER_DEG"]


@dataclass(frozen=True)
class Unit:
    """A wire unit: ``si = wire * factor``. ``symbol`` is the wire unit, ``si_symbol`` SI's.

    Where the factor is the reciprocal of an exact number (1/1000 for mm → m), ``divisor`` holds
    that number and the conversion divides: one correctly rounded operation instead of two
    roundings (5410 g·cm² → 0.000541 kg·m² rather than 0.0005409999999999999 kg·m²).
    """

    symbol: str
    si_symbol: str
    factor: float
    divisor: float | None = None

    def to_si(self, wire_value: float) -> float:
        if self.divisor is not None:
            return float(wire_value) / self.divisor
        return float(wire_value) * self.factor

    def to_wire(self, si_value: float) -> float:
        """Shortest decimal ``w`` (as a float) with ``self.to_si(w) == si_value``."""
        si_value = float(si_value)
        if self.factor == 1.0 or not math.isfinite(si_value):
            return si_value
        estimate = si_value / self.factor
        for digits in range(1, 18):
            candidate = float(f"{estimate:.{digits}g}")
            if self.to_si(candidate) == si_value:
                return candidate
        # Multiplication by factor is monotone but not injective; search neighbours for an
        # exact pre-image, else return the closest estimate (round trip then holds to 1 ulp).
        below = above = estimate
        for _ in range(8):
            below, above = math.nextafter(below, -math.inf), math.nextafter(above, math.inf)
            for candidate in (below, above):
                if self.to_si(candidate) == si_value:
                    return candidate
        return estimate


SI = Unit("", "", 1.0)
MM = Unit("mm", "m", 1e-3, 1e3)
G = Unit("g", "kg", 1e-3, 1e3)
G_CM2 = Unit("g·cm²", "kg·m²", 1e-7, 1e7)
DEG = Unit("deg", "rad", math.pi / 180.0)
CC = Unit("cm³", "m³", 1e-6, 1e6)
INCH = Unit("in", "m", 0.0254)
G_PER_M = Unit("g/m", "kg/m", 1e-3, 1e3)
CPM = Unit("cpm", "Hz", 1.0 / 60.0, 60.0)
RPM = Unit("rpm", "rad/s", 2.0 * math.pi / 60.0)
PCT = Unit("%", "1", 1e-2, 1e2)
M_PER_G = Unit("m/g", "m/kg", 1e3)
RPM_PER_DEG = Unit("rpm/deg", "(rad/s)/rad", (2.0 * math.pi / 60.0) / (math.pi / 180.0))
