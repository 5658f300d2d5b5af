"""Spatial algebra and the project's spatial conventions (the one place they are defined).

Read with docs/conventions.md, which states the same conventions with figures and examples.

* World frame W: Z up, Y along the target line, X to the right (right-handed).
* Twists are (ω, v): ω in world coordinates, v the velocity of a *named* reference point in
  world coordinates. Moving the reference point: ``v_B = v_A + ω × r_{B/A}`` (departure D1: the
  article's printed adjoint has the wrong sign).
* Rotations are proper (det = +1). Quaternions are (w, x, y, z), unit, and canonical in the
  hemisphere w > 0 (ties broken by the first non-zero of x, y, z being positive).
* Head frame H (right-handed, origin at the CG): x along the horizontal projection of the face
  normal (toward the target at address), z up (toward the crown), y = z × x. So y points to the
  heel of a right-handed club and to the toe of a left-handed one (departure D5). The document's
  components are the same for both hands (y toward the toe); :func:`document_vector_to_head`
  and :func:`document_inertia_to_head` map them.
* Shaft butt frame B (and tip frame T, equal to B when the shaft is straight): z along the
  undeformed shaft from butt to tip, x toward the face normal, y = z × x.
* Shaft deflection of the tip relative to the butt section's undeformed line: lead positive
  toward the face normal; droop negative toe-down; twist positive face closing, for either hand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "WORLD_RIGHT", "WORLD_TARGET", "WORLD_UP", "cross3", "skew", "shift_twist",
    "twist_shift_matrix",
    "RigidTransform", "rotation_about_axis", "rot_x", "rot_y", "rot_z", "quat_to_matrix",
    "matrix_to_quat", "matrices_to_quats", "canonical_quat", "quat_multiply", "quat_conjugate",
    "quat_wxyz_to_xyzw", "quat_xyzw_to_wxyz", "rotation_vector", "twist_angle_about", "toe_sign",
    "MIRROR_Y",
    "mirror_vector", "mirror_pseudovector", "mirror_inertia", "mirror_rotation",
    "document_vector_to_head", "document_inertia_to_head", "cg_offset_in_head",
    "head_frame_at_address", "butt_frame_in_head", "hosel_adapter_rotation",
    "head_in_tip_frame", "ShaftDeflection", "shaft_deflection", "Handedness",
]

Handedness = Literal["right", "left"]

WORLD_RIGHT = np.array([1.0, 0.0, 0.0])   # X: to the right, looking down the target line
WORLD_TARGET = np.array([0.0, 1.0, 0.0])  # Y: along the target line
WORLD_UP = np.array([0.0, 0.0, 1.0])      # Z: up


def cross3(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """a × b of two 3-vectors: ``np.cross`` without its per-call overhead (~10x faster for
    single vectors, which is what per-step and per-sample readings need)."""
    a0, a1, a2 = (float(x) for x in a)
    b0, b1, b2 = (float(x) for x in b)
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def skew(v: ArrayLike) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b == np.cross(a, b)``."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


# ------------------------------------------------------------------------------- twists

def shift_twist(omega: ArrayLike, v_a: ArrayLike, r_b_from_a: ArrayLike) -> np.ndarray:
    """Velocity of point B from the twist at A: ``v_B = v_A + ω × r_{B/A}`` (all in one frame)."""
    omega, r = np.asarray(omega, float), np.asarray(r_b_from_a, float)
    return np.asarray(v_a, float) + np.cross(omega, r)


def twist_shift_matrix(r_b_from_a: ArrayLike) -> np.ndarray:
    """6×6 map of (ω, v_A) to (ω, v_B): ``[[I, 0], [−[r_{B/A}]×, I]]`` (departure D1)."""
    m = np.eye(6)
    m[3:, :3] = -skew(r_b_from_a)
    return m


# ----------------------------------------------------------------------- rigid transforms

@dataclass(frozen=True, eq=False)
class RigidTransform:
    """Pose of frame B in frame A: ``p_A = rotation @ p_B + translation``.

    ``rotation`` is a proper 3×3 rotation (B's axes in A's coordinates, as columns);
    ``translation`` is B's origin in A, shape (3,).
    """

    rotation: np.ndarray
    translation: np.ndarray

    @staticmethod
    def identity() -> RigidTransform:
        return RigidTransform(np.eye(3), np.zeros(3))

    def __matmul__(self, other: RigidTransform) -> RigidTransform:
        """Composition: ``(T_AB @ T_BC)`` is T_AC."""
        return RigidTransform(self.rotation @ other.rotation,
                              self.rotation @ other.translation + self.translation)

    def inverse(self) -> RigidTransform:
        rt = self.rotation.T
        return RigidTransform(rt, -rt @ self.translation)

    def apply_point(self, p: ArrayLike) -> np.ndarray:
        return self.rotation @ np.asarray(p, float) + self.translation

    def apply_vector(self, v: ArrayLike) -> np.ndarray:
        return self.rotation @ np.asarray(v, float)

    def adjoint(self) -> np.ndarray:
        """6×6 map of a (ω, v) twist from B coordinates (at B's origin) to A (at A's origin)."""
        ad = np.zeros((6, 6))
        ad[:3, :3] = self.rotation
        ad[3:, 3:] = self.rotation
        ad[3:, :3] = skew(self.translation) @ self.rotation
        return ad

    def as_matrix(self) -> np.ndarray:
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = self.rotation, self.translation
        return m


# ----------------------------------------------------------------------------- rotations

def rotation_about_axis(axis: ArrayLike, angle_rad: float) -> np.ndarray:
    """Rotation by ``angle_rad`` about ``axis`` (right-hand rule), Rodrigues' formula."""
    a = np.asarray(axis, float)
    n = np.linalg.norm(a)
    if n == 0.0:
        raise ValueError("rotation axis must be non-zero")
    k = skew(a / n)
    return np.eye(3) + math.sin(angle_rad) * k + (1.0 - math.cos(angle_rad)) * (k @ k)


