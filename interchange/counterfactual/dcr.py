"""The drift-control ratio (DCR) along a swing (../shared/seed/DEFINITIONS.md):

    DCR_{W,U}(x) = ‖W a_d(x)‖₂ / ( sup_{u ∈ U} ‖W B_a(x) u‖₂ + ε ).

Declared choices (reported in every output, docs/counterfactual.md):

* **W**, the projection (:class:`Projection`): by default the head CG's spatial acceleration
  J = [ℓ J_ω; J_v], its angular rows scaled by a declared length ℓ (default
  :data:`DEFAULT_ANGULAR_LENGTH_M`, about a driver head's half-size: ℓ α is the tangential
  acceleration the angular acceleration gives a point of the head that far from the CG), so
  that every row is in m/s². ``linear`` (J_v, m/s²) and ``angular`` (J_ω, rad/s²) are the
  sub-blocks.
* **U**, the admissible set of the player document: its ``box`` (the supremum of a convex
  function over a box is attained at one of its 2^m vertices: all 32 are evaluated) or its
  ``ellipsoid`` {c + L z : ‖z‖ ≤ 1}, P = L Lᵀ (the supremum of ‖a + G z‖ over the unit ball,
  a trust-region problem solved exactly: :func:`ellipsoid_sup`; with c = 0 it is σ_max(G)).
  The document's U is their intersection when both are given; its supremum lies below both
  and is not computed here: the output names the set used.
* **ε** = :data:`DEFAULT_EPSILON` in W's units (m/s², rad/s² for ``angular``), far below any
  sup over a real U, so the identities DCR(k U) = DCR(U)/k and DCR with c W = DCR hold to
  ε / sup.

The *realized drift-to-input ratio* ‖W a_d‖ / ‖W B_a u(t)‖, with the player's actual u(t) in
place of the admissible set, is a different quantity and is reported under that name.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from interchange.counterfactual.case import SwingCase
from interchange.counterfactual.drift import DriftSample, drift_along
from interchange.counterfactual.ztcf import DEFAULT_STRIDE
from interchange.errors import DocumentError, ModelError, Violation
from interchange.swing.rig import GOLFER_COORDINATES
from interchange.wire.models.player import AdmissibleControls

__all__ = ["Projection", "AdmissibleSet", "box_sup", "ellipsoid_sup", "dcr_value", "dcr",
           "torque_limit_violations",
           "DEFAULT_ANGULAR_LENGTH_M", "DEFAULT_EPSILON", "PROJECTIONS", "SETS"]

DEFAULT_ANGULAR_LENGTH_M = 0.05
DEFAULT_EPSILON = 1e-9
PROJECTIONS = ("spatial", "linear", "angular")
SETS = ("box", "ellipsoid")


def torque_limit_violations(admissible: AdmissibleControls) -> list[Violation]:
    """Every box limit that is not positive in magnitude (``min_nm < 0 < max_nm`` fails): the
    counterfactuals need U to contain u = 0, the zero-torque counterfactual's input, with room
    on both sides (the player format itself only asks ``min_nm < max_nm``)."""
    out = []
    for name, box in admissible.box.by_name().items():
        base = f"/admissible_controls/box/{name}"
        if not box.min_nm < 0.0:
            out.append(Violation(f"{base}/min_nm", "must be < 0 N·m (a torque limit positive in "
                                 "magnitude: U must contain u = 0)", box.min_nm))
        if not box.max_nm > 0.0:
            out.append(Violation(f"{base}/max_nm", "must be > 0 N·m (a torque limit positive in "
                                 "magnitude: U must contain u = 0)", box.max_nm))
    return out


@dataclass(frozen=True)
class Projection:
    """W: which rows of the head CG's accelerations, and ℓ for the spatial one."""

    kind: str = "spatial"
    angular_length_m: float = DEFAULT_ANGULAR_LENGTH_M

    def __post_init__(self) -> None:
        if self.kind not in PROJECTIONS:
            raise ModelError(f"projection must be one of {', '.join(PROJECTIONS)}")
        if not (math.isfinite(self.angular_length_m) and self.angular_length_m > 0):
            raise ModelError("the projection's angular length must be finite and > 0 m")

    def rows(self, angular: np.ndarray, linear: np.ndarray) -> np.ndarray:
        """W applied to the (angular, linear) head accelerations (3 or 3 × k each)."""
        if self.kind == "linear":
            out = linear
        elif self.kind == "angular":
            out = angular
        else:
            out = np.concatenate([self.angular_length_m * angular, linear], axis=0)
        return np.asarray(out, float)

    def to_json(self) -> dict[str, Any]:
        text = {"spatial": "the head CG's spatial acceleration [l * angular; linear], m/s^2",
                "linear": "the head CG's linear acceleration, m/s^2",
                "angular": "the head's angular acceleration, rad/s^2"}[self.kind]
        out: dict[str, Any] = {"kind": self.kind, "definition": text}
        if self.kind == "spatial":
            out["angular_length_m"] = self.angular_length_m
        return out


