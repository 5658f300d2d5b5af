"""The club-level plant: a club on a rig built in one engine, read in the club's terms.

:func:`build_plant` lays the club out as a multibody tree (:func:`interchange.club.tree.club_tree`),
has the backend build that tree, and wraps the engine-neutral
:class:`~interchange.backends.plant.TreePlant` in a :class:`ClubPlant`: tip and grip loads, the
spring angles node by node, the head and segment poses, the head's twist and the shaft's
deflection (docs/club-model.md, docs/conventions.md). Nothing here is engine-specific, and
nothing in the adapters is club-specific.
"""

from __future__ import annotations

import numpy as np

from interchange.backends.base import Backend, NumericalSettings, declared_settings
from interchange.backends.plant import TreePlant
from interchange.club.model import ClubModel
from interchange.club.rigs import Rig
from interchange.club.tree import club_tree, segment_name
from interchange.errors import ModelError
from interchange.spatial import RigidTransform, ShaftDeflection, cross3, shaft_deflection

__all__ = ["ClubPlant", "build_plant", "declared_club_settings", "head_pose_from_tip",
           "face_centre_velocity", "head_twist_at_face_centre", "refuse_grip_load_when_clamped"]


def refuse_grip_load_when_clamped(rig: Rig) -> None:
    if rig.clamped:
        raise ModelError("grip loads need a driven rig (the grip is clamped here)")


def head_pose_from_tip(model: ClubModel, tip: RigidTransform) -> RigidTransform:
    """The head frame H (origin at the CG) from a tip pose and the club model."""
    return RigidTransform(tip.rotation @ model.head_rotation_in_tip,
                          tip.apply_point(model.head.cg_from_tip_in_butt_m))


def face_centre_velocity(model: ClubModel, tip: RigidTransform, omega: np.ndarray,
                         v_cg: np.ndarray) -> np.ndarray:
    """Velocity of the face centre from the CG twist and the tip pose (v_B = v_A + ω × r)."""
    r = tip.apply_vector(model.face_centre_from_tip_in_butt_m - model.head.cg_from_tip_in_butt_m)
    return v_cg + cross3(omega, r)


class ClubPlant:
    """One club built in one engine on one rig; readings in the rig's world frame (the butt
    frame of the undeformed club) and SI units."""

    def __init__(self, model: ClubModel, rig: Rig, tree_plant: TreePlant) -> None:
        self.model, self.rig, self.tree_plant = model, rig, tree_plant
        self.settings: NumericalSettings = tree_plant.settings
        self._segments = [segment_name(i) for i in range(len(model.segments))]

    # ------------------------------------------------------------------ state and loads
    @property
    def time_s(self) -> float:
        return self.tree_plant.time_s

    def reset(self) -> None:
        self.tree_plant.reset()

    def joint_angles_rad(self) -> np.ndarray:
        """(N + 1, 3) spring angles about x, y, z at each node."""
        return self.tree_plant.positions().reshape(-1, 3)

    def set_joint_state(self, angles_rad: np.ndarray, rates_rad_s: np.ndarray) -> None:
        self.tree_plant.set_state(angles_rad, rates_rad_s)

    def set_tip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        """A force at the shaft tip point and a torque, fixed in world axes, held until changed."""
        self.tree_plant.set_load("tip", force_in_world_n, torque_in_world_nm)

    def set_grip_load(self, force_in_world_n, torque_in_world_nm) -> None:
        """Driven rig only: a force at the butt point and a torque on the grip, world axes."""
        refuse_grip_load_when_clamped(self.rig)
        self.tree_plant.set_load("butt", force_in_world_n, torque_in_world_nm)

    def advance_to(self, time_s: float) -> None:
        """Integrate to ``time_s``; raises :class:`SimulationError` on a blow-up."""
        self.tree_plant.advance_to(time_s)

    def settle(self, tolerance_rad: float = 1e-12, max_time_s: float = 30.0,
               method: str = "auto") -> None:
        """Static equilibrium under the held loads (:meth:`TreePlant.settle`; ``method``:
        auto, newton or stepping)."""
        self.tree_plant.settle(tolerance_rad, max_time_s, method=method)

    # ------------------------------------------------------------------------ readings
    def tip_pose_in_world(self) -> RigidTransform:
        return self.tree_plant.frame_pose("tip")

    def head_pose_in_world(self) -> RigidTransform:
        """The head frame H (origin at the CG)."""
        return head_pose_from_tip(self.model, self.tip_pose_in_world())

    def head_twist_at_cg(self) -> tuple[np.ndarray, np.ndarray]:
        """(ω, v) in world axes, v of the CG."""
        return self.tree_plant.frame_twist("head_cg")

    def segment_poses_in_world(self) -> list[RigidTransform]:
        """Each shaft segment's frame (origin at its root node, axes of its section)."""
        return [self.tree_plant.body_pose(name) for name in self._segments]

    def butt_pose_in_world(self) -> RigidTransform:
        """The butt frame B (the grip body's frame; the world itself on a clamped rig)."""
        return self.tree_plant.frame_pose("butt")

    def shaft_deflection(self) -> ShaftDeflection:
        """Lead/lag, droop and twist of the tip relative to the butt section."""
        tip_in_butt = self.butt_pose_in_world().inverse() @ self.tip_pose_in_world()
        return shaft_deflection(tip_in_butt.translation, tip_in_butt.rotation,
                                self.model.length_m, self.model.handedness)

    def mass_matrix(self) -> np.ndarray:
        """The spring coordinates' block of the engine's mass matrix (a free grip held)."""
        return self.tree_plant.mass_matrix()

    def stiffness_matrix(self) -> np.ndarray:
        """Diagonal spring stiffness in the same coordinates, as the engine holds it."""
        return self.tree_plant.stiffness_matrix()

    def momentum_in_world(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum, and angular momentum about the club's CoM (world axes)."""
        return self.tree_plant.momentum_in_world()

    def energies_j(self) -> dict[str, float]:
        return self.tree_plant.energies_j()

    def close(self) -> None:
        self.tree_plant.close()


def head_twist_at_face_centre(plant: ClubPlant) -> tuple[np.ndarray, np.ndarray]:
    """(ω, v) of the face centre in world axes, from the plant's CG twist."""
    omega, v_cg = plant.head_twist_at_cg()
    return omega, face_centre_velocity(plant.model, plant.tip_pose_in_world(), omega, v_cg)


def build_plant(backend: Backend, model: ClubModel, rig: Rig,
                settings: NumericalSettings | None = None) -> ClubPlant:
    """``model`` on ``rig`` built by ``backend`` with ``settings`` (default: the settings the
    backend declares for this tree)."""
    tree = club_tree(model, rig)
    engine = backend.build(tree, settings or declared_settings(backend, tree))
    plant = ClubPlant(model, rig, TreePlant(engine))
    plant.reset()
    return plant


def declared_club_settings(backend: Backend, model: ClubModel, rig: Rig) -> NumericalSettings:
    """The settings ``backend`` declares for ``model`` on ``rig`` (:func:`declared_settings`)."""
    return declared_settings(backend, club_tree(model, rig))
