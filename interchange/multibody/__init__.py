"""The engine-neutral multibody description (:mod:`interchange.multibody.tree`): bodies, joints,
springs, dampers, actuated axes, frames and gravity, built by every engine adapter and written
by the model exporters. It knows no engine and no golf."""

from interchange.multibody.tree import (
                                        FIXED,
                                        FREE,
                                        GIMBAL_XYZ,
                                        REVOLUTE,
                                        WORLD,
                                        Body,
                                        Coordinate,
                                        Frame,
                                        Inertial,
                                        Joint,
                                        MultibodyTree,
)

__all__ = ["WORLD", "FIXED", "REVOLUTE", "GIMBAL_XYZ", "FREE", "Inertial", "Body", "Joint",
           "Frame", "Coordinate", "MultibodyTree"]
