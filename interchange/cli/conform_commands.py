"""Handlers of ``interchange conform`` and ``interchange archive info|export``: parse, call the
library (:mod:`interchange.conformance.suite`, :mod:`interchange.conformance.archive`), format."""

from __future__ import annotations

import argparse
import sys

from interchange.cli.options import check_output_path, write_output
from interchange.wire import canonical_json

__all__ = ["cmd_conform", "cmd_archive_info", "cmd_archive_export", "cmd_archive_recover"]


class _Progress:
    """One self-overwriting status line on a terminal's stderr; silent otherwise."""

    def __init__(self, total: int) -> None:
        self.total, self.done = total, 0
        self.enabled = sys.stderr.isatty()

    def show(self, scenario, backend: str) -> None:
        self.done += 1
        if self.enabled:
            sys.stderr.write(f"\r\033[K  [{self.done}/{self.total}] finished {scenario.name} on "
                             f"{backend}")
            sys.stderr.flush()

    def clear(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def _names(text: str | None) -> list[str] | None:
    return None if text is None else [n.strip() for n in text.split(",") if n.strip()]


def _plan(args: argparse.Namespace):
    from interchange.conformance.suite import plan_suite

    require = (None if not args.require_backends else
               "all" if args.require_backends == "all" else _names(args.require_backends))
    plan = plan_suite(None if args.backends in (None, "all") else _names(args.backends),
                      require=require, scenarios=_names(args.scenarios) if args.scenarios else None,
                      budgets_path=args.budgets, defects=args.plant_defect or [])
    for option, name in ((args.archive, "--archive"), (args.junit, "--junit"),
                         (args.timings, "--timings")):
        if option:
            check_output_path(option, name)
    return plan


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
    from interchange.conformance.parallel import default_jobs
    from interchange.conformance.suite import run_planned

    plan = _plan(args)
    jobs = args.jobs or default_jobs()
    for row in plan.skipped_backends:
        print(f"interchange: skipping backend {row['name']}: {row['reason']} ({row['install']})",
              file=sys.stderr)
    for backend, defect in plan.defects.items():
        print(f"interchange: planted defect {defect.name} in {backend}: {defect.summary} "
              "(this run is meant to fail)", file=sys.stderr)
    progress = _Progress(sum(s.procedure in get_backend(b).capabilities
                             for s in plan.scenarios for b in plan.backends))
    try:
        result = run_planned(plan, archive_path=args.archive, junit_path=args.junit,
                             timings_path=args.timings, on_start=progress.show,
                             revision=args.revision, jobs=jobs)
    finally:
        progress.clear()
    if not result.complete:
        kept = (f"; {result.archive} is a readable archive of what finished: "
                f"{', '.join(result.archived_runs) or 'nothing'}" if result.archive else "")
        print(f"interchange: {result.stopped_because}{kept}", file=sys.stderr)
        return 130
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(result.to_json()))
    else:
        sys.stdout.write(_table(result.verdicts, result.outputs))
        for note in result.skipped_runs:
            print(f"skipped: {note}")
        if args.budget_report:
            sys.stdout.write("\n" + _usage_table(result.budget_use, plan.budgets.max_factor))
        if args.archive:
            print(f"archive: {args.archive}")
    return 0 if result.passed else 1


def cmd_archive_info(args: argparse.Namespace) -> int:
    from interchange.conformance.archive import archive_info

    info = archive_info(args.archive)
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(info))
        return 0
    status = "complete" if info["complete"] else f"INCOMPLETE ({info['reason']})"
    if info["complete"] and not info["file_finished"]:
        status += (" but the file is cut short after its data (its index is missing: "
                   f"'interchange archive recover {info['file']} -o OUT.mcap' rewrites it)")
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


def cmd_archive_recover(args: argparse.Namespace) -> int:
    from pathlib import Path

    from interchange.conformance.archive import recover_archive
    from interchange.errors import UsageError

    journal = Path(args.journal)
    output = Path(args.output) if args.output else (
        journal.with_suffix("") if journal.suffix == ".partial" else None)
    if output is None:
        raise UsageError(f"{journal}: not a journal's name (NAME.partial); give -o OUT.mcap")
    check_output_path(str(output), "-o")
    if output.exists() and not args.force:
        raise UsageError(f"{output} exists; --force replaces it, or give -o OUT.mcap")
    found = recover_archive(journal, output)
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(found))
        return 0
    state = "complete" if found["complete"] else "not complete"
    print(f"{found['archive']}: recovered from {found['journal']} ({state}): "
          f"{found['blocks']} block(s), runs finished: {', '.join(found['runs']) or 'none'}"
          + (f"; the journal ends in a damaged record ({found['stopped']})"
             if found["stopped"] and not found["stopped"].startswith("EndOfFile") else ""))
    return 0
