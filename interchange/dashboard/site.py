"""Assemble the dashboard site of a history (``interchange dashboard``).

The site is a directory: ``index.html`` (Plotly's JavaScript embedded once, so nothing is
fetched when it is viewed, from a web server or from disk) and ``comparisons/RUN.html``, one
page per run that regressed against the run before it. ``index.html`` holds, in order: the
latest run's verdicts (filterable; error/budget as bars), the runs that regressed (linked to
their comparison pages), every comparison's error/budget ratio across runs (one chart per
scenario, the regressed runs marked and linked), each engine's wall time per simulated second
across runs, and the latest run's trajectories (head speed, lead/lag, droop,
twist, every engine overlaid). The same history gives the same bytes.
"""

from __future__ import annotations

import html
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from interchange.conformance.history import History, as_run_record, latest_trajectories, record_of
from interchange.conformance.record import read_run
from interchange.conformance.regression import (
    RegressionBudgets,
    compare_runs,
    load_regression_budgets,
)
from interchange.conformance.timings import file_sha256
from interchange.dashboard.charts import (
    ratio_figure,
    require_plotly,
    speed_figure,
    trajectory_figure,
)
from interchange.dashboard.tables import (
    GENERATOR,
    comparison_page,
    page,
    regressed_table,
    verdict_table,
)
from interchange.errors import InterchangeError, UsageError

__all__ = ["Site", "build_site", "history_from_archives", "regressions_between_runs"]


@dataclass(frozen=True)
class Site:
    """What was written: the index page, the number of runs, charts and regressed runs, and
    the site's total size."""

    index: Path
    runs: int
    charts: int
    regressed_runs: int
    bytes: int


def history_from_archives(paths: list[str]) -> History:
    """A history of archives given in order (oldest first; no wall times, no dates: the runs
    are numbered in the order given)."""
    records, last = [], None
    for n, path in enumerate(paths, start=1):
        last = read_run(path)
        records.append(record_of(last, file_sha256(path), f"archive {n}", None))
    trajectories = latest_trajectories(last, records[-1]["run_id"]) if last else None
    return History(Path(paths[0]).parent, records, trajectories,
                   tuple(Path(p) for p in paths))


def _good(record: dict[str, Any]) -> bool:
    return record["complete"] and all(v[7] for v in record["verdicts"])


def regressions_between_runs(records: list[dict[str, Any]],
                             budgets: RegressionBudgets | None = None
                             ) -> list[tuple[int, dict[str, Any], dict[str, Any], Any]]:
    """(run number, record, baseline record, comparison) for every run that regressed against
    its baseline: the last good run before it, by the rule CI promotes a run with, judged here
    on the history's summaries rather than every sample, and within one history (a pull
    request's store holds its own runs). Good: complete, every comparison within budget, and
    not regressed against its own baseline unless accepted (``history add --accept``, CI's
    rebaseline). A run that returns to the good state after a bad one is therefore not
    flagged, and after an accepted change the runs that agree with it are not flagged either.
    Verdicts, scalar results and the trajectories' summaries (the history keeps no samples)."""
    budgets = budgets or load_regression_budgets()
    found = []
    baseline = None
    runs = [as_run_record(r) for r in records]   # each converted once, not once per use
    for n, record in enumerate(records):
        regressed = False
        if baseline is not None:
            comparison = compare_runs(runs[baseline], runs[n], budgets)
            if comparison.regressed:
                found.append((n + 1, record, records[baseline], comparison))
                regressed = True
        if _good(record) and (not regressed or record.get("accepted")):
            baseline = n
    return found


def _summary(record: dict[str, Any]) -> str:
    failed = sum(not v[7] for v in record["verdicts"])
    engines = ", ".join(f"{k} {e['version']}" for k, e in sorted(record["engines"].items()))
    state = "complete" if record["complete"] else f"INCOMPLETE ({record['reason']})"
    return (f"<p id=\"latest\">Latest run <b>{record['run_id']}</b>: revision "
            f"<code>{html.escape(record['revision'])}</code>, {html.escape(record['time_utc'])}, "
            f"interchange {html.escape(record['version'])}; {html.escape(engines)}; {state}; "
            f"<b>{len(record['verdicts']) - failed}</b> of {len(record['verdicts'])} comparisons "
            f"within budget, <b class=\"{'fail' if failed else 'pass'}\">{failed}</b> failed.</p>")


def _is_site(directory: Path) -> bool:
    index = directory / "index.html"
    try:
        with index.open("r", encoding="utf-8") as stream:
            return GENERATOR in stream.read(4096)
    except (OSError, UnicodeDecodeError):
        return False


