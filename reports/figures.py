"""The report's figures: the paper's Figs. 1–7 and the extras a reader wants.

Each figure is built with matplotlib's object API (``matplotlib.figure.Figure``, no pyplot
state) from one or more runs, so it can be embedded in a page or saved alone for a paper.
Lines are min/max decimated (every plotted point is a logged sample; peaks survive).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from diffobs.core import fit_exponential
from matplotlib.figure import Figure

from .decimate import minmax_decimate
from .run_styles import RunStyle, run_styles
from .runfile import RunFile
from .style import COLUMN_WIDTH, COLUMNS_PX, PANEL_HEIGHT, RUN_COLOURS

LEGEND_ROW = 0.14  # in: a row of a figure's legend below its axes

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


def new_figure(panels: int) -> tuple[Figure, list]:
    fig = Figure(figsize=(COLUMN_WIDTH, PANEL_HEIGHT * panels + 0.35), layout="constrained")
    axes = fig.subplots(panels, 1, sharex=True, squeeze=False)[:, 0]
    axes[-1].set_xlabel("time [s]")
    return fig, list(axes)


def _plot(ax, t, y, label, colour, style="-", run: RunStyle | None = None) -> None:
    """One line, min/max decimated; a comparison's run style sets its weight and order."""
    td, yd = minmax_decimate(np.asarray(t), np.asarray(y), COLUMNS_PX)
    weight = {} if run is None else {"linewidth": run.width, "zorder": run.zorder}
    ax.plot(td, yd, style, color=colour, label=label, **weight)


