"""Fitting a figure to what it holds: legends outside the axes, axes never squashed.

matplotlib's constrained layout makes room for a figure legend placed ``"outside"``
(``fig.legend(loc="outside lower center")``) and for every label, but it does so inside the
figure's fixed size: a long legend shrinks the axes instead. :func:`fit_heights` grows the
figure until every axes is at least a given height, the legend and labels keeping their
room.
"""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.figure import Figure

LONG_LABEL = 24  # characters: past this a legend below a single-column figure is one column


def legend_below(fig: Figure, handles: Sequence, labels: Sequence[str]) -> None:
    """One legend for the figure, below its axes and outside them."""
    if not handles:
        return
    ncols = 1 if len(labels) < 2 or max(len(label) for label in labels) > LONG_LABEL else 2
    if fig.get_figwidth() > 5:  # a double-column figure has room for more
        ncols = min(len(labels), 2 * ncols)
    fig.legend(list(handles), list(labels), loc="outside lower center", ncols=ncols)


def legend_above(fig: Figure, handles: Sequence, labels: Sequence[str]):
    """A key to the figure's line styles, above its axes and outside them, in one row (the
    legend, None without handles)."""
    if handles:
        return fig.legend(
            list(handles),
            list(labels),
            loc="outside upper center",
            ncols=len(labels),
            columnspacing=2.0,
        )
    return None


def axes_heights(fig: Figure) -> list[float]:
    """Every axes' height in inches, as the figure's layout places it."""
    fig.get_layout_engine().execute(fig)
    return [ax.get_position().height * fig.get_figheight() for ax in fig.axes]


def fit_heights(fig: Figure, minimum: float, tries: int = 4) -> None:
    """Grow ``fig`` until its lowest axes is at least ``minimum`` inches tall, then keep
    that layout (saving the figure does not lay it out again: with forty axes, each
    layout costs seconds)."""
    for _ in range(tries):
        heights = axes_heights(fig)
        if not heights or min(heights) >= minimum:
            break
        rows = len({round(ax.get_position().y0, 3) for ax in fig.axes})
        fig.set_figheight(fig.get_figheight() + 1.05 * rows * (minimum - min(heights)))
    else:
        axes_heights(fig)
    fig.set_layout_engine(None)  # laid out: saving it draws it once (no engine, no pass)
