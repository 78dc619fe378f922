"""Small multiples placed by hand, from what each cell's texts measure.

Constrained layout finds each axes' room by asking it for its tight box, which updates and
measures every tick of every cell; with fifty cells one pass costs as much as drawing the
figure, and saving it draws every tick again. A grid of cells needs less:

- a column is as wide on its left as its widest y tick labels (the first column, and any
  cell with a y label, that label too);
- a row is as tall above as its tallest title and y offset text (``×10⁻³``), and below as
  its x tick labels where a cell shows them.

:func:`place_cells` measures those texts (the strings the axes' locators and formatters
will make of their limits, their sizes from the font, as matplotlib lays them) and places
every cell, the key above the grid and the x label below it; the figure's height follows
from the rows, each cell ``height`` inches tall.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Sequence

from matplotlib import rcParams
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.text import Text

GAP = 5.0  # pt: between a cell's right edge and the next column's tick labels
ROW_GAP = 3.0  # pt: between a row's lowest text and the next row's titles
EDGE = 3.0  # pt: the figure's margin around the grid
POWER = re.compile(r"\$\\mathdefault\{(?P<base>[^{}^]*)\^\{(?P<exponent>[^{}]*)\}\}\$")
SUPERSCRIPT = 0.7  # mathtext's superscript size, of the text's (its SHRINK_FACTOR)
TITLE_PAD = 2.0  # pt: between a cell and its title (the cells' ``set_title(pad=...)``)


def place_cells(
    fig: Figure, grid: Sequence[Sequence[object | None]], height: float, key=None, xlabel: str = ""
) -> None:
    """Place the axes of ``grid`` (rows of cells, ``None`` where a row ends early), each
    ``height`` inches tall, in ``fig``'s width; ``key`` (a figure legend) above the grid and
    ``xlabel`` below it. Sets the figure's height; no layout engine is left on it."""
    fig.set_layout_engine("none")
    cols = max(len(row) for row in grid)
    y_ticks = {ax: _tick_labels(ax.yaxis) for row in grid for ax in row if ax is not None}
    left = [0.0] * cols
    for row in grid:
        for c, ax in enumerate(row):
            if ax is not None:
                left[c] = max(left[c], _left(ax, y_ticks[ax][0]))
    raised = {ax: _offset_room(offset) for ax, (_, offset) in y_ticks.items()}
    tops = [max((_top(ax) + raised[ax] for ax in row if ax is not None), default=0.0)
            for row in grid]  # fmt: skip
    bottoms = [ROW_GAP + max((_bottom(ax) for ax in row if ax is not None), default=0.0)
               for row in grid]  # fmt: skip
    key_height = _legend_height(key) + EDGE if key is not None else 0.0
    label_size = rcParams["axes.labelsize"]
    label_height = _text(xlabel, label_size)[1] + EDGE if xlabel else 0.0

    width = fig.get_figwidth() * 72
    cell_w = (width - 2 * EDGE - sum(left) - cols * GAP) / cols
    cell_h = height * 72
    total = 2 * EDGE + key_height + label_height + sum(tops) + sum(bottoms) + len(grid) * cell_h
    fig.set_figheight(total / 72)

    x = [EDGE + left[0]]
    for c in range(1, cols):
        x.append(x[-1] + cell_w + GAP + left[c])
    y = total - EDGE - key_height  # pt from the bottom: the top of the first row's titles
    for row, top, bottom in zip(grid, tops, bottoms, strict=True):
        y -= top + cell_h
        for c, ax in enumerate(row):
            if ax is not None:
                ax.set_position([x[c] / width, y / total, cell_w / width, cell_h / total])
                if raised[ax]:  # the title above the offset text
                    ax.title.set_y(1.0 + raised[ax] / cell_h)
        y -= bottom
    if key is not None:
        key.set_loc("upper center")
        key.set_bbox_to_anchor((0.5, 1 - EDGE / total), transform=fig.transFigure)
    if xlabel:
        fig.supxlabel(xlabel, y=EDGE / total, va="bottom", fontsize=label_size)


def _text(text: str, size: float | str) -> tuple[float, float]:
    """Width and height in points of ``text`` (lines, mathtext) at ``size`` in the rc's
    font. Cells repeat their labels (``10⁻³``): each is measured once a font."""
    font = tuple(str(rcParams[k]) for k in ("font.family", "font.serif", "mathtext.fontset"))
    return _measured(text, size, font)


