"""The Plant protocol every engine adapter implements, the numerical settings it declares, and
the backend registry (guarded imports: an engine that is not installed never breaks the core).

A backend module (one per engine) exposes ``BACKEND``, an object satisfying :class:`Backend`.
``backend.build(model, rig, settings)`` returns a :class:`Plant`; its readings are in the rig's
world frame (the butt frame of the undeformed club, docs/club-model.md) and SI units.
"""

from __future__ import annotations

import importlib
import os
import sys
from contextlib import contextmanager
from dataclasses import asdict, dataclass, replace
from typing import Any, Protocol, runtime_checkable

import numpy as np

from interchange.club_model import ClubModel
from interchange.errors import ModelError, SimulationError, UsageError
from interchange.rigs import Rig
from interchange.spatial import RigidTransform, ShaftDeflection, cross3, shaft_deflection

__all__ = ["NumericalSettings", "Plant", "Backend", "BackendUnavailableError",
           "SimulationError", "REGISTRY", "available_backends", "get_backend", "backend_status",
           "head_twist_at_face_centre", "face_centre_velocity", "skipped_backends",
           "deflection_of", "head_pose_of", "head_pose_from_tip", "momentum_of_bodies",
           "step_until_at_rest", "SETTLE_DAMPING_ALPHA_S", "check_fits", "declared_settings",
           "refuse_grip_load_when_clamped", "FIRST_ORDER_IMPLICIT", "NO_NUMERICAL_DAMPING",
           "quiet_stderr"]


class BackendUnavailableError(UsageError):
    """An unknown backend, or one whose engine is not installed (a usage error: exit 2)."""


#: ``NumericalSettings.numerical_damping`` of a first-order implicit step (backward Euler in the
#: velocities): it damps a lightly damped mode of angular frequency ω by ζ ≈ ω·dt/2 on top of
#: the model's own damping (per step the undamped amplitude shrinks by 1/√(1 + ω²dt²)).
FIRST_ORDER_IMPLICIT = "first-order implicit"
#: ``NumericalSettings.numerical_damping`` of a scheme whose own damping is negligible at its
#: declared step: symplectic Euler (|λ|² = 1 − 2ζω·dt exactly, no added damping) or an
#: error-controlled variable-step integrator.
NO_NUMERICAL_DAMPING = "none"


