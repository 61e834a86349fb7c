"""Plots as base64 PNG made with matplotlib's Agg canvas (no pyplot, no global figure state)."""

from __future__ import annotations

import base64
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class Series:
    label: str
    x: Sequence[float] | np.ndarray
    y: Sequence[float] | np.ndarray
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
    legend: bool = False  # a legend in the panel (its series differ from the figure's other panels)


@dataclass(frozen=True)
class Plot:
    """One picture of the report: ``plot_id`` is unique in the report, ``image_base64`` its image in
    ``image_format`` (``png``, or ``gif`` for an animation)."""

    plot_id: str
    title: str
    image_base64: str
    image_format: str = "png"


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
    if handles and not panels[0].legend:
        figure.legend(handles, labels, loc="outside lower center", fontsize=LEGEND_FONT_SIZE,
                      ncols=legend_columns(labels, panel_width_in * columns))
    figure.suptitle(title, fontsize=10)
    return figure_plot(plot_id, title, figure)


LEGEND_FONT_SIZE = 8
# Width of one legend character at LEGEND_FONT_SIZE (in), and of an entry's line sample and gaps.
LEGEND_CHARACTER_IN = 0.075
LEGEND_ENTRY_IN = 0.6
MAX_LEGEND_COLUMNS = 5


def legend_columns(labels: Sequence[str], width_in: float) -> int:
    """The most legend columns (at most :data:`MAX_LEGEND_COLUMNS`) whose rows fit the figure's width,
    the widest label setting every column's width, so that no entry is cut off at the edges."""
    widest = max(len(label) for label in labels) * LEGEND_CHARACTER_IN + LEGEND_ENTRY_IN
    return max(1, min(len(labels), MAX_LEGEND_COLUMNS, int(width_in // widest)))


PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2")
LINE_STYLES = ("-", "--", ":", "-.")
MARKERS = ("o", "s", "^", "v", "D", "x", "+", "*")
MARKS_PER_CURVE = 8
MARKER_CODES = frozenset("o.,sv^<>Dd*xX+pPh")


def series_style(series: Series, index: int, count: int, points: int) -> dict:
    """Matplotlib keywords that tell ``series`` apart from the others of its panel, even where they coincide:
    the first curve wide and light, the others thinner on top, each with its own marker placed between
    the other curves' markers; the series' own colour and line style when it gives them."""
    line = next((d for d in ("--", "-.", ":", "-") if d in series.style), None)
    rest = series.style.replace(line, "", 1) if line else series.style
    colour = next((c for c in rest if c in "bgrcmyk"), None)
    marker = next((m for m in rest if m in MARKER_CODES), None)
    keywords: dict[str, object] = {"color": colour or PALETTE[index % len(PALETTE)],
                "linestyle": line or ("" if marker else LINE_STYLES[(index // len(PALETTE)) % len(LINE_STYLES)])}
    if marker:
        return {**keywords, "marker": marker, "markersize": 5}
    if count == 1:
        return {**keywords, "linewidth": 1.4}
    step = max(points // MARKS_PER_CURVE, count)
    keywords.update(marker=MARKERS[index % len(MARKERS)], markersize=4, markevery=(index * step // count, step),
                    markerfacecolor="none")
    if index == 0:
        return {**keywords, "linewidth": 3.0, "alpha": 0.45}
    return {**keywords, "linewidth": 1.2}


def _draw_panel(axis, panel: Panel) -> None:
    for index, series in enumerate(panel.series):
        x, y = list(series.x), list(series.y)
        axis.plot(x, y, label=series.label, **series_style(series, index, len(panel.series), len(x)))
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
    if panel.legend:
        axis.legend(fontsize=6, ncols=2, loc="best")


def figure_png(figure) -> bytes:
    """A matplotlib figure as PNG bytes."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()


def image_base64(image: bytes) -> str:
    """An image's bytes as the base64 text a :class:`Plot` holds."""
    return base64.b64encode(image).decode("ascii")


def figure_plot(plot_id: str, title: str, figure) -> Plot:
    """A matplotlib figure as a PNG :class:`Plot`."""
    return Plot(plot_id, title, image_base64(figure_png(figure)))
