"""Consistency lint of delivery trajectories and fitting reports, and a text lint for all."""

from __future__ import annotations

import re
from typing import Any

from interchange.wire.jsonio import pointer_join
from interchange.wire.lint.findings import Finding
from interchange.wire.lint.thresholds import thresholds
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory
from interchange.wire.models.fitting_report import FittingReport
from interchange.wire.models.fitting_session import FittingSession

__all__ = ["lint_delivery_trajectory", "lint_fitting_report", "lint_fitting_session", "lint_text"]

# A UTF-8 lead byte of a two-byte sequence shown in a single-byte code page (Â, Ã, Β, Γ in
# ISO-8859-7 ...) followed by a character from U+0080–U+00BF (the continuation byte).
_MOJIBAKE = re.compile("[\u00c2\u00c3\u0392\u0393\u00e2\u00ce\u00cf][\u0080-\u00bf\u2018-\u203a]")


def lint_text(data: Any, pointer: str = "") -> list[Finding]:
    """Warn about strings that look like mis-decoded UTF-8 ('Β°' for '°')."""
    out: list[Finding] = []
    if isinstance(data, str):
        match = _MOJIBAKE.search(data)
        if match:
            out.append(Finding("TEXT_MOJIBAKE", "warning", pointer,
                               f"text contains {match.group()!r}, which looks like UTF-8 decoded "
                               "with the wrong code page (e.g. 'Β°' for '°')", category="text"))
    elif isinstance(data, dict):
        for key, value in data.items():
            out += lint_text(value, pointer_join(pointer, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            out += lint_text(value, pointer_join(pointer, i))
    return out


def lint_delivery_trajectory(traj: DeliveryTrajectory) -> list[Finding]:
    out: list[Finding] = []
    times = [s.time_s for s in traj.samples]
    if 0.0 not in times:
        out.append(Finding("NO_IMPACT_SAMPLE", "warning", "/trajectory_samples",
                           "no sample at t = 0 s (impact); impact quantities must be "
                           f"interpolated (samples span {times[0]:g} to {times[-1]:g} s)",
                           measured=min(times, key=abs), expected=0.0, unit="s"))
    statement = traj.reference_frames.clubhead.lower()
    if "toe" in statement and "face normal" in statement:
        out.append(Finding("CLUBHEAD_FRAME_STATEMENT", "info", "/reference_frames/clubhead",
                           "'X face normal, Y toe, Z crown' is left-handed for a right-handed "
                           "club; orientations here are read as the right-handed head frame of "
                           "docs/conventions.md (y = z × x)", category="physics"))
    return out


def lint_fitting_report(report: FittingReport) -> list[Finding]:
    limit = thresholds()["smash_factor"]["absolute_warning"]
    out: list[Finding] = []
    for i, c in enumerate(report.candidates):
        ratio = c.ball_launch.ball_speed_m_s / c.delivery_at_impact.clubhead_speed_m_s
        diff = c.ball_launch.smash_factor - ratio
        severity = "warning" if abs(diff) > limit else "info"
        out.append(Finding("SMASH_FACTOR", severity,
                           f"/candidate_comparison/{i}/ball_launch/smash_factor",
                           f"ball speed / clubhead speed = {ratio:.4f}; smash_factor differs by "
                           f"{diff:+.4f} (warning beyond ±{limit:g})",
                           measured=c.ball_launch.smash_factor, expected=round(ratio, 6), unit="1"))
    return out


def lint_fitting_session(session: FittingSession) -> list[Finding]:
    """A session's physical checks are the fitting's own (``interchange calibrate`` refuses
    what it cannot fit); the lint adds the measured shots' spread: a shot more than four
    standard deviations from the others' mean in any quantity is probably a mis-read."""
    from interchange.fitting.shots import outlier_findings
    return outlier_findings(session)
