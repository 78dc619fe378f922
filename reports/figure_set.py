"""Which figures a report draws: the paper's for single runs, the bands for Monte Carlo files."""

from __future__ import annotations

from collections.abc import Sequence

from .figures import FigureDef, run_figures_for
from .figures_diagnostics import diagnostic_figures_for
from .figures_mc import MC_ERR, mc_figures_for
from .runfile import RunFile


def figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The figures every one of ``runs`` can fill.

    Single runs get the paper's figures their channels allow (open loop Figs. 1–2, closed
    loop Figs. 3–7, and the extras); Monte Carlo statistics files, when all of ``runs`` are,
    get the band figures of :mod:`.figures_mc`. A mix gets the single runs' figures, each
    file drawn as its bands in those of its signals.
    """
    if runs and all(run.has(MC_ERR) for run in runs):
        return mc_figures_for(runs)
    return run_figures_for(runs)


def page_figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The figures of ``runs``' page: :func:`figures_for`'s, then those of the section of
    diagnostics without a truth (a single filter run's whiteness)."""
    return figures_for(runs) + diagnostic_figures_for(runs)
