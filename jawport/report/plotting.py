"""Plots as base64 PNG made with matplotlib's Agg canvas (no pyplot, no global figure state)."""

from __future__ import annotations

import base64
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Series:
    label: str
    x: Sequence[float]
    y: Sequence[float]
    style: str = "-"


@dataclass(frozen=True)
class Panel:
    title: str
    series: tuple[Series, ...]
    x_label: str = ""
    y_label: str = ""
    references: tuple[tuple[str, float], ...] = ()
    x_ticks: tuple[str, ...] = ()
    log_y: bool = False


@dataclass(frozen=True)
class Plot:
    """One picture of the report: ``plot_id`` is unique in the report, ``png_base64`` its image."""

    plot_id: str
    title: str
    png_base64: str


def panel_plot(plot_id: str, title: str, panels: Sequence[Panel], columns: int = 4,
               panel_width_in: float = 3.2) -> Plot:
    """A grid of panels, one legend for the figure; ``references`` draw horizontal lines."""
    from matplotlib.figure import Figure

    columns = max(1, min(columns, len(panels)))
    rows = math.ceil(len(panels) / columns)
    figure = Figure(figsize=(panel_width_in * columns, 2.6 * rows + 0.6), dpi=90, layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False).ravel()
    for axis, panel in zip(axes, panels):
        _draw_panel(axis, panel)
    for axis in axes[len(panels):]:
        axis.set_visible(False)
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        figure.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 5), fontsize=8)
    figure.suptitle(title, fontsize=10)
    return Plot(plot_id, title, _png_base64(figure))


def _draw_panel(axis, panel: Panel) -> None:
    for series in panel.series:
        axis.plot(list(series.x), list(series.y), series.style, label=series.label, linewidth=1.2)
    for label, value in panel.references:
        axis.axhline(value, color="grey", linestyle=":", linewidth=1.0)
        axis.annotate(label, (0.01, value), xycoords=("axes fraction", "data"), fontsize=7, color="grey")
    if panel.log_y:
        axis.set_yscale("log")
    if panel.x_ticks:
        axis.set_xticks(range(len(panel.x_ticks)), panel.x_ticks, rotation=90)
    axis.set_title(panel.title, fontsize=9)
    axis.set_xlabel(panel.x_label, fontsize=8)
    axis.set_ylabel(panel.y_label, fontsize=8)
    axis.tick_params(labelsize=7)
    axis.grid(True, linewidth=0.3)


def _png_base64(figure) -> str:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return base64.b64encode(buffer.getvalue()).decode("ascii")
