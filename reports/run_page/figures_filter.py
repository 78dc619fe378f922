"""The figures an observer's declaration adds to its run's page (``figures`` of
``core/sim/observers/base.py``; docs/design.md §Reports), by key, and Fig. A2 for runs of
observers other than the paper's.

- ``filter_sigma`` (Fig. F1): a filter's v̂ and ω̂ with their ±2σ band (σ_v = √P_vv and
  σ_ω = √P_ωω, the file's ``sigma_v``, ``sigma_omega``) over the truth v, ω where the file
  has one; a consistent filter's truth stays in its band about 95 % of the time.
- ``nis`` (Fig. F2): the normalised innovation squared of the filter's latest correction
  over time, on a log axis over the 95 % band of one χ²_k sample (k the rank of R,
  :func:`~.estimators.nis_dof`), titled with the share of ticks outside it.
- ``nees`` (Fig. F3): the NEES of (v, ω) over time over the band of one χ²_2 sample; only
  with a truth (the file has ``nees`` only then).

These are a single run's: a comparison has the estimators table's mean NIS and NEES
instead. A plug-in may add a key of its own with :func:`add_figure`.

Fig. A2 of the paper's observer draws eq. (13)'s bound fitted to ‖(v̄, ω̄)‖; for the runs
of other observers :func:`log_errors_for` gives it without the bound (a comparison draws
the bound of the paper's observer's runs only).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from ..compare.comparison import compare
from ..compare.run_styles import uses_pose
from ..compare.traces import Panel, signal, velocity_error
from ..decimate import band_decimate, minmax_decimate
from ..figure_fit import legend_below
from ..read.runfile import RunFile
from ..style import BAND_GREY, COLUMNS_PX, PANEL_HEIGHT, RUN_COLOURS
from .estimators import NEES_DOF, nis_dof
from .figures import ERR, FigureDef, new_figure
from .notes import chi2_band, declaration, is_paper

EST = "/observer/estimate"
STATE = "/robot/state"
SIGMAS = 2.0  # the band is v̂ ± 2σ
BAND_ALPHA = 0.3
TRUTH = "#000000"


def _colour(run: RunFile) -> str:
    observer = declaration(run)
    return (observer.colour if observer is not None else None) or RUN_COLOURS[1]


def sigma_band(
    run: RunFile, field: str, sigma: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """t, the estimate ``field`` and its band's lower and upper edges ± 2·``sigma``, all
    from the file's own ``/observer/estimate``."""
    data = run.signals(EST)
    t, y, s = data["t"], data[field], data[sigma]
    return t, y, y - SIGMAS * s, y + SIGMAS * s


