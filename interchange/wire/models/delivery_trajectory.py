"""Typed model of ``swing-sim/delivery-trajectory/v1`` (SI units).

Positions and velocities are of the head CG in world coordinates; the quaternion is the
orientation of the right-handed head frame in the world frame (docs/conventions.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from interchange.units import DEG, MM
from interchange.wire.models._mapping import (
    nested,
    nested_list,
    number,
    raw,
    text,
    text_list,
    vector,
)

__all__ = ["DeliveryTrajectory", "EngineMetadata", "ReferenceFrames", "TrajectorySample",
           "Twist", "ShaftDeflection", "WIRE_VERSION"]

WIRE_VERSION = "swing-sim/delivery-trajectory/v1"


@dataclass(frozen=True)
class EngineMetadata:
    source_backend: str = text("source_backend")
    interchange_compatibility: tuple[str, ...] = text_list("interchange_compatibility")
    integrator: str = text("integrator")
    time_step_s: float = number("time_step_seconds")


@dataclass(frozen=True)
class ReferenceFrames:
    world: str = text("world")
    clubhead: str = text("clubhead")


@dataclass(frozen=True)
class Twist:
    """Head twist: ω and the CG velocity, both in world coordinates."""

    angular_velocity_in_world_rad_s: tuple[float, float, float] = vector("angular_velocity_rad_s")
    cg_velocity_in_world_m_s: tuple[float, float, float] = vector("linear_velocity_m_s")


@dataclass(frozen=True)
class ShaftDeflection:
    lead_lag_m: float = number("lead_lag", MM)
    droop_m: float = number("droop", MM)
    twist_rad: float = number("twist_deg", DEG)


@dataclass(frozen=True)
class TrajectorySample:
    time_s: float = number("time_seconds")
    cg_position_in_world_m: tuple[float, float, float] = vector("position_world_m")
    orientation_wxyz: tuple[float, float, float, float] = vector("orientation_quaternion_wxyz")
    twist: Twist = nested("twist_se3", Twist)
    shaft_deflection: ShaftDeflection = nested("shaft_deflection_mm", ShaftDeflection)


@dataclass(frozen=True)
class DeliveryTrajectory:
    wire_version: str = text("wire_version")
    engine_metadata: EngineMetadata = nested("engine_metadata", EngineMetadata)
    reference_frames: ReferenceFrames = nested("reference_frames", ReferenceFrames)
    samples: tuple[TrajectorySample, ...] = nested_list("trajectory_samples", TrajectorySample)
    schema_uri: str | None = text("$schema", optional=True)
    extensions: Mapping[str, Any] | None = raw("extensions")

    def times_s(self) -> np.ndarray:
        """Sample times, s, shape (n,)."""
        return np.array([s.time_s for s in self.samples])
