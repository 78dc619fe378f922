"""Comparison figures: several runs in one figure, legible from two runs to twenty.

Every signal gets its own panel (:class:`~.traces.Panel`), and each run the colour, weight
and drawing order of :func:`~.run_styles.run_styles`, the same in every figure.

- **Overlaid** (up to ``OVERLAY_MAX`` distinct runs in every panel): the runs share each
  panel, the noisiest drawn first and thin; one legend for the figure, below its axes and
  outside them, one entry a run, then a key to the figure's other line styles.
- **Small multiples** (more): a double-column figure, each panel a grid of cells, one cell a
  run drawn over the grey range of every run (the context), titled with its name in its
  colour (darkened to WCAG AA contrast where the line's is paler); the cells share the time
  axis, and each cell's y axis spans its own run's values (the context cut at its edges),
  so a quiet run is not flattened by the noisiest. The key to the line styles is one row
  above the grid.

A linear panel whose runs' late RMS span more than a decade is drawn as |·| on a log axis
(finite differences beside an EKF: on a linear axis the EKF lies flat on zero under the
baseline's noise). A fitted bound is drawn over every run's line, so what the legend keys
is seen.

Runs that draw exactly the same thing in a panel (the shared noise n(t) of an experiment,
the path of an open loop whose observer is not in the loop) are drawn once, as one group
named for all of them. A run with nothing for a panel is not in it; a figure in which no run
draws anything has no axes, and the page leaves it out. The figure then grows until every
axes is at least ``MIN_PANEL`` (``MIN_CELL``) tall (:func:`~..figure_fit.fit_heights`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator, NullLocator

from ..decimate import band_decimate, minmax_decimate
from ..figure_fit import fit_heights, legend_above, legend_below
from ..read.runfile import RunFile
from ..style import COLUMN_WIDTH, COLUMNS_PX, PANEL_HEIGHT, readable
from .cell_grid import TITLE_PAD, place_cells
from .run_styles import FULL, RunStyle, run_styles
from .scales import Group, as_magnitudes, own_limits
from .traces import Panel

OVER_LINES = 100  # added to a fitted bound's drawing order: over every run's line
OVERLAY_MAX = 4  # distinct runs a panel overlays; more are drawn as small multiples
WIDE = 7.0  # in: a small-multiples figure, IEEE double column (7.16 in) less a margin
MIN_PANEL = 1.0  # in: the least height of an overlaid panel's axes
MIN_CELL = 0.8  # in: the least height of a small multiple's axes
CELL_HEIGHT = 0.95  # in: a small multiple's axes, as place_cells lays them
CONTEXT = "#c8c8c8"  # the grey range of every run behind each small multiple
SHARED = "#444444"  # a group of several runs that draw the same thing
BAND_ALPHA = 0.25
TICK_STEPS = [1, 2, 2.5, 5, 10]  # matplotlib's AutoLocator's: ticks at round numbers
KEYS = {  # the legend's word for each kind of trace but the runs' own lines
    "band": "5–95 % of a Monte Carlo's runs",
    "bound": r"fitted bound $m e^{-\rho t}\|\bar e(0)\|$",
    "envelope": "max |·| over a Monte Carlo's runs",
    "start": "start",
    "target": "target $z_d$",
}


def compared(
    single: Callable[[Sequence[RunFile], Sequence[str]], Figure],
    panels: Callable[[Sequence[RunFile]], list[Panel]],
) -> Callable[[Sequence[RunFile], Sequence[str]], Figure]:
    """A figure's builder: ``single`` draws one run, :func:`compare` several."""

    def build(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
        if len(runs) > 1:
            return compare(runs, names, panels(runs))
        return single(runs, names)

    build.panels = panels  # type: ignore[attr-defined]  # what page_runs.take takes
    return build


def compare(runs: Sequence[RunFile], names: Sequence[str], panels: Sequence[Panel]) -> Figure:
    """One figure of ``panels`` over ``runs`` (see the module's docstring)."""
    styles = run_styles(runs)
    filled = [(panel, groups) for panel, groups in _groups(panels, runs, names) if groups]
    filled = [as_magnitudes(panel, groups, runs) for panel, groups in filled]
    if not filled:
        return Figure(figsize=(COLUMN_WIDTH, PANEL_HEIGHT))  # nothing to draw: left out
    most = max(len(groups) for _, groups in filled)
    if most == 1 or (most <= OVERLAY_MAX and all(panel.overlay for panel, _ in filled)):
        return _overlay(filled, styles)
    drawn = {i for _, groups in filled for group in groups for i in group.members}
    return _multiples(filled, styles, len(drawn))


def _groups(
    panels: Sequence[Panel], runs: Sequence[RunFile], names: Sequence[str]
) -> list[tuple[Panel, list[Group]]]:
    """Each panel with its groups: runs that draw the same in every panel of the figure
    are one group (so a figure's panels show the same groups, in run order)."""
    traces = [[panel.traces(run) for panel in panels] for run in runs]
    members: dict[tuple, list[int]] = {}
    for i, per_panel in enumerate(traces):
        if any(per_panel):
            key = tuple(tuple(t.key() for t in panel) for panel in per_panel)
            members.setdefault(key, []).append(i)
    out = []
    for k, panel in enumerate(panels):
        groups = [
            Group(ids, traces[ids[0]][k], _label([names[i] for i in ids], len(runs)))
            for ids in members.values()
            if traces[ids[0]][k]
        ]
        out.append((panel, groups))
    return out


def _label(members: list[str], total: int) -> str:
    if len(members) == 1:
        return members[0]
    if len(members) == total:
        return "both runs (the same)" if total == 2 else f"all {total} runs (the same)"
    if len(members) <= 3:
        return ", ".join(members) + " (the same)"
    return f"{members[0]} and {len(members) - 1} more (the same)"


def _style(group: Group, styles: Sequence[RunStyle]) -> RunStyle:
    """A run's own style; a group of every run is dark grey, another group its first run's
    colour."""
    first = styles[group.members[0]]
    if len(group.members) == 1:
        return first
    colour = SHARED if len(group.members) == len(styles) else first.colour
    return RunStyle(colour, FULL, min(styles[i].zorder for i in group.members))


def _draw(ax, group: Group, style: RunStyle, columns: int) -> set[str]:
    """``group``'s traces in ``style``; returns the kinds drawn (for the legend's key)."""
    kinds = set()
    for trace in group.traces:
        kinds.add(trace.kind)
        x, y = np.asarray(trace.x), np.asarray(trace.y)
        if trace.kind == "band":
            tb, lo, hi = band_decimate(x, y, np.asarray(trace.hi), columns)
            ax.fill_between(
                tb, lo, hi, color=style.colour, alpha=BAND_ALPHA, lw=0, zorder=style.zorder - 0.1
            )
        elif trace.kind in ("line", "envelope"):
            td, yd = minmax_decimate(x, y, columns) if len(x) > 1 else (x, y)
            dashes = "-" if trace.kind == "line" else "--"
            ax.plot(td, yd, dashes, color=style.colour, lw=style.width, zorder=style.zorder,
                    label=group.label)  # fmt: skip
        elif trace.kind == "bound":  # over every run's line: two points among many
            ax.plot(x, y, ":", color=style.colour, lw=FULL, zorder=OVER_LINES + style.zorder)
        elif trace.kind == "start":
            ax.plot(x, y, "o", color=style.colour, ms=3, zorder=style.zorder + 0.5)
        elif trace.kind == "target":
            ax.plot(x, y, "x", color="k", ms=6, zorder=style.zorder + 0.5)
    return kinds


def _look(ax, panel: Panel) -> None:
    ax.set_ylabel(panel.ylabel)
    if panel.log:
        ax.set_yscale("log")
    if panel.plane:
        ax.set_aspect("equal", adjustable="datalim")


def _overlay(filled: list[tuple[Panel, list[Group]]], styles: Sequence[RunStyle]) -> Figure:
    height = COLUMN_WIDTH * 0.8 if filled[0][0].plane else PANEL_HEIGHT * len(filled) + 0.35
    fig = Figure(figsize=(COLUMN_WIDTH, height), layout="constrained")
    axes = fig.subplots(len(filled), 1, sharex=not filled[0][0].plane, squeeze=False)[:, 0]
    handles: dict[str, object] = {}
    kinds: set[str] = set()
    for ax, (panel, groups) in zip(axes, filled, strict=True):
        for group in sorted(groups, key=lambda g: _style(g, styles).zorder):
            style = _style(group, styles)
            drawn = _draw(ax, group, style, COLUMNS_PX)
            kinds |= drawn
            handles.setdefault(group.label, _handle(style, drawn))
        _look(ax, panel)
    axes[-1].set_xlabel(filled[-1][0].xlabel)
    order = sorted(handles, key=lambda label: min(_member_order(filled, label)))
    keys = [k for k in KEYS if k in kinds and k != "start"]
    legend_below(
        fig,
        [handles[label] for label in order] + [_key(k) for k in keys],
        order + [KEYS[k] for k in keys],
    )
    fit_heights(fig, MIN_PANEL)
    return fig


def _member_order(filled, label: str) -> list[int]:
    return [g.members[0] for _, groups in filled for g in groups if g.label == label]


def _handle(style: RunStyle, kinds: set[str]):
    line = Line2D([], [], color=style.colour, lw=max(style.width, FULL))
    if "band" in kinds:
        return (Patch(color=style.colour, alpha=BAND_ALPHA, lw=0), line)
    if kinds == {"envelope"}:
        return Line2D([], [], color=style.colour, ls="--", lw=FULL)
    return line


def _key(kind: str):
    if kind == "band":
        return Patch(color="k", alpha=BAND_ALPHA, lw=0)
    if kind == "target":
        return Line2D([], [], color="k", marker="x", ls="", ms=6)
    return Line2D([], [], color="k", ls={"bound": ":", "envelope": "--"}[kind], lw=0.8)


def _multiples(
    filled: list[tuple[Panel, list[Group]]], styles: Sequence[RunStyle], total: int
) -> Figure:
    most = max(len(groups) for _, groups in filled)
    cols = min(most, 3 if most <= 6 else 4)
    rows = [math.ceil(len(groups) / cols) for _, groups in filled]
    fig = Figure(figsize=(WIDE, 1.0))  # its height: place_cells, from its rows
    columns = int(COLUMNS_PX * WIDE / cols / COLUMN_WIDTH)  # as fine as a single figure's
    # A title is as wide as its text (no layout reads titles' widths): wrap it to the
    # axes' width, a cell less its tick labels, at 3.5 pt a character of 7 pt.
    wrap = int((WIDE / cols - 0.5) * 72 / 3.5)
    kinds: set[str] = set()
    bottom: dict[int, object] = {}  # column → its lowest cell
    time_cells = []
    grid: list[list] = []
    for (panel, groups), n_rows in zip(filled, rows, strict=True):
        cells = []
        context = _context(panel, groups, columns)
        for j, group in enumerate(groups):
            ax = fig.add_axes((0, 0, 1, 1))
            context(ax)
            style = _style(group, styles)
            kinds |= _draw(ax, group, style, columns)
            title = _wrapped(group.label, wrap)
            # y given: matplotlib does not move the title above top ticks (there are none),
            # a search that costs a layout pass a cell
            ax.set_title(title, color=readable(style.colour), fontsize=7, pad=TITLE_PAD, y=1.0)
            _look(ax, panel)
            if not panel.log:  # a small cell reads four ticks or so
                ax.yaxis.set_major_locator(MaxNLocator(4, steps=TICK_STEPS))
            else:  # and its decades, no ticks between them
                ax.yaxis.set_minor_locator(NullLocator())
            ax.xaxis.set_major_locator(MaxNLocator(4, steps=TICK_STEPS))
            if j % cols:  # each cell has its own y scale (own_limits): its ticks say it
                ax.set_ylabel("")
            bottom[j % cols] = ax
            cells.append(ax)
            if not panel.plane:
                own_limits(ax, group, panel.log)
        grid += [cells[r * cols : (r + 1) * cols] for r in range(n_rows)]
        if not panel.plane:
            time_cells += cells
    _same_limits(time_cells, "x")
    for ax in time_cells:
        if ax not in bottom.values():
            ax.tick_params(labelbottom=False)
    keys = [k for k in KEYS if k in kinds and k != "start"]
    key = legend_above(
        fig,
        [Patch(color=CONTEXT, lw=0)] + [_key(k) for k in keys],
        ["range of both runs" if total == 2 else f"range of all {total} runs"]
        + [KEYS[k] for k in keys],
    )
    place_cells(fig, grid, CELL_HEIGHT, key, filled[-1][0].xlabel)
    return fig


def _wrapped(label: str, width: int) -> str:
    """``label`` in lines of at most ``width`` characters, broken after a ``__`` (between a
    variant and its sweep point), a comma or a space, and within a longer name after a
    hyphen."""
    marked = label.replace("__", "__\0").replace(", ", ",\0").replace(" ", "\0")
    words = [piece for word in marked.split("\0") for piece in _hyphenated(word, width)]
    lines = [""]
    for word in words:
        sep = "" if not lines[-1] or lines[-1].endswith(("__", "-")) else " "
        if lines[-1] and len(lines[-1]) + len(sep) + len(word) > width:
            lines.append(word)
        else:
            lines[-1] += sep + word
    return "\n".join(lines)


def _hyphenated(word: str, width: int) -> list[str]:
    """A name longer than ``width`` in pieces that each end at one of its hyphens."""
    if len(word) <= width or "-" not in word:
        return [word]
    pieces = [part + "-" for part in word.split("-")]
    pieces[-1] = pieces[-1][:-1]
    return pieces


def _same_limits(cells: list, which: str) -> None:
    """The cells of a panel on one scale (as shared axes would be, without their cost:
    matplotlib's shared axes visit every sibling at every tick update)."""
    if not cells:
        return
    limits = [getattr(ax, f"get_{which}lim")() for ax in cells]
    low, high = min(lo for lo, _ in limits), max(hi for _, hi in limits)
    for ax in cells:
        getattr(ax, f"set_{which}lim")(low, high)


def _context(panel: Panel, groups: list[Group], columns: int) -> Callable[[object], None]:
    """What is drawn behind each small multiple of ``panel`` (computed once for all its
    cells): the range of every run's values, column by column (a path: every run's path,
    thinned)."""
    lines = [t for g in groups for t in g.traces if t.kind in ("line", "band", "envelope")]
    if panel.plane:
        steps = [max(1, len(t.x) // 300) for t in lines]
        thinned = [(t.x[::step], t.y[::step]) for t, step in zip(lines, steps, strict=True)]

        def paths(ax) -> None:
            for x, y in thinned:
                ax.plot(x, y, color=CONTEXT, lw=0.6, zorder=1)

        return paths
    t0 = min(float(t.x[0]) for t in lines)
    t1 = max(float(t.x[-1]) for t in lines)
    if not t1 > t0:
        return lambda ax: None
    lo, hi = np.full(columns, np.inf), np.full(columns, -np.inf)
    for t in lines:
        at = np.clip(((t.x - t0) / (t1 - t0) * columns).astype(int), 0, columns - 1)
        np.minimum.at(lo, at, t.y)
        np.maximum.at(hi, at, t.y if t.hi is None else t.hi)
    seen = np.isfinite(lo)
    centres = (t0 + (np.arange(columns) + 0.5) / columns * (t1 - t0))[seen]
    low, high = lo[seen], hi[seen]
    return lambda ax: ax.fill_between(centres, low, high, color=CONTEXT, lw=0, zorder=1)
