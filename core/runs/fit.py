"""The exponential bound of eq. (13): ‖ē(t)‖ ≤ m·exp(−ρ·t)·‖ē(0)‖, fitted to a run.

ρ is the slope of a least-squares line through log‖ē‖ over the decay window: from the start
until the signal first reaches its floor, the larger of ``floor`` × its start (rounding) and
three times the RMS of the run's last quarter (a noise level, zero for a noise-free run).
m is then the smallest constant for which the bound holds at every logged time of that window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FLOOR = 1e-9  # relative to the start: below this, rounding (not dynamics) sets the slope


@dataclass(frozen=True)
class ExpFit:
    rho: float  # decay rate [1/s]
    m: float  # overshoot constant of eq. (13) [1]
    t0: float  # fitted window [s]
    t1: float

    def bound(self, t: np.ndarray, start: float) -> np.ndarray:
        return self.m * np.exp(-self.rho * (t - self.t0)) * start


def fit_exponential(
    t: np.ndarray,
    magnitude: np.ndarray,
    t0: float | None = None,
    t1: float | None = None,
    floor: float = FLOOR,
) -> ExpFit | None:
    """Fit ρ and m to a non-negative ``magnitude`` over [t0, t1] (default: the decay window).

    Returns None when the window has fewer than 10 positive samples (nothing to fit).
    """
    t = np.asarray(t, float)
    magnitude = np.asarray(magnitude, float)
    lo = t[0] if t0 is None else t0
    window = t >= lo
    start = magnitude[window][0] if window.any() else 0.0
    if start <= 0:
        return None
    if t1 is None:
        tail = magnitude[t >= t[0] + 0.75 * (t[-1] - t[0])]
        level = max(floor * start, 3.0 * float(np.sqrt(np.mean(tail**2))) if len(tail) else 0.0)
        below = np.nonzero(window & (magnitude <= level))[0]
        t1 = t[below[0]] if len(below) else t[-1]
    window &= (t <= t1) & (magnitude > 0)
    if window.sum() < 10:
        return None
    slope, _ = np.polyfit(t[window] - lo, np.log(magnitude[window]), 1)
    rho = -float(slope)
    m = float(np.max(magnitude[window] * np.exp(rho * (t[window] - lo))) / start)
    return ExpFit(rho=rho, m=m, t0=float(lo), t1=float(t1))
