"""What belongs to the paper's observer alone, and what a run's observer declares that its
page and layout add (docs/design.md §Reports).

The paper's known slips (docs/design.md §Slips) are about its I&I observer: a page notes
them when one of its runs is of the observer whose declaration says ``paper``, as it gives
eq. (13)'s fitted bound and H_z for those runs only. The values a spec marks as chosen are
:mod:`.chosen`'s.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from diffobs.core import DEFAULT_OBSERVER, OBSERVERS

from ..read.runfile import RunFile

PAPER_SLIPS = (
    "φ⊥ is not any vector orthogonal to φ: the cancellation in eq. (18) needs exactly "
    "dφ/dθ = (−sin θ, cos θ), which diffobs uses.",
    "tanh is monotone but not strongly monotone over all of ℝ, so the rate "
    "λ1 = a1 + fω1 + α2·fω2 of eq. (17) holds only near ω = 0; globally the guaranteed rate "
    "is a1 + fω1.",
    "The line that leads to eq. (14) drops the factor fω2 in front of tanh(α2·ω); "
    "eq. (14) itself carries it.",
    "The invariant set of eq. (22) is r_v ≥ 1, not r_v ≥ 0.",
    "Eq. (8) writes φ(θ) and z where the observer can only use the measured θ_m and z_m.",
)


def declaration(run: RunFile):
    """The registered declaration of ``run``'s observer (``core/sim/observers/``), or None
    for a kind this process has not registered (a plug-in's run read without it)."""
    kind = run.spec.get("observer", {}).get("kind", DEFAULT_OBSERVER)
    return OBSERVERS.get(str(kind))


def is_paper(run: RunFile) -> bool:
    """Whether ``run``'s observer is the paper's (its declaration's ``paper``)."""
    observer = declaration(run)
    return bool(observer is not None and observer.paper)


def declared_figures(run: RunFile) -> tuple[str, ...]:
    """The keys of the figures ``run``'s observer declares for its page."""
    observer = declaration(run)
    return tuple(observer.figures) if observer is not None else ()


def declared_plots(run: RunFile) -> tuple[str, ...]:
    """The keys of the Foxglove plots ``run``'s observer declares for its layout."""
    observer = declaration(run)
    return tuple(observer.plots) if observer is not None else ()


def slips_for(runs: Sequence[RunFile]) -> tuple[str, ...]:
    """The paper's slips when a run of ``runs`` is of the paper's observer, else none."""
    return PAPER_SLIPS if any(is_paper(run) for run in runs) else ()


def chi2_band(dof: int) -> tuple[float, float]:
    """The 95 % band of one χ²_dof sample, what a consistent filter's NIS (NEES) stays in at
    95 % of its ticks: 2·P⁻¹(dof/2, q) at q = 0.025 and 0.975, P the regularised lower
    incomplete gamma (scipy.special's; the page's figures and the layout's plots)."""
    from scipy.special import gammaincinv

    low, high = 2.0 * gammaincinv(0.5 * dof, np.array([0.025, 0.975]))
    return float(low), float(high)
