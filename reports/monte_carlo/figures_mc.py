"""The paper's figures drawn from a Monte Carlo statistics file (``<name>-mc.mcap``).

Each panel shows one error signal over the runs: the 5–95 % band (light), the median, the
mean (dashed) and ±max |·| (dotted, thin), from the per-tick statistics of
``core/runs/montecarlo.py``. Open-loop files get Fig. 2, closed-loop ones Figs. 3–6, with the
single-run captions and the number of runs.

A filter's NEES and NIS panels (Fig. A5) also draw the 95 % band of the per-tick mean over
the N runs, that of a mean of N χ² samples of its degrees of freedom
(:func:`~..run_page.estimators.chi2_mean_band`, :func:`~..run_page.estimators.mc_dof`), and
their titles give the mean over the runs and the ticks of the second half against the band of
runs × ticks samples, inside or outside (:func:`~..run_page.estimators.mc_mean`).

Lines are min/max decimated like the single-run figures. The band is thinned on the same
column grid with :func:`~..decimate.band_decimate`, which only ever widens it, so the
decimated median line never leaves it and every plotted point sits at a logged tick.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np
from diffobs.core import UNITS
from matplotlib.figure import Figure

from ..compare.comparison import MIN_PANEL, compared
from ..compare.traces import MC_PREFIX, Panel, positive
from ..compare.traces import signal as signal_of
from ..decimate import band_decimate, minmax_decimate
from ..figure_fit import fit_heights
from ..read.runfile import RunFile
from ..run_page.estimators import chi2_mean_band, mc_dof, mc_mean
from ..run_page.figures import FIGURES, FigureDef, new_figure
from ..style import COLUMNS_PX, RUN_COLOURS
from .figures_mc_runs import LABELS, RUNS_FIGURES

MC_ERR = "/mc/observer/error"
MC_REG = "/mc/regulation/error"
MC_EST = "/mc/observer/estimate"  # a filter's NIS

# (topic, signal, mathtext label, unit): the fields are ``<signal>_<stat>`` on ``topic``.
MCSignal = tuple[str, str, str, str]
V_BAR: MCSignal = (MC_ERR, "v_bar", r"$\bar v$", "m/s")
W_BAR: MCSignal = (MC_ERR, "omega_bar", r"$\bar\omega$", "rad/s")
THETA_BAR: MCSignal = (MC_ERR, "theta_bar", r"$\bar\theta$", "rad")
R_V_BAR: MCSignal = (MC_ERR, "r_v_bar", r"$\bar r_v$", "1")
X_ERR: MCSignal = (MC_REG, "x_err", r"$\tilde x$", "m")
Y_ERR: MCSignal = (MC_REG, "y_err", r"$\tilde y$", "m")
THETA_ERR: MCSignal = (MC_REG, "theta_err", r"$\tilde\theta$", "rad")

LOG_SIGNALS = {"H_z"}  # never negative, over decades: drawn on a log axis
NONNEGATIVE = {"H_z", "nees", "nis"}  # quadratic forms: no −max |·| line below zero
BAND_ALPHA = 0.3
THIN = 0.5  # linewidth of the mean and the ±max |·| lines
MAX_GREY = "#555555"
BAND_GREY = "#222222"


def _line(ax, t, y, colour, style, label, **kwargs) -> None:
    td, yd = minmax_decimate(t, y, COLUMNS_PX)
    ax.plot(td, yd, style, color=colour, label=label, **kwargs)


def _statistics(
    ax, data: dict[str, np.ndarray], signal: str, colours: tuple[str, str, str], log: bool
) -> None:
    """One signal of one file: band and median, mean, ±max |·| in ``colours`` (for a signal
    that is never negative, +max |·| only)."""
    t = data["t"]
    band, mean, peak = colours
    tb, lo, hi = band_decimate(t, data[f"{signal}_p05"], data[f"{signal}_p95"], COLUMNS_PX)
    if log:
        lo = np.where(lo > 0, lo, np.nan)
    ax.fill_between(tb, lo, hi, color=band, alpha=BAND_ALPHA, lw=0, label="5–95 %")
    _line(ax, t, data[f"{signal}_p50"], band, "-", "median")
    _line(ax, t, data[f"{signal}_mean"], mean, "--", "mean", lw=THIN)
    largest = data[f"{signal}_max_abs"]
    _line(ax, t, largest, peak, ":", "max |·|", lw=THIN)
    if signal not in NONNEGATIVE:
        _line(ax, t, -largest, peak, ":", "_−max |·|", lw=THIN)


def _mean_band(ax, run: RunFile, signal: str) -> None:
    """The 95 % band of the mean NEES or NIS over the file's runs at a tick, and in the title
    the mean over its runs × the ticks of its second half against that mean's band."""
    runs = run.summary.get("runs")
    if not isinstance(runs, int) or runs < 1:
        return
    low, high = chi2_mean_band(mc_dof(run, signal), runs)
    for level, text in ((low, "95 % band of the mean"), (high, "_high")):
        ax.axhline(level, color=BAND_GREY, ls="-.", lw=THIN, label=text)
    late = mc_mean(run, signal)
    if late is not None:
        verdict = "inside" if late.inside else "outside"
        ax.set_title(
            f"mean {signal.upper()} ({late.dof} dof), second half: {late.mean:.4g}, {verdict} "
            f"[{late.band[0]:.4g}, {late.band[1]:.4g}]",
            fontsize="small",
        )


