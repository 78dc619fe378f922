"""A Monte Carlo's runs one by one: how each run's late error is spread, and what it
depends on.

The statistics file records, in run order, every run's drawn values and noise seed and its
late RMS (over its second half) of each error signal (``diffobs.mc``: ``draws``,
``late_rms``; docs/mcap.md §Monte Carlo statistics). From these:

- **Fig. A6**, the distribution of each late RMS over the runs: a histogram, and a tick
  under it for every run;
- **Fig. A7**, each late RMS against each varied key, a dot a run (left out when nothing
  was varied).

Several files are drawn in a colour each, with one legend below the figure.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence

import numpy as np
from diffobs.core import UNITS
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from ..compare.comparison import MIN_CELL, WIDE
from ..compare.run_styles import run_styles
from ..figure_fit import fit_heights, legend_below
from ..read.describe import varied_draws
from ..read.runfile import RunFile
from ..run_page.figures import FigureDef
from ..run_page.metrics import SIGNALS
from ..style import COLUMN_WIDTH, RUN_COLOURS

LABELS = {field: label for _, field, label, _ in SIGNALS} | {
    "z_v": "$z_v$",
    "H_z": "$H_z$",
    "nees": "NEES",
    "nis": "NIS",
}
ORDER = [field for _, field, _, _ in SIGNALS] + ["z_v", "H_z", "nees"]
MAX_BINS = 30
HIST_ALPHA = 0.35


# A filter's NEES is judged by its mean against a χ² band (Fig. A5, the page's table), not by
# an RMS: it is left out of the late RMS figures.
NOT_RMS = {"nees", "nis"}


def late_rms(run: RunFile) -> dict[str, np.ndarray]:
    """Each error signal's late RMS, one value a run (NaN where a run has none); not the
    NEES's (``NOT_RMS``)."""
    try:
        record = json.loads(run.mc_record.get("late_rms", "{}"))
    except ValueError:
        return {}
    out = {
        name: np.array([np.nan if v is None else v for v in values], dtype=float)
        for name, values in record.items()
        if isinstance(values, list) and name not in NOT_RMS
    }
    return dict(sorted(out.items(), key=lambda kv: ORDER.index(kv[0]) if kv[0] in ORDER else 99))


def drawn_values(run: RunFile) -> dict[str, np.ndarray]:
    """Each varied key's drawn value, one a run, in run order."""
    try:
        draws = json.loads(run.mc_record.get("draws", "[]"))
    except ValueError:
        return {}
    return {
        key: np.array([float(d.get(key, np.nan)) for d in draws], dtype=float)
        for key in varied_draws(run)
    }


def _metric_label(name: str) -> str:
    unit = UNITS.get(name, "1")
    return f"late RMS of {LABELS.get(name, name)}" + (f" [{unit}]" if unit != "1" else "")


def _colours(runs: Sequence[RunFile]) -> list[str]:
    return [RUN_COLOURS[0]] if len(runs) == 1 else [s.colour for s in run_styles(runs)]