def rot_x(angle_rad: float) -> np.ndarray:
    return rotation_about_axis((1.0, 0.0, 0.0), angle_rad)


def rot_y(angle_rad: float) -> np.ndarray:
    return rotation_about_axis((0.0, 1.0, 0.0), angle_rad)


def rot_z(angle_rad: float) -> np.ndarray:
    return rotation_about_axis((0.0, 0.0, 1.0), angle_rad)


def canonical_quat(q: ArrayLike) -> np.ndarray:
    """Unit quaternion (w, x, y, z) in the canonical hemisphere (w > 0; ties: first non-zero
    of x, y, z positive)."""
    q = np.asarray(q, float)
    n = np.linalg.norm(q)
    if not n > 0.0 or not np.isfinite(n):
        raise ValueError("quaternion must be finite and non-zero")
    q = q / n
    for c in q:
        if c != 0.0:
            return q if c > 0.0 else -q
    return q  # unreachable: a unit quaternion has a non-zero component


def quat_to_matrix(q: ArrayLike) -> np.ndarray:
    """Rotation matrix of a quaternion (w, x, y, z); the quaternion is normalised first."""
    w, x, y, z = canonical_quat(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat(r: ArrayLike) -> np.ndarray:
    """Canonical unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    m = np.asarray(r, float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    candidates = (trace, m[0, 0], m[1, 1], m[2, 2])
    i = int(np.argmax(candidates))
    if i == 0:
        s = 2.0 * math.sqrt(max(1.0 + trace, 0.0))
        q = (0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    elif i == 1:
        s = 2.0 * math.sqrt(max(1.0 + m[0, 0] - m[1, 1] - m[2, 2], 0.0))
        q = ((m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s)
    elif i == 2:
        s = 2.0 * math.sqrt(max(1.0 - m[0, 0] + m[1, 1] - m[2, 2], 0.0))
        q = ((m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s)
    else:
        s = 2.0 * math.sqrt(max(1.0 - m[0, 0] - m[1, 1] + m[2, 2], 0.0))
        q = ((m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s)
    return canonical_quat(q)


def matrices_to_quats(r: ArrayLike) -> np.ndarray:
    """:func:`matrix_to_quat` of every matrix in an (..., 3, 3) array, vectorised: (..., 4)."""
    m = np.asarray(r, float)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    m00, m11, m22 = m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]
    trace = m00 + m11 + m22
    choice = np.argmax(np.stack([trace, m00, m11, m22], axis=1), axis=1)
    d21, d02, d10 = m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]
    s01, s02, s12 = m[:, 0, 1] + m[:, 1, 0], m[:, 0, 2] + m[:, 2, 0], m[:, 1, 2] + m[:, 2, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = [2.0 * np.sqrt(np.maximum(x, 0.0)) for x in
             (1.0 + trace, 1.0 + m00 - m11 - m22, 1.0 - m00 + m11 - m22, 1.0 - m00 - m11 + m22)]
        cases = [np.stack([0.25 * s[0], d21 / s[0], d02 / s[0], d10 / s[0]], axis=1),
                 np.stack([d21 / s[1], 0.25 * s[1], s01 / s[1], s02 / s[1]], axis=1),
                 np.stack([d02 / s[2], s01 / s[2], 0.25 * s[2], s12 / s[2]], axis=1),
                 np.stack([d10 / s[3], s02 / s[3], s12 / s[3], 0.25 * s[3]], axis=1)]
    q = np.choose(choice[:, None], cases)
    q /= np.linalg.norm(q, axis=1)[:, None]
    first = np.argmax(q != 0.0, axis=1)  # canonical sign: first non-zero component positive
    q *= np.where(q[np.arange(len(q)), first] < 0.0, -1.0, 1.0)[:, None]
    return q.reshape(shape + (4,))


def quat_multiply(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Hamilton product a ⊗ b of (w, x, y, z) quaternions: the rotation ``R(a) @ R(b)``."""
    aw, ax, ay, az = np.asarray(a, float)
    bw, bx, by, bz = np.asarray(b, float)
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


def quat_conjugate(q: ArrayLike) -> np.ndarray:
    w, x, y, z = np.asarray(q, float)
    return np.array([w, -x, -y, -z])


def quat_wxyz_to_xyzw(q: ArrayLike) -> np.ndarray:
    """Reorder to the (x, y, z, w) layout PyBullet uses."""
    w, x, y, z = np.asarray(q, float)
    return np.array([x, y, z, w])


def quat_xyzw_to_wxyz(q: ArrayLike) -> np.ndarray:
    x, y, z, w = np.asarray(q, float)
    return np.array([w, x, y, z])


def rotation_vector(r: ArrayLike) -> np.ndarray:
    """Rotation vector (axis × angle, angle in [0, π]) of a rotation matrix."""
    w, x, y, z = matrix_to_quat(r)
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-12:
        return 2.0 * np.array([x, y, z])  # first-order, exact as s → 0
    angle = 2.0 * math.atan2(s, w)
    return np.array([x, y, z]) * (angle / s)


def twist_angle_about(r: ArrayLike, axis: ArrayLike) -> float:
    """Angle (rad, in (−π, π]) of the twist part of ``r`` about ``axis`` (swing–twist split)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    w, x, y, z = matrix_to_quat(r)
    projection = float(np.dot((x, y, z), a))
    if w == 0.0 and projection == 0.0:
        return 0.0
    angle = 2.0 * math.atan2(projection, w)
    return angle - 2.0 * math.pi if angle > math.pi else angle


# ------------------------------------------------------------------ head frame, handedness

MIRROR_Y = np.diag([1.0, -1.0, 1.0])  # reflection through the head frame's x–z plane


def toe_sign(handedness: Handedness) -> float:
    """Component of the toe direction along the head frame's y axis: −1 right, +1 left."""
    if handedness == "right":
        return -1.0
    if handedness == "left":
        return 1.0
    raise ValueError(f"handedness must be 'right' or 'left', got {handedness!r}")


def mirror_vector(v: ArrayLike) -> np.ndarray:
    """Mirror image of a position-like (polar) vector in head coordinates."""
    return MIRROR_Y @ np.asarray(v, float)


def mirror_pseudovector(w: ArrayLike) -> np.ndarray:
    """Mirror image of an axial vector (angular velocity, moment): ``−M w`` as det M = −1."""
    return -(MIRROR_Y @ np.asarray(w, float))


def mirror_inertia(i: ArrayLike) -> np.ndarray:
    """Mirror image of an inertia tensor: ``M I M`` (flips Ixy and Iyz)."""
    return MIRROR_Y @ np.asarray(i, float) @ MIRROR_Y


def mirror_rotation(r: ArrayLike) -> np.ndarray:
    """Mirror image of a rotation: ``M R M`` (still proper)."""
    return MIRROR_Y @ np.asarray(r, float) @ MIRROR_Y


def _document_axes(handedness: Handedness) -> np.ndarray:
    return np.diag([1.0, toe_sign(handedness), 1.0])


def document_vector_to_head(v_doc: ArrayLike, handedness: Handedness) -> np.ndarray:
    """Map document components (x face normal, y toward toe, z up) to head-frame components."""
    return _document_axes(handedness) @ np.asarray(v_doc, float)


def document_inertia_to_head(i_doc: ArrayLike, handedness: Handedness) -> np.ndarray:
    """Map a document inertia tensor (y toward toe) to the head frame: ``S I S``."""
    s = _document_axes(handedness)
    return s @ np.asarray(i_doc, float) @ s


def cg_offset_in_head(depth_rearward_m: float, toeward_m: float, up_m: float,
                      handedness: Handedness) -> np.ndarray:
    """CG relative to the hosel reference point in head-frame components, m.

    The document's ``x_face_normal`` is a CG *depth* (positive rearward), so it enters with a
    minus sign along the head frame's x (toward the target).
    """
    return document_vector_to_head((-depth_rearward_m, toeward_m, up_m), handedness)


def head_frame_at_address() -> np.ndarray:
    """Orientation of the head frame in the world at the reference address pose.

    Face square to the target, sole line level: x_H = +Y_W, z_H = +Z_W, y_H = −X_W, for either
    hand (the toe is at +X_W for a right-handed club, −X_W for a left-handed one).
    """
    return np.column_stack([WORLD_TARGET, -WORLD_RIGHT, WORLD_UP])


def butt_frame_in_head(handedness: Handedness, lie_rad: float) -> np.ndarray:
    """Axes of the (undeformed) shaft frame in head coordinates, nominal hosel setting.

    The shaft lies in the head's heel–toe vertical plane at ``lie_rad`` above the ground; it runs
    from the butt (up, toward the heel) down to the tip (at the hosel). Returns the 3×3 matrix
    whose columns are x_B (= x_H, face normal), y_B = z_B × x_B and z_B (butt → tip).
    """
    toe = np.array([0.0, toe_sign(handedness), 0.0])
    z_b = math.cos(lie_rad) * toe - math.sin(lie_rad) * np.array([0.0, 0.0, 1.0])
    x_b = np.array([1.0, 0.0, 0.0])
    return np.column_stack([x_b, np.cross(z_b, x_b), z_b])


def hosel_adapter_rotation(loft_delta_rad: float, lie_delta_rad: float,
                           face_angle_delta_rad: float, handedness: Handedness) -> np.ndarray:
    """Rotation of the head relative to a fixed shaft produced by the adapter, in head axes.

    Intrinsic order face angle (about z_H), then loft (about y_H), then lie (about x_H):
    ``Rz(s·Δface) · Ry(−Δloft) · Rx(s·Δlie)`` with s = toe_sign. Positive loft tilts the face
    normal up, positive lie raises the toe (more upright), positive face angle turns the face
    normal toward the toe (open), for either hand.
    """
    s = toe_sign(handedness)
    return rot_z(s * face_angle_delta_rad) @ rot_y(-loft_delta_rad) @ rot_x(s * lie_delta_rad)


def head_in_tip_frame(handedness: Handedness, lie_rad: float, loft_delta_rad: float = 0.0,
                      lie_delta_rad: float = 0.0, face_angle_delta_rad: float = 0.0) -> np.ndarray:
    """Orientation of the head frame in the shaft tip frame: ``R_TH = R_HT0ᵀ · R_adapter``."""
    r_ht0 = butt_frame_in_head(handedness, lie_rad)
    return r_ht0.T @ hosel_adapter_rotation(loft_delta_rad, lie_delta_rad,
                                            face_angle_delta_rad, handedness)


# ------------------------------------------------------------------------ shaft deflection

@dataclass(frozen=True)
class ShaftDeflection:
    """Tip deflection relative to the butt section's undeformed line (m, m, rad)."""

    lead_lag_m: float
    droop_m: float
    twist_rad: float


def shaft_deflection(tip_position_in_butt_m: ArrayLike, tip_rotation_in_butt: ArrayLike,
                     shaft_length_m: float, handedness: Handedness) -> ShaftDeflection:
    """Lead/lag, droop and twist of the shaft tip, from its pose in the butt frame.

    ``tip_position_in_butt_m`` is the tip point in butt coordinates (undeformed: (0, 0, L));
    ``tip_rotation_in_butt`` the tip section's orientation in the butt frame (undeformed: I).
    Lead = displacement along x_B (toward the face normal). y_B points toe-up for a right-handed
    club and toe-down for a left-handed one, so droop = s_d · displacement along y_B with
    s_d = +1 (right), −1 (left). A positive rotation about z_B turns the face toward the toe
    (opens it) for a right-handed club and toward the heel for a left-handed one, so
    twist = toe_sign · (twist angle about z_B): −1 (right), +1 (left) times the angle.
    """
    d = np.asarray(tip_position_in_butt_m, float) - np.array([0.0, 0.0, shaft_length_m])
    s = toe_sign(handedness)
    twist = twist_angle_about(tip_rotation_in_butt, (0.0, 0.0, 1.0))
    return ShaftDeflection(lead_lag_m=float(d[0]), droop_m=float(-s * d[1]),
                           twist_rad=float(s * twist))
