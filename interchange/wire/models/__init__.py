"""Typed, frozen models of the three v1 wire formats, in SI units.

Load them with :func:`interchange.wire.load`; dump with :func:`interchange.wire.dump_bytes`.
"""

from interchange.wire.models.delivery_trajectory import DeliveryTrajectory
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.fitting_report import FittingReport

__all__ = ["DeliveryTrajectory", "FittingDocument", "FittingReport"]
