"""The budgets of ``interchange replay`` (docs/trajectories.md, "Replay budgets"): the bundled
:data:`BUDGETS_FILE` or a user's, read and checked — every entry a finite number with its
reason. The torque budgets scale with the source engine's step and with the square of the
sample interval; the head budgets are the engines' kinematic precision."""

from __future__ import annotations

import importlib.resources
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from interchange.errors import InterchangeError

__all__ = ["ReplayBudgets", "load_budgets", "BUDGETS_FILE", "BUDGETS_VERSION", "HEAD_KEYS"]

#: The bundled budgets (package data of interchange.trajectories).
BUDGETS_FILE = "replay_budgets.toml"
BUDGETS_VERSION = "interchange/replay-budgets/v1"


@dataclass(frozen=True)
class ReplayBudgets:
    """The budgets file, read and checked (docs/trajectories.md, "Replay budgets")."""

    source: str
    factor: float
    sampling: dict[str, Any]
    integrator: dict[str, dict[str, Any]]
    head: dict[str, dict[str, Any]]

    def torque_relative(self, engine: str, step_s: float, sample_s: float,
                        kind: str) -> tuple[float, str]:
        """(budget relative to the torque scale U, its reason) for the ``kind`` ("input" or
        "passive") residual of a trajectory from ``engine`` at ``step_s`` sampled every
        ``sample_s``: factor × (the integrator's term + the sampling's c Δ²)."""
        entry = self.integrator[engine]
        if f"{kind}_per_s" in entry:
            integrator = entry[f"{kind}_per_s"] * step_s
        else:
            integrator = entry[f"{kind}_relative"]
        sampling = self.sampling[f"{kind}_per_s2"] * sample_s ** 2
        return (self.factor * (integrator + sampling),
                f"{self.factor:g} × (A's integrator: {entry['reason']} + sampling: "
                f"{self.sampling['reason']})")


HEAD_KEYS = ("position_m", "orientation_rad", "angular_velocity_rad_s", "linear_velocity_m_s")


def _budget_error(source: str, key: str, constraint: str, value: Any) -> InterchangeError:
    return InterchangeError(f"{source}: replay budgets: at {key}: {constraint} (found {value!r})")


def _positive(table: dict[str, Any], key: str, where: str, source: str,
              zero_ok: bool = False) -> float:
    value = table.get(key)
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool)
          and math.isfinite(value) and (value >= 0 if zero_ok else value > 0))
    if not ok:
        raise _budget_error(source, f"{where}.{key}", "must be a finite number "
                            f"{'≥' if zero_ok else '>'} 0", value)
    return float(value)


def _reason(table: dict[str, Any], where: str, source: str) -> str:
    reason = table.get("reason")
    if not isinstance(reason, str) or not reason.strip():
        raise _budget_error(source, f"{where}.reason", "every budget states its reason", reason)
    return reason


def load_budgets(path: str | Path | None = None) -> ReplayBudgets:
    """The budgets in ``path`` (default: the bundled :data:`BUDGETS_FILE`)."""
    import tomllib

    from interchange.wire.jsonio import read_toml_file

    if path is None:
        source = f"<bundled {BUDGETS_FILE}>"
        text = importlib.resources.files("interchange.trajectories").joinpath(BUDGETS_FILE)
        data = tomllib.loads(text.read_text(encoding="utf-8"))
    else:
        source, data = str(path), read_toml_file(path, "replay budgets")
    if data.get("budgets_version") != BUDGETS_VERSION:
        raise _budget_error(source, "budgets_version", f"must be {BUDGETS_VERSION!r}",
                            data.get("budgets_version"))
    factor = _positive(data, "factor", "", source)
    sampling = data.get("sampling")
    if not isinstance(sampling, dict):
        raise _budget_error(source, "sampling", "must be a table", sampling)
    for key in ("input_per_s2", "passive_per_s2"):
        _positive(sampling, key, "sampling", source)
    _reason(sampling, "sampling", source)
    tables = {}
    for name in ("integrator", "head"):
        table = data.get(name)
        if not isinstance(table, dict) or not table:
            raise _budget_error(source, name, "must be a table of engines", table)
        tables[name] = table
    for engine, entry in tables["integrator"].items():
        where = f"integrator.{engine}"
        for kind in ("input", "passive"):
            if f"{kind}_per_s" in entry:
                _positive(entry, f"{kind}_per_s", where, source)
            else:
                _positive(entry, f"{kind}_relative", where, source, zero_ok=True)
        _reason(entry, where, source)
    for engine, entry in tables["head"].items():
        for key in HEAD_KEYS:
            _positive(entry, key, f"head.{engine}", source)
        _reason(entry, f"head.{engine}", source)
    return ReplayBudgets(source, factor, sampling, tables["integrator"], tables["head"])
