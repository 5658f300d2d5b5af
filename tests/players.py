"""Players the tests drive the swing rig with, beside the bundled default one."""

from __future__ import annotations

from interchange.swing.api import default_player
from interchange.wire.models._mapping import from_wire, to_wire
from interchange.wire.models.player import Player

__all__ = ["steady_player", "pulse"]


def pulse(level_nm: float) -> dict:
    """A torque ramped up over 50 ms from the top and held through impact."""
    return {"kind": "pulse", "level_nm": level_nm, "on_s": 0.0, "rise_s": 0.05, "off_s": 0.6,
            "fall_s": 0.0}


def steady_player() -> Player:
    """The default golfer driven steadily: every in-plane torque ramps up over 50 ms and is then
    held through impact (torso 144, shoulder 104, wrist 20 N·m). Under a steady drive the
    directions are the textbook ones; the default player's wrist torque ramps down right at
    impact, which sets the shaft ringing, so its lead/lag at impact is a vibration's phase
    (docs/swing.md, "Findings")."""
    data = to_wire(default_player())
    for name, level in (("torso_rotation", 144.0), ("shoulder_swing", 104.0),
                        ("wrist_cock", 20.0)):
        data["controls"][name] = pulse(level)
    return from_wire(Player, data)
