"""A comparison's ranking of its estimators by the pose prediction error, which needs no
truth: √(RMS_x² + RMS_y²) of the measured pose minus the pose predicted k·Δ ahead, at the
ranking horizon (``diffobs.core.position_rms``), smallest first. Beside it, what else can
be judged without a truth (a filter's mean NIS of the pose, its whiteness) and, only where
a truth exists, the late RMS of v̄ (over the run's second half).

The ranking compares estimators when the runs are estimates over one recording (the same
sha256); otherwise each run's prediction error is against its own measurements, and the
page says so.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..read.runfile import RunFile
from ..run_page.diagnostics import Diagnostics, WhitenessRow, diagnostics_of, has_truth
from ..run_page.estimators import Consistency
from ..run_page.metrics import is_monte_carlo, late_window_rms

ERR = "/observer/error"


@dataclass(frozen=True)
class RankRow:
    rank: int | None  # 1 the smallest prediction error; None without one
    label: str
    observer: str
    error: float | None  # position_rms at the ranking horizon [m]
    horizon: str  # e.g. "100·Δ = 0.1 s"
    nis: Consistency | None  # the filter's mean NIS of the pose
    whiteness: WhitenessRow | None  # of the pose's innovations
    late_rms_v: float | None  # [m/s]; None without a truth
    diagnostics: Diagnostics


@dataclass(frozen=True)
class HorizonColumn:
    """One horizon of the table by horizon: k, k·Δ [s], and every ranked run's prediction
    error there [m], in rank order."""

    k: int
    seconds: float
    errors: list[float | None]


@dataclass(frozen=True)
class Ranking:
    rows: list[RankRow]
    horizon: str | None  # the ranking horizon of every run, None when they differ
    filters: bool  # a filter among the runs: the NIS and whiteness columns
    truth: bool  # a run with a truth: the late RMS column
    same_log: bool  # estimates over one recording
    by_horizon: list[HorizonColumn]


def ranking_of(runs: Sequence[RunFile], labels: Sequence[str]) -> Ranking | None:
    """The ranking of ``runs`` (Monte Carlo files left out); None when fewer than two of
    them have a prediction error."""
    rows = []
    for run, label in zip(runs, labels, strict=True):
        found = None if is_monte_carlo(run) else diagnostics_of(run, label)
        if found is not None:
            rows.append(_row(run, found))
    if sum(row.error is not None for row in rows) < 2:
        return None
    order = sorted(range(len(rows)), key=lambda i: (rows[i].error is None, rows[i].error or 0.0))
    ranked = []
    for place, i in enumerate(order, start=1):
        row = rows[i]
        ranked.append(_ranked(row, place if row.error is not None else None))
    horizons = {row.horizon for row in ranked if row.error is not None}
    return Ranking(
        rows=ranked,
        horizon=horizons.pop() if len(horizons) == 1 else None,
        filters=any(row.diagnostics.is_filter for row in ranked),
        truth=any(row.late_rms_v is not None for row in ranked),
        same_log=_same_log(runs),
        by_horizon=_by_horizon(ranked),
    )


def _row(run: RunFile, found: Diagnostics) -> RankRow:
    prediction = found.prediction
    late = None
    if has_truth(run) and run.has(ERR, "v_bar"):
        err = run.signals(ERR)
        late = late_window_rms(err["t"], err["v_bar"])
    nis = found.nis_of("pose")
    return RankRow(
        rank=None,
        label=found.label,
        observer=found.observer,
        error=prediction.error if prediction else None,
        horizon=prediction.horizon_text if prediction else "—",
        nis=nis.consistency if nis else None,
        whiteness=found.whiteness_of("pose"),
        late_rms_v=late,
        diagnostics=found,
    )


def _ranked(row: RankRow, rank: int | None) -> RankRow:
    return RankRow(rank, row.label, row.observer, row.error, row.horizon, row.nis,
                   row.whiteness, row.late_rms_v, row.diagnostics)  # fmt: skip


def _same_log(runs: Sequence[RunFile]) -> bool:
    if not all(run.is_estimate for run in runs):
        return False
    digests = {run.estimate.get("sha256") for run in runs}
    return len(digests) == 1 and None not in digests


def _by_horizon(rows: list[RankRow]) -> list[HorizonColumn]:
    """Every horizon any ranked run predicted over, with each run's error there."""
    seconds: dict[int, float] = {}
    for row in rows:
        prediction = row.diagnostics.prediction
        for h in prediction.horizons if prediction else []:
            seconds.setdefault(h.k, h.seconds)
    out = []
    for k in sorted(seconds):
        errors = []
        for row in rows:
            prediction = row.diagnostics.prediction
            at = [h for h in prediction.horizons if h.k == k] if prediction else []
            errors.append(at[0].position if at else None)
        out.append(HorizonColumn(k, seconds[k], errors))
    return out
