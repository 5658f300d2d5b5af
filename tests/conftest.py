"""Shared fixtures and the test tiers: the bundled examples, a JSON-pointer editor, a
crafted-club builder, the engines a test runs on, and ``--full``.

**Two tiers** (docs/testing.md). ``python -m pytest`` runs the fast tier: every capability,
on MuJoCo with DART as its cross-engine partner, in minutes. ``python -m pytest --full`` (CI)
runs everything: the other engines, the whole planted-defect matrix, the install tests. A test
or a parameter marked ``full`` is left out of the fast tier (deselected, counted in pytest's
summary); :func:`engine_params` marks the engines outside the fast tier's pair.
"""

from __future__ import annotations

import copy
import json
import os
from importlib import resources
from typing import Any

import pytest

from interchange.wire.formats import FORMATS

#: Each engine backend and the module that must import for it to run.
ENGINE_MODULES = {"mujoco": "mujoco", "drake": "pydrake", "dart": "dartpy",
                  "pybullet": "pybullet", "opensim": "opensim"}
#: The engines the fast tier runs: MuJoCo, with DART (the other first-order engine, the
#: fastest) where a second engine is compared.
FAST_ENGINES = ("mujoco", "dart")


def engine_params(names=None, fast: tuple[str, ...] = FAST_ENGINES) -> list:
    """pytest parameters, one per engine of ``names`` (default: all five), those outside
    ``fast`` marked ``full``."""
    return [pytest.param(name, id=name, marks=() if name in fast else pytest.mark.full)
            for name in (names if names is not None else ENGINE_MODULES)]


def pytest_addoption(parser) -> None:
    parser.addoption("--full", action="store_true", default=False,
                     help="run the full tier too: every engine, the whole planted-defect "
                          "matrix, the install tests (what CI runs; docs/testing.md)")


def _full(config) -> bool:
    return bool(config.getoption("--full")) or os.environ.get("INTERCHANGE_FULL") == "1"


def pytest_configure(config) -> None:
    from hypothesis import settings

    # This machine's two cores are shared by the engines: a 200 ms deadline per example
    # would fail a correct test under load; hypothesis's health checks stay on.
    settings.register_profile("interchange", deadline=None)
    settings.load_profile("interchange")
    # The swing cache of the commands that use one (report, calibrate): one per test session,
    # shared by its tests, its xdist workers (which inherit the environment) and the commands
    # they start, and never the user's own ~/.cache.
    if "INTERCHANGE_CACHE" not in os.environ:
        import tempfile

        os.environ["INTERCHANGE_CACHE"] = tempfile.mkdtemp(prefix="interchange-test-cache-")
        config._interchange_cache = os.environ["INTERCHANGE_CACHE"]


def pytest_unconfigure(config) -> None:
    made = getattr(config, "_interchange_cache", None)
    if made:
        import shutil

        shutil.rmtree(made, ignore_errors=True)
        os.environ.pop("INTERCHANGE_CACHE", None)


def _package_index_host() -> str:
    """The host pip installs from (its configured index, else PyPI)."""
    import subprocess
    import sys
    from urllib.parse import urlparse

    try:
        url = subprocess.run([sys.executable, "-m", "pip", "config", "get", "global.index-url"],
                             capture_output=True, text=True, timeout=20).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        url = ""
    return (urlparse(url).hostname or "pypi.org") if url.startswith("http") else "pypi.org"


def network_reason() -> str | None:
    """Why the tests that need the internet cannot run here (None: they can): the package
    index must answer a TCP connection within 5 s."""
    import socket

    host = _package_index_host()
    try:
        socket.create_connection((host, 443), timeout=5).close()
    except OSError as exc:
        return f"offline: {host}:443 does not answer ({exc})"
    return None


def pytest_collection_modifyitems(config, items) -> None:
    needs_network = [item for item in items if item.get_closest_marker("network")]
    if needs_network:
        reason = network_reason()
        if reason is not None:
            for item in needs_network:
                item.add_marker(pytest.mark.skip(reason=reason))
    if _full(config):
        return
    kept, dropped = [], []
    for item in items:
        (dropped if item.get_closest_marker("full") else kept).append(item)
    if dropped:
        config.hook.pytest_deselected(items=dropped)
        items[:] = kept


def pytest_report_header(config) -> str:
    return ("tier: full (every engine, the whole planted-defect matrix)" if _full(config) else
            "tier: fast (MuJoCo and DART; pytest --full runs everything: docs/testing.md)")

#: Each wire format's bundled example, as its registry record names it.
EXAMPLE_NAMES = {version: fmt.example for version, fmt in FORMATS.items()}


def example_json(wire_version: str) -> dict[str, Any]:
    examples = resources.files("interchange.wire.examples")
    raw = examples.joinpath(EXAMPLE_NAMES[wire_version]).read_text("utf-8")
    return json.loads(raw)


