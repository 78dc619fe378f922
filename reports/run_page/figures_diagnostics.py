"""The figures of a run's diagnostics without a truth (:mod:`.diagnostics`), drawn in the
page's section of them: Fig. A9, the whiteness of a Kalman filter's innovations.

Drawn for a single run's page only: a comparison ranks its runs in a table instead
(:mod:`..compare.ranking`), the whiteness of each filter in a column of it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..figure_fit import fit_heights, legend_below
from ..read.runfile import RunFile
from ..style import BAND_GREY, COLUMN_WIDTH, FAIL_COLOUR, PANEL_HEIGHT, PASS_COLOUR, RUN_COLOURS
from .diagnostics import KIND_NAMES, whiteness_of, whiteness_row
from .figures import FigureDef

# One colour per component, the same in every kind's axes (ω of the gyro and of a twist alike).
COMPONENTS = {
    "x": ("$x$", RUN_COLOURS[0]),
    "y": ("$y$", RUN_COLOURS[1]),
    "theta": (r"$\theta$", RUN_COLOURS[2]),
    "right": ("right wheel", RUN_COLOURS[4]),
    "left": ("left wheel", RUN_COLOURS[5]),
    "v": ("$v$", RUN_COLOURS[6]),
    "omega": (r"$\omega$", RUN_COLOURS[3]),
}
BAND_LABEL = r"$\pm 1.96/\sqrt{N}$"
MIN_AXES = 1.0  # in: the least height of one kind's axes


def whiteness(runs: Sequence[RunFile], names: Sequence[str]) -> Figure:
    """Fig. A9: per measurement kind, the autocorrelation ρ(ℓ) of each component of the
    normalised innovation at lags ℓ = 1 … 50 over the band ±1.96/√N, titled with the share
    of lags outside it and the verdict (in the pass or fail colour, and in words)."""
    (run,) = runs
    entries = _in_order(whiteness_of(run), list(KIND_NAMES))
    fig = Figure(
        figsize=(COLUMN_WIDTH, PANEL_HEIGHT * max(len(entries), 1) + 0.6), layout="constrained"
    )
    if not entries:
        return fig  # nothing drawn: left out
    axes = fig.subplots(len(entries), 1, sharex=True, squeeze=False)[:, 0]
    shown: dict[str, object] = {}
    for ax, (kind, entry) in zip(axes, entries.items(), strict=True):
        row = whiteness_row(kind, entry)
        lags = np.arange(1, row.lags + 1)
        ax.axhspan(-row.bound, row.bound, color=BAND_GREY, lw=0, zorder=1)
        ax.axhline(0.0, color="k", lw=0.4, zorder=1.5)
        for component, rho in _in_order(entry["autocorrelation"], list(COMPONENTS)).items():
            label, colour = COMPONENTS.get(component, (component, "k"))
            ax.plot(lags, rho, "-o", color=colour, ms=1.6, lw=0.6, zorder=2, label=label)
            shown.setdefault(label, Line2D([], [], color=colour, marker="o", ms=1.6, lw=0.6))
        ax.set_title(row.title, color=PASS_COLOUR if row.white else FAIL_COLOUR)
        ax.set_ylabel(rf"$\rho(\ell)$, {KIND_NAMES.get(kind, kind)}")
    axes[-1].set_xlabel(r"lag $\ell$ [corrections]")
    legend_below(fig, [*shown.values(), Patch(color=BAND_GREY, lw=0)], [*shown, BAND_LABEL])
    fit_heights(fig, MIN_AXES)
    return fig


def _in_order(entries: dict, order: list[str]) -> dict:
    """``entries`` with their keys in ``order`` (others after, as they came)."""
    return dict(
        sorted(entries.items(), key=lambda e: order.index(e[0]) if e[0] in order else len(order))
    )


def _has_whiteness(runs: Sequence[RunFile]) -> bool:
    return len(runs) == 1 and bool(whiteness_of(runs[0]))


DIAGNOSTIC_FIGURES: tuple[FigureDef, ...] = (
    FigureDef(
        "figA9_whiteness",
        "A9",
        "Whiteness of the filter's innovations: the autocorrelation ρ(ℓ) of each component "
        "of the normalised innovation L⁻¹·ỹ at lags 1–50, over the band ±1.96/√N that a "
        "white sequence's lags stay in, 95 % of them (white: at most 10 % outside)",
        (),
        whiteness,
        paper=False,
        shown=_has_whiteness,
        section="diagnostics",
    ),
)


def diagnostic_figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The diagnostics figures ``runs`` can fill: a single filter run's whiteness."""
    return [fig for fig in DIAGNOSTIC_FIGURES if fig.shown is None or fig.shown(runs)]
