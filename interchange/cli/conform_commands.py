"""Handlers of ``interchange conform`` and ``interchange archive info|export``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from interchange import canonical_json
from interchange.atomic_io import atomic_write_bytes
from interchange.cli.options import write_output
from interchange.errors import InterchangeError, UsageError

__all__ = ["cmd_conform", "cmd_archive_info", "cmd_archive_export"]


class _Progress:
    """One self-overwriting status line on a terminal's stderr; silent otherwise."""

    def __init__(self, total: int) -> None:
        self.total, self.done = total, 0
        self.enabled = sys.stderr.isatty()

    def show(self, scenario: str, backend: str) -> None:
        self.done += 1
        if self.enabled:
            sys.stderr.write(f"\r\033[K  [{self.done}/{self.total}] {scenario} on {backend} …")
            sys.stderr.flush()

    def clear(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def _setup(args: argparse.Namespace):
    from backends.base import available_backends, get_backend, skipped_backends
    from conformance.budgets import default_budgets_path, load_budgets
    from conformance.scenario import default_scenarios

    try:
        skipped: list[dict[str, str]] = []
        if args.backends in (None, "all"):
            names = available_backends()
            skipped = skipped_backends()
            if not names:
                raise UsageError('no engine backend is installed; pip install '
                                 '"interchange-golf[mujoco]" (or drake, dart)')
        else:
            names = [n.strip() for n in args.backends.split(",") if n.strip()]
            if not names:
                raise UsageError("--backends is empty")
            for name in names:
                get_backend(name)
        scenarios = default_scenarios([s.strip() for s in args.scenarios.split(",")]
                                      if args.scenarios else None)
        budgets_path = args.budgets or str(default_budgets_path())
        budgets = load_budgets(budgets_path)
        for option in (args.archive, args.junit):
            if option and not Path(option).resolve().parent.is_dir():
                raise UsageError(f"{option}: directory {Path(option).parent} does not exist")
    except UsageError:
        raise
    except InterchangeError as exc:  # unknown backend, unreadable input: a setup error (2)
        raise UsageError(str(exc)) from None
    return names, skipped, scenarios, budgets, budgets_path


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.3e}"


def _table(verdicts, runs) -> str:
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
    for run in runs:
        lines.append(f"{run['scenario']} on {run['backend']} {run['version']}: "
                     f"{run['settings']['integrator']} at {run['settings']['time_step_s']:g} s, "
                     f"{run['wall_time_s']:.2f} s wall ({run['engine_time_s']:.2f} s stepping)")
    lines.append("")
    lines.append(f"{len(verdicts)} comparison(s): {len(verdicts) - len(failed)} within budget, "
                 f"{len(failed)} over budget or failed")
    for v in failed:
        lines.append(f"  {v.scenario} / {v.backend} vs {v.reference} / {v.quantity}: {v.reason}")
    return "\n".join(lines) + "\n"


def cmd_conform(args: argparse.Namespace) -> int:
    from backends.base import SimulationError, get_backend
    from conformance.archive import ArchiveWriter
    from conformance.junit import junit_xml
    from conformance.runner import Verdict, compare, run_one

    names, skipped, scenarios, budgets, budgets_path = _setup(args)
    for row in skipped:
        hint = f" ({row['install']})" if row["install"] else ""
        print(f"interchange: skipping backend {row['name']}: {row['reason']}{hint}",
              file=sys.stderr)
    archive = ArchiveWriter(args.archive) if args.archive else None
    if archive is not None:
        archive.add_inputs(scenarios, budgets_path)
        for name in names:
            backend = get_backend(name)
            archive.add_engine(name, backend.version(), backend.default_settings.to_json())
    progress = _Progress(len(scenarios) * len(names))
    verdicts: list[Verdict] = []
    runs: list[dict[str, Any]] = []
    skipped_runs: list[str] = []
    complete, reason = False, ""
    try:
        for scenario in scenarios:
            outputs = []
            for name in names:
                progress.show(scenario.name, name)
                if scenario.procedure not in get_backend(name).capabilities:
                    note = (f"{scenario.name} skipped on {name}: the backend does not declare "
                            f"the {scenario.procedure!r} capability")
                    skipped_runs.append(note)
                    print(f"interchange: {note}", file=sys.stderr)
                    continue
                try:
                    out = run_one(scenario, name, segment_poses=archive is not None)
                except SimulationError as exc:
                    verdicts.append(Verdict.failed_run(scenario.name, name, str(exc)))
                    continue
                outputs.append(out)
                runs.append({"scenario": scenario.name, "backend": name, "version": out.version,
                             "settings": out.settings.to_json(),
                             "wall_time_s": out.wall_time_s, "engine_time_s": out.engine_time_s})
                if archive is not None:
                    archive.add_output(scenario, out, names)
            found = compare(scenario, outputs, budgets)
            verdicts.extend(found)
            if archive is not None:
                archive.add_verdicts(found)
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
    passed = all(v.passed for v in verdicts)
    if not complete:
        print(f"interchange: {reason}", file=sys.stderr)
        return 130
    if args.junit:
        atomic_write_bytes(args.junit, junit_xml(verdicts))
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps({
            "passed": passed, "backends": names, "skipped_backends": skipped,
            "skipped_runs": skipped_runs,
            "scenarios": [s.name for s in scenarios],
            "budgets": budgets_path, "archive": args.archive,
            "verdicts": [v.to_json() for v in verdicts]}))
    else:
        sys.stdout.write(_table(verdicts, runs))
        for note in skipped_runs:
            print(f"skipped: {note}")
        if args.archive:
            print(f"archive: {args.archive}")
    return 0 if passed else 1


def cmd_archive_info(args: argparse.Namespace) -> int:
    from conformance.archive import archive_info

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
        print(f"  {name[7:]} {meta[name]['version']}: {meta[name]['settings']}")
    print(f"  finished: {', '.join(info['finished']) or 'nothing'}")
    print(f"  inputs: {len(meta.get('inputs', {}))} (SHA-256 in metadata 'inputs'); "
          f"attachments: {', '.join(info['attachments']) or 'none'}")
    for topic, row in info["topics"].items():
        print(f"  {topic}  {row['messages']} message(s)  [{row['schema']}]")
    return 0


def cmd_archive_export(args: argparse.Namespace) -> int:
    from conformance.archive import export_trajectory

    data = export_trajectory(args.archive, args.scenario, args.backend)
    write_output(data, args.output)
    return 0