def _mc_panels(
    panels: Callable[[Sequence[RunFile]], Sequence[MCSignal]],
) -> Callable[[Sequence[RunFile], Sequence[str]], Figure]:
    """Stacked panels, one signal each, of one file's statistics (a colour each); several
    files are compared (:mod:`..compare.comparison`): the band and median of each, a colour a
    file."""

    def build(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
        (run,) = runs
        chosen = [p for p in panels(runs) if run.has(p[0], f"{p[1]}_p50")]
        fig, axes = new_figure(len(chosen))
        for ax, (topic, signal, label, unit) in zip(axes, chosen, strict=True):
            log = signal in LOG_SIGNALS
            colours = (RUN_COLOURS[0], RUN_COLOURS[1], MAX_GREY)
            _statistics(ax, run.signals(topic), signal, colours, log)
            ax.set_ylabel(f"{label} [{unit}]" if unit != "1" else label)
            if log:
                ax.set_yscale("log")
            if signal in ("nees", "nis"):
                _mean_band(ax, run, signal)
        # the same styles in every panel: one legend, above them, covering no data
        legend = {}
        for ax in axes:
            for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
                legend.setdefault(text, handle)
        fig.legend(list(legend.values()), list(legend), loc="outside upper center", ncol=4)
        fit_heights(fig, MIN_PANEL)
        return fig

    def compared_panels(runs: Sequence[RunFile]) -> list[Panel]:
        out = []
        for topic, signal, label, unit in panels(runs):
            single = topic.removeprefix(MC_PREFIX)
            traces = (
                positive(single, signal) if signal in LOG_SIGNALS else signal_of(single, signal)
            )
            ylabel = f"{label} [{unit}]" if unit != "1" else label
            out.append(Panel(ylabel, traces, log=signal in LOG_SIGNALS))
        return out

    return compared(build, compared_panels)


def _fixed(*panels: MCSignal) -> Callable[[Sequence[RunFile]], Sequence[MCSignal]]:
    return lambda runs: panels


PAPER_SIGNALS = {"v_bar", "omega_bar", "theta_bar", "r_v_bar", "x_err", "y_err", "theta_err"}


def other_signals(runs: Sequence[RunFile]) -> list[MCSignal]:
    """The error signals of the files that the paper's figures do not show (z_v, H_z, a
    filter's NEES and NIS; θ̄ and r̄_v of an open loop), in the order of the files' channels."""
    closed = all(run.has(MC_REG) for run in runs)
    shown = PAPER_SIGNALS if closed else {"v_bar", "omega_bar"}
    out: dict[str, MCSignal] = {}
    for run in runs:
        for topic in (MC_ERR, MC_REG, MC_EST):
            for field in run.fields.get(topic, []) if run.has(topic) else []:
                name = field.removesuffix("_p50")
                if field.endswith("_p50") and name not in shown:
                    out.setdefault(
                        name, (topic, name, LABELS.get(name, name), UNITS.get(name, "1"))
                    )
    order = ["theta_bar", "r_v_bar", "z_v", "H_z", "nees", "nis"]
    return sorted(out.values(), key=lambda s: (order.index(s[1]) if s[1] in order else 99, s[1]))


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
        f"{single.key}_mc", number, single.caption, topics, _mc_panels(_fixed(*panels)), needs=needs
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
    FigureDef(
        "figA5_mc_other_errors",
        "A5",
        "The other error signals over the runs: the 5–95 % band and the median (of one file "
        "also the mean and max |·|)",
        (MC_ERR,),
        _mc_panels(other_signals),
        paper=False,
        shown=lambda runs: bool(other_signals(runs)),
    ),
    *RUNS_FIGURES,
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
        if fig.shown is not None and not fig.shown(runs):
            continue
        chosen.append(replace(fig, caption=fig.caption + suffix))
    return chosen