@dataclass(frozen=True)
class NumericalSettings:
    """What a backend integrates with; reported with every result.

    ``variable_step``: the integrator chooses its own steps (``time_step_s`` is then the largest
    it may take, and a scenario's ``fixed_step_s`` does not apply). ``numerical_damping``: the
    damping the step itself adds to a vibration mode (:data:`FIRST_ORDER_IMPLICIT` or
    :data:`NO_NUMERICAL_DAMPING`), which the damping oracle adds to the model's.
    """

    integrator: str
    time_step_s: float
    stiffness_treatment: str
    damping_treatment: str
    variable_step: bool = False
    numerical_damping: str = NO_NUMERICAL_DAMPING

    def __post_init__(self) -> None:
        if self.numerical_damping not in (FIRST_ORDER_IMPLICIT, NO_NUMERICAL_DAMPING):
            raise ModelError(f"unknown numerical_damping {self.numerical_damping!r}")

    def step_damping_ratio(self, omega_rad_s: float) -> float:
        """The damping ratio the step adds to a mode of angular frequency ``omega_rad_s``."""
        if self.numerical_damping == FIRST_ORDER_IMPLICIT:
            return 0.5 * omega_rad_s * self.time_step_s
        return 0.0

    def with_time_step(self, time_step_s: float) -> "NumericalSettings":
        return replace(self, time_step_s=float(time_step_s))

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@runtime_checkable
class Plant(Protocol):
    """One club built in one engine on one rig."""

    settings: NumericalSettings
    model: ClubModel

    @property
    def time_s(self) -> float: ...
    def reset(self) -> None: ...
    def joint_angles_rad(self) -> np.ndarray:
        """(N + 1, 3) spring angles about x, y, z at each node."""
    def set_joint_state(self, angles_rad: np.ndarray, rates_rad_s: np.ndarray) -> None: ...
    def set_tip_load(self, force_in_world_n: np.ndarray, torque_in_world_nm: np.ndarray) -> None:
        """A force at the shaft tip point and a torque, fixed in world axes, held until changed."""
    def set_grip_load(self, force_in_world_n: np.ndarray, torque_in_world_nm: np.ndarray) -> None:
        """Driven rig only: a force at the butt point and a torque on the grip, world axes."""
    def momentum_in_world(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum, and angular momentum about the club's CoM (world axes)."""
    def advance_to(self, time_s: float) -> None:
        """Integrate to ``time_s``; raises :class:`SimulationError` on a blow-up."""
    def settle(self, tolerance_rad: float = 1e-12, max_time_s: float = 30.0) -> None:
        """Integrate with extra damping until the joint angles stop changing (static solve)."""
    def tip_pose_in_world(self) -> RigidTransform: ...
    def segment_poses_in_world(self) -> list[RigidTransform]:
        """Each shaft segment's frame (origin at its root node, axes of its section)."""
    def butt_pose_in_world(self) -> RigidTransform:
        """The butt frame B (the grip body's frame; the world itself on a clamped rig)."""
    def head_pose_in_world(self) -> RigidTransform:
        """The head frame H (origin at the CG)."""
    def head_twist_at_cg(self) -> tuple[np.ndarray, np.ndarray]:
        """(ω, v) in world axes, v of the CG."""
    def shaft_deflection(self) -> ShaftDeflection: ...
    def mass_matrix(self) -> np.ndarray:
        """The engine's generalized mass matrix at the current state (spring coordinates)."""
    def stiffness_matrix(self) -> np.ndarray:
        """Diagonal spring stiffness in the same coordinates, as the engine holds it."""
    def energies_j(self) -> dict[str, float]: ...


class Backend(Protocol):
    """An engine adapter. A backend whose driven rig needs other settings than its clamped
    rigs also has ``driven_settings`` (PyBullet), which ``build`` uses when none are given
    and ``backend_status`` reports."""

    name: str
    extra: str
    capabilities: frozenset[str]
    default_settings: NumericalSettings

    def version(self) -> str: ...
    def build(self, model: ClubModel, rig: Rig,
              settings: NumericalSettings | None = None) -> Plant: ...


def declared_settings(backend: Backend, rig: Rig) -> NumericalSettings:
    """The settings ``backend`` declares for ``rig``: its ``driven_settings`` on a free (driven)
    rig where it has them, else its ``default_settings``."""
    if not rig.clamped and hasattr(backend, "driven_settings"):
        return backend.driven_settings
    return backend.default_settings


def check_fits(model: ClubModel, rig: Rig) -> None:
    """Refuse a club model whose rigid root is not the rig's (built for another rig)."""
    if abs(rig.root_m - model.root_m) > 1e-12:
        raise ModelError(f"the club model's root length ({model.root_m * 1e3:g} mm) must equal "
                         f"the {rig.name} rig's ({rig.root_m * 1e3:g} mm)")


def refuse_grip_load_when_clamped(rig: Rig) -> None:
    if rig.clamped:
        raise ModelError("grip loads need a driven rig (the grip is clamped here)")


@contextmanager
def quiet_stderr():
    """Silence everything written to file descriptor 2 meanwhile (an engine's banner printed by
    C code on import); ``sys.stderr`` writes to the same descriptor, so it is silenced too,
    which is why only an import is wrapped."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no real descriptor (e.g. captured by a test runner)
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


#: Stiffness-proportional damping coefficient (s) used while settling to a static equilibrium:
#: near-critical for a driver's first bending mode (ζ = α ω / 2 ≈ 0.5 at 21 rad/s).
SETTLE_DAMPING_ALPHA_S = 0.05


def step_until_at_rest(plant: Plant, tolerance_rad: float, max_time_s: float,
                       interval_s: float = 0.05, relative: float = 0.0) -> None:
    """Advance until no spring angle changes by more than ``tolerance_rad`` + ``relative`` ×
    the largest angle in ``interval_s`` (a solver with a relative tolerance, such as Drake's
    SAP, needs the relative part: its angles jitter in proportion to the load)."""
    start, previous = plant.time_s, plant.joint_angles_rad()
    while plant.time_s - start < max_time_s:
        plant.advance_to(plant.time_s + interval_s)
        current = plant.joint_angles_rad()
        limit = tolerance_rad + relative * float(np.abs(current).max())
        if np.abs(current - previous).max() < limit:
            return
        previous = current
    raise SimulationError(f"no static equilibrium within {max_time_s:g} s of settling")


def head_pose_from_tip(model: ClubModel, tip: RigidTransform) -> RigidTransform:
    """The head frame H (origin at the CG) from a tip pose and the club model."""
    return RigidTransform(tip.rotation @ model.head_rotation_in_tip,
                          tip.apply_point(model.head.cg_from_tip_in_butt_m))


def head_pose_of(plant: Plant) -> RigidTransform:
    """The head frame H of a plant, from its tip pose."""
    return head_pose_from_tip(plant.model, plant.tip_pose_in_world())


def momentum_of_bodies(bodies) -> tuple[np.ndarray, np.ndarray]:
    """Σ m v_c and Σ (I_world ω + m (c − C) × v_c) about the common CoM C, for bodies given as
    (mass, CoM in world, inertia about the CoM in world axes, CoM velocity, ω)."""
    rows = list(bodies)
    total = sum(r[0] for r in rows)
    com = sum(r[0] * r[1] for r in rows) / total
    linear, angular = np.zeros(3), np.zeros(3)
    for mass, centre, inertia, v, w in rows:
        linear += mass * v
        angular += inertia @ w + mass * cross3(centre - com, v)
    return linear, angular


def deflection_of(plant: Plant) -> ShaftDeflection:
    """Lead/lag, droop and twist of the tip relative to the butt section (docs/conventions.md)."""
    tip_in_butt = plant.butt_pose_in_world().inverse() @ plant.tip_pose_in_world()
    return shaft_deflection(tip_in_butt.translation, tip_in_butt.rotation, plant.model.length_m,
                            plant.model.handedness)


def face_centre_velocity(model: ClubModel, tip: RigidTransform, omega: np.ndarray,
                         v_cg: np.ndarray) -> np.ndarray:
    """Velocity of the face centre from the CG twist and the tip pose (v_B = v_A + ω × r)."""
    r = tip.apply_vector(model.face_centre_from_tip_in_butt_m - model.head.cg_from_tip_in_butt_m)
    return v_cg + cross3(omega, r)


def head_twist_at_face_centre(plant: Plant) -> tuple[np.ndarray, np.ndarray]:
    """(ω, v) of the face centre in world axes, from the plant's CG twist."""
    omega, v_cg = plant.head_twist_at_cg()
    return omega, face_centre_velocity(plant.model, plant.tip_pose_in_world(), omega, v_cg)


#: name → (module, pip extra). Modules are imported only when asked for.
REGISTRY: dict[str, tuple[str, str]] = {
    "mujoco": ("backends.mujoco_backend", "mujoco"),
    "drake": ("backends.drake_backend", "drake"),
    "dart": ("backends.dart_backend", "dart"),
    "pybullet": ("backends.pybullet_backend", "pybullet"),
    "opensim": ("backends.opensim_backend", "opensim"),
}


def _load(name: str) -> tuple[Backend | None, str | None]:
    module_name, _extra = REGISTRY[name]
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:  # the engine (or its adapter) is not installed
        return None, str(exc)
    return module.BACKEND, None


def backend_status() -> list[dict[str, Any]]:
    """Every backend the project covers: usable or not (and why), version, capabilities."""
    rows = []
    for name, (_module, extra) in REGISTRY.items():
        backend, why = _load(name)
        rows.append({"name": name, "installed": backend is not None,
                     "version": backend.version() if backend else None,
                     "capabilities": sorted(backend.capabilities) if backend else [],
                     "settings": backend.default_settings.to_json() if backend else None,
                     # a backend whose driven rig needs other settings says so (PyBullet)
                     "driven_settings": (backend.driven_settings.to_json()
                                         if hasattr(backend, "driven_settings") else None),
                     "install": f'pip install "interchange-golf[{extra}]"',
                     "reason": None if backend else f"not installed ({why})"})
    return rows


def skipped_backends() -> list[dict[str, str]]:
    """Backends ``--backends all`` cannot run here, each with the reason and the extra."""
    return [{"name": r["name"], "reason": r["reason"], "install": r["install"]}
            for r in backend_status() if not r["installed"]]


def available_backends() -> list[str]:
    """Names of the backends whose engines import here."""
    return [row["name"] for row in backend_status() if row["installed"]]


def get_backend(name: str) -> Backend:
    """The backend called ``name``, or :class:`BackendUnavailableError` saying what to do."""
    if name not in REGISTRY:
        raise BackendUnavailableError(
            f"unknown backend {name!r}; known: {', '.join(REGISTRY)}; "
            f"installed: {', '.join(available_backends()) or 'none'}")
    backend, why = _load(name)
    if backend is None:
        raise BackendUnavailableError(
            f"backend {name!r} is not installed ({why}); install it with "
            f'pip install "interchange-golf[{REGISTRY[name][1]}]"; installed: '
            f"{', '.join(available_backends()) or 'none'}")
    return backend
