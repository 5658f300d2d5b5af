"""The golfer holding a rigid club as a double pendulum, and its oracle integrated independently
(scipy's DOP853 from Lagrange's equations): what tests/test_swing_double_pendulum.py and
tests/test_control_affine.py check every engine against. The derivation is in
tests/test_swing_double_pendulum.py's docstring."""

from __future__ import annotations

import dataclasses
import functools
import math
import time

import numpy as np
import pytest

from interchange.backends import base
from interchange.backends.plant import TreePlant
from interchange.multibody.tree import FIXED, WORLD, Body, Inertial, Joint, MultibodyTree
from interchange.swing.golfer import GRAVITY_IN_WORLD_M_S2, SHOULDER_LINK_MASS_KG, golfer_part
from interchange.wire.models._mapping import from_wire
from interchange.wire.models.player import JOINTS, Player
from tests.conftest import example_json, set_at

#: The rigid club: mass (kg), CoM from the wrist along the hands' z (m), inertia about its CoM.
CLUB_MASS_KG, CLUB_COM_M = 0.35, 0.75
CLUB_TRANSVERSE_KG_M2, CLUB_AXIAL_KG_M2 = 0.045, 1e-4
#: The hands' CoM is moved off the wrist hinge (the example's is on it) so that its sign
#: convention is tested too.
HANDS_COM_MM = 40.0
#: Constant inputs (N·m) and the start: the top of the backswing, at rest.
TORQUES_NM = {"torso_rotation": 60.0, "shoulder_swing": 40.0, "wrist_cock": 8.0}
START_DEG = {"torso_rotation": -60.0, "shoulder_swing": -75.0, "shoulder_lift": 0.0,
             "forearm_roll": 0.0, "wrist_cock": -90.0}
END_S = 0.25
IN_PLANE = [JOINTS.index(n) for n in ("torso_rotation", "shoulder_swing", "wrist_cock")]
OUT_OF_PLANE = [JOINTS.index(n) for n in ("shoulder_lift", "forearm_roll")]
#: Every engine must come this close to the oracle (rad; the angles are ~1 rad) at its finer step.
ANGLE_TOLERANCE_RAD = 1e-5


def swing_player() -> Player:
    """The bundled player with the shoulder at the hub centre, the hands' CoM off the wrist and
    no springs or dampers on the in-plane joints (the out-of-plane ones keep theirs)."""
    doc = example_json("swing-sim/player/v1")
    doc = set_at(doc, "/geometry/lead_shoulder_offset_mm", 0)
    doc = set_at(doc, "/segments/hands/com_from_proximal_joint_mm", HANDS_COM_MM)
    for name in ("torso_rotation", "shoulder_swing", "wrist_cock"):
        doc = set_at(doc, f"/joints/{name}", {"stiffness_nm_per_rad": 0,
                                              "damping_nms_per_rad": 0})
    return from_wire(Player, doc)


def in_plane_gravity(player: Player) -> np.ndarray:
    beta = player.geometry.swing_plane_inclination_rad
    n = np.array([math.sin(beta), 0.0, math.cos(beta)])
    g = GRAVITY_IN_WORLD_M_S2
    return g - float(g @ n) * n


def pendulum_tree(player: Player) -> MultibodyTree:
    """The golfer with the rigid club welded to its hands, under in-plane gravity."""
    club = MultibodyTree(
        (Body("club", Inertial(CLUB_MASS_KG, [0.0, 0.0, CLUB_COM_M],
                               np.diag([CLUB_TRANSVERSE_KG_M2, CLUB_TRANSVERSE_KG_M2,
                                        CLUB_AXIAL_KG_M2]))),),
        (Joint("grip", FIXED, WORLD, "club"),), name="rigid club")
    tree = golfer_part(player).graft(club, "hands")
    return MultibodyTree(tree.bodies, tree.joints, tree.frames, in_plane_gravity(player),
                         tree.name)


