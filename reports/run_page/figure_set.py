"""Which figures a report draws: the paper's for single runs, the bands for Monte Carlo files,
and those a run's observer declares (docs/design.md §Reports)."""

from __future__ import annotations

from collections.abc import Sequence

from ..monte_carlo.figures_mc import MC_ERR, mc_figures_for
from ..read.runfile import RunFile
from .figures import FigureDef, run_figures_for
from .figures_diagnostics import diagnostic_figures_for
from .figures_filter import log_errors_for, observer_figure
from .notes import declaration, is_paper

PAPER_ONLY = ("figA3_lyapunov",)  # H_z of eq. (25): the paper's observer's figure
LOG_ERRORS = "figA2_log_errors"  # its bound is eq. (13)'s, fitted for the paper's runs only


def figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The figures every one of ``runs`` can fill.

    Single runs get the paper's figures their channels allow (open loop Figs. 1–2, closed
    loop Figs. 3–7, and the extras), then those their observers declare; Monte Carlo
    statistics files, when all of ``runs`` are, get the band figures of
    :mod:`..monte_carlo.figures_mc`.
    A mix gets the single runs' figures, each file drawn as its bands in those of its
    signals. What is the paper's observer's (H_z; eq. (13)'s bound in Fig. A2) is drawn for
    its runs only.
    """
    if runs and all(run.has(MC_ERR) for run in runs):
        return mc_figures_for(runs)
    paper = any(is_paper(run) for run in runs)
    chosen = []
    for fig in run_figures_for(runs):
        if fig.key in PAPER_ONLY and not paper:
            continue
        chosen.append(log_errors_for(runs, fig) if fig.key == LOG_ERRORS else fig)
    return chosen + observer_figures_for(runs)


def observer_figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The figures the observers of ``runs`` declare (``figures`` of their declaration), in
    the order declared, each once, those whose ``shown`` holds for ``runs``."""
    out: dict[str, FigureDef] = {}
    for run in runs:
        observer = declaration(run)
        for key in observer.figures if observer is not None else ():
            fig = observer_figure(key, observer.kind)
            if fig.key not in out and (fig.shown is None or fig.shown(runs)):
                if all(run.has(topic) for topic in fig.topics):
                    out[fig.key] = fig
    return list(out.values())


def page_figures_for(runs: Sequence[RunFile]) -> list[FigureDef]:
    """The figures of ``runs``' page: :func:`figures_for`'s, then those of the section of
    diagnostics without a truth (a single filter run's whiteness)."""
    return figures_for(runs) + diagnostic_figures_for(runs)
