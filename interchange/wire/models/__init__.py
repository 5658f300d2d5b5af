"""Typed, frozen models of the v1 wire formats, in SI units.

Load them with :func:`interchange.wire.load`; dump with :func:`interchange.wire.dump_bytes`.
"""

from interchange.wire.models.delivery_trajectory import DeliveryTrajectory
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.fitting_report import FittingReport
from interchange.wire.models.fitting_session import FittingSession
from interchange.wire.models.player import Player

__all__ = ["DeliveryTrajectory", "FittingDocument", "FittingReport", "FittingSession", "Player"]