@dataclasses.dataclass(frozen=True)
class DoublePendulum:
    """The oracle (module docstring): the torso and the two in-plane links, SI units."""

    torso_inertia: float  # I_t about n through C
    inertia_1: float  # I₁ about n through C
    moment_1: float  # Σ m r of link 1 about C
    length_1: float  # l₁, C to W
    mass_2: float
    com_2: float  # c₂, W to link 2's CoM
    inertia_2: float  # J₂ about n through link 2's CoM
    gravity_d: float  # g·d

    @classmethod
    def of(cls, player: Player) -> DoublePendulum:
        s = player.segments
        l_ua, l_fa = s.upper_arm.length_m, s.forearm.length_m
        # link 1: the shoulder link (a sphere at C), the upper arm from C, the forearm from the
        # elbow at l_ua, each inertia about n its transverse one (n ⟂ the arm's long axis)
        arm = [(SHOULDER_LINK_MASS_KG, 0.0, 0.4 * SHOULDER_LINK_MASS_KG * 0.01 ** 2),
               (s.upper_arm.mass_kg, s.upper_arm.com_from_proximal_joint_m,
                s.upper_arm.transverse_inertia_kg_m2),
               (s.forearm.mass_kg, l_ua + s.forearm.com_from_proximal_joint_m,
                s.forearm.transverse_inertia_kg_m2)]
        # link 2: the hands and the club, both along d from W
        hand = [(s.hands.mass_kg, s.hands.com_from_proximal_joint_m,
                 s.hands.transverse_inertia_kg_m2),
                (CLUB_MASS_KG, CLUB_COM_M, CLUB_TRANSVERSE_KG_M2)]
        m2 = sum(m for m, _r, _i in hand)
        c2 = sum(m * r for m, r, _i in hand) / m2
        beta = player.geometry.swing_plane_inclination_rad
        return cls(torso_inertia=s.torso.axial_inertia_kg_m2,
                   inertia_1=sum(i + m * r * r for m, r, i in arm),
                   moment_1=sum(m * r for m, r, _i in arm),
                   length_1=l_ua + l_fa, mass_2=m2, com_2=c2,
                   inertia_2=sum(i + m * (r - c2) ** 2 for m, r, i in hand),
                   gravity_d=-float(GRAVITY_IN_WORLD_M_S2[2]) * math.sin(beta))

    def mass_matrix(self, phi: np.ndarray) -> np.ndarray:
        k = self.mass_2 * self.length_1 * self.com_2 * math.cos(phi[0] - phi[1])
        return np.array([[self.inertia_1 + self.mass_2 * self.length_1 ** 2, k],
                         [k, self.inertia_2 + self.mass_2 * self.com_2 ** 2]])

    def gravity_moments(self) -> tuple[float, float]:
        """(A, B): V = −A cos φ₁ − B cos φ₂ (module docstring)."""
        return ((self.moment_1 + self.mass_2 * self.length_1) * self.gravity_d,
                self.mass_2 * self.com_2 * self.gravity_d)

    def rates(self, y: np.ndarray, torques_nm: dict[str, float]) -> np.ndarray:
        """d/dt of (θ_t, φ₁, φ₂, θ̇_t, φ̇₁, φ̇₂)."""
        tau_t, tau_s, tau_w = (torques_nm.get(n, 0.0) for n in
                               ("torso_rotation", "shoulder_swing", "wrist_cock"))
        phi, rate = y[1:3], y[4:6]
        s = self.mass_2 * self.length_1 * self.com_2 * math.sin(phi[0] - phi[1])
        a, b = self.gravity_moments()
        force = (np.array([tau_s - tau_w, tau_w])
                 - np.array([a * math.sin(phi[0]), b * math.sin(phi[1])])
                 - s * np.array([rate[1] ** 2, -rate[0] ** 2]))
        accel = np.linalg.solve(self.mass_matrix(phi), force)
        return np.concatenate([y[3:6], [(tau_t - tau_s) / self.torso_inertia], accel])

    def energy_j(self, y: np.ndarray) -> float:
        phi, rate = y[1:3], y[4:6]
        a, b = self.gravity_moments()
        return float(0.5 * self.torso_inertia * y[3] ** 2
                     + 0.5 * rate @ self.mass_matrix(phi) @ rate
                     - a * math.cos(phi[0]) - b * math.cos(phi[1]))

    def solve(self, y0: np.ndarray, torques_nm: dict[str, float], end_s: float,
              t_eval=None):
        from scipy.integrate import solve_ivp

        sol = solve_ivp(lambda _t, y: self.rates(y, torques_nm), (0.0, end_s), y0,
                        method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t_eval)
        assert sol.success, sol.message
        return sol


def to_absolute(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The oracle's state (θ_t, φ₁, φ₂, rates) of the tree's coordinates (in JOINTS order)."""
    t, s, w = IN_PLANE
    return np.array([q[t], q[t] + q[s], q[t] + q[s] + q[w], v[t], v[t] + v[s], v[t] + v[s] + v[w]])


def to_coordinates(y: np.ndarray) -> np.ndarray:
    """The tree's coordinates (out-of-plane ones 0) of the oracle's angles."""
    q = np.zeros(len(JOINTS))
    q[IN_PLANE] = [y[0], y[1] - y[0], y[2] - y[1]]
    return q


def start_state() -> tuple[np.ndarray, np.ndarray]:
    return np.radians([START_DEG[n] for n in JOINTS]), np.zeros(len(JOINTS))


@functools.cache
def oracle_end() -> np.ndarray:
    """The tree's coordinates at END_S, from the oracle."""
    q0, v0 = start_state()
    sol = DoublePendulum.of(swing_player()).solve(to_absolute(q0, v0), TORQUES_NM, END_S)
    return to_coordinates(sol.y[:, -1])


def run_engine(name: str, settings: base.NumericalSettings) -> dict[str, float]:
    """The tree in engine ``name`` from the start with the constant inputs to END_S: the
    largest in-plane angle error against the oracle, the largest out-of-plane angle, wall s."""
    backend = base.get_backend(name)
    plant = TreePlant(backend.build(pendulum_tree(swing_player()), settings))
    try:
        started = time.perf_counter()
        plant.reset()
        plant.set_state(*start_state())
        plant.set_inputs(TORQUES_NM)
        plant.advance_to(END_S)
        wall = time.perf_counter() - started
        q, end_s = plant.positions(), plant.time_s
    finally:
        plant.close()
    # a fixed-step plant counts whole steps (advance_to rounds END_S / dt): the step must
    # divide END_S, or the comparison is at another time (0.248 s for dt = 4 ms)
    assert end_s == pytest.approx(END_S, rel=1e-12, abs=0.0)
    errors = np.abs(q - oracle_end())[IN_PLANE]
    return {"error": float(errors.max()), "errors": errors,
            "out_of_plane": float(np.abs(q[OUT_OF_PLANE]).max()), "wall_s": wall}
