"""A recorded log put on the identification's grid: the torques the model is driven by and
the pose it is compared with.

The grid is the estimate's (:func:`diffobs.core.estimate.inputs.inputs_on_clock`): log ticks of the
spec's rate from the time both the pose and the torques cover. The torques are taken as
linear between their samples (the grid's points and midpoints, where RK4 reads them); the
pose is compared at its own sample times, the model's pose interpolated linearly between grid
points (an error of h²/8·|z̈|, 10⁻⁷ m at 1 kHz, far below any pose sensor's noise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..estimate.inputs import Inputs


@dataclass(frozen=True)
class GridLog:
    h: float  # the grid's step [s]
    n_steps: int
    u: np.ndarray  # (2n + 1, 2): U1 = τ1 + τ2, U2 = τ1 − τ2 at t = 0, h/2, h, …
    pose_t: np.ndarray  # (m,) the pose's sample times [s] from the origin, within the grid
    pose: np.ndarray  # (m, 3): x_m, y_m, θ_m (continuous)
    at: np.ndarray  # (m,) grid index left of each pose sample
    frac: np.ndarray  # (m,) its weight on the next grid point
    sigma: np.ndarray  # (3,) each pose channel's noise, from its second differences
    floored: tuple[bool, bool, bool] = (False, False, False)  # a channel without noise

    @property
    def duration(self) -> float:
        return self.n_steps * self.h

    def grid_t(self) -> np.ndarray:
        return np.arange(self.n_steps + 1) * self.h

    def at_samples(self, on_grid: np.ndarray) -> np.ndarray:
        """Values on the grid (first axis) interpolated at the pose's sample times."""
        lo, w = on_grid[self.at], self.frac.reshape((-1,) + (1,) * (on_grid.ndim - 1))
        return lo + w * (on_grid[self.at + 1] - lo)

    def on_grid(self, values: np.ndarray) -> np.ndarray:
        """Pose-sample values (m, k) interpolated linearly at the grid's points."""
        t = self.grid_t()
        return np.column_stack([np.interp(t, self.pose_t, c) for c in values.T])


def log_of(inputs: Inputs) -> GridLog:
    h = inputs.tick_ns / 1e9
    n = inputs.n_ticks - 1
    tau1, tau2 = inputs.inputs[:, 2], inputs.inputs[:, 3]
    t_in = inputs.input_t / 1e9
    half = np.arange(2 * n + 1) * (0.5 * h)
    u = np.column_stack([np.interp(half, t_in, tau1 + tau2), np.interp(half, t_in, tau1 - tau2)])
    t = inputs.pose_t / 1e9
    keep = (inputs.pose_t >= 0) & (inputs.pose_t <= n * inputs.tick_ns)
    t, pose = t[keep], inputs.pose[keep]
    at = np.minimum((inputs.pose_t[keep] // inputs.tick_ns).astype(np.int64), max(n - 1, 0))
    frac = t / h - at
    sigma, floored = noise_sigma(pose)
    return GridLog(h, n, np.ascontiguousarray(u), t, pose, at, frac, sigma, floored)


def noise_sigma(pose: np.ndarray) -> tuple[np.ndarray, tuple[bool, bool, bool]]:
    """Each channel's noise σ from its second differences: white noise n gives
    Var(Δ²n) = 6σ², while a smooth motion's Δ²z is h²·z̈, far below it at a pose sensor's rate.
    The median absolute deviation (×1.4826) keeps outliers out. The level sets the channels'
    relative weights only: the covariance is scaled by χ²ᵣ. A channel without noise (a
    simulation's, a quantised sensor's) is floored at 10⁻⁹ of its span, and said so."""
    d2 = pose[2:] - 2.0 * pose[1:-1] + pose[:-2]
    mad = np.median(np.abs(d2 - np.median(d2, axis=0)), axis=0)
    sigma = 1.4826 * mad / np.sqrt(6.0)
    floor = 1e-9 * np.maximum(np.ptp(pose, axis=0), 1.0)
    floored = tuple(bool(x) for x in sigma < floor)
    return np.maximum(sigma, floor), floored  # type: ignore[return-value]  # three channels