@dataclass(frozen=True)
class AdmissibleSet:
    """U: a box [lower, upper] or an ellipsoid (centre, P), over the inputs in JOINTS order."""

    kind: str
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    centre: np.ndarray | None = None
    #: L with L Lᵀ = P (the ellipsoid's shape).
    factor: np.ndarray | None = None

    @classmethod
    def of_player(cls, admissible: AdmissibleControls, kind: str = "box") -> AdmissibleSet:
        if kind == "box":
            problems = torque_limit_violations(admissible)
            if problems:
                raise DocumentError("<player>", problems)
            lower, upper = admissible.box.bounds()
            return cls("box", lower=lower, upper=upper)
        if kind == "ellipsoid":
            if admissible.ellipsoid is None:
                raise ModelError("the player document has no admissible ellipsoid "
                                 "(/admissible_controls/ellipsoid)")
            e = admissible.ellipsoid
            shape = e.matrix()
            return cls("ellipsoid", centre=np.array(e.centre_nm, float),
                       factor=np.linalg.cholesky(0.5 * (shape + shape.T)))
        raise ModelError(f"the admissible set must be one of {', '.join(SETS)}")

    def sup_norm(self, g: np.ndarray) -> float:
        """sup over U of ‖G u‖₂."""
        if self.kind == "box":
            return box_sup(g, self.lower, self.upper)
        return ellipsoid_sup(g @ self.centre, g @ self.factor)

    def to_json(self) -> dict[str, Any]:
        if self.kind == "box":
            return {"kind": "box", "min_nm": [float(x) for x in self.lower],
                    "max_nm": [float(x) for x in self.upper],
                    "supremum": "the largest norm over the box's 2^m vertices"}
        return {"kind": "ellipsoid", "centre_nm": [float(x) for x in self.centre],
                "supremum": "exact trust-region solution (sigma_max when centred)"}


