"""The estimators table of a comparison page: per run, its observer and, over the run's second
half (the late window, past the transient), the RMS and max |·| of v̄ and ω̄; the settling
time of v̄ (2 %, ``core/runs/merit.py``; noise-free runs only); and a Kalman filter's mean
NEES and NIS, each against the 95 % χ² band of its own degrees of freedom, inside or outside.

Degrees of freedom: the NEES is of (v, ω), 2; the NIS is of the pose's three innovations, 3,
but 1 when the filter's R is rank one (one noise shared by x, y and θ, the paper's: the filter
takes the differences of the measurements as exact; docs/design.md §Kalman filters).

The band of a mean of n samples of χ²_k is that of χ²_{kn}/n (Bar-Shalom et al., §5.4), its
quantiles by the Wilson–Hilferty approximation (against scipy's χ² quantiles: 1.3 % relative
at kn = 8, 1e-3 from kn = 30, 2e-6 from kn = 1000).
Treating a run's successive samples as independent is exact for a consistent filter's
innovations (white) and optimistic for its estimation errors (correlated), so the NEES band
is a guide and the NIS band a test.

A Monte Carlo statistics file gives the same quantities as the spread over its runs of each
run's late RMS and peak (``late_rms``, ``peak`` in its summary), and a filter's mean NEES over
its runs and their late samples, and its NIS's (``mc_consistency_rows``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from diffobs.core import UNITS, second_half, settling_time

from ..compare.run_styles import observer_kind, observer_text, uses_pose
from ..read.runfile import RunFile
from .metrics import MIN_SAMPLES, late_window_rms, noisy_reason, settling_text

Z95 = 1.959963984540054  # the normal quantile of 0.975
NEES_DOF = 2  # ē = (v̂ − v, ω̂ − ω): the filter logs the NEES of (v, ω) (docs/mcap.md)
NIS_DOF = 3  # ỹ = z − (X̂, Ŷ, θ̂)
NIS_DOF_RANK_ONE = 1  # R = σσᵀ: one effective degree of freedom


@dataclass(frozen=True)
class Consistency:
    """A filter's mean NIS or NEES over ``samples`` samples against the 95 % band of the mean
    of as many χ²_dof."""

    mean: float
    dof: int
    samples: int
    band: tuple[float, float]

    @property
    def inside(self) -> bool:
        return self.band[0] <= self.mean <= self.band[1]

    @property
    def text(self) -> str:
        """E.g. ``2.9499 ✗ outside [2.952, 3.048]``: the verdict in words, not colour alone."""
        low, high = self.band
        verdict = "✓ inside" if self.inside else "✗ outside"
        return f"{self.mean:.5g} {verdict} [{low:.4g}, {high:.4g}]"


def consistency(values: np.ndarray, dof: int, samples: int | None = None) -> Consistency | None:
    """The mean of ``values`` against the band of a mean of ``samples`` (by default as many
    as the values) χ²_dof; None with fewer than two values."""
    if len(values) < MIN_SAMPLES:
        return None
    n = len(values) if samples is None else samples
    return Consistency(float(np.mean(values)), dof, n, chi2_mean_band(dof, n))


@dataclass(frozen=True)
class EstimatorRow:
    label: str
    observer: str
    late_rms_v: float | None
    late_rms_w: float | None
    late_max_v: float | None
    late_max_w: float | None
    t_2pct_v: float | None  # s; the settling time of v̄ to 2 %, None for a noisy run
    noisy: str | None  # why t_2pct_v is not defined ("noisy run"), None if it is
    nees: Consistency | None  # mean over the late window, dof 2
    nis: Consistency | None  # dof 1 or 3 (:func:`nis_dof`)

    @property
    def t_2pct_v_text(self) -> str:
        return settling_text(self.t_2pct_v, self.noisy)


def chi2_mean_band(k: int, n: int) -> tuple[float, float]:
    """The 95 % band of the mean of n independent χ²_k samples (Wilson–Hilferty)."""
    dof = k * n
    a = 2.0 / (9.0 * dof)
    low, high = ((dof * (1 - a + z * math.sqrt(a)) ** 3) / n for z in (-Z95, Z95))
    return low, high


def nis_dof(spec: dict) -> int:
    """The NIS's degrees of freedom for a filter of ``spec``: the rank of its R, 1 when it is
    rank one (the run's noise ``shared`` and ``measurement_noise: auto``, or
    ``measurement_noise`` given with ``shared: true``, or one noise on a single target), 2
    with independent noise on two targets, otherwise 3. A direction R leaves exact is one
    the filter's P collapses onto after its first corrections: its innovation is ≈ 0."""
    given = spec.get("observer", {}).get("measurement_noise", "auto")
    if isinstance(given, dict):
        sigma = [given.get(k, 0.0) for k in ("x", "y", "theta")]
        shared = bool(given.get("shared", False))
    else:
        noise = spec.get("noise", {})
        if noise.get("kind", "none") == "none":
            return NIS_DOF
        amplitude = noise.get("std", noise.get("half_width")) or 0.0
        targets = noise.get("targets", ("x", "y", "theta"))
        sigma = [amplitude if k in targets else 0.0 for k in ("x", "y", "theta")]
        shared = bool(noise.get("shared", True))
    nonzero = sum(1 for s in sigma if s > 0)
    rank = min(nonzero, 1) if shared else nonzero
    return max(rank, NIS_DOF_RANK_ONE)


