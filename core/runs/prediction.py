"""The pose prediction error of a run's estimate, for every estimator and without a truth
(docs/design.md §Pose prediction; MATLAB's ``compare``): from the estimate at a start t
(the measured pose there, and v̂, ω̂), the pose is predicted k·Δ ahead (Δ the pose
interval, k the spec's ``diagnostics.horizons``) with the spec's model and the logged
inputs, or the kinematic model for an estimator without one
(:mod:`diffobs.core.sim.predict`), and the RMS of the measured pose minus the prediction
is given per component and horizon.

Every estimator starts from the measured pose, a filter too: the figure then judges the
velocities alone, which every estimator estimates, and no estimator's start is less noisy
than another's (a filter's own pose would start it from a filtered one).

The starts are the ticks where a new pose arrived (the measured pose changed), at most
:data:`MAX_STARTS` of them spread evenly over the run; the rows stream through, keeping
only the longest horizon's ticks.
"""

from __future__ import annotations

import math

import numpy as np

from ..signals import COL
from ..sim.observers import observer_of

MAX_STARTS = 1000  # chosen: an RMS to ≈ 2 % from 1000 starts, at a small cost a run
_COLUMNS = [COL[c] for c in ("x_m", "y_m", "theta_m", "v_hat", "omega_hat", "u1", "u2")]
_MEASURED = [COL[c] for c in ("x_m", "y_m", "theta_m")]


def pose_interval(spec) -> float:
    """Δ of a simulated run: its noise's draw interval, or the log tick without noise."""
    tick = 1.0 / spec.log.rate_hz
    rate = getattr(spec.noise, "rate_hz", None)
    return max(tick, 1.0 / rate) if rate else tick


class PosePrediction:
    """The pose prediction error of one run of ``spec`` on log ticks of ``tick`` [s], its
    pose every ``interval`` [s], over about ``n_ticks`` ticks; only from starts at
    t ≥ ``since`` [s] (all by default)."""

    def __init__(
        self, spec, tick: float, interval: float, n_ticks: int, since: float = 0.0
    ) -> None:
        from ..sim.predict import prediction_sums  # numba: loaded when a run is tallied

        self._sums_of = prediction_sums
        self.model = "torques" in observer_of(spec).needs
        f = spec.observer_friction
        self._friction = np.array([f.fv1, f.fv2, f.alpha1, f.fw1, f.fw2, f.alpha2], float)
        self.tick, self.interval = tick, interval
        self.horizons = spec.diagnostics.horizons
        self.ranked_by = spec.diagnostics.ranking_horizon
        self.steps = np.array([max(1, round(k * interval / tick)) for k in self.horizons])
        per_pose = max(1, round(interval / tick))
        counted = n_ticks - min(n_ticks, round(since / tick))
        self._stride = max(1, math.ceil(counted / per_pose / MAX_STARTS))
        self._sums = np.zeros((len(self.steps), 3))
        self._counts = np.zeros(len(self.steps), dtype=np.int64)
        self._tail = np.zeros((0, len(_COLUMNS) + 1))
        self._last_pose: np.ndarray | None = None
        self._fresh = 0
        self._since = since

    def add(self, rows: np.ndarray) -> None:
        if not len(rows):
            return
        pose = rows[:, _MEASURED]
        previous = np.vstack([pose[:1] + 1.0 if self._last_pose is None else self._last_pose,
                              pose[:-1]])  # fmt: skip
        fresh = (pose != previous).any(axis=1)
        self._last_pose = pose[-1:]
        ordinal = self._fresh + np.cumsum(fresh) - 1
        self._fresh += int(fresh.sum())
        start = fresh & (ordinal % self._stride == 0) & (rows[:, COL["t"]] >= self._since)
        block = np.hstack([rows[:, _COLUMNS], start[:, None].astype(float)])
        buffer = np.vstack([self._tail, block])
        last = int(self.steps[-1])
        done = max(0, len(buffer) - last)
        starts = np.flatnonzero(buffer[:done, -1] > 0.5)
        if len(starts):
            self._sums_of(starts, buffer, self.tick, self.steps, self._friction, self.model,
                          self._sums, self._counts)  # fmt: skip
        self._tail = buffer[done:]

    def result(self) -> dict:
        """``diagnostics.prediction_rms`` (module docstring)."""
        horizons = []
        each = zip(self.horizons, self.steps, self._sums, self._counts, strict=True)
        for k, steps, sums, n in each:
            rms = [float(r) for r in np.sqrt(sums / n)] if n else [None] * 3
            horizons.append({
                "k": int(k), "seconds": float(steps * self.tick), "starts": int(n),
                "x": rms[0], "y": rms[1], "theta": rms[2],
            })  # fmt: skip
        return {
            "interval": self.interval,
            "model": "the spec's model" if self.model else "kinematic",
            "ranked_by": int(self.ranked_by),
            "horizons": horizons,
        }


def position_rms(prediction: dict, k: int | None = None) -> float | None:
    """√(RMS_x² + RMS_y²) at horizon k (default the ranking one): the figure that ranks."""
    k = prediction["ranked_by"] if k is None else k
    for h in prediction["horizons"]:
        if h["k"] == k and h["x"] is not None:
            return math.hypot(h["x"], h["y"])
    return None


def prediction_score(prediction: dict, k: int | None = None) -> float | None:
    """What ``diffobs tune`` minimises by the prediction: at horizon k (default the ranking
    one) the RMS of x, y and θ each over its own at the shortest horizon (where the
    measurement noise dominates), combined as √(mean of their squares); unit-free, so the
    heading weighs as the position does."""
    k = prediction["ranked_by"] if k is None else k
    by_k = {h["k"]: h for h in prediction["horizons"]}
    first, at = by_k[min(by_k)], by_k.get(k)
    if at is None or at["x"] is None:
        return None
    ratios = [at[c] / first[c] for c in ("x", "y", "theta") if first[c]]
    return math.sqrt(sum(r * r for r in ratios) / len(ratios)) if ratios else None