def build_site(history: History, output: str | Path,
               budgets: RegressionBudgets | None = None) -> Site:
    """Write the site of ``history`` into the directory ``output``: built beside it and moved
    into place (the old site is renamed away first, so a reader sees the old site, none for an
    instant, or the new one, never half of one). ``budgets``: the regression budgets the runs
    are judged with (default: the bundled ones)."""
    require_plotly()
    records = history.records
    if not records:
        raise InterchangeError(f"{history.store}: the history holds no run")
    output = Path(output)
    if output.exists() and not output.is_dir():
        raise UsageError(f"{output}: -o names a file; the dashboard is a directory")
    if not output.resolve().parent.is_dir():
        raise UsageError(f"{output}: directory {output.parent} does not exist")
    for source in history.inputs:
        where = source.resolve()
        if output.resolve() == where or output.resolve() in where.parents:
            raise UsageError(f"{output}: {source}, an input of this dashboard, is inside it; a "
                             "rebuilt site replaces the whole directory")
    if output.is_dir() and any(output.iterdir()) and not _is_site(output):
        raise UsageError(f"{output}: a directory that is not a dashboard site (no index.html "
                         "written by interchange dashboard); give a new or empty directory")
    regressed = regressions_between_runs(records, budgets)
    links = {n: f"comparisons/{r['run_id']}.html" for n, r, _p, _c in regressed}
    latest = records[-1]
    scenarios = list(dict.fromkeys(v[0] for r in records for v in r["verdicts"]))
    charts = [ratio_figure(s, records, links) for s in scenarios]
    speed = speed_figure(records)
    trajectories = history.trajectories
    plotted: dict[str, dict[str, Any]] = {}
    if trajectories is not None and trajectories.get("run_id") == latest["run_id"]:
        for key, channels in trajectories["runs"].items():
            scenario, backend = key.split("/", 1)
            plotted.setdefault(scenario, {})[backend] = channels
    traj_charts = [trajectory_figure(s, runs) for s, runs in plotted.items()]
    parts = [f"<h1>interchange conformance: {len(records)} run(s)</h1>",
             "<nav><a href=\"#verdicts-section\">verdicts</a><a href=\"#regressed-section\">"
             "regressions</a><a href=\"#trends\">error/budget trends</a><a href=\"#speed-section"
             "\">engine speed</a><a href=\"#trajectories\">latest trajectories</a></nav>",
             _summary(latest),
             "<h2 id=\"verdicts-section\">Latest verdicts</h2>", verdict_table(latest),
             "<h2 id=\"regressed-section\">Runs that regressed against the last good run</h2>",
             regressed_table([(n, r, c) for n, r, _p, c in regressed]),
             "<h2 id=\"trends\">Error/budget of every comparison across runs</h2>",
             "<p class=\"note\">1 is the budget; hover for the revision; dotted red lines mark "
             "the runs that regressed (click 'regressed').</p>"]
    shown = charts + ([speed] if speed.figure.data else []) + traj_charts
    html_of = {id(c): c.html(include_plotlyjs=(i == 0)) for i, c in enumerate(shown)}
    parts += [html_of[id(c)] for c in charts]
    parts += ["<h2 id=\"speed-section\">Engine speed across runs</h2>",
              "<p class=\"note\">Each run's wall time (building the plant, settling, stepping) "
              "per simulated second, from its <code>conform --timings</code> (runs without "
              "timings are gaps).</p>", html_of[id(speed)] if speed.figure.data else
              "<p class=\"note\" id=\"speed\">No run of this history has timings "
              "(interchange history add --timings).</p>"]
    parts += ["<h2 id=\"trajectories\">Latest run's trajectories</h2>"]
    parts += [html_of[id(c)] for c in traj_charts] or [
        "<p class=\"note\">No trajectories of the latest run in this history.</p>"]
    index_html = page("interchange conformance dashboard", "".join(parts))
    output.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{output.name}.", dir=output.resolve().parent))
    umask = os.umask(0)
    os.umask(umask)
    staging.chmod(0o777 & ~umask)   # mkdtemp's 0700 would hide the site from a web server
    try:
        (staging / "comparisons").mkdir()
        for _n, record, previous, comparison in regressed:
            (staging / "comparisons" / f"{record['run_id']}.html").write_text(
                comparison_page(record, previous, comparison), encoding="utf-8")
        (staging / "index.html").write_text(index_html, encoding="utf-8")
        size = sum(p.stat().st_size for p in staging.rglob("*") if p.is_file())
        if output.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{output.name}.old.",
                                        dir=output.resolve().parent))
            output.rename(old / "site")
            staging.rename(output)
            shutil.rmtree(old)
        else:
            staging.rename(output)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return Site(output / "index.html", len(records), len(shown), len(regressed), size)
