"""The backend protocol, the numerical settings a backend declares, and the backend registry
(guarded imports: an engine that is not installed never breaks the core).

A backend module (one per engine) exposes ``BACKEND``, an object satisfying :class:`Backend`.
``backend.build(tree, settings)`` builds an engine-neutral
:class:`~interchange.multibody.tree.MultibodyTree` in its engine and returns an
:class:`~interchange.backends.plant.Engine`, which :class:`~interchange.backends.plant.TreePlant`
drives. Backends know nothing of golf: the club reaches them as a tree
(:func:`interchange.club.plant.build_plant`).
"""

from __future__ import annotations

import functools
import importlib
import os
import sys
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import asdict, dataclass, replace
from importlib import metadata
from typing import Any, Protocol

from interchange.errors import ModelError, SimulationError, UsageError
from interchange.multibody.tree import MultibodyTree

__all__ = ["NumericalSettings", "Backend", "EngineBackend", "TREE_CAPABILITIES",
           "BackendUnavailableError", "SimulationError", "REGISTRY", "available_backends",
           "get_backend", "backend_status", "skipped_backends",
           "declared_settings", "FIRST_ORDER_IMPLICIT", "NO_NUMERICAL_DAMPING", "quiet_stderr"]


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

    def with_time_step(self, time_step_s: float) -> NumericalSettings:
        return replace(self, time_step_s=float(time_step_s))

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


class Backend(Protocol):
    """An engine adapter: what the registry hands out (:class:`EngineBackend` is the one
    implementation)."""

    name: str
    extra: str
    capabilities: frozenset[str]
    default_settings: NumericalSettings
    free_base_settings: NumericalSettings | None

    def version(self) -> str: ...
    def build(self, tree: MultibodyTree, settings: NumericalSettings) -> Any:
        """The tree built in the engine: an :class:`~interchange.backends.plant.Engine`."""


#: The rig procedures of the conformance harness a backend can run. Every backend that builds
#: a tree runs them all; an engine that cannot (no momentum reading, say) declares fewer.
TREE_CAPABILITIES = frozenset({"static", "modal", "free_vibration", "driven", "swing",
                               "counterfactual",
                               "energies", "momentum"})


@dataclass(frozen=True)
class EngineBackend:
    """A backend: its name, pip extra and distribution, the engine class that builds a tree,
    and the settings it declares (``free_base_settings``: for a tree with a free joint, where
    the engine needs other ones — PyBullet's explicit step)."""

    name: str
    extra: str
    distribution: str
    engine: Callable[[MultibodyTree, NumericalSettings], Any]
    default_settings: NumericalSettings
    free_base_settings: NumericalSettings | None = None
    capabilities: frozenset[str] = TREE_CAPABILITIES

    def version(self) -> str:
        return _distribution_version(self.distribution)

    def build(self, tree: MultibodyTree, settings: NumericalSettings) -> Any:
        return self.engine(tree, settings)


@functools.cache
def _distribution_version(distribution: str) -> str:
    """An installed distribution's version, read once per process: reading the metadata costs
    10 ms, and a fitting report asks 144 times (every swing's cache key names its engine)."""
    return metadata.version(distribution)


def declared_settings(backend: Backend, tree: MultibodyTree) -> NumericalSettings:
    """The settings ``backend`` declares for ``tree``: its ``free_base_settings`` for a tree with
    a free joint where it has them, else its ``default_settings``."""
    if tree.free_joint is not None and backend.free_base_settings is not None:
        return backend.free_base_settings
    return backend.default_settings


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


#: name → (module, pip extra). Modules are imported only when asked for.
REGISTRY: dict[str, tuple[str, str]] = {
    "mujoco": ("interchange.backends.mujoco_backend", "mujoco"),
    "drake": ("interchange.backends.drake_backend", "drake"),
    "dart": ("interchange.backends.dart_backend", "dart"),
    "pybullet": ("interchange.backends.pybullet_backend", "pybullet"),
    "opensim": ("interchange.backends.opensim_backend", "opensim"),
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
                     # a backend that needs other settings with a free base says so (PyBullet)
                     "free_base_settings": (backend.free_base_settings.to_json()
                                            if backend and backend.free_base_settings else None),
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
