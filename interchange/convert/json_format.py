"""``swing-sim/delivery-trajectory/v1`` JSON: the reference format, read fully validated and
written in canonical form; it carries everything."""

from __future__ import annotations

from pathlib import Path

from interchange import wire
from interchange.atomic_io import atomic_write_bytes
from interchange.convert.formats import Report
from interchange.errors import DocumentError, Violation
from interchange.wire.models.delivery_trajectory import WIRE_VERSION, DeliveryTrajectory

__all__ = ["read", "write", "as_trajectory"]


def as_trajectory(document: object, source: str) -> DeliveryTrajectory:
    """``document`` if it is a delivery trajectory, else an error naming its wire version."""
    if not isinstance(document, DeliveryTrajectory):
        raise DocumentError(source, [Violation("/wire_version", f"must be {WIRE_VERSION!r} "
                                               "to convert", document.wire_version)])
    return document


def read(path: Path, run: str | None = None) -> tuple[DeliveryTrajectory, Report]:
    return as_trajectory(wire.load(path), str(path)), Report()


def write(trajectory: DeliveryTrajectory, path: Path, run: str | None = None) -> Report:
    atomic_write_bytes(path, wire.dump_bytes(trajectory))
    return Report()
