"""Built-in clubhead material densities (kg/m³), each with the grade it stands for.

The values are nominal handbook densities of the grades clubheads are made from; a real part's
density varies by a percent or so with alloy and process (and a composite's with its resin
fraction), which is why a manifest may give ``density_kg_m3`` instead, or leave one part free
and fit it to a weighed head with ``--target-mass-g``.
"""

from __future__ import annotations

from dataclasses import dataclass

from interchange.errors import UsageError

__all__ = ["Material", "MATERIALS", "material_density", "DENSITY_RANGE_KG_M3",
           "HEAD_MASS_RANGE_KG", "check_density", "check_head_mass"]

#: Densities accepted for a part (kg/m³): from structural foams (~30) to osmium (22 590), the
#: densest element; anything outside is a unit slip (g/cm³ for kg/m³) or a typo.
DENSITY_RANGE_KG_M3 = (10.0, 25000.0)
#: Clubhead masses accepted (kg): the fitting document's bound (the heaviest heads, putters,
#: weigh 300–450 g).
HEAD_MASS_RANGE_KG = (0.0, 1.0)


def check_density(density_kg_m3: float, what: str) -> str | None:
    """Why ``density_kg_m3`` is not a density a clubhead part can have, or None."""
    low, high = DENSITY_RANGE_KG_M3
    if not low <= density_kg_m3 <= high:  # also refuses NaN and ±inf
        return (f"{what} must be between {low:g} and {high:g} kg/m³ (foam to osmium; got "
                f"{density_kg_m3:g})")
    return None


def check_head_mass(mass_kg: float, what: str) -> str | None:
    """Why ``mass_kg`` is not a clubhead's mass, or None."""
    low, high = HEAD_MASS_RANGE_KG
    if not low < mass_kg <= high:
        return (f"{what} must be in ({low * 1e3:g}, {high * 1e3:g}] g (the heaviest clubheads "
                f"weigh 300–450 g; got {mass_kg * 1e3:g} g)")
    return None


@dataclass(frozen=True)
class Material:
    name: str
    density_kg_m3: float
    grade: str


MATERIALS: dict[str, Material] = {m.name: m for m in (
    Material("titanium", 4430.0, "Ti-6Al-4V (grade 5), the usual cast or forged driver body"),
    Material("carbon_composite", 1500.0, "carbon-fibre/epoxy laminate, ~60 % fibre by volume"),
    Material("tungsten", 19300.0, "tungsten (pure W 19 250–19 300); sintered W-Ni-Fe weights "
                                  "are 17 000–18 500, give those as density_kg_m3"),
    Material("steel", 7850.0, "carbon and low-alloy steel; 17-4 PH stainless is about 7 800"),
    Material("stainless_17_4", 7800.0, "17-4 PH stainless steel, cast iron and fairway bodies"),
    Material("aluminium", 2700.0, "aluminium alloys (6061, 7075 are 2 700–2 810)"),
)}


def material_density(name: str) -> float:
    """Density of a built-in material, or a :class:`UsageError` listing the known names."""
    try:
        return MATERIALS[name].density_kg_m3
    except KeyError:
        raise UsageError(f"unknown material {name!r}; known: "
                         f"{', '.join(sorted(MATERIALS))}") from None
