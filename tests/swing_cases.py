"""Swings the counterfactual tests share: the example driver swung by a player in an engine,
computed once per (engine, segments, player) in a test session. Each is read-only: tests that
need a changed case make a copy (``dataclasses.replace``)."""

from __future__ import annotations

import functools

from interchange import wire
from interchange.counterfactual.case import SwingCase, swing_case
from interchange.wire.models.fitting_document import FittingDocument
from tests.conftest import ENGINE_MODULES, example_json, require_module
from tests.players import steady_player

__all__ = ["example_document", "example_case"]


def example_document() -> FittingDocument:
    return wire.from_json(example_json("golf-club/fitting-document/v1"), "<example document>")


@functools.cache
def example_case(backend: str = "mujoco", segments: int = 10, steady: bool = False) -> SwingCase:
    """The example driver swung in ``backend`` by the default player (``steady``: the steady
    drive of tests/players.py)."""
    require_module(ENGINE_MODULES[backend])
    return swing_case(example_document(), steady_player() if steady else None, backend,
                      segments)
