"""Handlers of ``interchange conform`` and ``interchange archive info|export``: parse, call the
library (:func:`interchange.conformance.runner.run_suite`, :mod:`interchange.conformance.archive`), format."""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from typing import Any

from interchange.wire import canonical_json
from interchange.atomic_io import atomic_write_bytes
from interchange.cli.options import check_output_path, write_output
from interchange.errors import UsageError

__all__ = ["cmd_conform", "cmd_archive_info", "cmd_archive_export"]


class _Progress:
    """One self-overwriting status line on a terminal's stderr; silent otherwise."""

    def __init__(self, total: int) -> None:
        self.total, self.done = total, 0
        self.enabled = sys.stderr.isatty()

    def show(self, scenario, backend: str) -> None:
        self.done += 1
        if self.enabled:
            sys.stderr.write(f"\r\033[K  [{self.done}/{self.total}] {scenario.name} on "
                             f"{backend} …")
            sys.stderr.flush()

    def clear(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def _names(text: str, option: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise UsageError(f"{option} is empty")
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise UsageError(f"{option} names {', '.join(repeated)} more than once (a backend is "
                         "compared with the others, not with itself)")
    return names


@dataclass
class _Setup:
    names: list[str]
    skipped: list[dict[str, str]]
    scenarios: list
    budgets: Any
    budgets_path: str
    defects: dict


def _backends(args: argparse.Namespace) -> tuple[list[str], list[dict[str, str]]]:
    from interchange.backends.base import REGISTRY, available_backends, get_backend, skipped_backends

    if args.backends in (None, "all"):
        names, skipped = available_backends(), skipped_backends()
    else:
        names, skipped = _names(args.backends, "--backends"), []
        for name in names:
            get_backend(name)  # unknown or not installed: a usage error, exit 2
    if args.require_backends:
        required = (list(REGISTRY) if args.require_backends == "all"
                    else _names(args.require_backends, "--require-backends"))
        for name in required:
            get_backend(name)
            if name not in names:
                raise UsageError(f"--require-backends names {name}, which --backends leaves out")
    if not names:
        raise UsageError('no engine backend is installed; pip install "interchange-golf[mujoco]" '
                         "(or drake, dart, pybullet, opensim; 'interchange backends' lists them)")
    return names, skipped


def _planted(args: argparse.Namespace, names: list[str]) -> dict:
    from interchange.backends.base import get_backend
    from interchange.conformance.defects import get_defect

    defects = {}
    for text in args.plant_defect or []:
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


def _setup(args: argparse.Namespace) -> _Setup:
    from interchange.conformance.budgets import default_budgets_path, load_budgets
    from interchange.conformance.scenario import default_scenarios

    names, skipped = _backends(args)
    defects = _planted(args, names)
    scenarios = default_scenarios([s.strip() for s in args.scenarios.split(",") if s.strip()]
                                  if args.scenarios else None)
    budgets_path = args.budgets or str(default_budgets_path())
    budgets = load_budgets(budgets_path)  # unreadable or invalid: an input error, exit 1
    for option, name in ((args.archive, "--archive"), (args.junit, "--junit")):
        if option:
            check_output_path(option, name)
    return _Setup(names, skipped, scenarios, budgets, budgets_path, defects)


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.3e}"


def _table(verdicts, outputs) -> str:
    header = ("scenario", "backend", "reference", "quantity", "error", "budget", "margin", "")
    rows = [header]
    for v in verdicts:
        rows.append((v.scenario, v.backend, v.reference, v.quantity,
                     f"{_fmt(v.error)} {v.unit}".strip(), _fmt(v.budget), _fmt(v.margin),
                     "ok" if v.passed else "OVER BUDGET" if v.budget is not None else "FAIL"))
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    failed = [v for v in verdicts if not v.passed]
    lines.append("")
    for out in outputs:
        planted = f" [planted defect: {out.defect}]" if out.defect else ""
        lines.append(f"{out.scenario} on {out.backend} {out.version}: "
                     f"{out.settings.integrator} at {out.settings.time_step_s:g} s, "
                     f"{out.wall_time_s:.2f} s wall ({out.engine_time_s:.2f} s stepping)"
                     f"{planted}")
    lines.append("")
    lines.append(f"{len(verdicts)} comparison(s): {len(verdicts) - len(failed)} within budget, "
                 f"{len(failed)} over budget or failed")
    for v in failed:
        lines.append(f"  {v.scenario} / {v.backend} vs {v.reference} / {v.quantity}: {v.reason}")
    return "\n".join(lines) + "\n"


def _finite_or_none(x: float | None) -> float | None:
    """JSON has no infinity: an error against a zero reference under a relative budget (worst
    = inf) or an entry that judged only exact agreement (budget/worst = inf) is null."""
    return x if x is None or math.isfinite(x) else None


def _usage_json(uses) -> list[dict[str, Any]]:
    return [{"entry": u.entry.budget.pointer, "selects": u.entry.describe(),
             "kind": u.entry.budget.kind, "budget": u.entry.budget.value,
             "measured": u.entry.budget.measured, "comparisons": u.comparisons,
             "worst": _finite_or_none(u.worst), "worst_comparison": u.worst_comparison,
             "budget_over_worst": _finite_or_none(u.factor)} for u in uses]


def _usage_table(uses, max_factor: float) -> str:
    lines = [f"budget entries (budget/measured at most {max_factor:g} when set):",
             f"  {'entry':<12}{'selects':<62}{'kind':<5}{'budget':>10}{'measured':>10}"
             f"{'worst now':>11}{'budget/worst':>13}  comparisons"]
    for u in uses:
        worst = "-" if u.worst is None else f"{u.worst:.2e}"
        factor = "unused" if u.factor is None else f"{u.factor:.2f}"
        lines.append(f"  {u.entry.budget.pointer:<12}{u.entry.describe():<62}"
                     f"{u.entry.budget.kind:<5}{u.entry.budget.value:>10.2e}"
                     f"{u.entry.budget.measured:>10.2e}{worst:>11}{factor:>13}  {u.comparisons}")
    return "\n".join(lines) + "\n"


def cmd_conform(args: argparse.Namespace) -> int:
    from interchange.backends.base import get_backend
    from interchange.conformance.archive import ArchiveWriter
    from interchange.conformance.budgets import budget_usage
    from interchange.conformance.junit import junit_xml
    from interchange.conformance.runner import run_suite

    setup = _setup(args)
    for row in setup.skipped:
        print(f"interchange: skipping backend {row['name']}: {row['reason']} ({row['install']})",
              file=sys.stderr)
    for backend, defect in setup.defects.items():
        print(f"interchange: planted defect {defect.name} in {backend}: {defect.summary} "
              "(this run is meant to fail)", file=sys.stderr)
    archive = ArchiveWriter(args.archive) if args.archive else None
    if archive is not None:
        archive.add_inputs(setup.scenarios, setup.budgets_path)
        for name in setup.names:
            backend = get_backend(name)
            archive.add_engine(name, backend.version(), backend.default_settings.to_json(),
                               setup.defects[name].name if name in setup.defects else None)
    progress = _Progress(len(setup.scenarios) * len(setup.names))
    complete, reason = False, ""
    try:
        suite = run_suite(setup.scenarios, setup.names, setup.budgets,
                          segment_poses=archive is not None, defects=setup.defects,
                          on_start=progress.show,
                          on_output=(lambda sc, out: archive.add_output(sc, out, setup.names))
                          if archive is not None else None,
                          on_verdicts=archive.add_verdicts if archive is not None else None)
        complete = True
    except KeyboardInterrupt:
        reason = "interrupted (Ctrl-C)"
    except BaseException as exc:  # a crash: still leave a readable archive, then re-raise
        reason = f"stopped by {type(exc).__name__}: {exc}"
        raise
    finally:
        progress.clear()
        if archive is not None:
            archive.close(complete, reason)
            if not complete:
                print(f"interchange: {reason}; {archive.path} is a readable archive of what "
                      f"finished: {', '.join(archive.finished) or 'nothing'}", file=sys.stderr)
    if not complete:
        print(f"interchange: {reason}", file=sys.stderr)
        return 130
    verdicts = suite.verdicts
    passed = all(v.passed for v in verdicts)
    uses = budget_usage(setup.budgets, verdicts)
    if args.junit:
        atomic_write_bytes(args.junit, junit_xml(verdicts))
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps({
            "passed": passed, "backends": setup.names, "skipped_backends": setup.skipped,
            "skipped_runs": suite.skipped,
            "planted_defects": {b: d.name for b, d in setup.defects.items()},
            "scenarios": [s.name for s in setup.scenarios],
            "budgets": setup.budgets_path, "archive": args.archive,
            "verdicts": [v.to_json() for v in verdicts],
            "budget_usage": _usage_json(uses)}))
    else:
        sys.stdout.write(_table(verdicts, suite.outputs))
        for note in suite.skipped:
            print(f"skipped: {note}")
        if args.budget_report:
            sys.stdout.write("\n" + _usage_table(uses, setup.budgets.max_factor))
        if args.archive:
            print(f"archive: {args.archive}")
    return 0 if passed else 1


