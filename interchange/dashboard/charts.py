"""The dashboard's Plotly figures, as HTML fragments: every comparison's error/budget ratio across
runs (one figure per scenario), each engine's wall time per simulated second across runs, and the
latest run's trajectories. Each fragment is a ``<div class="chart">`` whose ``data-traces``
attribute says how many traces it must draw (the browser test checks it)."""

from __future__ import annotations

import html
from typing import Any

from interchange.errors import UsageError

__all__ = ["require_plotly", "ratio_figure", "speed_figure", "trajectory_figure", "ENGINE_COLOURS",
           "Chart"]

ENGINE_COLOURS = {"mujoco": "#1f77b4", "drake": "#d62728", "dart": "#2ca02c",
                  "pybullet": "#9467bd", "opensim": "#ff7f0e"}
_OTHER = ("#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")


def require_plotly() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError as exc:
        raise UsageError(f"the dashboard needs plotly (pip install 'interchange-golf[plot]'): "
                         f"{exc}") from None
    return go


def _colour(engine: str, i: int) -> str:
    return ENGINE_COLOURS.get(engine, _OTHER[i % len(_OTHER)])


class Chart:
    """A figure rendered into the page (the first one carries plotly.js)."""

    def __init__(self, figure: Any, div_id: str, title: str) -> None:
        self.figure, self.div_id, self.title = figure, div_id, title

    def html(self, include_plotlyjs: bool) -> str:
        inner = self.figure.to_html(full_html=False, include_plotlyjs=include_plotlyjs,
                                    div_id=self.div_id, config={"displaylogo": False})
        return (f"<div class=\"chart\" data-chart=\"{html.escape(self.div_id)}\" "
                f"data-traces=\"{len(self.figure.data)}\">{inner}</div>")


def _hover(records: list[dict[str, Any]]) -> list[str]:
    """Each run's revision for the hover (10 hex digits: the one string every point repeats,
    so kept short; the run's time is in the tables)."""
    return [r["revision"][:10] for r in records]


def _plotted(x: float | None) -> float | None:
    """Four significant digits: what a chart can show, and a quarter of the page's bytes."""
    return None if x is None else float(f"{x:.4g}")


_HOVER = "run #%{x} · %{customdata}<br>%{fullData.name}: %{y:.3g}<extra></extra>"


def ratio_figure(scenario: str, records: list[dict[str, Any]], regressed: dict[int, str]
                 ) -> Chart:
    """Error/budget of each of ``scenario``'s comparisons across ``records`` (oldest first);
    ``regressed`` maps a run number (1-based) to its comparison page, marked and linked."""
    go = require_plotly()
    tables = [{(v[1], v[2], v[3]): v for v in r["verdicts"] if v[0] == scenario}
              for r in records]
    keys = list(dict.fromkeys(k for table in tables for k in table))
    figure = go.Figure()
    runs = list(range(1, len(records) + 1))
    for i, (backend, reference, quantity) in enumerate(keys):
        ys = []
        for table in tables:
            found = table.get((backend, reference, quantity))
            ratio = None if found is None or found[5] is None or not found[6] \
                else found[5] / found[6]
            ys.append(_plotted(ratio) if ratio is None or ratio > 0 else None)   # log axis
        figure.add_trace(go.Scatter(
            x=runs, y=ys, mode="lines+markers", name=f"{backend} vs {reference}: {quantity}",
            legendgroup=backend, customdata=_hover(records), hovertemplate=_HOVER,
            line={"color": _colour(backend, i), "width": 1}, marker={"size": 4}))
    figure.add_hline(y=1.0, line={"color": "#c62828", "dash": "dash"})
    # on a log axis an annotation's y is log10 of the value: 0 is the budget line
    figure.add_annotation(x=0, xref="paper", y=0.0, yref="y", text="budget", showarrow=False,
                          xanchor="left", yanchor="bottom", font={"color": "#c62828"})
    for run, link in sorted(regressed.items()):
        figure.add_vline(x=run, line={"color": "#c62828", "width": 1, "dash": "dot"})
        figure.add_annotation(x=run, y=1.0, yref="paper", showarrow=False, yanchor="bottom",
                              text=f"<a href=\"{link}\">regressed</a>",
                              font={"color": "#c62828", "size": 10})
    figure.update_xaxes(tickformat="d")
    figure.update_layout(title=f"{scenario}: error/budget per comparison",
                         xaxis_title="run (oldest first)", yaxis_title="error / budget",
                         yaxis_type="log", template="plotly_white", height=420,
                         legend={"font": {"size": 9}}, margin={"t": 60, "r": 20})
    return Chart(figure, f"ratio-{scenario}", scenario)


def speed_figure(records: list[dict[str, Any]]) -> Chart:
    """Each engine's wall time per simulated second (the whole run: building, settling,
    stepping), per dynamic scenario, across the runs that carry timings (an asv-style
    benchmark trend)."""
    go = require_plotly()
    series: dict[tuple[str, str], dict[int, float]] = {}
    for n, r in enumerate(records, start=1):
        for t in r["timings"] or []:
            if t["simulated_s"]:
                series.setdefault((t["backend"], t["scenario"]), {})[n] = \
                    _plotted(t["wall_time_s"] / t["simulated_s"])
    figure = go.Figure()
    runs = list(range(1, len(records) + 1))
    hover = _hover(records)
    for i, ((backend, scenario), values) in enumerate(sorted(series.items())):
        figure.add_trace(go.Scatter(
            x=runs, y=[values.get(n) for n in runs], mode="lines+markers",
            name=f"{backend}: {scenario}", legendgroup=backend, customdata=hover,
            hovertemplate=_HOVER.replace("%{y:.3g}", "%{y:.3g} s per simulated s"),
            line={"color": _colour(backend, i), "width": 1}, marker={"size": 4},
            connectgaps=False))
    figure.update_xaxes(tickformat="d")
    figure.update_layout(title="Wall time per simulated second",
                         xaxis_title="run (oldest first)",
                         yaxis_title="wall s / simulated s", yaxis_type="log",
                         template="plotly_white", height=420, legend={"font": {"size": 9}})
    return Chart(figure, "speed", "speed")


_PANELS = (("head_speed_m_s", "head speed [m/s]", 1.0), ("lead_lag_m", "lead/lag [mm]", 1e3),
           ("droop_m", "droop [mm]", 1e3), ("twist_rad", "twist [deg]", 57.29577951308232))


def trajectory_figure(scenario: str, runs: dict[str, dict[str, list[float]]]) -> Chart:
    """The latest run's trajectories of ``scenario``: head speed, lead/lag, droop and twist,
    one colour per engine, overlaid."""
    go = require_plotly()
    from plotly.subplots import make_subplots

    figure = make_subplots(rows=len(_PANELS), cols=1, shared_xaxes=True,
                           vertical_spacing=0.04, subplot_titles=[p[1] for p in _PANELS])
    for i, (backend, channels) in enumerate(sorted(runs.items())):
        for row, (name, _label, factor) in enumerate(_PANELS, start=1):
            figure.add_trace(go.Scatter(
                x=channels["time_s"], y=[x * factor for x in channels[name]], mode="lines",
                name=backend, legendgroup=backend, showlegend=row == 1,
                line={"color": _colour(backend, i), "width": 1.5}), row=row, col=1)
    figure.update_xaxes(title_text="time [s]", row=len(_PANELS), col=1)
    figure.update_layout(title=f"{scenario}: latest run, every engine", template="plotly_white",
                         height=760, margin={"t": 70})
    return Chart(figure, f"trajectory-{scenario}", scenario)
