"""A swing case: a fitting document swung by a player in one backend (the baseline every
counterfactual starts from, or a candidate's counterfactual swing), kept with what is needed to
rebuild the same plant (same tree, same settings) for evaluations at its states."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from interchange.backends.base import Backend, NumericalSettings, get_backend
from interchange.club.model import ClubModel
from interchange.multibody.tree import MultibodyTree
from interchange.swing.api import SWING_SEGMENTS, default_player
from interchange.swing.cache import SwingCache
from interchange.swing.rig import swing_club_model, swing_tree
from interchange.swing.simulate import (
    SwingOptions,
    SwingPlant,
    SwingRun,
    build_swing_plant,
    run_swing,
)
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.player import Player

__all__ = ["SwingCase", "swing_case", "CONTROL_TEXT"]

#: The declared control u of every counterfactual here (DEFINITIONS.md: "no declared control
#: input", not "no muscle").
CONTROL_TEXT = ("u: the player's five joint torques (torso_rotation, shoulder_swing, "
                "shoulder_lift, forearm_roll, wrist_cock); the golfer's passive joint springs "
                "and dampers and the shaft's are part of the plant's drift")


@dataclass(frozen=True)
class SwingCase:
    """A swing and how to rebuild its plant."""

    doc: FittingDocument
    player: Player
    backend: Backend
    model: ClubModel
    run: SwingRun
    segments: int
    document_name: str = "<document>"
    #: A change of the tree before it is built (the conformance harness plants defects there).
    tree_edit: Callable[[MultibodyTree], MultibodyTree] | None = None
    #: Where swings of this case (the candidates' from the top) are looked up and stored
    #: (:mod:`interchange.swing.cache`); None: always computed.
    cache: SwingCache | None = None

    @property
    def settings(self) -> NumericalSettings:
        return self.run.settings

    @property
    def options(self) -> SwingOptions:
        return self.run.options

    @property
    def loft_rad(self) -> float:
        return self.doc.head.nominal_loft_rad

    def plant(self) -> SwingPlant:
        """A fresh plant of the same tree with the run's settings (the caller closes it)."""
        return build_swing_plant(self.backend, self.player, self.model, self.loft_rad,
                                 self.settings, self.tree_edit)

    def swing(self, model: ClubModel, loft_rad: float, start=None) -> SwingRun:
        """Swing ``model`` (this case's player, backend, options, settings and tree edit) from
        ``start`` (default: the top of the backswing) with the player's torques."""
        return run_swing(self.backend, self.player, model, loft_rad, self.options, self.settings,
                         tree_edit=self.tree_edit, start=start, cache=self.cache)

    def coordinate_names(self) -> list[str]:
        """The tree's coordinates in the order of every generalised vector here."""
        return [c.name for c in swing_tree(self.player, self.model).coordinates()]

    def with_run(self, doc: FittingDocument, model: ClubModel, run: SwingRun) -> SwingCase:
        """Another club's swing (``run`` of ``model``) with this case's player, backend,
        segments and tree edit."""
        return replace(self, doc=doc, model=model, run=run)

    def header(self) -> dict[str, Any]:
        return {"document": self.document_name, "player": self.player.metadata.player_id,
                "handedness": self.player.handedness, "backend": self.run.backend,
                "engine_version": self.run.version, "settings": self.settings.to_json(),
                "segments": self.segments, "sample_s": self.options.sample_s,
                "control": CONTROL_TEXT,
                "baseline_impact_time_s": self.run.impact_time_s}


def swing_case(doc: FittingDocument, player: Player | None = None, backend: str = "mujoco",
                   segments: int = SWING_SEGMENTS, options: SwingOptions | None = None,
                   settings: NumericalSettings | None = None,
                   document_name: str = "<document>",
                   tree_edit: Callable[[MultibodyTree], MultibodyTree] | None = None,
                   model: ClubModel | None = None,
                   cache: SwingCache | None = None) -> SwingCase:
    """Swing ``doc`` with ``player`` (the bundled default unless given) in ``backend``
    (``model``: the club model to build instead of ``doc``'s, as the harness's defects do;
    ``cache``: where this swing and the case's later ones are looked up and stored)."""
    player = player or default_player()
    engine = get_backend(backend)
    model = model or swing_club_model(doc, segments)
    run = run_swing(engine, player, model, doc.head.nominal_loft_rad, options, settings,
                    tree_edit=tree_edit, cache=cache)
    return SwingCase(doc, player, engine, model, run, segments, document_name, tree_edit, cache)