def _late(t: np.ndarray, window: tuple[float, float]) -> np.ndarray:
    return (t >= window[0]) & (t <= window[1])


def estimator_row(run: RunFile, label: str) -> EstimatorRow | None:
    if not run.has("/observer/error", "v_bar"):
        return None
    err = run.signals("/observer/error")
    t = err["t"]
    v, w = err["v_bar"], err["omega_bar"]
    window = second_half(t)
    late = _late(t, window)
    enough = late.sum() >= MIN_SAMPLES
    nees = nis = None
    if "nees" in err and enough:
        nees = consistency(err["nees"][late], NEES_DOF)
    if run.has("/observer/estimate", "nis") and enough and uses_pose(run):
        est = run.signals("/observer/estimate")
        nis = consistency(est["nis"][_late(est["t"], window)], nis_dof(run.spec))
    noisy = noisy_reason(run)
    return EstimatorRow(
        label=label,
        observer=observer_text(run),
        late_rms_v=late_window_rms(t, v),
        late_rms_w=late_window_rms(t, w),
        late_max_v=float(np.abs(v[late]).max()) if enough else None,
        late_max_w=float(np.abs(w[late]).max()) if enough else None,
        t_2pct_v=settling_time(t, v) if noisy is None and len(t) >= MIN_SAMPLES else None,
        noisy=noisy,
        nees=nees,
        nis=nis,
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

    @property
    def unit(self) -> str:
        """The unit of the signal's late RMS and peak (both in the signal's own)."""
        return UNITS.get(self.signal, "1")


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


@dataclass(frozen=True)
class MCConsistencyRow:
    """A Monte Carlo file of a filter: its mean NEES and NIS over every run's late samples."""

    label: str
    observer: str
    runs: int
    nees: Consistency | None
    nis: Consistency | None


MC_TOPICS = {"nees": "/mc/observer/error", "nis": "/mc/observer/estimate"}


def mc_dof(run: RunFile, signal: str) -> int:
    """The degrees of freedom of a Monte Carlo file's NEES (2) or NIS (the rank of R)."""
    return NEES_DOF if signal == "nees" else nis_dof(run.spec)


def mc_mean(run: RunFile, signal: str) -> Consistency | None:
    """The mean NEES or NIS (``signal``) over a Monte Carlo file's runs and the ticks of its
    second half (the mean of the per-tick means, every tick having every run), against the
    band of the mean of runs × ticks χ² samples of its degrees of freedom; None for a file
    without it."""
    topic = MC_TOPICS[signal]
    if not run.has(topic, f"{signal}_mean"):
        return None
    runs = run.summary.get("runs")
    data = run.signals(topic)
    t = data["t"]
    if not isinstance(runs, int) or runs < 1 or len(t) < MIN_SAMPLES:
        return None
    ticks = data[f"{signal}_mean"][_late(t, second_half(t))]
    if len(ticks) < MIN_SAMPLES:
        return None
    return consistency(ticks, mc_dof(run, signal), runs * len(ticks))


def mc_nees(run: RunFile) -> Consistency | None:
    return mc_mean(run, "nees")


def mc_consistency_rows(runs: Sequence[RunFile], labels: Sequence[str]) -> list[MCConsistencyRow]:
    out = []
    for run, label in zip(runs, labels, strict=True):
        nees, nis = mc_mean(run, "nees"), mc_mean(run, "nis")
        if nees is not None or nis is not None:
            out.append(MCConsistencyRow(label, observer_kind(run), run.summary["runs"], nees, nis))
    return out