def box_sup(g: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """max over the box's vertices of ‖G u‖₂ (a convex function's supremum over a box)."""
    if not np.isfinite(g).all():
        raise ModelError("the box supremum needs a finite G")
    vertices = np.array(list(itertools.product(*zip(lower, upper))), float)
    return float(np.linalg.norm(vertices @ np.asarray(g, float).T, axis=1).max())


def ellipsoid_sup(a: np.ndarray, g: np.ndarray, tolerance: float = 1e-13) -> float:
    """sup over ‖z‖ ≤ 1 of ‖a + G z‖₂: maximise a convex quadratic over the ball. The maximiser
    is on the sphere, z = (λ I − H)⁻¹ G ᵀa with H = GᵀG and the multiplier λ ≥ λ_max(H) the root
    of ‖z(λ)‖ = 1 (decreasing in λ); in the hard case (Gᵀa ⟂ the top eigenvectors) λ = λ_max
    and z is completed along them."""
    a, g = np.asarray(a, float), np.asarray(g, float)
    if not (np.isfinite(a).all() and np.isfinite(g).all()):
        raise ModelError("the ellipsoid supremum needs finite a and G")
    size = max(float(np.abs(a).max(initial=0.0)), float(np.abs(g).max(initial=0.0)))
    if size == 0.0:
        return 0.0
    if not 0.5 <= size <= 2.0:  # the supremum is homogeneous in (a, G): solve it at unit size
        return size * ellipsoid_sup(a / size, g / size, tolerance)
    h = g.T @ g
    b = g.T @ a
    mu, vectors = np.linalg.eigh(h)
    beta = vectors.T @ b
    top = mu[-1]
    scale = max(top, float(np.abs(beta).max(initial=0.0)), 1e-300)

    near_top = np.abs(mu - top) <= 1e-12 * scale
    rest = ~near_top
    partial = np.zeros_like(beta)
    partial[rest] = beta[rest] / (top - mu[rest])
    if np.all(np.abs(beta[near_top]) <= 1e-12 * scale) and float(partial @ partial) <= 1.0:
        # The hard case: λ = λ_max, z completed along a top eigenvector to the sphere.
        z_hat = partial
        z_hat[np.flatnonzero(near_top)[0]] = math.sqrt(1.0 - float(partial @ partial))
        return float(np.linalg.norm(a + g @ (vectors @ z_hat)))
    # Bisect on t = λ − λ_max ∈ (0, ‖β‖], to a tolerance relative to t itself: near the hard
    # case t is tiny beside λ_max, and z's top component is β_top / t.
    # hi ≥ ‖β‖ (without squaring β, which can underflow): ‖z(top + hi)‖ ≤ 1 < ‖z(top + 0⁺)‖.
    lo, hi = 0.0, math.sqrt(len(beta)) * float(np.abs(beta).max())
    gaps = top - mu
    for _ in range(400):
        mid = 0.5 * (lo + hi)
        if float(np.sum((beta / (mid + gaps)) ** 2)) > 1.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= tolerance * hi:
            break
    z = vectors @ (beta / (hi + gaps))
    z /= float(np.linalg.norm(z))  # the maximiser is on the sphere
    return float(np.linalg.norm(a + g @ z))


def dcr_value(wa: np.ndarray, wb: np.ndarray, admissible: AdmissibleSet,
              epsilon: float = DEFAULT_EPSILON) -> tuple[float, float]:
    """(DCR, sup) for W a_d = ``wa`` and W B_a = ``wb``."""
    sup = admissible.sup_norm(wb)
    return float(np.linalg.norm(wa)) / (sup + epsilon), sup


def dcr(baseline: SwingCase, projection: Projection | None = None, admissible: str = "box",
        epsilon: float = DEFAULT_EPSILON, stride: int = DEFAULT_STRIDE) -> dict[str, Any]:
    """The DCR series over the baseline's downswing and its summary (module docstring)."""
    projection = projection or Projection()
    if not (math.isfinite(epsilon) and epsilon > 0):
        raise ModelError("epsilon must be finite and > 0")
    u_set = AdmissibleSet.of_player(baseline.player.admissible_controls, admissible)
    samples = drift_along(baseline.plant, baseline.run, stride)
    controls = baseline.player.controls
    dt = baseline.options.sample_s
    values, sups, numerators, realized = [], [], [], []
    for s in samples:
        value, sup, wa, wbu = _ratio(s, projection, u_set, epsilon, controls, dt)
        values.append(value)
        sups.append(sup)
        numerators.append(wa)
        realized.append(wbu)
    k_max = int(np.argmax(values))
    return {"quantity": "DCR", "definition": "||W a_d|| / (sup_{u in U} ||W B_a u|| + epsilon)",
            **baseline.header(), "projection": projection.to_json(),
            "admissible_set": u_set.to_json(), "epsilon": epsilon,
            "epsilon_units": "W's units", "stride_samples": stride,
            "time_s": [s.time_s for s in samples], "dcr": values,
            "drift_norm": numerators, "control_sup_norm": sups,
            "realized_drift_to_input_ratio": realized,
            "realized_definition": "||W a_d|| / ||W B_a u(t)|| with the player's u(t) (not a "
                                   "DCR); null where W B_a u(t) = 0",
            "last_sample": "the state at impact (interpolated)",
            "summary": {"at_impact": values[-1], "maximum": values[k_max],
                        "time_of_maximum_s": samples[k_max].time_s}}


def _ratio(sample: DriftSample, projection: Projection, u_set: AdmissibleSet, epsilon: float,
           controls, dt: float) -> tuple[float, float, float, float | None]:
    wa = projection.rows(sample.drift_angular_rad_s2, sample.drift_linear_m_s2)
    wb = projection.rows(sample.input_angular_rad_s2_per_nm, sample.input_linear_m_s2_per_nm)
    value, sup = dcr_value(wa, wb, u_set, epsilon)
    # The torque held over the interval that starts at this sample (midpoint hold).
    u = controls.values(sample.time_s + 0.5 * dt)
    wbu = float(np.linalg.norm(wb @ np.array([u[n] for n in GOLFER_COORDINATES])))
    numerator = float(np.linalg.norm(wa))
    return value, sup, numerator, (numerator / wbu if wbu > 0.0 else None)