def _filter_sigma(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    (run,) = runs
    fig, axes = new_figure(2)
    colour = _colour(run)
    rows = (
        ("v_hat", "sigma_v", "v", r"$\hat v \pm 2\sigma_v$", "$v$", "$v$ [m/s]"),
        ("omega_hat", "sigma_omega", "omega", r"$\hat\omega \pm 2\sigma_\omega$",
         r"$\omega$", r"$\omega$ [rad/s]"),
    )  # fmt: skip
    for ax, (field, sigma, truth, label, truth_label, ylabel) in zip(axes, rows, strict=True):
        t, y, lo, hi = sigma_band(run, field, sigma)
        tb, lob, hib = band_decimate(t, lo, hi, COLUMNS_PX)
        ax.fill_between(tb, lob, hib, color=colour, alpha=BAND_ALPHA, lw=0, label=label)
        td, yd = minmax_decimate(t, y, COLUMNS_PX)
        ax.plot(td, yd, color=colour, lw=0.8, label=label.split(r" \pm")[0] + "$")
        if run.has(STATE, truth):
            state = run.signals(STATE)
            ts, ys = minmax_decimate(state["t"], state[truth], COLUMNS_PX)
            ax.plot(ts, ys, color=TRUTH, lw=0.5, label=truth_label)
        ax.set_ylabel(ylabel)
        ax.legend(loc="best")
    return fig


def outside_share(values: np.ndarray, band: tuple[float, float]) -> float:
    """The share of ``values`` outside ``band`` (0 for none)."""
    if not len(values):
        return 0.0
    return float(np.mean((values < band[0]) | (values > band[1])))


def _consistency(topic: str, field: str, symbol: str, dof_of: Callable[[RunFile], int]):
    def build(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
        (run,) = runs
        fig, (ax,) = new_figure(1)
        fig.set_figheight(PANEL_HEIGHT * 1.6)
        data = run.signals(topic)
        t, y = data["t"], data[field]
        seen = y > 0  # 0 before the filter's first correction
        dof = dof_of(run)
        band = chi2_band(dof)
        ax.axhspan(*band, color=BAND_GREY, lw=0, zorder=1)
        ax.axhline(dof, color="k", lw=0.5, ls="--", zorder=1.5)
        td, yd = minmax_decimate(t[seen], y[seen], COLUMNS_PX)
        ax.plot(td, yd, color=_colour(run), lw=0.6, zorder=2, label=symbol)
        ax.set_yscale("log")
        ax.set_ylabel(f"{symbol} [1]")
        share = outside_share(y[seen], band)
        ax.set_title(f"{100 * share:.1f} % of ticks outside the 95 % band (5 % expected)")
        handles = [ax.lines[-1], Patch(color=BAND_GREY, lw=0), ax.lines[0]]
        labels = [symbol, rf"95 % band of one $\chi^2_{{{dof}}}$", f"its mean, {dof}"]
        legend_below(fig, handles, labels)
        return fig

    return build


def _single(runs: Sequence[RunFile]) -> bool:
    return len(runs) == 1


def _has_band(runs: Sequence[RunFile]) -> bool:
    return _single(runs) and runs[0].has(EST, "sigma_v") and runs[0].has(EST, "sigma_omega")


def _has_nis(runs: Sequence[RunFile]) -> bool:
    return _single(runs) and runs[0].has(EST, "nis") and uses_pose(runs[0])


def _has_nees(runs: Sequence[RunFile]) -> bool:
    return _single(runs) and runs[0].has(ERR, "nees")


OBSERVER_FIGURES: dict[str, FigureDef] = {
    "filter_sigma": FigureDef(
        "figF1_filter_sigma",
        "F1",
        "The filter's v̂ and ω̂ with their ±2σ band (σ from its covariance P), over the "
        "truth v, ω where there is one",
        (EST,),
        _filter_sigma,
        paper=False,
        shown=_has_band,
    ),
    "nis": FigureDef(
        "figF2_nis",
        "F2",
        "NIS of the filter's latest correction over time, over the 95 % band of one χ² "
        "sample of its degrees of freedom (the rank of R) and their mean (dashed)",
        (EST,),
        _consistency(EST, "nis", "NIS", lambda run: nis_dof(run.spec)),
        paper=False,
        shown=_has_nis,
    ),
    "nees": FigureDef(
        "figF3_nees",
        "F3",
        "NEES of (v, ω) over time, over the 95 % band of one χ²₂ sample and its mean 2 (dashed)",
        (ERR,),
        _consistency(ERR, "nees", "NEES", lambda run: NEES_DOF),
        paper=False,
        shown=_has_nees,
    ),
}


def add_figure(key: str, definition: FigureDef) -> None:
    """Let an observer's declaration name ``key`` for ``definition`` (a plug-in's own
    figure); a key the reports have already is refused."""
    if key in OBSERVER_FIGURES and OBSERVER_FIGURES[key] is not definition:
        raise ValueError(f"an observer figure of key {key!r} exists already")
    OBSERVER_FIGURES[key] = definition


def remove_figure(key: str) -> None:
    """Forget a plug-in's figure (a test leaves the shipped set as it found it)."""
    OBSERVER_FIGURES.pop(key)


def observer_figure(key: str, kind: str) -> FigureDef:
    """The figure of ``key`` that observer ``kind`` declares; an unknown key is the
    observer's mistake, named with the keys there are."""
    try:
        return OBSERVER_FIGURES[key]
    except KeyError:
        raise ValueError(
            f"observer {kind!r} declares the figure {key!r}, which no report draws; the "
            f"figures are {sorted(OBSERVER_FIGURES)} (add one with "
            "diffobs.reports.run_page.figures_filter.add_figure)"
        ) from None


def _log_errors(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """|v̄|, |ω̄| of one run on a log axis, without a fitted bound."""
    (run,) = runs
    fig, (ax,) = new_figure(1)
    fig.set_figheight(PANEL_HEIGHT * 1.6)
    data = run.signals(ERR)
    for s, (field, label) in enumerate(
        (("v_bar", r"$|\bar v|$"), ("omega_bar", r"$|\bar\omega|$"))
    ):
        magnitude = np.abs(data[field])
        above = magnitude > 0
        td, yd = minmax_decimate(data["t"][above], magnitude[above], COLUMNS_PX)
        ax.plot(td, yd, "-" if s == 0 else "--", color=RUN_COLOURS[s], label=label)
    ax.set_yscale("log")
    ax.set_ylabel("velocity error")
    ax.legend(loc="upper right")
    return fig


def _paper_only(name: str):
    """|v̄| or |ω̄|, with eq. (13)'s bound for a run of the paper's observer only."""
    with_bound, without = velocity_error(name), signal(ERR, name, magnitude=True)
    return lambda run: with_bound(run) if is_paper(run) else without(run)


def _compared_log_errors(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    if len(runs) == 1:
        return _log_errors(runs, names)
    panels = [
        Panel(r"$|\bar v|$ [m/s]", _paper_only("v_bar"), log=True),
        Panel(r"$|\bar\omega|$ [rad/s]", _paper_only("omega_bar"), log=True),
    ]
    return compare(runs, names, panels)


def log_errors_for(runs: Sequence[RunFile], paper_a2: FigureDef) -> FigureDef:
    """Fig. A2 for ``runs``: the paper's (``paper_a2``) when every run is of the paper's
    observer; otherwise the same signals, eq. (13)'s bound drawn for the paper's runs only."""
    if all(is_paper(run) for run in runs):
        return paper_a2
    some = any(is_paper(run) for run in runs)
    caption = "|v̄| and |ω̄| on a log axis" + (
        ", with the bound m·e^(−ρt)·‖ē(0)‖ of eq. (13) fitted to ‖(v̄, ω̄)‖ for the paper's "
        "observer's runs"
        if some
        else ""
    )
    return FigureDef(
        paper_a2.key, paper_a2.number, caption, paper_a2.topics, _compared_log_errors,
        paper=False, needs=paper_a2.needs, shown=paper_a2.shown, section=paper_a2.section,
    )  # fmt: skip