def _grid(n: int, cols: int) -> tuple[Figure, list]:
    rows = math.ceil(n / cols)
    width = WIDE if cols > 1 else COLUMN_WIDTH
    fig = Figure(figsize=(width, rows * (MIN_CELL + 0.6) + 0.3), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax in axes[n:]:
        fig.delaxes(ax)
    return fig, list(axes[:n])


def _file_legend(fig: Figure, names: Sequence[str], colours: Sequence[str]) -> None:
    if len(names) > 1:
        legend_below(fig, [Patch(color=c) for c in colours], list(names))


def _distributions(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """Fig. A6: a histogram of each late RMS over the runs, a tick a run beneath it."""
    per_file = [late_rms(run) for run in runs]
    signals = list(dict.fromkeys(name for values in per_file for name in values))
    colours = _colours(runs)
    fig, axes = _grid(len(signals), min(3, len(signals)))
    for ax, name in zip(axes, signals, strict=True):
        finite = [v[np.isfinite(v)] for values in per_file if (v := values.get(name)) is not None]
        every = np.concatenate(finite) if finite else np.zeros(0)
        log = spans_decades(every)
        edges = _log_edges(every) if log else _edges(every)
        for values, colour in zip(per_file, colours, strict=True):
            v = values.get(name)
            v = v[np.isfinite(v)] if v is not None else np.zeros(0)
            if not len(v):
                continue
            ax.hist(v, edges, histtype="stepfilled", color=colour, alpha=HIST_ALPHA, lw=0)
            ax.hist(v, edges, histtype="step", color=colour, lw=0.8)
            ax.plot(v, np.zeros_like(v), "|", color=colour, ms=6, mew=0.6, clip_on=False)
        if log:
            ax.set_xscale("log")
        ax.set_xlabel(_metric_label(name))
        ax.set_ylabel("runs")
    _file_legend(fig, names, colours)
    fit_heights(fig, MIN_CELL)
    return fig


def _edges(values: np.ndarray) -> np.ndarray:
    """Histogram bin edges over ``values`` (numpy's "auto", at most ``MAX_BINS``)."""
    if not len(values) or values.min() == values.max():
        centre = float(values[0]) if len(values) else 0.0
        half = max(abs(centre) * 0.05, 1e-12)
        return np.array([centre - half, centre + half])
    edges = np.histogram_bin_edges(values, bins="auto")
    if len(edges) > MAX_BINS + 1:
        edges = np.linspace(values.min(), values.max(), MAX_BINS + 1)
    return edges


DECADE_SPAN = 10.0  # max / min past which a histogram's bins are on a log scale


def spans_decades(values: np.ndarray) -> bool:
    """Whether ``values`` are all positive and their max / min exceeds ``DECADE_SPAN``: linear
    bins would put the smaller ones (an EKF's 0.005 beside a kinematic EKF's 0.015 and a
    baseline's 0.3) in one bin."""
    return bool(len(values)) and values.min() > 0 and values.max() / values.min() > DECADE_SPAN


def _log_edges(values: np.ndarray) -> np.ndarray:
    """Bin edges equally spaced in log10 over ``values`` (as many as numpy's "auto" gives
    their logarithms, at most ``MAX_BINS``)."""
    return 10.0 ** _edges(np.log10(values))


def _against_draws(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """Fig. A7: each late RMS against each varied key, a dot a run."""
    per_file = [(late_rms(run), drawn_values(run)) for run in runs]
    signals = list(dict.fromkeys(name for values, _ in per_file for name in values))
    keys = list(dict.fromkeys(key for _, draws in per_file for key in draws))
    colours = _colours(runs)
    cells = [(name, key) for name in signals for key in keys]
    fig, axes = _grid(len(cells), 3 if len(keys) == 1 else len(keys))
    for ax, (name, key) in zip(axes, cells, strict=True):
        for (values, draws), colour in zip(per_file, colours, strict=True):
            if name in values and key in draws and len(values[name]) == len(draws[key]):
                ax.plot(draws[key], values[name], "o", color=colour, ms=2.5, mew=0, alpha=0.8)
        ax.set_xlabel(key)
        ax.set_ylabel(_metric_label(name))
    _file_legend(fig, names, colours)
    fit_heights(fig, MIN_CELL)
    return fig


def _has_draws(runs: Sequence[RunFile]) -> bool:
    return any(late_rms(run) and drawn_values(run) for run in runs)


RUNS_FIGURES: tuple[FigureDef, ...] = (
    FigureDef(
        "figA6_mc_late_rms",
        "A6",
        "The late RMS (over each run's second half) of each error signal: its distribution "
        "over the runs, a tick a run",
        ("/mc/observer/error",),
        _distributions,
        paper=False,
        shown=lambda runs: any(late_rms(run) for run in runs),
    ),
    FigureDef(
        "figA7_mc_late_rms_vs_draws",
        "A7",
        "Each run's late RMS of each error signal against each value its run drew",
        ("/mc/observer/error",),
        _against_draws,
        paper=False,
        shown=_has_draws,
    ),
)
