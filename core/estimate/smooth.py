"""``diffobs estimate --smooth``: the Rauch–Tung–Striebel smoother over a Kalman filter's
forward pass (:mod:`diffobs.core.sim.smoothing`), written as ``/observer/smoothed``
(docs/design.md §Smoother, docs/mcap.md).

Memory stays bounded for a long log: the forward pass hands over its steps block by block
and they are spilled to an unnamed temporary file beside the output (:data:`STEP` numbers,
536 bytes a step); the backward pass reads them from the end :data:`BLOCK` steps at a
time, and the smoothed ticks (7 numbers each) go to a second such file, read forward as
the channel is written. Both files vanish when the estimate ends, whole or not.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..runs.metrics import RunningStats
from ..signals import COL, N_COLUMNS, SMOOTHED_TOPIC
from ..sim.observers.kalman_algebra import N_MEAN, unpack
from ..sim.smoothing import N_STATE, POSTERIOR, STEP, TICK

BLOCK = 4096  # steps in memory at a time in the backward pass
_SMOOTHED = ("x_hat", "y_hat", "theta_hat", "v_hat", "omega_hat", "sigma_v", "sigma_omega")


class Smoother:
    """The forward pass's steps, spilled to a file in ``folder``, and the backward pass."""

    def __init__(self, folder: Path) -> None:
        self._folder = folder
        self._file = tempfile.TemporaryFile(dir=folder, prefix=".smoothing-")
        self.n = 0

    def buffer(self, inputs, done: int, n: int) -> np.ndarray:
        """Room for the steps of ticks ``done … done + n``: one a tick and one at every pose
        sample and event between them."""
        t0, t1 = done * inputs.tick_ns, (done + n) * inputs.tick_ns
        between = sum(
            int(np.searchsorted(times, t1, side="right") - np.searchsorted(times, t0, "right"))
            for times in (inputs.pose_t, inputs.events_t)
        )
        return np.empty((n + between + 1, STEP))

    def add(self, steps: np.ndarray) -> None:
        self._file.write(np.ascontiguousarray(steps).tobytes())
        self.n += len(steps)

    def smooth(self, n_ticks: int) -> np.ndarray:
        """(x̂ˢ, ŷˢ, θ̂ˢ, v̂ˢ, ω̂ˢ, σ_v, σ_ω) at each of the ``n_ticks`` log ticks (a read-only
        array backed by a temporary file)."""
        from ..sim.smoothing import rts_steps  # numba: loaded when an estimate smooths

        self._file.flush()
        steps = np.memmap(self._file, dtype=np.float64, mode="r", shape=(self.n, STEP))
        out = np.memmap(
            tempfile.TemporaryFile(dir=self._folder, prefix=".smoothed-"),
            dtype=np.float64, mode="w+", shape=(n_ticks, len(_SMOOTHED)),
        )  # fmt: skip
        last = np.array(steps[self.n - 1])
        x, cov = unpack(last[POSTERIOR : POSTERIOR + N_STATE])
        k = n_ticks
        if last[TICK] > 0.5:
            k -= 1
            out[k, :N_MEAN] = x
            out[k, N_MEAN:] = np.sqrt(cov[3, 3]), np.sqrt(cov[4, 4])
        end, following = self.n - 1, last
        while end > 0:
            start = max(0, end - BLOCK)
            block = np.array(steps[start:end])
            x, cov, k = rts_steps(block, x, cov, following, out, k)
            following, end = block[0], start
        if k != 0:
            raise RuntimeError(f"the smoother's steps hold {n_ticks - k} of {n_ticks} log ticks")
        return out


def write_smoothed(record, smoother: Smoother, n_ticks: int, tick_ns: int, truth, duration):
    """Write ``/observer/smoothed`` for ``n_ticks`` ticks (its errors against ``truth``,
    rows (x, y, θ, v, ω) per tick, if given) and return its summary entry: the smoothed
    errors' metrics with a truth."""
    smoothed = smoother.smooth(n_ticks)
    stats = (
        RunningStats(("v_bar", "omega_bar"), late_from=duration / 2) if truth is not None else None
    )
    for first in range(0, n_ticks, BLOCK):
        part = np.asarray(smoothed[first : first + BLOCK])
        rows = np.zeros((len(part), N_COLUMNS))
        rows[:, COL["t"]] = np.arange(first, first + len(part)) * tick_ns / 1e9
        for j, name in enumerate(_SMOOTHED):
            rows[:, COL[name]] = part[:, j]
        if truth is not None:
            rows[:, COL["v_bar"]] = part[:, 3] - truth[first : first + len(part), 3]
            rows[:, COL["omega_bar"]] = part[:, 4] - truth[first : first + len(part), 4]
            stats.add(rows)
        record.later(SMOOTHED_TOPIC, first, rows)
    return {"topic": SMOOTHED_TOPIC, "metrics": stats.result() if stats else {}}
