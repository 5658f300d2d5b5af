"""The objective, the ranking and the recommendation with its Monte Carlo confidence
(docs/fitting.md, "Recommendation").

* ``carry``: the largest mean carry; ``dispersion``: the smallest lateral 95 % half-width;
  ``score``: the largest Σ wᵢ mᵢ over the declared metrics (``mean_carry_m``,
  ``carry_dispersion_m``, ``lateral_dispersion_m``, ``abs_mean_lateral_m``). Ties keep the
  session's order (the baseline first).
* **Confidence** is the probability, over the Monte Carlo, that one shot with the recommended
  club beats one shot with the club it is compared with — the baseline, or the runner-up when
  the baseline itself is recommended: a longer carry (``carry``, ``score``) or a landing nearer
  the target line (``dispersion``), shots drawn independently (the Mann–Whitney statistic over
  all pairs of the two ensembles), bounded to [1/n, 1 − 1/n] for n shots.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from interchange.fitting.dispersion import probability_greater

__all__ = ["objective_value", "recommendation"]


def objective_value(kind: str, weights: dict[str, float] | None,
                    metrics: dict[str, float]) -> float:
    """The value ranked (larger is better)."""
    if kind == "carry":
        return float(metrics["mean_carry_m"])
    if kind == "dispersion":
        return -float(metrics["lateral_dispersion_m"])
    values = dict(metrics, abs_mean_lateral_m=abs(metrics["mean_lateral_m"]))
    return float(sum(w * values[name] for name, w in (weights or {}).items()))


def _per_shot(kind: str, outcome) -> np.ndarray:
    e = outcome.ensemble
    return -np.abs(e.lateral_m) if kind == "dispersion" else e.carry_m


def recommendation(resolved, rows: list[dict[str, Any]], values: dict[str, float],
                   outcomes: dict[str, Any], kind: str):
    """(the recommended club, the ranking, the confidence statement)."""
    order = [r["club_config_ref"] for r in rows]
    ranking = sorted(order, key=lambda ref: (-values[ref], order.index(ref)))
    best = ranking[0]
    base = resolved.baseline.ref
    other = base if best != base else (ranking[1] if len(ranking) > 1 else base)
    p = probability_greater(_per_shot(kind, outcomes[best]), _per_shot(kind, outcomes[other]))
    club = next(c for c in resolved.clubs if c.ref == best)
    what = "lands nearer the target line" if kind == "dispersion" else "carries farther"
    return club, ranking, {
        "probability": p, "recommended": best, "compared_with": other,
        "statement": f"a shot with {best} {what} than a shot with {other} with probability "
                     f"{p:.3f} (Monte Carlo, independent shots)",
        "definition": "P(one shot with the recommended club beats one with the other), "
                      "Mann–Whitney over all pairs of the two ensembles; the report's "
                      "confidence_level, bounded to [1/n, 1 − 1/n]"}