def _tokens(pointer: str) -> list[str]:
    return [t.replace("~1", "/").replace("~0", "~") for t in pointer.split("/")[1:]]


def _container(doc: Any, tokens: list[str]) -> Any:
    for t in tokens:
        doc = doc[int(t)] if isinstance(doc, list) else doc[t]
    return doc


def set_at(doc: Any, pointer: str, value: Any) -> Any:
    """Copy of ``doc`` with the value at ``pointer`` replaced (or added; ``-`` appends)."""
    doc = copy.deepcopy(doc)
    tokens = _tokens(pointer)
    parent = _container(doc, tokens[:-1])
    key = tokens[-1]
    if isinstance(parent, list):
        if key == "-" or int(key) == len(parent):
            parent.append(value)
        else:
            parent[int(key)] = value
    else:
        parent[key] = value
    return doc


def delete_at(doc: Any, pointer: str) -> Any:
    """Copy of ``doc`` without the member at ``pointer``."""
    doc = copy.deepcopy(doc)
    tokens = _tokens(pointer)
    parent = _container(doc, tokens[:-1])
    key = tokens[-1]
    if isinstance(parent, list):
        del parent[int(key)]
    else:
        del parent[key]
    return doc


def crafted_club(*, length_mm: float = 1000.0, lam_g_m: tuple[float, float] = (50.0, 50.0),
                 ei_nm2: float = 30.0, gj_nm2: float = 12.0, head_mass_g: float = 200.0,
                 cg_mm: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 inertia_g_cm2: tuple[float, ...] = (1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0),
                 lie_deg: float = 60.0, grip_g: float = 1e-6, grip_mm: float = 1.0,
                 frequency_cpm: float = 200.0, club_type: str = "driver",
                 handedness: str = "right") -> dict[str, Any]:
    """A fitting document whose physics has closed-form answers (uniform or linear λ)."""
    ixx, iyy, izz, ixy, ixz, iyz = inertia_g_cm2
    l0, l1 = lam_g_m
    mass = 0.5 * (l0 + l1) * length_mm / 1000.0
    return {
        "wire_version": "golf-club/fitting-document/v1",
        "metadata": {"manufacturer": "Test", "model_name": "Crafted", "club_type": club_type,
                     "handedness": handedness},
        "head": {"mass_grams": head_mass_g, "volume_cc": 400.0,
                 "cg_offset_hosel_mm": {"x_face_normal": cg_mm[0], "y_heel_toe": cg_mm[1],
                                        "z_sole_crown": cg_mm[2]},
                 "inertia_tensor_cg_g_cm2": {"Ixx_sole_crown": ixx, "Iyy_heel_toe": iyy,
                                             "Izz_face_normal": izz, "Ixy": ixy, "Ixz": ixz,
                                             "Iyz": iyz},
                 "nominal_loft_deg": 10.0, "nominal_lie_deg": lie_deg,
                 "face_progression_mm": 0.0, "bulge_radius_inch": 12.0,
                 "roll_radius_inch": 10.0, "coefficient_of_restitution": 0.8},
        "shaft": {"model_name": "Uniform", "total_length_mm": length_mm,
                  "raw_mass_grams": mass * 1.1, "cut_mass_grams": mass,
                  "balance_point_from_butt_mm": length_mm * (l0 + 2 * l1) / (3 * (l0 + l1)),
                  "ei_profile_samples": [
                      {"station_from_butt_mm": 0.0, "ei_nm2": ei_nm2, "gj_nm2": gj_nm2,
                       "linear_mass_g_m": l0},
                      {"station_from_butt_mm": length_mm, "ei_nm2": ei_nm2, "gj_nm2": gj_nm2,
                       "linear_mass_g_m": l1}],
                  "frequency_cpm": frequency_cpm},
        "hosel_adapter": {"setting_id": "STD", "loft_delta_deg": 0.0, "lie_delta_deg": 0.0,
                          "face_angle_delta_deg": 0.0},
        "grip": {"model_name": "Test", "mass_grams": grip_g, "length_mm": grip_mm},
    }


@pytest.fixture
def fitting_example() -> dict[str, Any]:
    return example_json("golf-club/fitting-document/v1")


def require_module(name: str):
    """Import an optional dependency, or skip; fail instead when the run requires it.

    ``INTERCHANGE_REQUIRE=mujoco,pydrake`` (set by ``.ci/run``) turns a missing module into a
    failure, so that engine comparisons cannot silently disappear from CI.
    """
    import importlib
    import os

    required = {m.strip() for m in os.environ.get("INTERCHANGE_REQUIRE", "").split(",") if m}
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        if name.split(".")[0] in required:
            pytest.fail(f"{name} is required in this run (INTERCHANGE_REQUIRE) but: {exc}")
        pytest.skip(f"{name} is not installed")
