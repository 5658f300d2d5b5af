"""The conformance suite as a library call: plan it, run it, get one result to format.

:func:`plan_suite` resolves what a user asked for (backends, required backends, scenarios,
budgets, planted defects) and refuses what cannot run with a :class:`UsageError` or an input
error, before anything is simulated. :func:`run_planned` runs the plan (every scenario on every
backend, judged, :func:`interchange.conformance.runner.run_suite`), writes the MCAP archive and
the JUnit file when asked, and returns a :class:`SuiteResult`, whose :meth:`SuiteResult.to_json`
is what ``interchange conform --format json`` prints. Ctrl-C during a run ends it with an
incomplete result (the archive closed and readable) instead of an exception, so a caller can say
what finished; anything else that escapes closes the archive and propagates.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from interchange.atomic_io import atomic_write_bytes
from interchange.backends.base import REGISTRY, available_backends, get_backend, skipped_backends
from interchange.conformance.budgets import (
    Budgets,
    EntryUse,
    budget_usage,
    default_budgets_path,
    load_budgets,
)
from interchange.conformance.defects import Defect, get_defect
from interchange.conformance.runner import RunOutput, Verdict, run_suite
from interchange.conformance.scenario import Scenario, default_scenarios
from interchange.errors import UsageError
from interchange.processes import sigint_deferred

__all__ = ["SuitePlan", "SuiteResult", "plan_suite", "run_planned", "run_conformance"]


@dataclass
class SuitePlan:
    """What will run: backends (and those skipped, with the reason), scenarios, budgets and the
    defects planted per backend."""

    backends: list[str]
    skipped_backends: list[dict[str, str]]
    scenarios: list[Scenario]
    budgets: Budgets
    budgets_path: str
    defects: dict[str, Defect] = field(default_factory=dict)


@dataclass
class SuiteResult:
    """A run's verdicts and outputs, budget usage, and whether it finished."""

    plan: SuitePlan
    verdicts: list[Verdict]
    outputs: list[RunOutput]
    skipped_runs: list[str]
    budget_use: list[EntryUse]
    complete: bool = True
    stopped_because: str = ""
    archive: str | None = None
    archived_runs: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return self.complete and all(v.passed for v in self.verdicts)

    def to_json(self) -> dict[str, Any]:
        return {"passed": self.passed, "backends": self.plan.backends,
                "skipped_backends": self.plan.skipped_backends, "skipped_runs": self.skipped_runs,
                "planted_defects": {b: d.name for b, d in self.plan.defects.items()},
                "scenarios": [s.name for s in self.plan.scenarios],
                "budgets": self.plan.budgets_path, "archive": self.archive,
                "verdicts": [v.to_json() for v in self.verdicts],
                "budget_usage": budget_usage_json(self.budget_use)}


def _finite_or_none(x: float | None) -> float | None:
    """JSON has no infinity: an error against a zero reference under a relative budget (worst
    = inf) or an entry that judged only exact agreement (budget/worst = inf) is null."""
    return x if x is None or math.isfinite(x) else None


def budget_usage_json(uses: list[EntryUse]) -> list[dict[str, Any]]:
    return [{"entry": u.entry.budget.pointer, "selects": u.entry.describe(),
             "kind": u.entry.budget.kind, "budget": u.entry.budget.value,
             "measured": u.entry.budget.measured, "comparisons": u.comparisons,
             "worst": _finite_or_none(u.worst), "worst_comparison": u.worst_comparison,
             "budget_over_worst": _finite_or_none(u.factor)} for u in uses]


def _unique(names: list[str], option: str) -> list[str]:
    if not names:
        raise UsageError(f"{option} is empty")
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise UsageError(f"{option} names {', '.join(repeated)} more than once (a backend is "
                         "compared with the others, not with itself)")
    return names


def _backends(backends: list[str] | None, require: list[str] | str | None
              ) -> tuple[list[str], list[dict[str, str]]]:
    if backends is None:
        names, skipped = available_backends(), skipped_backends()
    else:
        names, skipped = _unique(list(backends), "--backends"), []
        for name in names:
            get_backend(name)  # unknown or not installed: a usage error, exit 2
    if require:
        required = list(REGISTRY) if require == "all" else _unique(list(require),
                                                                   "--require-backends")
        for name in required:
            get_backend(name)
            if name not in names:
                raise UsageError(f"--require-backends names {name}, which --backends leaves out")
    if not names:
        raise UsageError('no engine backend is installed; pip install "interchange-golf[mujoco]" '
                         "(or drake, dart, pybullet, opensim; 'interchange backends' lists them)")
    return names, skipped


