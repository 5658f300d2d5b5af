"""Test rigs the backends build the club into (docs/club-model.md).

The world frame of every rig is the butt frame B of the undeformed club (z along the shaft from
butt to tip, x toward the face normal), origin at the butt end; gravity is off unless a rig
says otherwise, so that the rigs' answers are those of the oracles.

* :class:`CantileverRig` — the butt is clamped over ``clamp_m`` (the root body is welded to the
  world); a static force or torque is applied at the shaft tip point.
* :class:`FreeVibrationRig` — the same clamp; the club is released from the static shape of a
  tip load (or given an initial velocity) and vibrates freely.
* :class:`DrivenRig` — nothing is clamped: the grip (the rigid root body, from the butt to
  ``grip_m``) is a free body, driven by a force at the butt point and a torque, both fixed in
  world axes (``Plant.set_grip_load``). The swing issue drives it with the player's torques.

Every rig states ``root_m``, the length of the rigid root body the club model must have, and
``root_joint``, how it holds that root in the club's multibody tree
(:func:`interchange.club.tree.club_part`).
"""

from __future__ import annotations

from dataclasses import dataclass

from interchange.errors import ModelError
from interchange.multibody.tree import FREE

__all__ = ["CantileverRig", "FreeVibrationRig", "DrivenRig", "Rig", "FREQUENCY_CLAMP_M"]

#: The 5 in (127 mm) butt clamp of shaft frequency analysers: the clamped rigs' default.
FREQUENCY_CLAMP_M = 0.127


class _Clamped:
    """The butt is held over ``clamp_m``: that length is the rigid root."""

    clamp_m: float

    @property
    def root_m(self) -> float:
        return self.clamp_m

    @property
    def clamped(self) -> bool:
        return True

    @property
    def root_joint(self) -> str | None:
        """The clamp holds the root: it is part of the world, not a body."""
        return None


@dataclass(frozen=True)
class CantileverRig(_Clamped):
    """The clamped club under a static tip force and torque."""

    clamp_m: float = FREQUENCY_CLAMP_M
    name: str = "cantilever"


@dataclass(frozen=True)
class FreeVibrationRig(_Clamped):
    """The clamped club released from a tip load
    (:func:`interchange.conformance.procedures.release`)."""

    clamp_m: float = FREQUENCY_CLAMP_M
    name: str = "free_vibration"


@dataclass(frozen=True)
class DrivenRig:
    """A free club driven through its grip; ``grip_m`` > 0 is the rigid root's length."""

    grip_m: float
    name: str = "driven"

    def __post_init__(self) -> None:
        if not self.grip_m > 0.0:
            raise ModelError("a driven rig needs a rigid grip body: grip_m > 0")

    @property
    def root_m(self) -> float:
        return self.grip_m

    @property
    def clamped(self) -> bool:
        return False

    @property
    def root_joint(self) -> str | None:
        """The grip is a free body."""
        return FREE


Rig = CantileverRig | FreeVibrationRig | DrivenRig
