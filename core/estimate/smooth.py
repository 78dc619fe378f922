"""``diffobs estimate --smooth``: the Rauch–Tung–Striebel smoother over a Kalman filter's
forward pass (:mod:`diffobs.core.sim.smoothing`), written as ``/observer/smoothed``
(docs/design.md §Smoother, docs/mcap.md).

Memory stays bounded for a long log: a first forward pass hands over its steps block by
block and they are spilled to an unnamed temporary file beside the output (:data:`STEP`
numbers, 536 bytes a step); the backward pass reads them from the end :data:`BLOCK` steps
at a time, and the smoothed ticks (7 numbers each) go to a second such file. The filter
then runs again, the same to the bit, and writes the file with the smoothed ticks beside
its own block by block, so the file's messages stay in log-time order (docs/mcap.md). Both
temporary files vanish when the estimate ends, whole or not.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..runs.metrics import RunningStats
from ..signals import COL, SMOOTHED_TOPIC, n_columns
from ..sim.observers.kalman_algebra import N_MEAN, unpack
from ..sim.smoothing import N_STATE, POSTERIOR, STEP, TICK
from .forward import forward_pass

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


class SmoothedRows:
    """The smoothed ticks (:meth:`Smoother.smooth`) as the rows of ``/observer/smoothed``,
    handed out block by block as the writing pass goes, with their errors against ``truth``
    (rows (x, y, θ, v, ω) per tick, if given) and those errors' metrics."""

    def __init__(self, smoothed: np.ndarray, tick_ns: int, truth, duration: float) -> None:
        self._smoothed, self._tick_ns, self._truth = smoothed, tick_ns, truth
        late = duration / 2
        self._stats = RunningStats(("v_bar", "omega_bar"), late) if truth is not None else None

    def rows(self, first: int, n: int) -> np.ndarray:
        part = np.asarray(self._smoothed[first : first + n])
        rows = np.zeros((len(part), n_columns()))
        rows[:, COL["t"]] = np.arange(first, first + len(part)) * self._tick_ns / 1e9
        for j, name in enumerate(_SMOOTHED):
            rows[:, COL[name]] = part[:, j]
        if self._truth is not None:
            rows[:, COL["v_bar"]] = part[:, 3] - self._truth[first : first + len(part), 3]
            rows[:, COL["omega_bar"]] = part[:, 4] - self._truth[first : first + len(part), 4]
            self._stats.add(rows)  # type: ignore[union-attr]  # kept with a truth
        return rows

    def summary(self) -> dict:
        """The summary's ``smoothed``: its topic, and its errors' metrics with a truth."""
        return {"topic": SMOOTHED_TOPIC, "metrics": self._stats.result() if self._stats else {}}


def smoothing_pass(plan, out: Path, truth, duration: float, should_stop=None, progress=None):
    """The forward pass that stores the smoother's steps and the backward pass over them
    (as the first half of ``progress``): the :class:`SmoothedRows` and None, or None and
    the summary's ``smoothed`` saying why there are none (the pass did not end ``ok``)."""
    inputs = plan.inputs
    smoother = Smoother(out.resolve().parent)
    halved = None if progress is None else (lambda done, total: progress(done, 2 * total))
    status, done = forward_pass(plan.loaded.spec, inputs, lambda first, rows: None,
                                smoother=smoother, should_stop=should_stop,
                                progress=halved)  # fmt: skip
    if status != "ok":
        return None, {"topic": None, "why": f"the filter's pass {status}: not smoothed"}
    smoothed = smoother.smooth(done)
    return SmoothedRows(smoothed, inputs.tick_ns, truth, duration), None