def _planted(requests: list[str], names: list[str]) -> dict[str, Defect]:
    defects: dict[str, Defect] = {}
    for text in requests:
        defect_name, _, backend = text.partition("@")
        if not backend:
            raise UsageError(f"--plant-defect {text!r}: give NAME@BACKEND, e.g. "
                             f"damping_removed@{names[0]}")
        if backend not in names:
            raise UsageError(f"--plant-defect {text!r}: backend {backend!r} is not in this run "
                             f"({', '.join(names)})")
        if backend in defects:
            raise UsageError(f"--plant-defect: one defect per backend ({backend} has two)")
        defect = get_defect(defect_name)
        if not defect.applies_to(get_backend(backend).default_settings):
            raise UsageError(f"--plant-defect {text!r}: {defect.name} needs a fixed-step "
                             f"backend; {backend} chooses its own steps")
        defects[backend] = defect
    return defects


def plan_suite(backends: list[str] | None = None, *, require: list[str] | str | None = None,
               scenarios: list[str] | None = None, budgets_path: str | Path | None = None,
               defects: list[str] | None = None) -> SuitePlan:
    """Resolve a request: ``backends`` None is every installed one (missing ones skipped, with
    the reason); ``require`` names backends that must run ("all": every known one);
    ``scenarios`` are bundled names or TOML paths (None: all bundled); ``defects`` are
    ``NAME@BACKEND``. Bad names are usage errors; an unreadable scenario or budget file is an
    input error."""
    names, skipped = _backends(backends, require)
    planted = _planted(list(defects or []), names)
    chosen = default_scenarios(scenarios or None)
    path = str(budgets_path or default_budgets_path())
    return SuitePlan(names, skipped, chosen, load_budgets(path), path, planted)


def run_planned(plan: SuitePlan, *, archive_path: str | Path | None = None,
                junit_path: str | Path | None = None, timings_path: str | Path | None = None,
                on_start: Callable[[Scenario, str], None] | None = None,
                revision: str | None = None, jobs: int = 1) -> SuiteResult:
    """Run ``plan``; write the MCAP archive, the JUnit XML and the timings file
    (:mod:`interchange.conformance.timings`) when their paths are given. ``revision``: the git
    revision the archive records (default: the checkout's). ``jobs``: worker processes
    (:mod:`interchange.conformance.parallel`; the same results and archive bytes as one)."""
    from interchange.conformance.archive import ArchiveWriter
    from interchange.conformance.junit import junit_xml
    from interchange.conformance.timings import timings_bytes

    archive = ArchiveWriter(archive_path, revision) if archive_path else None
    skipped = [f"{row['name']}: {row['reason']}" for row in plan.skipped_backends]
    if archive is not None:
        archive.add_inputs(plan.scenarios, plan.budgets_path)
        for name in plan.backends:
            backend = get_backend(name)
            archive.add_engine(name, backend.version(), backend.default_settings.to_json(),
                               plan.defects[name].name if name in plan.defects else None)
    complete, reason, suite = False, "", None
    try:
        suite = run_suite(plan.scenarios, plan.backends, plan.budgets,
                          segment_poses=archive is not None, defects=plan.defects,
                          on_start=on_start,
                          on_output=(lambda sc, out, at: archive.add_output(sc, out,
                                                                            plan.backends, at))
                          if archive is not None else None,
                          on_verdicts=archive.add_verdicts if archive is not None else None,
                          jobs=jobs)
        complete = True
    except KeyboardInterrupt:
        reason = "interrupted (Ctrl-C)"
    except BaseException as exc:  # a crash: still leave a readable archive, then re-raise
        reason = f"stopped by {type(exc).__name__}: {exc}"
        raise
    finally:
        if archive is not None:
            with sigint_deferred():  # a second Ctrl-C waits until the archive is whole
                archive.close(complete, reason, skipped + (suite.skipped if suite else []))
    finished = list(archive.finished) if archive is not None else []
    if suite is None:
        return SuiteResult(plan, [], [], [], [], complete=False, stopped_because=reason,
                           archive=str(archive_path) if archive_path else None,
                           archived_runs=finished)
    if junit_path:
        atomic_write_bytes(junit_path, junit_xml(suite.verdicts))
    if timings_path:
        atomic_write_bytes(timings_path, timings_bytes(suite.outputs, archive_path))
    return SuiteResult(plan, suite.verdicts, suite.outputs, suite.skipped,
                       budget_usage(plan.budgets, suite.verdicts),
                       archive=str(archive_path) if archive_path else None,
                       archived_runs=finished)


def run_conformance(backends: list[str] | None = None, **options: Any) -> SuiteResult:
    """:func:`plan_suite` then :func:`run_planned` (keyword options of either)."""
    plan_keys = {"require", "scenarios", "budgets_path", "defects"}
    plan = plan_suite(backends, **{k: v for k, v in options.items() if k in plan_keys})
    return run_planned(plan, **{k: v for k, v in options.items() if k not in plan_keys})
