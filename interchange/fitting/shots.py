"""The measured shots of a session as numbers: the delivery of each (SI, the seven quantities of
:data:`~interchange.wire.models.fitting_session.QUANTITIES` in order), their mean, their
shot-to-shot covariance, and the measured launches where the monitor gave them."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from interchange.wire.lint.findings import Finding
from interchange.wire.models.fitting_session import QUANTITIES, FittingSession, MeasuredShot

__all__ = ["ShotTable", "shot_table", "WIRE_FACTORS", "to_wire_units", "outlier_findings",
           "OUTLIER_SIGMAS"]

#: SI → wire unit of each quantity (m/s, degrees, mm).
WIRE_FACTORS = np.array([1.0, 180.0 / math.pi, 180.0 / math.pi, 180.0 / math.pi,
                         180.0 / math.pi, 1e3, 1e3])
#: A shot this many standard deviations (of the other shots) from their mean is flagged.
OUTLIER_SIGMAS = 4.0
_LAUNCH = ("ball_speed_m_s", "launch_angle_rad", "launch_direction_rad", "spin_rate_rad_s",
           "spin_axis_tilt_rad")


def _row(shot: MeasuredShot) -> list[float]:
    return [shot.clubhead_speed_m_s, shot.attack_angle_rad, shot.club_path_rad,
            shot.face_angle_rad, shot.dynamic_loft_rad, shot.impact_location.toeward_m,
            shot.impact_location.up_m]


def to_wire_units(values_si: np.ndarray) -> np.ndarray:
    """Delivery vectors (…, 7) from SI to the wire's units."""
    return np.asarray(values_si, float) * WIRE_FACTORS


@dataclass(frozen=True, eq=False)
class ShotTable:
    """``deliveries`` (n, 7) SI; ``launches`` (n, 5) SI with NaN where not measured."""

    deliveries: np.ndarray
    launches: np.ndarray

    @property
    def count(self) -> int:
        return int(self.deliveries.shape[0])

    @property
    def mean(self) -> np.ndarray:
        return self.deliveries.mean(axis=0)

    @property
    def covariance(self) -> np.ndarray:
        """The sample covariance (n − 1 in the denominator)."""
        return np.cov(self.deliveries, rowvar=False, ddof=1)

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(np.diag(self.covariance))

    def measured_launch_mean(self) -> dict[str, float] | None:
        """The mean of each launch quantity over the shots that have it (SI), or None."""
        out = {}
        for j, name in enumerate(_LAUNCH):
            column = self.launches[:, j]
            if np.isfinite(column).any():
                out[name] = float(np.nanmean(column))
        return out or None


def shot_table(session: FittingSession) -> ShotTable:
    """The session's measured shots as arrays (SI)."""
    deliveries = np.array([_row(s) for s in session.shots], float)
    launches = np.array([[math.nan if getattr(s, n) is None else getattr(s, n) for n in _LAUNCH]
                         for s in session.shots], float)
    return ShotTable(deliveries, launches)


def outlier_findings(session: FittingSession) -> list[Finding]:
    """Warnings for shots far from the others (leave-one-out: the mean and standard deviation
    of the other shots), which a launch monitor's mis-read produces."""
    table = shot_table(session)
    out: list[Finding] = []
    if table.count < 4:
        return out
    for i in range(table.count):
        others = np.delete(table.deliveries, i, axis=0)
        mean, std = others.mean(axis=0), others.std(axis=0, ddof=1)
        for j, name in enumerate(QUANTITIES):
            if std[j] > 0 and abs(table.deliveries[i, j] - mean[j]) > OUTLIER_SIGMAS * std[j]:
                z = (table.deliveries[i, j] - mean[j]) / std[j]
                out.append(Finding("SHOT_OUTLIER", "warning", f"/shots/{i}",
                                   f"{name} is {z:+.1f} standard deviations from the other "
                                   f"shots' mean ({mean[j] * WIRE_FACTORS[j]:.4g}): a mis-read?",
                                   category="rule",
                                   measured=float(table.deliveries[i, j] * WIRE_FACTORS[j]),
                                   expected=float(mean[j] * WIRE_FACTORS[j])))
    return out
