"""Test rigs the backends build the club into (docs/club-model.md).

The world frame of every rig is the butt frame B of the undeformed club (z along the shaft from
butt to tip, x toward the face normal), origin at the butt end; gravity is off unless a rig
says otherwise, so that the rigs' answers are those of the oracles.

* :class:`CantileverRig` — the butt is clamped over ``clamp_m`` (the root body is welded to the
  world); a static force or torque is applied at the shaft tip point.
* :class:`FreeVibrationRig` — the same clamp; the club is released from the static shape of a
  tip load (or given an initial velocity) and vibrates freely.

A driven rig, whose grip is moved or torqued through a free root body, is the swing issue's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from interchange.club_beam import FREQUENCY_CLAMP_M

__all__ = ["CantileverRig", "FreeVibrationRig", "Rig"]


@dataclass(frozen=True)
class CantileverRig:
    clamp_m: float = FREQUENCY_CLAMP_M
    name: str = "cantilever"


@dataclass(frozen=True, eq=False)
class FreeVibrationRig:
    clamp_m: float = FREQUENCY_CLAMP_M
    release_force_in_butt_n: np.ndarray | None = None
    release_torque_in_butt_nm: np.ndarray | None = None
    name: str = "free_vibration"


Rig = CantileverRig | FreeVibrationRig
