"""The dashboard's HTML tables: the latest verdicts (filterable, margins as bars), the runs that
regressed, and the page of one run's comparison with the run before it."""

from __future__ import annotations

import html
from typing import Any

__all__ = ["verdict_table", "regressed_table", "comparison_page", "STYLE", "page", "GENERATOR"]

#: Marks a page as the dashboard's, so that rebuilding a site never replaces another directory.
GENERATOR = "<meta name=\"generator\" content=\"interchange dashboard\">"

STYLE = """
body{font-family:system-ui,sans-serif;margin:24px;color:#222;max-width:1400px}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:2em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:13px}td,th{padding:3px 8px;text-align:left;
border-bottom:1px solid #eee}th{background:#f4f4f4}td.num{text-align:right;
font-variant-numeric:tabular-nums}.bar{background:#eee;width:160px;height:12px;position:relative}
.bar span{position:absolute;left:0;top:0;height:12px}.ok{background:#4caf50}
.over{background:#e53935}.fail{color:#c62828;font-weight:600}.pass{color:#2e7d32}
.filters select{margin-right:12px}.scroll{max-height:420px;overflow:auto;
border:1px solid #ddd;display:inline-block}.scroll th{position:sticky;top:0}
.note{color:#666;font-size:13px}nav a{margin-right:14px}
"""


def page(title: str, body: str, script: str = "") -> str:
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">{GENERATOR}"
            f"<title>{html.escape(title)}</title><style>{STYLE}</style></head>"
            f"<body>{body}{script}</body></html>\n")


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.3e}"


def _options(name: str, values: list[str]) -> str:
    items = "".join(f"<option value=\"{html.escape(v)}\">{html.escape(v)}</option>"
                    for v in values)
    return (f"<label>{name} <select id=\"filter-{name}\" onchange=\"filterVerdicts()\">"
            f"<option value=\"\">all</option>{items}</select></label>")


_FILTER_SCRIPT = """<script>
function filterVerdicts(){
  const want={scenario:document.getElementById('filter-scenario').value,
    engine:document.getElementById('filter-engine').value,
    status:document.getElementById('filter-status').value};
  let shown=0;
  for(const row of document.querySelectorAll('#verdicts tbody tr')){
    const ok=Object.entries(want).every(([k,v])=>!v||row.dataset[k]===v);
    row.style.display=ok?'':'none'; if(ok) shown++;
  }
  document.getElementById('verdict-count').textContent=shown;
}
</script>"""


def verdict_table(record: dict[str, Any]) -> str:
    """The latest run's verdicts: filters by scenario, engine and status; the margin (budget −
    error) as a number and the share of the budget used as a bar (green within budget, a full
    red bar over it, where the negative margin and the ratio say by how much)."""
    rows = []
    for scenario, backend, reference, quantity, unit, error, budget, passed, _entry, reason \
            in record["verdicts"]:
        ratio = None if error is None or not budget else error / budget
        margin = None if error is None or budget is None else budget - error
        width = 0.0 if ratio is None else min(ratio, 1.0) * 100.0
        bar = (f"<div class=\"bar\" title=\"budget used: "
               f"{'-' if ratio is None else f'{ratio:.3f}'}\"><span class=\""
               f"{'ok' if passed else 'over'}\" style=\"width:{width:.1f}%\"></span></div>")
        status = "pass" if passed else "fail"
        rows.append(
            f"<tr data-scenario=\"{html.escape(scenario)}\" data-engine=\"{html.escape(backend)}\""
            f" data-status=\"{status}\"><td>{html.escape(scenario)}</td>"
            f"<td>{html.escape(backend)}</td><td>{html.escape(reference)}</td>"
            f"<td>{html.escape(quantity)}</td><td class=\"num\">{_num(error)} "
            f"{html.escape(unit)}</td><td class=\"num\">{_num(budget)}</td>"
            f"<td class=\"num\">{_num(margin)}</td>"
            f"<td class=\"num\">{'-' if ratio is None else f'{ratio:.3f}'}</td><td>{bar}</td>"
            f"<td class=\"{status}\" title=\"{html.escape(reason or '')}\">{status}</td></tr>")
    scenarios = sorted({v[0] for v in record["verdicts"]})
    engines = sorted({v[1] for v in record["verdicts"]})
    filters = (f"<div class=\"filters\">{_options('scenario', scenarios)}"
               f"{_options('engine', engines)}{_options('status', ['pass', 'fail'])}"
               f"<span class=\"note\"><span id=\"verdict-count\">{len(rows)}</span> shown</span>"
               "</div>")
    head = "".join(f"<th>{h}</th>" for h in ("scenario", "engine", "reference", "quantity",
                                             "error", "budget", "margin", "error/budget",
                                             "budget used", "verdict"))
    return (f"{filters}<div class=\"scroll\"><table id=\"verdicts\"><thead><tr>{head}</tr>"
            "</thead><tbody>" + "".join(rows) + f"</tbody></table></div>{_FILTER_SCRIPT}")


