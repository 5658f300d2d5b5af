"""Handlers of ``interchange compare``, ``interchange history add|list`` and ``interchange
dashboard``: parse, call the library (:mod:`interchange.conformance.regression`,
:mod:`interchange.conformance.history`, :mod:`interchange.dashboard`), format."""

from __future__ import annotations

import argparse
import sys

from interchange.cli.options import check_output_path
from interchange.errors import InterchangeError, UsageError
from interchange.wire import canonical_json

__all__ = ["cmd_compare", "cmd_history_add", "cmd_history_list", "cmd_dashboard"]


def _fmt(x: float | None, digits: int = 3) -> str:
    return "-" if x is None else f"{x:.{digits}e}"


def _ratio(x: float | None) -> str:
    return "-" if x is None else f"{x:.3g}"


def _columns(rows: list[tuple[str, ...]]) -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
            for r in rows]


def _compare_text(result) -> str:
    data = result.to_json()
    lines = [f"BASE {result.base}", f"NEW  {result.new}", "", "what changed in the inputs:"]
    lines += [f"  {c['what']}: {c['base']} -> {c['new']}" for c in data["input_changes"]] \
        or ["  nothing (same revision, documents, engines and settings)"]
    runs = data["runs"]
    removed = "removed runs" + (" (expected: --allow-removed)" if result.removals_allowed
                                else " (a regression)")
    for label, items in (("new runs", runs["new"]), (removed, runs["removed"]),
                         ("skipped in BASE", runs["skipped"]["base"]),
                         ("skipped in NEW", runs["skipped"]["new"])):
        if items:
            lines.append(f"{label}: {', '.join(items)}")
    lines += ["", "verdicts (error/budget BASE -> NEW):"]
    rows = [("scenario", "backend", "reference", "quantity", "error BASE", "error NEW",
             "change", "margin BASE", "margin NEW", "ratio", "status")]
    for c in data["verdicts"]:
        ratio = c["error_over_budget"]
        rows.append((c["scenario"], c["backend"], c["reference"], c["quantity"],
                     _fmt(c["error"]["base"]), _fmt(c["error"]["new"]),
                     _fmt(c["error"]["change"], 2), _fmt(c["margin"]["base"]),
                     _fmt(c["margin"]["new"]),
                     f"{_ratio(ratio['base'])}->{_ratio(ratio['new'])}",
                     c["status"].upper() if c["regression"] else c["status"]))
    lines += ["  " + line for line in _columns(rows)]
    drifts = result.drifts
    moved = [d for d in drifts if d.move is None or d.move > 0.0 or not d.passed]
    lines += ["", f"drift of each engine's results: {len(drifts)} quantities, "
                  f"{sum(d.move == 0.0 for d in drifts)} identical, "
                  f"{sum(d.passed and (d.move or 0.0) > 0.0 for d in drifts)} moved within "
                  f"budget, {sum(not d.passed for d in drifts)} over budget"]
    if moved:
        rows = [("scenario", "backend", "quantity", "move", "of", "budget", "")]
        rows += [(d.scenario, d.backend, d.quantity, f"{_fmt(d.move)} {d.unit}".strip(),
                  _fmt(d.scale), _fmt(d.budget), "ok" if d.passed else "MOVED")
                 for d in moved]
        lines += ["  " + line for line in _columns(rows)]
    lines.append("")
    if result.regressed:
        lines.append(f"REGRESSION: {len(result.regressions)} finding(s)")
        lines += [f"  {r}" for r in result.regressions]
    else:
        lines.append("no regression")
    return "\n".join(lines) + "\n"


def cmd_compare(args: argparse.Namespace) -> int:
    from interchange.atomic_io import atomic_write_bytes
    from interchange.conformance.junit import regression_junit_xml
    from interchange.conformance.record import read_run
    from interchange.conformance.regression import compare_runs, load_regression_budgets

    if args.junit:
        check_output_path(args.junit, "--junit")
    try:  # exit 1 means a regression; inputs that cannot be compared are exit 2
        budgets = load_regression_budgets(args.budgets)
        base, new = read_run(args.base), read_run(args.new)
    except UsageError:
        raise
    except InterchangeError as exc:
        raise UsageError(f"cannot compare: {exc}") from None
    result = compare_runs(base, new, budgets, allow_removed=args.allow_removed)
    if args.junit:
        atomic_write_bytes(args.junit, regression_junit_xml(result))
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(result.to_json()))
    else:
        sys.stdout.write(_compare_text(result))
    return 1 if result.regressed else 0


def cmd_history_add(args: argparse.Namespace) -> int:
    from interchange.conformance.history import add_run

    record = add_run(args.store, args.archive, args.timings, args.time, args.accept)
    failed = sum(not row[7] for row in record["verdicts"])
    print(f"{args.store}: added run {record['run_id']} ({record['revision'][:12]} at "
          f"{record['time_utc']}): {len(record['verdicts'])} comparison(s), {failed} failed"
          + ("" if record["timings"] is not None else "; no timings (--timings)")
          + ("; accepted: the dashboard's new baseline if every verdict passed"
             if record["accepted"] else ""))
    return 0


def cmd_history_list(args: argparse.Namespace) -> int:
    from interchange.conformance.history import read_history

    history = read_history(args.store)
    rows = [{"run_id": r["run_id"], "time_utc": r["time_utc"], "revision": r["revision"],
             "complete": r["complete"], "comparisons": len(r["verdicts"]),
             "failed": sum(not v[7] for v in r["verdicts"]),
             "engines": {k: e["version"] for k, e in r["engines"].items()}}
            for r in history.records]
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps({"store": str(args.store), "runs": rows}))
        return 0
    table = [("run", "time (UTC)", "revision", "comparisons", "failed", "engines")]
    table += [(r["run_id"], r["time_utc"], r["revision"][:12], str(r["comparisons"]),
               str(r["failed"]) + ("" if r["complete"] else " (incomplete)"),
               ", ".join(f"{k} {v}" for k, v in r["engines"].items())) for r in rows]
    print("\n".join(_columns(table)))
    return 0


def cmd_dashboard(args: argparse.Namespace) -> int:
    from interchange.dashboard.site import build_site, history_from_archives

    if bool(args.store) == bool(args.archives):
        raise UsageError("give --store DIR or one or more RUN.mcap archives (not both)")
    from interchange.conformance.history import read_history
    from interchange.conformance.regression import load_regression_budgets

    budgets = load_regression_budgets(args.budgets)
    history = read_history(args.store) if args.store else history_from_archives(args.archives)
    site = build_site(history, args.output, budgets)
    print(f"{site.index}: {site.runs} run(s), {site.charts} chart(s), "
          f"{site.regressed_runs} run(s) with a regression; {site.bytes / 2**20:.1f} MiB")
    return 0
