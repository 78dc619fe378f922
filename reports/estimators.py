"""The estimators table of a comparison page: per run, its observer and, over the run's second
half (the late window, past the transient), the RMS and max |·| of v̄ and ω̄; the time after
which |v̄| stays within the larger of 5× its late RMS and 1 % of its peak; and a Kalman
filter's mean NEES and NIS against their 95 % χ² bands.

The band of a mean of n samples of χ²_k is that of χ²_{kn}/n (Bar-Shalom et al., §5.4), its
quantiles by the Wilson–Hilferty approximation (1e-3 relative from kn = 10, far more here).
Treating a run's successive samples as independent is exact for a consistent filter's
innovations (white) and optimistic for its estimation errors (correlated), so the NEES band
is a guide and the NIS band a test.

A Monte Carlo statistics file gives the same quantities as the spread over its runs of each
run's late RMS and peak (``late_rms``, ``peak`` in its summary).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .run_styles import observer_kind
from .runfile import RunFile

Z95 = 1.959963984540054  # the normal quantile of 0.975
# Settled: |v̄| within the larger of 5× its own late RMS and 1 % of its peak from then on
# (chosen: the noise's level, or the transient's end for an error that keeps falling).
SETTLE_FACTOR, SETTLE_FRACTION = 5.0, 0.01


@dataclass(frozen=True)
class EstimatorRow:
    label: str
    observer: str
    late_rms_v: float
    late_rms_w: float
    late_max_v: float
    late_max_w: float
    settle_v: float | None  # s
    nees: float | None  # mean over the late window
    nees_band: tuple[float, float] | None
    nis: float | None
    nis_band: tuple[float, float] | None


def chi2_mean_band(k: int, n: int) -> tuple[float, float]:
    """The 95 % band of the mean of n independent χ²_k samples (Wilson–Hilferty)."""
    dof = k * n
    a = 2.0 / (9.0 * dof)
    low, high = ((dof * (1 - a + z * math.sqrt(a)) ** 3) / n for z in (-Z95, Z95))
    return low, high


def settling_time(t: np.ndarray, e: np.ndarray, level: float) -> float | None:
    """The time after which |e| stays ≤ level; None if it ends above."""
    above = np.flatnonzero(np.abs(e) > level)
    if not len(above):
        return float(t[0])
    return None if above[-1] == len(t) - 1 else float(t[above[-1] + 1])


def estimator_row(run: RunFile, label: str) -> EstimatorRow | None:
    if not run.has("/observer/error", "v_bar"):
        return None
    err = run.signals("/observer/error")
    t = err["t"]
    late = t >= t[0] + 0.5 * (t[-1] - t[0])
    v, w = err["v_bar"], err["omega_bar"]
    rms_v = float(np.sqrt(np.mean(v[late] ** 2)))
    nees = nis = nees_band = nis_band = None
    if "nees" in err:
        nees = float(np.mean(err["nees"][late]))
        nees_band = chi2_mean_band(2, int(late.sum()))
    if run.has("/observer/estimate", "nis"):
        est = run.signals("/observer/estimate")
        late_est = est["t"] >= t[0] + 0.5 * (t[-1] - t[0])
        nis = float(np.mean(est["nis"][late_est]))
        nis_band = chi2_mean_band(3, int(late_est.sum()))
    return EstimatorRow(
        label=label,
        observer=observer_kind(run),
        late_rms_v=rms_v,
        late_rms_w=float(np.sqrt(np.mean(w[late] ** 2))),
        late_max_v=float(np.abs(v[late]).max()),
        late_max_w=float(np.abs(w[late]).max()),
        settle_v=settling_time(
            t, v, max(SETTLE_FACTOR * rms_v, SETTLE_FRACTION * float(np.abs(v).max()), 1e-12)
        ),
        nees=nees,
        nees_band=nees_band,
        nis=nis,
        nis_band=nis_band,
    )


def estimator_rows(runs: Sequence[RunFile], labels: Sequence[str]) -> list[EstimatorRow]:
    rows = [estimator_row(run, label) for run, label in zip(runs, labels, strict=True)]
    return [row for row in rows if row is not None]


@dataclass(frozen=True)
class SpreadRow:
    """A Monte Carlo file's runs: mean, std, p05 and p95 of a per-run metric."""

    label: str
    observer: str
    signal: str
    metric: str
    mean: float
    std: float
    p05: float
    p95: float
    runs: int


def spread_rows(runs: Sequence[RunFile], labels: Sequence[str]) -> list[SpreadRow]:
    out = []
    for run, label in zip(runs, labels, strict=True):
        spread = run.summary.get("spread", {})
        for signal in ("v_bar", "omega_bar"):
            for metric in ("late_rms", "peak"):
                s = spread.get(signal, {}).get(metric)
                if s:
                    out.append(SpreadRow(label, observer_kind(run), signal, metric, **s))
    return out