def regressed_table(items: list[tuple[int, dict[str, Any], Any]]) -> str:
    """(run number, record, comparison with its baseline) of each run that regressed."""
    if not items:
        return ("<p id=\"regressed\" class=\"note\">No run regressed against the last good run "
                "before it.</p>")
    rows = "".join(
        f"<tr><td>#{n}</td><td><a href=\"comparisons/{r['run_id']}.html\">{r['run_id']}</a></td>"
        f"<td>{html.escape(r['revision'][:12])}</td><td>{html.escape(r['time_utc'])}</td>"
        f"<td>{len(c.regressions)}</td><td>{html.escape(c.regressions[0])}</td></tr>"
        for n, r, c in items)
    return ("<table id=\"regressed\"><thead><tr><th>run</th><th>id</th><th>revision</th>"
            "<th>time (UTC)</th><th>findings</th><th>first finding</th></tr></thead><tbody>"
            f"{rows}</tbody></table>")


def _rows(headers: tuple[str, ...], rows: list[tuple[str, ...]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                   for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def comparison_page(record: dict[str, Any], previous: dict[str, Any], comparison) -> str:
    """One run against its baseline (the last good run before it): the findings, what changed
    in the inputs, the comparisons that changed status and the quantities that moved beyond
    budget."""
    data = comparison.to_json()
    findings = "".join(f"<li>{html.escape(r)}</li>" for r in comparison.regressions)
    changes = _rows(("input", "before", "this run"),
                    [(c["what"], str(c["base"]), str(c["new"])) for c in data["input_changes"]])
    verdicts = _rows(("scenario", "engine", "reference", "quantity", "status", "error before",
                      "error now", "reason"),
                     [(c["scenario"], c["backend"], c["reference"], c["quantity"], c["status"],
                       _num(c["error"]["base"]), _num(c["error"]["new"]), c["reason"] or "")
                      for c in data["verdicts"] if c["status"] != "passing"])
    drift = _rows(("scenario", "engine", "quantity", "move", "of", "budget", "why"),
                  [(d["scenario"], d["backend"], d["quantity"], _num(d["move"]),
                    _num(d["scale"]), _num(d["budget"]), d["reason"])
                   for d in data["drift"] if not d["pass"]])
    title = f"Run {record['run_id']} against {previous['run_id']}"
    body = (f"<nav><a href=\"../index.html\">← dashboard</a></nav><h1>{html.escape(title)}</h1>"
            f"<p>{html.escape(record['revision'])} at {html.escape(record['time_utc'])}, against "
            f"{html.escape(previous['revision'])} at {html.escape(previous['time_utc'])}.</p>"
            f"<h2>Findings</h2><ul id=\"findings\">{findings}</ul>"
            f"<h2>What changed in the inputs</h2>{changes}"
            f"<h2>Comparisons that changed</h2>{verdicts}"
            f"<h2>Results that moved beyond their regression budget</h2>{drift}"
            "<p class=\"note\">From the history's verdicts, scalar results and trajectory "
            "summaries (each channel's last sample and peak); <code>interchange compare "
            "BASE.mcap NEW.mcap</code> on the two archives compares every sample.</p>")
    return page(title, body)
