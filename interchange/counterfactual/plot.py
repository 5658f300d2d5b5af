"""Pictures of a counterfactual: stacked panels of series against time (s from the top of the
backswing), as a PNG (matplotlib, Agg) or a self-contained HTML page (Plotly, its JavaScript
embedded: no network at view time). Both are deterministic: the same series give the same bytes
(matplotlib writes no date into a PNG; the page's element id is fixed).

The plotting libraries are the ``plot`` extra (``pip install "interchange-golf[plot]"``); the
core never imports them.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from interchange.atomic_io import atomic_write_bytes
from interchange.errors import UsageError

__all__ = ["Trace", "Panel", "write_plot", "swing_panels", "check_plot_path", "PLOT_SUFFIXES"]

PLOT_SUFFIXES = (".png", ".html")
_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e")


@dataclass(frozen=True)
class Trace:
    label: str
    time_s: np.ndarray
    values: np.ndarray
    dashed: bool = False


@dataclass(frozen=True)
class Panel:
    title: str
    unit: str
    traces: list[Trace] = field(default_factory=list)
    #: Vertical markers (label, time s), e.g. each run's impact.
    markers: list[tuple[str, float]] = field(default_factory=list)


def swing_panels(series: Sequence[tuple[str, dict, bool]],
                 markers: Sequence[tuple[str, float]] = ()) -> list[Panel]:
    """Head speed, lead/lag, droop and twist of each (label, series, dashed): the series as
    :func:`interchange.counterfactual.ztcf.trajectory_series` gives them."""
    rows = [("clubhead (CG) speed", "m/s", "head_cg_speed_mps"),
            ("lead/lag (+ lead)", "mm", "lead_lag_mm"),
            ("droop (+ toe up)", "mm", "droop_mm"),
            ("twist (+ closing)", "deg", "twist_deg")]
    return [Panel(title, unit, [Trace(label, np.asarray(data["time_s"], float),
                                      np.asarray(data[key], float), dashed)
                                for label, data, dashed in series], list(markers))
            for title, unit, key in rows]


def check_plot_path(path: str | Path) -> str:
    """The plot's format ('.png' or '.html') from ``path``'s suffix, its library importable:
    a :class:`UsageError` otherwise, before any work is done."""
    suffix = Path(path).suffix.lower()
    if suffix not in PLOT_SUFFIXES:
        raise UsageError(f"{path}: --plot writes .png or .html (got {suffix or 'no suffix'!r})")
    library = "matplotlib" if suffix == ".png" else "plotly"
    try:
        __import__(library)
    except ImportError as exc:
        raise _missing(library, exc) from None
    return suffix


def write_plot(panels: Sequence[Panel], title: str, path: str | Path) -> Path:
    """Write the panels to ``path``: PNG or HTML by its suffix (atomically)."""
    suffix = check_plot_path(path)
    data = _png(panels, title) if suffix == ".png" else _html(panels, title)
    return atomic_write_bytes(Path(path), data)


def _missing(what: str, exc: ImportError) -> UsageError:
    return UsageError(f"--plot needs {what} ({exc}); install it with "
                      'pip install "interchange-golf[plot]"')


def _png(panels: Sequence[Panel], title: str) -> bytes:
    try:
        import matplotlib
        matplotlib.use("Agg")
        from matplotlib import pyplot as plt
    except ImportError as exc:
        raise _missing("matplotlib", exc) from None
    figure, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(9, 2.2 * len(panels) + 0.8),
                                squeeze=False)
    try:
        for ax, panel in zip(axes[:, 0], panels):
            for i, trace in enumerate(panel.traces):
                ax.plot(trace.time_s, trace.values, label=trace.label,
                        color=_COLOURS[i % len(_COLOURS)], linestyle="--" if trace.dashed else "-",
                        linewidth=1.2)
            for i, (label, t) in enumerate(panel.markers):
                ax.axvline(t, color=_COLOURS[i % len(_COLOURS)], linewidth=0.6, linestyle=":",
                           label=label)
            ax.set_ylabel(f"{panel.title}\n[{panel.unit}]", fontsize=8)
            ax.grid(True, linewidth=0.3)
            ax.legend(fontsize=7, loc="best")
        axes[-1, 0].set_xlabel("time from the top of the backswing [s]")
        figure.suptitle(title, fontsize=10)
        figure.tight_layout()
        out = io.BytesIO()
        figure.savefig(out, format="png", dpi=110, metadata={"Software": None})
        return out.getvalue()
    finally:
        plt.close(figure)


def _finite(values: np.ndarray) -> list[float | None]:
    return [float(v) if v is not None and math.isfinite(float(v)) else None for v in values]


def _html(panels: Sequence[Panel], title: str) -> bytes:
    try:
        import plotly.graph_objects as go
        from plotly.subplots import make_subplots
    except ImportError as exc:
        raise _missing("plotly", exc) from None
    figure = make_subplots(rows=len(panels), cols=1, shared_xaxes=True, vertical_spacing=0.04,
                           subplot_titles=[f"{p.title} [{p.unit}]" for p in panels])
    for row, panel in enumerate(panels, start=1):
        for i, trace in enumerate(panel.traces):
            figure.add_trace(go.Scatter(
                x=[float(t) for t in trace.time_s], y=_finite(np.asarray(trace.values, object)),
                name=trace.label, legendgroup=trace.label, showlegend=row == 1,
                line={"color": _COLOURS[i % len(_COLOURS)],
                      "dash": "dash" if trace.dashed else "solid"}), row=row, col=1)
        values = [v for trace in panel.traces for v in _finite(np.asarray(trace.values, object))
                  if v is not None]
        for i, (label, t) in enumerate(panel.markers):
            if not values:
                break
            figure.add_trace(go.Scatter(
                x=[float(t), float(t)], y=[min(values), max(values)], mode="lines", name=label,
                legendgroup=label, showlegend=row == 1, hoverinfo="name+x",
                line={"color": _COLOURS[i % len(_COLOURS)], "dash": "dot", "width": 1}),
                row=row, col=1)
    figure.update_layout(title=title, height=230 * len(panels) + 120, template="plotly_white")
    figure.update_xaxes(title_text="time from the top of the backswing [s]", row=len(panels),
                        col=1)
    page = figure.to_html(full_html=True, include_plotlyjs=True, div_id="interchange-plot")
    return page.encode("utf-8")
