"""The paper's figures drawn from a Monte Carlo statistics file (``<name>-mc.mcap``).

Each panel shows one error signal over the runs: the 5–95 % band (light), the median, the
mean (dashed) and ±max |·| (dotted, thin), from the per-tick statistics of
``core/runs/montecarlo.py``. Open-loop files get Fig. 2, closed-loop ones Figs. 3–6, with the
single-run captions and the number of runs.

Lines are min/max decimated like the single-run figures. The band is thinned on the same
column grid with :func:`band_decimate`, which only ever widens it, so the decimated median
line never leaves it and every plotted point sits at a logged tick.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np
from matplotlib.figure import Figure

from .decimate import minmax_decimate
from .figures import FIGURES, FigureDef, new_figure
from .runfile import RunFile
from .style import COLUMNS_PX, RUN_COLOURS

MC_ERR = "/mc/observer/error"
MC_REG = "/mc/regulation/error"

# (topic, signal, mathtext label, unit): the fields are ``<signal>_<stat>`` on ``topic``.
MCSignal = tuple[str, str, str, str]
V_BAR: MCSignal = (MC_ERR, "v_bar", r"$\bar v$", "m/s")
W_BAR: MCSignal = (MC_ERR, "omega_bar", r"$\bar\omega$", "rad/s")
THETA_BAR: MCSignal = (MC_ERR, "theta_bar", r"$\bar\theta$", "rad")
R_V_BAR: MCSignal = (MC_ERR, "r_v_bar", r"$\bar r_v$", "1")
X_ERR: MCSignal = (MC_REG, "x_err", r"$\tilde x$", "m")
Y_ERR: MCSignal = (MC_REG, "y_err", r"$\tilde y$", "m")
THETA_ERR: MCSignal = (MC_REG, "theta_err", r"$\tilde\theta$", "rad")

BAND_ALPHA = 0.3
THIN = 0.5  # linewidth of the mean and the ±max |·| lines
MAX_GREY = "#555555"


def band_decimate(
    t: np.ndarray, lo: np.ndarray, hi: np.ndarray, columns: int = 1000
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A band (t, lo ≤ hi) thinned to ``2·columns`` points that never shrinks.

    On the column grid of :func:`~diffobs.reports.decimate.minmax_decimate`, each column
    keeps its first and last tick with the column's smallest ``lo`` and largest ``hi``,
    widened to those of the neighbouring columns: a segment of a min/max-decimated line
    joins points of two neighbouring columns, so a line that lies in the full band lies in
    the thinned one. Every point is at a logged tick and every value is one of ``lo``
    (``hi``); a short signal is returned as it is.
    """
    n = len(t)
    if n <= 2 * columns + 2:
        return t, lo, hi
    edges = np.linspace(0, n, columns + 1).astype(int)
    low = np.minimum.reduceat(lo, edges[:-1])
    high = np.maximum.reduceat(hi, edges[:-1])
    low = np.minimum(low, np.minimum(np.r_[low[:1], low[:-1]], np.r_[low[1:], low[-1:]]))
    high = np.maximum(high, np.maximum(np.r_[high[:1], high[:-1]], np.r_[high[1:], high[-1:]]))
    ticks = np.column_stack([edges[:-1], edges[1:] - 1]).ravel()  # each column's two ends
    return t[ticks], np.repeat(low, 2), np.repeat(high, 2)


def _line(ax, t, y, colour, style, label, **kwargs) -> None:
    td, yd = minmax_decimate(t, y, COLUMNS_PX)
    ax.plot(td, yd, style, color=colour, label=label, **kwargs)


def _statistics(
    ax, data: dict[str, np.ndarray], signal: str, colours: tuple[str, str, str], suffix: str
) -> None:
    """One signal of one file: band and median, mean, ±max |·| in ``colours``."""
    t = data["t"]
    band, mean, peak = colours
    tb, lo, hi = band_decimate(t, data[f"{signal}_p05"], data[f"{signal}_p95"], COLUMNS_PX)
    ax.fill_between(tb, lo, hi, color=band, alpha=BAND_ALPHA, lw=0, label="5–95 %" + suffix)
    _line(ax, t, data[f"{signal}_p50"], band, "-", "median" + suffix)
    _line(ax, t, data[f"{signal}_mean"], mean, "--", "mean" + suffix, lw=THIN)
    largest = data[f"{signal}_max_abs"]
    _line(ax, t, largest, peak, ":", "max |·|" + suffix, lw=THIN)
    _line(ax, t, -largest, peak, ":", "_−max |·|" + suffix, lw=THIN)


def _mc_panels(panels: Sequence[MCSignal]) -> Callable[[Sequence[RunFile], Sequence[str]], Figure]:
    """Stacked panels, one signal each; one file's statistics in a colour each, or several
    files overlaid in a colour per file."""

    def build(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
        fig, axes = new_figure(len(panels))
        for ax, (topic, signal, label, unit) in zip(axes, panels, strict=True):
            for r, (run, name) in enumerate(zip(runs, names, strict=True)):
                if not run.has(topic, f"{signal}_p50"):
                    continue  # e.g. a finite-difference baseline has no θ̄, r̄_v
                if len(runs) > 1:
                    colours = (RUN_COLOURS[r % len(RUN_COLOURS)],) * 3
                else:
                    colours = (RUN_COLOURS[0], RUN_COLOURS[1], MAX_GREY)
                suffix = f" {name}" if len(runs) > 1 else ""
                _statistics(ax, run.signals(topic), signal, colours, suffix)
            ax.set_ylabel(f"{label} [{unit}]")
        # the same styles in every panel: one legend, above them, covering no data
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside upper center", ncol=4)
        return fig

    return build


_SINGLE = {f.number: f for f in FIGURES}


def _like(
    number: str,
    topics: tuple[str, ...],
    panels: Sequence[MCSignal],
    needs: tuple[tuple[str, str], ...] = (),
) -> FigureDef:
    """The MC version of the single-run Fig. ``number``: its caption, a ``_mc`` key."""
    single = _SINGLE[number]
    return FigureDef(
        f"{single.key}_mc", number, single.caption, topics, _mc_panels(panels), needs=needs
    )


MC_FIGURES: tuple[FigureDef, ...] = (
    _like("2", (MC_ERR,), [V_BAR, W_BAR]),
    _like("3", (MC_REG,), [X_ERR, Y_ERR]),
    _like("4", (MC_REG,), [THETA_ERR]),
    _like("5", (MC_ERR, MC_REG), [V_BAR, W_BAR]),
    _like(
        "6",
        (MC_ERR, MC_REG),
        [THETA_BAR, R_V_BAR],
        needs=((MC_ERR, "theta_bar_p50"), (MC_ERR, "r_v_bar_p50")),
    ),
)


def mc_figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The figures every MC file can fill (open loop Fig. 2, closed loop Figs. 3–6), each
    caption ending in "— Monte Carlo over N runs"."""
    closed = all(run.has(MC_REG) for run in runs)
    counts = list(dict.fromkeys(str(run.summary.get("runs", "?")) for run in runs))
    suffix = f" — Monte Carlo over {' and '.join(counts)} runs"
    chosen = []
    for fig in MC_FIGURES:
        if not all(run.has(topic) for run in runs for topic in fig.topics):
            continue
        if not any(all(run.has(*need) for need in fig.needs) for run in runs):
            continue
        if fig.number == "2" and closed:
            continue
        chosen.append(replace(fig, caption=fig.caption + suffix))
    return chosen
