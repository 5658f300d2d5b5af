"""The rig procedures, engine-independent: static tip load, modal analysis, release from a shape
(free vibration), and driving the grip with a control u(t); and the two measurements made on a
ring-down (its frequency and its damping ratio).

Each takes a built :class:`~interchange.club.plant.ClubPlant` and returns plain results in SI, so
the same
procedure runs on every backend and its result can be compared with the oracles. Every dynamic
procedure samples through :func:`interchange.conformance.trajectory.record`, the one sampling path
that the
runner and the tests share.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from interchange.club.plant import ClubPlant as Plant
from interchange.conformance.chain_modal import chain_modes
from interchange.conformance.trajectory import Recording, record
from interchange.errors import AnalysisError
from interchange.oracles.club_answers import ModalAnswer
from interchange.spatial import ShaftDeflection, rotation_vector

__all__ = ["StaticResponse", "static_response", "modal_response", "release", "drive",
           "GripControl", "zero_crossing_frequency_hz", "decay_damping_ratio",
           "fit_damped_mode", "DampedModeFit"]

#: u(t) of a driven rig: time (s) → (force at the butt point N, torque N·m), world axes.
GripControl = Callable[[float], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True, eq=False)
class StaticResponse:
    """Tip point displacement (m), tip rotation vector (rad), deflection, in the butt frame;
    the spring angles of the equilibrium (``(N + 1, 3)`` rad), from which it can be released."""

    tip_displacement_m: np.ndarray
    tip_rotation_rad: np.ndarray
    deflection: ShaftDeflection
    joint_angles_rad: np.ndarray


def static_response(plant: Plant, force_in_butt_n=(0.0, 0.0, 0.0),
                    torque_in_butt_nm=(0.0, 0.0, 0.0), method: str = "auto") -> StaticResponse:
    """Equilibrium under a tip force (at the shaft tip point) and torque, from rest
    (``method``: how it is found, :meth:`TreePlant.settle`)."""
    plant.reset()
    plant.set_tip_load(np.asarray(force_in_butt_n, float), np.asarray(torque_in_butt_nm, float))
    plant.settle(method=method)
    tip = plant.tip_pose_in_world()
    return StaticResponse(tip.translation - np.array([0.0, 0.0, plant.model.length_m]),
                          rotation_vector(tip.rotation), plant.shaft_deflection(),
                          plant.joint_angles_rad())


def modal_response(plant: Plant, source: str) -> ModalAnswer:
    """Linear modes from the engine's mass matrix and spring stiffness at rest."""
    plant.reset()
    return chain_modes(plant.mass_matrix(), plant.stiffness_matrix(), source)


def release(plant: Plant, joint_angles_rad: np.ndarray, times_s: np.ndarray, *,
            segments: bool = True, momentum: bool = True) -> Recording:
    """Free vibration: from rest at ``joint_angles_rad`` (e.g. a static shape, possibly found on
    another plant of the same club), loads off, recorded at ``times_s`` after the release
    (t = 0 at the release)."""
    plant.reset()
    angles = np.asarray(joint_angles_rad, float)
    plant.set_joint_state(angles, np.zeros_like(angles))
    return record(plant, times_s, segments=segments, momentum=momentum)


def drive(plant: Plant, control: GripControl, times_s: np.ndarray, *, segments: bool = True,
          momentum: bool = True) -> Recording:
    """From rest, drive the grip with u(t) held over each sample interval (zero-order hold, the
    control evaluated at the interval's start) and record at ``times_s``."""
    plant.reset()

    def hold(p: Plant) -> None:
        force, torque = control(p.time_s)
        p.set_grip_load(np.asarray(force, float), np.asarray(torque, float))
    return record(plant, times_s, before_step=hold, segments=segments, momentum=momentum)


def _upward_crossings(times_s: np.ndarray, signal: np.ndarray) -> np.ndarray:
    x = np.asarray(signal, float) - np.mean(signal)
    up = np.flatnonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))
    return times_s[up] - x[up] * (times_s[up + 1] - times_s[up]) / (x[up + 1] - x[up])


def zero_crossing_frequency_hz(times_s: np.ndarray, signal: np.ndarray) -> float:
    """Mean frequency from the first to the last upward zero crossing (linear interpolation)."""
    t = _upward_crossings(np.asarray(times_s, float), signal)
    if len(t) < 2:
        raise AnalysisError("fewer than two upward zero crossings: the signal does not ring "
                            "(flat, overdamped, or recorded too briefly)")
    return (len(t) - 1) / (t[-1] - t[0])


@dataclass(frozen=True)
class DampedModeFit:
    """x(t) = offset + e^(−σ (t − t₀)) (a cos ω_d (t − t₀) + b sin ω_d (t − t₀)): decay rate σ
    (1/s), damped angular frequency ω_d (rad/s), the offset the signal rings about, and the
    damping ratio ζ = σ / √(σ² + ω_d²)."""

    sigma_1_s: float
    omega_d_rad_s: float
    offset: float
    damping_ratio: float


def fit_damped_mode(times_s: np.ndarray, signal: np.ndarray) -> DampedModeFit:
    """Least-squares fit of one damped mode about an offset over the whole record.

    The fit is separable: for each (σ, ω_d) the amplitudes (a, b) and the offset are a linear
    least-squares solution, and (σ, ω_d) are found by :func:`scipy.optimize.least_squares`
    from ω_d of the zero crossings and σ = 0. On the torsion ring-down it recovers the chain's
    ζ to −0.3 % (a little bending rides on the twist), where a line through the logarithms of
    the sampled peaks is biased by −3 % (docs/conformance.md).
    """
    t = np.asarray(times_s, float)
    x = np.asarray(signal, float)
    omega0 = 2.0 * np.pi * zero_crossing_frequency_hz(t, x)
    t0 = t - t[0]
    scale = float(np.abs(x - x.mean()).max())

    def basis(p: np.ndarray) -> np.ndarray:
        sigma, omega = p
        decay = np.exp(-sigma * t0)
        return np.column_stack([decay * np.cos(omega * t0), decay * np.sin(omega * t0),
                                np.ones_like(t0)])

    def residual(p: np.ndarray) -> np.ndarray:
        a = basis(p)
        coefficients, *_ = np.linalg.lstsq(a, x, rcond=None)
        return (a @ coefficients - x) / scale

    fit = least_squares(residual, x0=[0.0, omega0], x_scale=[1.0, omega0], method="lm")
    sigma, omega = (float(v) for v in fit.x)
    if not fit.success or not np.isfinite([sigma, omega]).all() or omega <= 0.0:
        raise AnalysisError(f"the damped-mode fit did not converge ({fit.message})")
    coefficients, *_ = np.linalg.lstsq(basis(fit.x), x, rcond=None)
    return DampedModeFit(sigma, omega, float(coefficients[2]),
                         sigma / float(np.hypot(sigma, omega)))


def decay_damping_ratio(times_s: np.ndarray, signal: np.ndarray) -> float:
    """Damping ratio ζ of a ringing signal (:func:`fit_damped_mode`)."""
    return fit_damped_mode(times_s, signal).damping_ratio
