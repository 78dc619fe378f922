"""The report's figures: the paper's Figs. 1–7 and the extras a reader wants.

Each figure is built with matplotlib's object API (``matplotlib.figure.Figure``, no pyplot
state), so it can be embedded in a page or saved alone for a paper. One run gets the paper's
look, its signals told apart by colour; several runs get the comparison figures of
:mod:`..compare.comparison`, from the panels each figure names here. Lines are min/max decimated
(every plotted point is a logged sample; peaks survive).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from diffobs.core import SMOOTHED_TOPIC, fit_exponential
from matplotlib.figure import Figure

from ..compare.comparison import compared
from ..compare.traces import (
    MC_PREFIX,
    Panel,
    has_noise,
    noise,
    path,
    positive,
    shared_noise,
    signal,
    velocity_error,
)
from ..decimate import minmax_decimate
from ..read.runfile import RunFile
from ..style import COLUMN_WIDTH, COLUMNS_PX, PANEL_HEIGHT, RUN_COLOURS
from .metrics import is_monte_carlo

# (topic, field, mathtext label, unit) of every plotted signal.
Signal = tuple[str, str, str, str]
ERR = "/observer/error"
REG = "/regulation/error"
MEAS = "/robot/measurement"


@dataclass(frozen=True)
class FigureDef:
    key: str  # file stem for --figures-dir
    number: str  # "1" … "7" for the paper's figures, "A1" … for the extras
    caption: str  # HTML-safe text with mathtext-free symbols
    topics: tuple[str, ...]  # the runs must have these channels
    build: Callable[[Sequence[RunFile], Sequence[str]], Figure]
    paper: bool = True
    needs: tuple[tuple[str, str], ...] = ()  # (topic, field) at least one run must have
    estimates_only: bool = False  # drawn only for estimates over recordings (diffobs estimate)
    shown: Callable[[Sequence[RunFile]], bool] | None = None  # drawn only when this holds
    section: str = "figures"  # the page's section: "figures", or "diagnostics" (no truth)


def new_figure(panels: int) -> tuple[Figure, list]:
    fig = Figure(figsize=(COLUMN_WIDTH, PANEL_HEIGHT * panels + 0.35), layout="constrained")
    axes = fig.subplots(panels, 1, sharex=True, squeeze=False)[:, 0]
    axes[-1].set_xlabel("time [s]")
    return fig, list(axes)


def _plot(ax, t, y, label, colour, style="-") -> None:
    """One line, min/max decimated."""
    td, yd = minmax_decimate(np.asarray(t), np.asarray(y), COLUMNS_PX)
    ax.plot(td, yd, style, color=colour, label=label)


def _legend(axes: Sequence, where: str = "best") -> None:
    """A legend in each axes that shows more than one signal."""
    for ax in axes:
        if len(ax.get_legend_handles_labels()[0]) > 1:
            ax.legend(loc=where)


def _time_panels(
    panels: Sequence[Sequence[Signal]], ylabels: Sequence[str] | None = None
) -> Callable[[Sequence[RunFile], Sequence[str]], Figure]:
    """Stacked panels, each with some signals of one run, told apart by colour (each
    panel's y label ``ylabels``, or its signals' labels); several runs get one panel a
    signal (:mod:`..compare.comparison`)."""

    def build(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
        (run,) = runs
        fig, axes = new_figure(len(panels))
        drawn = []
        for p, (ax, signals) in enumerate(zip(axes, panels, strict=True)):
            for s, (topic, field, label, _unit) in enumerate(signals):
                if run.has(topic, field):  # the finite-difference baseline has no θ̄, r̄_v
                    data = run.signals(topic)
                    _plot(ax, data["t"], data[field], label, RUN_COLOURS[s % len(RUN_COLOURS)])
            units = {unit for *_, unit in signals}
            labels = ", ".join(label for _, _, label, _ in signals)
            if ylabels is not None:
                ax.set_ylabel(ylabels[p])
            else:
                ax.set_ylabel(f"{labels} [{units.pop()}]" if len(units) == 1 else labels)
            if ax.lines:
                drawn.append(ax)
        for ax in axes:
            if ax not in drawn:
                fig.delaxes(ax)  # the run has none of this panel's signals
        _legend(drawn)
        return fig

    def one_each(runs: Sequence[RunFile]) -> list[Panel]:
        return [
            Panel(f"{label} [{unit}]", signal(topic, field))
            for signals in panels
            for topic, field, label, unit in signals
        ]

    return compared(build, one_each)


def _noise(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """Fig. 1: n(t), one line per distinct noise signal (a shared noise is one line)."""
    (run,) = runs
    fig, (ax,) = new_figure(1)
    data = run.signals(MEAS)
    shown: list[np.ndarray] = []
    for s, (field, label) in enumerate(
        (("noise_x", "x"), ("noise_y", "y"), ("noise_theta", r"\theta"))
    ):
        y = data[field]
        if not y.any() or any(np.array_equal(y, other) for other in shown):
            continue
        shown.append(y)
        tag = "$n(t)$" if _all_shared(data) else f"$n_{{{label}}}(t)$"
        _plot(ax, data["t"], y, tag, RUN_COLOURS[s % len(RUN_COLOURS)])
    ax.set_ylabel("$n(t)$ [m, rad]")
    _legend([ax], "upper right")
    return fig


def _noise_panels(runs: Sequence[RunFile]) -> list[Panel]:
    if shared_noise(runs):
        return [Panel("$n(t)$ [m, rad]", noise(None), overlay=False)]
    return [
        Panel("$n_x(t)$ [m]", noise("noise_x"), overlay=False),
        Panel("$n_y(t)$ [m]", noise("noise_y"), overlay=False),
        Panel(r"$n_\theta(t)$ [rad]", noise("noise_theta"), overlay=False),
    ]


def _all_shared(data: dict[str, np.ndarray]) -> bool:
    present = [data[f] for f in ("noise_x", "noise_y", "noise_theta") if data[f].any()]
    return all(np.array_equal(present[0], y) for y in present[1:]) if present else True


def _path(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """The path in the plane, its start and the target pose when there is one."""
    (run,) = runs
    fig = Figure(figsize=(COLUMN_WIDTH, COLUMN_WIDTH * 0.8), layout="constrained")
    ax = fig.add_subplot()
    state = run.signals("/robot/state")
    colour = RUN_COLOURS[0]
    step = max(1, len(state["x"]) // (4 * COLUMNS_PX))
    ax.plot(state["x"][::step], state["y"][::step], color=colour, label="path")
    ax.plot(state["x"][0], state["y"][0], "o", color=colour, ms=3)
    target = None if run.is_estimate else run.spec.get("controller", {}).get("target")
    if target:
        ax.plot(target["x"], target["y"], "x", color="k", ms=6, label="target $z_d$")
        length = 0.05 * max(1.0, np.ptp(state["x"]), np.ptp(state["y"]))
        ax.annotate(
            "",
            xy=(
                target["x"] + length * np.cos(target["theta"]),
                target["y"] + length * np.sin(target["theta"]),
            ),
            xytext=(target["x"], target["y"]),
            arrowprops={"arrowstyle": "->", "lw": 0.8},
        )
    ax.set_xlabel("$x$ [m]")
    ax.set_ylabel("$y$ [m]")
    ax.set_aspect("equal", adjustable="datalim")
    _legend([ax])
    return fig


def _log_errors(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """|v̄|, |ω̄| on a log axis with the fitted bound m·e^{−ρt}·‖ē(0)‖ of eq. (13)."""
    (run,) = runs
    fig, (ax,) = new_figure(1)
    fig.set_figheight(PANEL_HEIGHT * 1.6)
    data = run.signals(ERR)
    t = data["t"]
    for s, (field, label) in enumerate(
        (("v_bar", r"$|\bar v|$"), ("omega_bar", r"$|\bar\omega|$"))
    ):
        magnitude = np.abs(data[field])
        above = magnitude > 0
        colour = RUN_COLOURS[s % len(RUN_COLOURS)]
        _plot(ax, t[above], magnitude[above], label, colour, "-" if s == 0 else "--")
    norm = np.hypot(data["v_bar"], data["omega_bar"])
    fit = fit_exponential(t, norm)
    if fit is not None:
        window = (t >= fit.t0) & (t <= fit.t1)
        ax.plot(
            t[window][[0, -1]],
            fit.bound(t[window][[0, -1]], norm[0]),
            ":",
            color="k",
            label=rf"$m e^{{-\rho t}}\|\bar e(0)\|$, $\rho$={fit.rho:.3g}, $m$={fit.m:.3g}",
        )
    ax.set_yscale("log")
    ax.set_ylabel("velocity error")
    _legend([ax], "upper right")
    return fig


def _lyapunov(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    (run,) = runs
    fig, (ax,) = new_figure(1)
    data = run.signals(ERR)
    above = data["H_z"] > 0
    _plot(ax, data["t"][above], data["H_z"][above], "$H_z$", RUN_COLOURS[0])
    ax.set_yscale("log")
    ax.set_ylabel("$H_z$")
    return fig


V_BAR: Signal = (ERR, "v_bar", r"$\bar v$", "m/s")
W_BAR: Signal = (ERR, "omega_bar", r"$\bar\omega$", "rad/s")
# The smoothed estimate of ``diffobs estimate --smooth`` and, with a truth, its errors.
SMOOTHED_V: Signal = (SMOOTHED_TOPIC, "v_hat", r"$\hat v$, smoothed", "m/s")
SMOOTHED_W: Signal = (SMOOTHED_TOPIC, "omega_hat", r"$\hat\omega$, smoothed", "rad/s")
SMOOTHED_V_BAR: Signal = (SMOOTHED_TOPIC, "v_bar", r"$\bar v$, smoothed", "m/s")
SMOOTHED_W_BAR: Signal = (SMOOTHED_TOPIC, "omega_bar", r"$\bar\omega$, smoothed", "rad/s")

FIGURES: tuple[FigureDef, ...] = (
    FigureDef(
        "fig1_noise",
        "1",
        "Noise signal added to θ and z",
        (MEAS,),
        compared(_noise, _noise_panels),
        needs=((MEAS, "noise_x"),),
        shown=has_noise,
    ),
    FigureDef(
        "fig2_velocity_errors",
        "2",
        "Transient behavior of v̄ and ω̄",
        (ERR,),
        _time_panels([[V_BAR], [W_BAR]]),
    ),
    FigureDef(
        "fig3_position_errors",
        "3",
        "Transient behavior of the position errors z̃",
        (REG,),
        _time_panels([[(REG, "x_err", r"$\tilde x$", "m"), (REG, "y_err", r"$\tilde y$", "m")]]),
    ),
    FigureDef(
        "fig4_angular_error",
        "4",
        "Transient behavior of the angular error θ̃",
        (REG,),
        _time_panels([[(REG, "theta_err", r"$\tilde\theta$", "rad")]]),
    ),
    FigureDef(
        "fig5_velocity_errors",
        "5",
        "Transient behavior of v̄ and ω̄",
        (ERR, REG),
        _time_panels([[V_BAR], [W_BAR]]),
    ),
    FigureDef(
        "fig6_theta_r_v",
        "6",
        "Transient behavior of θ̄ and r̄_v",
        (ERR, REG),
        _time_panels(
            [[(ERR, "theta_bar", r"$\bar\theta$", "rad")], [(ERR, "r_v_bar", r"$\bar r_v$", "1")]]
        ),
        needs=((ERR, "theta_bar"), (ERR, "r_v_bar")),
    ),
    FigureDef(
        "fig7_torques",
        "7",
        "Transient behavior of the input controller τ",
        ("/control", REG),
        _time_panels(
            [[("/control", "tau1", r"$\tau_1$", "N·m"), ("/control", "tau2", r"$\tau_2$", "N·m")]]
        ),
    ),
    FigureDef(
        "figA1_path",
        "A1",
        "Path in the plane (start ●, target ×)",
        ("/robot/state",),
        compared(
            _path,
            lambda runs: [Panel("$y$ [m]", path, plane=True, xlabel="$x$ [m]", overlay=False)],
        ),
        paper=False,
    ),
    FigureDef(
        "figA2_log_errors",
        "A2",
        "|v̄| and |ω̄| on a log axis, with the bound m·e^(−ρt)·‖ē(0)‖ of eq. (13) fitted to ‖(v̄, ω̄)‖",
        (ERR,),
        compared(
            _log_errors,
            lambda runs: [
                Panel(r"$|\bar v|$ [m/s]", velocity_error("v_bar"), log=True),
                Panel(r"$|\bar\omega|$ [rad/s]", velocity_error("omega_bar"), log=True),
            ],
        ),
        paper=False,
    ),
    FigureDef(
        "figA3_lyapunov",
        "A3",
        "Lyapunov function H_z of eq. (25)",
        (ERR,),
        compared(_lyapunov, lambda runs: [Panel("$H_z$", positive(ERR, "H_z"), log=True)]),
        paper=False,
        needs=((ERR, "H_z"),),
    ),
    FigureDef(
        "figA4_estimates",
        "A4",
        "The estimates v̂, ω̂ over the recording (and the smoothed estimate, with --smooth), "
        "beside the truth v, ω where there is one",
        ("/observer/estimate",),
        _time_panels(
            [
                [
                    ("/observer/estimate", "v_hat", r"$\hat v$", "m/s"),
                    ("/robot/state", "v", "$v$", "m/s"),
                    SMOOTHED_V,
                ],
                [
                    ("/observer/estimate", "omega_hat", r"$\hat\omega$", "rad/s"),
                    ("/robot/state", "omega", r"$\omega$", "rad/s"),
                    SMOOTHED_W,
                ],
            ],
            ["$v$ [m/s]", r"$\omega$ [rad/s]"],
        ),  # fmt: skip
        paper=False,
        estimates_only=True,
    ),
    FigureDef(
        "figA8_smoothed_errors",
        "A8",
        "v̄ and ω̄ of the filter beside those of its smoothed estimate (--smooth), which "
        "uses the whole recording",
        (ERR,),
        _time_panels(
            [[V_BAR, SMOOTHED_V_BAR], [W_BAR, SMOOTHED_W_BAR]],
            [r"$\bar v$ [m/s]", r"$\bar\omega$ [rad/s]"],
        ),
        paper=False,
        needs=((SMOOTHED_TOPIC, "v_bar"),),
        estimates_only=True,
    ),
)


def run_figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The figures every run can fill: open-loop runs get Figs. 1–2, closed-loop Figs. 3–7.

    A Monte Carlo statistics file among single runs draws the bands of its runs in the
    figures of its error signals and is not in the others (the noise, the path, the
    torques): the single runs decide which figures there are."""
    singles = [run for run in runs if not is_monte_carlo(run)]
    closed = all(run.has(REG) or run.has(MC_PREFIX + REG) for run in runs)
    chosen = []
    for fig in FIGURES:
        if not all(run.has(topic) for run in singles for topic in fig.topics):
            continue
        if not any(all(run.has(*need) for need in fig.needs) for run in singles):
            continue
        if fig.number in ("1", "2") and closed:
            continue
        if fig.estimates_only and not all(run.is_estimate for run in runs):
            continue
        if fig.shown is not None and not fig.shown(runs):
            continue
        chosen.append(fig)
    return chosen