@functools.lru_cache(maxsize=1024)
def _measured(text: str, size: float | str, font: tuple[str, ...]) -> tuple[float, float]:
    """:func:`_text` of the font the rc named ``font`` (part of the key, not read here):
    the box matplotlib lays ``text`` out in, lines and all, at 72 dpi (points)."""
    box = Text(0, 0, text, fontsize=size, figure=_points()[0]).get_window_extent(_points()[1])
    return box.width, box.height


@functools.cache
def _points() -> tuple[Figure, RendererAgg]:
    """A figure and a renderer at 72 dpi, whose pixels are points, to measure text in."""
    return Figure(dpi=72), RendererAgg(1, 1, 72)


def _label_width(label: str, size: float | str) -> float:
    """Points wide a tick label is: a log axis' power of ten (``$\\mathdefault{10^{-4}}$``,
    as ``LogFormatterSciNotation`` writes it) as its base at ``size`` and its exponent at
    mathtext's superscript size (0.7 of it), without a mathtext parse (each costs more
    than the rest of a cell's layout, and the drawing parses it again); any other text as
    :func:`_text` measures it."""
    power = POWER.fullmatch(label)
    if power is None:
        return _text(label, size)[0]
    points = FontProperties(size=size).get_size_in_points()
    base, exponent = (power[k].replace("-", "\N{MINUS SIGN}") for k in ("base", "exponent"))
    return _text(base, points)[0] + _text(exponent, SUPERSCRIPT * points)[0]


def _tick_labels(axis) -> tuple[list[str], str]:
    """The labels ``axis`` will draw at its limits (major and minor), and its offset text."""
    low, high = sorted(axis.get_view_interval())
    labels: list[str] = []
    offset = ""
    for locator, formatter in (
        (axis.get_major_locator(), axis.get_major_formatter()),
        (axis.get_minor_locator(), axis.get_minor_formatter()),
    ):
        span = (high - low) * 1e-10
        locs = [v for v in locator() if low - span <= v <= high + span]
        labels += [s for s in formatter.format_ticks(locs) if s]
        offset = offset or (formatter.get_offset() if hasattr(formatter, "get_offset") else "")
    return labels, offset


def _ticks_out(which: str) -> float:
    """Points a tick and its pad take outside the axes."""
    out = rcParams[f"{which}tick.direction"] in ("out", "inout")
    size = rcParams[f"{which}tick.major.size"] if out else 0.0
    return size + rcParams[f"{which}tick.major.pad"]


def _left(ax, labels: list[str]) -> float:
    """Points left of ``ax``'s frame its y tick ``labels`` (if drawn) and y label take."""
    if not ax.yaxis.get_tick_params()["labelleft"]:
        labels = []
    size = rcParams["ytick.labelsize"]
    room = max((_label_width(s, size) for s in labels), default=0.0) + _ticks_out("y")
    ylabel = ax.get_ylabel()
    if ylabel:
        room += _text(ylabel, ax.yaxis.label.get_fontsize())[1] + rcParams["axes.labelpad"]
    return room


def _top(ax) -> float:
    """Points above ``ax``'s frame its title takes (at its pad)."""
    title = ax.title
    return _text(title.get_text(), title.get_fontsize())[1] + TITLE_PAD


def _offset_room(offset: str) -> float:
    """Points a y axis' ``offset`` text takes above its frame, 0 without one."""
    return _text(offset, rcParams["ytick.labelsize"])[1] + 2.0 if offset else 0.0


def _bottom(ax) -> float:
    """Points below ``ax``'s frame its x tick labels take (a tick's length if none)."""
    if not ax.xaxis.get_tick_params()["labelbottom"]:
        return _ticks_out("x")
    labels, offset = _tick_labels(ax.xaxis)
    size = rcParams["xtick.labelsize"]
    room = max((_text(s, size)[1] for s in labels), default=0.0) + _ticks_out("x")
    return room + (_text(offset, size)[1] if offset else 0.0)


def _legend_height(legend) -> float:
    """Points a one-row figure legend takes (its text, handles and padding)."""
    size = legend.prop.get_size_in_points()
    texts = [t.get_text() for t in legend.get_texts()] or [" "]
    text = max(_text(t, size)[1] for t in texts)
    return max(text, legend.handleheight * size) + 2 * legend.borderpad * size
