"""A figure's geometry as matplotlib lays it out, for the report tests: what would make it
hard to read (a legend over the data, a label past the edge, an axes squashed to a strip,
an empty axes)."""

from __future__ import annotations

import matplotlib
from diffobs.reports.read.runfile import run_label
from diffobs.reports.run_page.figure_set import figures_for
from diffobs.reports.style import PAPER_RC
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

MIN_HEIGHT_IN = 0.75  # an axes lower than this reads as a strip
SLACK_PX = 0.5  # rounding of the layout's pixel positions


def drawn(runs, key=None):
    """Every figure of ``runs`` (or the one named ``key``), drawn: [(key, figure, renderer)]."""
    names = [run_label(run, runs) for run in runs]
    out = []
    with matplotlib.rc_context(PAPER_RC):
        for definition in figures_for(runs):
            if key is not None and definition.key != key:
                continue
            fig = definition.build(runs, names)
            FigureCanvasAgg(fig).draw()
            out.append((definition.key, fig, fig.canvas.get_renderer()))
    return out


def _texts(fig: Figure):
    """Every visible, non-empty text of ``fig``: tick labels, axis labels, titles, legends,
    figure labels."""
    texts = []
    for ax in fig.axes:
        texts += _shown(ax.get_xticklabels(), ax.get_xlim(), 0)
        texts += _shown(ax.get_yticklabels(), ax.get_ylim(), 1)
        texts += [ax.xaxis.label, ax.yaxis.label, ax.title, ax._left_title, ax._right_title]
    for legend in fig.legends:
        texts += legend.get_texts()
    texts += fig.texts + [t for t in (fig._supxlabel, fig._supylabel, fig._suptitle) if t]
    return [t for t in texts if t.get_visible() and t.get_text().strip()]


def _shown(labels, limits, coordinate: int):
    """The tick labels matplotlib draws: those of ticks inside the view (the locator also
    returns one beyond each end, whose label is kept but never drawn)."""
    low, high = sorted(limits)
    span = 1e-9 * (high - low)
    return [t for t in labels if low - span <= t.get_position()[coordinate] <= high + span]


def problems(fig: Figure, renderer) -> list[str]:
    """What makes ``fig`` hard to read: a legend over an axes, a text past the figure's
    edge, an axes squashed to a strip, an axes with nothing in it."""
    found = []
    boxes = [(ax, ax.get_window_extent(renderer)) for ax in fig.axes]
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for _ax, axes_box in boxes:
            overlap_w = min(box.x1, axes_box.x1) - max(box.x0, axes_box.x0)
            overlap_h = min(box.y1, axes_box.y1) - max(box.y0, axes_box.y0)
            if overlap_w > SLACK_PX and overlap_h > SLACK_PX:
                found.append(f"legend {legend.get_texts()[0].get_text()!r} over an axes")
    edge = fig.bbox
    for text in _texts(fig):
        box = text.get_window_extent(renderer)
        if (
            box.x0 < edge.x0 - SLACK_PX
            or box.y0 < edge.y0 - SLACK_PX
            or box.x1 > edge.x1 + SLACK_PX
            or box.y1 > edge.y1 + SLACK_PX
        ):
            found.append(f"text {text.get_text()!r} clipped at {box} (figure {edge})")
    for ax, box in boxes:
        if box.height / fig.dpi < MIN_HEIGHT_IN:
            found.append(f"axes {ax.get_ylabel()!r} {box.height / fig.dpi:.2f} in tall")
        if not ax.has_data():
            found.append(f"axes {ax.get_ylabel()!r} is empty")
    if not fig.axes:
        found.append("no axes")
    return found