def cmd_archive_info(args: argparse.Namespace) -> int:
    from interchange.conformance.archive import archive_info

    info = archive_info(args.archive)
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(info))
        return 0
    status = "complete" if info["complete"] else f"INCOMPLETE ({info['reason']})"
    meta = info["metadata"]
    print(f"{info['file']}: {status}; written by {info['library']}")
    print(f"  interchange {meta.get('interchange', {}).get('version')} at git "
          f"{meta.get('interchange', {}).get('git_revision')}")
    for name in sorted(k for k in meta if k.startswith("engine/")):
        planted = meta[name].get("planted_defect")
        note = f" [planted defect: {planted}]" if planted else ""
        print(f"  {name[7:]} {meta[name]['version']}: {meta[name]['settings']}{note}")
    print(f"  finished: {', '.join(info['finished']) or 'nothing'}")
    print(f"  inputs: {len(meta.get('inputs', {}))} (SHA-256 in metadata 'inputs'); "
          f"attachments: {', '.join(info['attachments']) or 'none'}")
    for topic, row in info["topics"].items():
        print(f"  {topic}  {row['messages']} message(s)  [{row['schema']}]")
    return 0


def cmd_archive_export(args: argparse.Namespace) -> int:
    from interchange.conformance.archive import export_trajectory

    data = export_trajectory(args.archive, args.scenario, args.backend)
    write_output(data, args.output)
    return 0