def _legend(fig: Figure, axes: Sequence, runs: Sequence[RunFile], where: str = "best") -> None:
    """One run: a legend in the axes. A comparison: one legend for the figure, below its
    axes and outside them (the figure grows by its rows), each label once."""
    if len(runs) < 2:
        for ax in axes:
            if len(ax.get_legend_handles_labels()[0]) > 1:
                ax.legend(loc=where)
        return
    entries: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    if not entries:
        return
    columns = 2 if max(len(label) for label in entries) < 28 else 1
    rows = -(-len(entries) // columns)
    fig.set_figheight(fig.get_figheight() + LEGEND_ROW * rows + 0.1)
    fig.legend(list(entries.values()), list(entries), loc="outside lower center", ncols=columns)


def _time_panels(
    panels: Sequence[Sequence[Signal]],
) -> Callable[[Sequence[RunFile], Sequence[str]], Figure]:
    """A figure of stacked panels, each with some signals, every run overlaid."""

    def build(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
        fig, axes = new_figure(len(panels))
        styles = run_styles(runs)
        drawn = []
        for ax, signals in zip(axes, panels, strict=True):
            for s, (topic, field, label, _unit) in enumerate(signals):
                for r, (run, name) in enumerate(zip(runs, names, strict=True)):
                    if not run.has(topic, field):
                        continue  # e.g. the finite-difference baseline has no θ̄, r̄_v
                    data = run.signals(topic)
                    if len(runs) > 1:
                        style = styles[r]
                        tag = f"{label} {name}" if len(signals) > 1 else name
                        _plot(ax, data["t"], data[field], tag, style.colour, style.dashes, style)
                    else:
                        _plot(ax, data["t"], data[field], label, RUN_COLOURS[s % len(RUN_COLOURS)])
            units = {unit for *_, unit in signals}
            labels = ", ".join(label for _, _, label, _ in signals)
            ax.set_ylabel(f"{labels} [{units.pop()}]" if len(units) == 1 else labels)
            if ax.lines:
                drawn.append(ax)
        for ax in axes:
            if ax not in drawn:
                fig.delaxes(ax)  # no run has this panel's signals
        _legend(fig, drawn, runs)
        return fig

    return build


def _noise(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """Fig. 1: n(t), one line per distinct noise signal (a shared noise is one line)."""
    fig, (ax,) = new_figure(1)
    styles = run_styles(runs)
    for r, (run, name) in enumerate(zip(runs, names, strict=True)):
        data = run.signals(MEAS)
        shown: list[np.ndarray] = []
        for s, (field, label) in enumerate(
            (("noise_x", "x"), ("noise_y", "y"), ("noise_theta", r"\theta"))
        ):
            y = data[field]
            if not y.any() or any(np.array_equal(y, other) for other in shown):
                continue
            shown.append(y)
            colour = styles[r].colour if len(runs) > 1 else RUN_COLOURS[s % len(RUN_COLOURS)]
            tag = "$n(t)$" if _all_shared(data) else f"$n_{{{label}}}(t)$"
            run_style = styles[r] if len(runs) > 1 else None
            _plot(
                ax, data["t"], y, f"{tag} {name}" if len(runs) > 1 else tag, colour, "-", run_style
            )
    ax.set_ylabel("$n(t)$ [m, rad]")
    if ax.get_legend_handles_labels()[0]:
        _legend(fig, [ax], runs, "upper right")
    else:
        ax.text(
            0.5,
            0.5,
            "no measurement noise in this run",
            ha="center",
            va="center",
            transform=ax.transAxes,
        )
    return fig


def _all_shared(data: dict[str, np.ndarray]) -> bool:
    present = [data[f] for f in ("noise_x", "noise_y", "noise_theta") if data[f].any()]
    return all(np.array_equal(present[0], y) for y in present[1:]) if present else True


def _path(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """The path in the plane: true, measured (faint) and the target pose when there is one."""
    fig = Figure(figsize=(COLUMN_WIDTH, COLUMN_WIDTH * 0.8), layout="constrained")
    ax = fig.add_subplot()
    styles = run_styles(runs)
    for r, (run, name) in enumerate(zip(runs, names, strict=True)):
        state = run.signals("/robot/state")
        colour = styles[r].colour
        step = max(1, len(state["x"]) // (4 * COLUMNS_PX))
        ax.plot(
            state["x"][::step],
            state["y"][::step],
            color=colour,
            label=f"path {name}" if len(runs) > 1 else "path",
        )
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
    _legend(fig, [ax], runs)
    return fig


def _log_errors(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """|v̄|, |ω̄| on a log axis with the fitted bound m·e^{−ρt}·‖ē(0)‖ of eq. (13)."""
    fig, (ax,) = new_figure(1)
    fig.set_figheight(PANEL_HEIGHT * 1.6)
    styles = run_styles(runs)
    for r, (run, name) in enumerate(zip(runs, names, strict=True)):
        data = run.signals(ERR)
        t = data["t"]
        suffix = f" {name}" if len(runs) > 1 else ""
        for s, (field, label) in enumerate(
            (("v_bar", r"$|\bar v|$"), ("omega_bar", r"$|\bar\omega|$"))
        ):
            colour = styles[r].colour if len(runs) > 1 else RUN_COLOURS[s % len(RUN_COLOURS)]
            magnitude = np.abs(data[field])
            positive = magnitude > 0
            _plot(
                ax,
                t[positive],
                magnitude[positive],
                label + suffix,
                colour,
                "-" if s == 0 else "--",
                styles[r] if len(runs) > 1 else None,
            )
        norm = np.hypot(data["v_bar"], data["omega_bar"])
        fit = fit_exponential(t, norm)
        if fit is not None:
            window = (t >= fit.t0) & (t <= fit.t1)
            ax.plot(
                t[window][[0, -1]],
                fit.bound(t[window][[0, -1]], norm[0]),
                ":",
                color="k",
                label=rf"$m e^{{-\rho t}}\|\bar e(0)\|$, $\rho$={fit.rho:.3g}, $m$={fit.m:.3g}"
                + suffix,
            )
    ax.set_yscale("log")
    ax.set_ylabel("velocity error")
    _legend(fig, [ax], runs, "upper right")
    return fig


def _lyapunov(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    fig, (ax,) = new_figure(1)
    styles = run_styles(runs)
    for r, (run, name) in enumerate(zip(runs, names, strict=True)):
        if not run.has(ERR, "H_z"):
            continue
        data = run.signals(ERR)
        positive = data["H_z"] > 0
        style = styles[r] if len(runs) > 1 else None
        _plot(
            ax,
            data["t"][positive],
            data["H_z"][positive],
            name if len(runs) > 1 else "$H_z$",
            styles[r].colour if len(runs) > 1 else RUN_COLOURS[0],
            style.dashes if style else "-",
            style,
        )
    ax.set_yscale("log")
    ax.set_ylabel("$H_z$")
    _legend(fig, [ax], runs, "upper right")
    return fig


V_BAR: Signal = (ERR, "v_bar", r"$\bar v$", "m/s")
W_BAR: Signal = (ERR, "omega_bar", r"$\bar\omega$", "rad/s")

FIGURES: tuple[FigureDef, ...] = (
    FigureDef(
        "fig1_noise",
        "1",
        "Noise signal added to θ and z",
        (MEAS,),
        _noise,
        needs=((MEAS, "noise_x"),),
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
        _path,
        paper=False,
    ),
    FigureDef(
        "figA2_log_errors",
        "A2",
        "|v̄| and |ω̄| on a log axis, with the bound m·e^(−ρt)·‖ē(0)‖ of eq. (13) fitted to ‖(v̄, ω̄)‖",
        (ERR,),
        _log_errors,
        paper=False,
    ),
    FigureDef(
        "figA3_lyapunov",
        "A3",
        "Lyapunov function H_z of eq. (25)",
        (ERR,),
        _lyapunov,
        paper=False,
        needs=((ERR, "H_z"),),
    ),
    FigureDef(
        "figA4_estimates",
        "A4",
        "The estimates v̂, ω̂ over the recording, beside the truth v, ω where there is one",
        ("/observer/estimate",),
        _time_panels(
            [
                [
                    ("/observer/estimate", "v_hat", r"$\hat v$", "m/s"),
                    ("/robot/state", "v", "$v$", "m/s"),
                ],
                [
                    ("/observer/estimate", "omega_hat", r"$\hat\omega$", "rad/s"),
                    ("/robot/state", "omega", r"$\omega$", "rad/s"),
                ],
            ]
        ),
        paper=False,
        estimates_only=True,
    ),
)


def run_figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The figures every run can fill: open-loop runs get Figs. 1–2, closed-loop Figs. 3–7."""
    closed = all(run.has(REG) for run in runs)
    chosen = []
    for fig in FIGURES:
        if not all(run.has(topic) for run in runs for topic in fig.topics):
            continue
        if not any(all(run.has(*need) for need in fig.needs) for run in runs):
            continue
        if fig.number in ("1", "2") and closed:
            continue
        if fig.estimates_only and not all(run.is_estimate for run in runs):
            continue
        chosen.append(fig)
    return chosen
