"""The swing as one call: a fitting document, a player (the bundled default unless given) and a
backend in; the run, its delivery and its trajectory out (``interchange swing`` formats it)."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from interchange import wire
from interchange.backends.base import NumericalSettings, get_backend
from interchange.club.model import DEFAULT_SEGMENTS
from interchange.errors import InterchangeError
from interchange.swing.rig import swing_club_model
from interchange.swing.simulate import SwingOptions, SwingRun, run_swing
from interchange.swing.trajectory import swing_coordinates, swing_trajectory
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.player import Player

__all__ = ["SwingResult", "swing", "default_player", "load_player", "load_fitting_document",
           "DEFAULT_PLAYER_FILE", "SWING_SEGMENTS"]

#: The bundled default player (``interchange examples``).
DEFAULT_PLAYER_FILE = "player.json"
#: Shaft segments of the swing rig unless asked (docs/swing.md: converged to < 0.1 m/s).
SWING_SEGMENTS = 10


def _load_as(path: str | Path, kind: type, what: str):
    model = wire.load(path)
    if not isinstance(model, kind):
        raise InterchangeError(f"{path}: needs a {what} document, not {model.wire_version}")
    return model


def load_player(path: str | Path) -> Player:
    return _load_as(path, Player, "swing-sim/player/v1")


def load_fitting_document(path: str | Path) -> FittingDocument:
    return _load_as(path, FittingDocument, "golf-club/fitting-document/v1")


def default_player() -> Player:
    """The bundled default player (docs/swing.md)."""
    text = resources.files("interchange.wire.examples").joinpath(DEFAULT_PLAYER_FILE)
    return wire.loads(text.read_text(encoding="utf-8"), f"<bundled {DEFAULT_PLAYER_FILE}>")


@dataclass(frozen=True)
class SwingResult:
    run: SwingRun
    trajectory: DeliveryTrajectory
    player_id: str
    document: str


def swing(doc: FittingDocument, player: Player | None = None, backend: str = "mujoco",
          segments: int = SWING_SEGMENTS, options: SwingOptions | None = None,
          settings: NumericalSettings | None = None, document_name: str = "<document>"
          ) -> SwingResult:
    """Swing ``doc``'s club with ``player`` in ``backend`` to impact."""
    player = player or default_player()
    engine = get_backend(backend)
    model = swing_club_model(doc, segments or DEFAULT_SEGMENTS)
    run = run_swing(engine, player, model, doc.head.nominal_loft_rad, options, settings)
    coordinates = swing_coordinates(run, doc, player, segments or DEFAULT_SEGMENTS)
    trajectory = swing_trajectory(run, player.metadata.player_id, document_name, coordinates)
    return SwingResult(run, trajectory, player.metadata.player_id, document_name)
