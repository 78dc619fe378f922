"""The innovation tests of a Kalman filter's run, where no truth is needed (docs/design.md
§Innovation tests): fed the run's rows, it reads the latest correction each row holds
(the ``innovation_*`` and ``corrections`` columns, :data:`~..sim.observers.kalman_algebra.TAIL`)
and gives, for each measurement kind,

- ``nis_mean``: the mean NIS over the kind's N corrections and its two-sided 95 % χ² band
  [χ²₀.₀₂₅(N·d), χ²₀.₉₇₅(N·d)] / N for the kind's d degrees of freedom (N·NIS̄ is χ²(N·d)
  for a consistent filter: Bar-Shalom, Li & Kirubarajan, §5.4); d is the measurement's
  dimension, the pose's the rank of its R (:func:`~..sim.observers.continuous_discrete.pose_dof`:
  1 with the paper's one noise shared by x, y and θ);
- ``innovation_whiteness``: of each of the first d components of the normalised
  innovation e = L⁻¹·ỹ (the Cholesky order x, y, θ), the
  sample autocorrelation ρ(ℓ) = Σₜ (eₜ − ē)(eₜ₊ℓ − ē) / Σₜ (eₜ − ē)² at lags ℓ = 1 … 50,
  the share of those lags outside ±1.96/√N, and ``white`` when that share is ≤ 10 %;
- ``log_likelihood``: Σ −½·(NIS + ln det S + d·ln 2π), the filter's innovation likelihood
  (what ``diffobs tune`` maximises).

A row holds one correction, its latest: a correction made between two log ticks and
followed by another before the next tick is not seen (``seen`` against ``corrections``:
with the log at the pose rate, every pose correction is seen). The sums are kept as the
rows stream, in memory bounded by the lags.
"""

from __future__ import annotations

import math

import numpy as np

from ..signals import COL

LAGS = 50
WHITE_SHARE = 0.10  # white: at most this share of the lags outside the band
KINDS = {0: "pose", 1: "wheel_speeds", 2: "gyro", 3: "twist"}  # the tail's codes
COMPONENTS = {
    "pose": ("x", "y", "theta"),
    "wheel_speeds": ("right", "left"),
    "gyro": ("omega",),
    "twist": ("v", "omega"),
}
_E = [COL[f"innovation_{i}"] for i in range(3)]


class Autocorrelation:
    """ρ(1 … lags) of a sequence fed in pieces, exactly as of the whole (mean removed):
    the lagged products' sums, the sum and the first and last ``lags`` values."""

    def __init__(self, lags: int = LAGS) -> None:
        self.lags = lags
        self.n, self.total = 0, 0.0
        self.products = np.zeros(lags + 1)
        self.head = np.zeros(0)
        self.tail = np.zeros(0)

    def add(self, values: np.ndarray) -> None:
        c = np.concatenate([self.tail, values])
        m = len(self.tail)
        for lag in range(self.lags + 1):
            start = max(m, lag)
            if start < len(c):
                self.products[lag] += float(np.dot(c[start - lag : len(c) - lag], c[start:]))
        self.n += len(values)
        self.total += float(values.sum())
        if len(self.head) < self.lags:
            self.head = np.concatenate([self.head, values])[: self.lags]
        self.tail = c[-self.lags :]

    def result(self) -> np.ndarray | None:
        """ρ(1 … lags), or None with too few values (n ≤ lags) or none that vary."""
        n = self.n
        if n <= self.lags:
            return None
        mean = self.total / n
        c0 = self.products[0] - n * mean * mean
        if not c0 > 0.0:
            return None
        rho = np.empty(self.lags)
        for lag in range(1, self.lags + 1):
            first = self.total - float(self.tail[len(self.tail) - lag :].sum())
            last = self.total - float(self.head[:lag].sum())
            c = self.products[lag] - mean * (first + last) + (n - lag) * mean * mean
            rho[lag - 1] = c / c0
        return rho


class InnovationTally:
    """The innovation tests of one filter's run, fed its rows as they come; only the
    corrections at t ≥ ``since`` [s] count (all of them by default)."""

    def __init__(self, since: float = 0.0, pose_dof: int = 3) -> None:
        self._since = since
        self._components = {**COMPONENTS, "pose": COMPONENTS["pose"][:pose_dof]}
        self._previous = 0.0
        self._seen = {k: 0 for k in KINDS.values()}
        self._nis = {k: 0.0 for k in KINDS.values()}
        self._log_likelihood = {k: 0.0 for k in KINDS.values()}
        self._whiteness = {k: [Autocorrelation() for _ in c] for k, c in self._components.items()}
        self._made = 0

    def add(self, rows: np.ndarray) -> None:
        count = rows[:, COL["corrections"]]
        before = np.concatenate([[self._previous], count[:-1]])
        fresh = (count > before) & (rows[:, COL["t"]] >= self._since)
        if len(count):
            self._previous = max(self._previous, float(count.max()))
            self._made = int(self._previous)
        if not fresh.any():
            return
        seen = rows[fresh]
        codes = seen[:, COL["innovation_kind"]]
        for code, kind in KINDS.items():
            mine = seen[codes == code]
            if not len(mine):
                continue
            dof = len(self._components[kind])
            nis = mine[:, COL["innovation_nis"]]
            log_det = mine[:, COL["innovation_log_det"]]
            self._seen[kind] += len(mine)
            self._nis[kind] += float(nis.sum())
            self._log_likelihood[kind] += float(
                -0.5 * (nis + log_det + dof * math.log(2.0 * math.pi)).sum()
            )
            for j, acf in enumerate(self._whiteness[kind]):
                acf.add(mine[:, _E[j]])

    def result(self) -> dict:
        """The ``diagnostics`` entries of the innovation tests (module docstring)."""
        # χ²_k's quantile q is 2·P⁻¹(k/2, q), P the regularised lower incomplete gamma:
        # scipy.special's, whose import is a fifth of scipy.stats's (which loads scipy.linalg)
        from scipy.special import gammaincinv

        nis_mean, whiteness = {}, {}
        for kind, n in self._seen.items():
            if not n:
                continue
            dof = len(self._components[kind])
            low, high = 2.0 * gammaincinv(0.5 * n * dof, np.array([0.025, 0.975])) / n
            mean = self._nis[kind] / n
            nis_mean[kind] = {
                "value": mean, "dof": dof, "corrections": n, "band": [float(low), float(high)],
                "within": bool(low <= mean <= high),
            }  # fmt: skip
            pairs = zip(self._components[kind], self._whiteness[kind], strict=True)
            results = {c: acf.result() for c, acf in pairs}
            rhos = {c: rho for c, rho in results.items() if rho is not None}
            if len(rhos) < len(results):
                continue
            bound = 1.96 / math.sqrt(n)
            outside = sum(int((np.abs(rho) > bound).sum()) for rho in rhos.values())
            share = outside / (LAGS * len(rhos))
            whiteness[kind] = {
                "lags": LAGS, "bound": bound, "share_outside": share,
                "white": bool(share <= WHITE_SHARE),
                "autocorrelation": {c: [float(r) for r in rho] for c, rho in rhos.items()},
            }  # fmt: skip
        seen = sum(self._seen.values())
        return {
            "corrections": self._made,
            "seen": seen,
            "log_likelihood": sum(self._log_likelihood.values()) if seen else None,
            "nis_mean": nis_mean,
            "innovation_whiteness": whiteness,
        }
