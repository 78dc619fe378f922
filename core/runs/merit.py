"""The two figures of merit of an estimator, defined once (docs/design.md §Figures of merit).

- **Settling time** t_s of an error e (v̄ or ω̄): the first time after which
  |e(t)| ≤ 0.02·|e(0)| for the rest of the run. It is a property of the noise-free run (the
  noise-free twin of a noisy one: same spec, ``noise: none``, same start); under noise it
  is undefined, since the noise alone keeps |e| above any small bound now and then.
  On logged samples: with k the last sample above the bound, t_s is where |e| crosses the
  bound between samples k and k + 1, |e| taken as linear between them (so t_s of a sampled
  exponential e(0)·e^(−t/τ) is τ·ln 50 to O(h²), not to the sample interval h). t_s = t(0)
  when no sample is above it, ∞ when the last sample is, NaN when e(0) = 0 (nothing to
  settle).
- **Late RMS** of e over a window [t_a, t_b], both ends included:
  √(mean of e(t_i)² over the samples t_a ≤ t_i ≤ t_b). The study's window is [10, 20] s of
  a 20-s run (:data:`LATE_WINDOW`); a report's, the run's second half.
"""

from __future__ import annotations

import math

import numpy as np

SETTLE_FRACTION = 0.02  # |e| ≤ 2 % of |e(0)|
LATE_WINDOW = (10.0, 20.0)  # s


def settling_time(t: np.ndarray, e: np.ndarray, fraction: float = SETTLE_FRACTION) -> float:
    """The first time after which |e| ≤ ``fraction``·|e(0)| for the rest of ``t``: linear
    between the last sample above the bound and the next; ∞ if the last sample is above,
    NaN if e(0) = 0."""
    t = np.asarray(t, dtype=float)
    magnitude = np.abs(np.asarray(e, dtype=float))
    if len(t) == 0 or len(t) != len(magnitude):
        raise ValueError("settling_time needs equally long, non-empty t and e")
    bound = fraction * magnitude[0]
    if not bound > 0:
        return math.nan
    above = np.flatnonzero(magnitude > bound)
    if not len(above):
        return float(t[0])
    k = int(above[-1])
    if k == len(t) - 1:
        return math.inf
    # |e| falls from above the bound at k to at most the bound at k + 1
    share = (magnitude[k] - bound) / (magnitude[k] - magnitude[k + 1])
    return float(t[k] + share * (t[k + 1] - t[k]))


def late_rms(t: np.ndarray, e: np.ndarray, window: tuple[float, float] = LATE_WINDOW) -> float:
    """√(mean e²) over the samples with window[0] ≤ t ≤ window[1]; ValueError if none."""
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    inside = (t >= window[0]) & (t <= window[1])
    if not inside.any():
        raise ValueError(f"no sample in the late window [{window[0]:g}, {window[1]:g}] s")
    return float(np.sqrt(np.mean(e[inside] ** 2)))


def second_half(t: np.ndarray) -> tuple[float, float]:
    """The late window of a single run: its second half, [t(0) + T/2, t(end)]."""
    return float(t[0] + 0.5 * (t[-1] - t[0])), float(t[-1])
