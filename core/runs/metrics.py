"""Streaming statistics of the logged signals for ``diffobs.summary``: final, peak |·|, RMS,
and the RMS of the run's second half (``late_rms``: past the transient, the error an
observer keeps)."""

from __future__ import annotations

import math

import numpy as np

from ..signals import COL
from ..sim.numba_jit import jit


class RunningStats:
    """Accumulates initial, final, peak |·| and RMS of some columns over blocks of rows."""

    def __init__(self, names: tuple[str, ...], late_from: float = 0.0) -> None:
        self.names = names
        self.late_from = late_from  # the second half starts here [s]
        self._late_count = 0
        self._late_sum_sq = np.zeros(len(names))
        self._cols = np.array([COL[n] for n in names], dtype=np.int64)
        self._count = 0
        self._sum_sq = np.zeros(len(names))
        self._peak = np.zeros(len(names))
        self._initial = np.full(len(names), math.nan)
        self._final = np.full(len(names), math.nan)
        self._t_peak = np.zeros(len(names))

    def add(self, rows: np.ndarray) -> None:
        if not len(rows):
            return
        self._late_count += _accumulate_rows(
            rows, self._cols, COL["t"], self._count == 0, self.late_from,
            self._initial, self._final, self._sum_sq, self._late_sum_sq, self._peak, self._t_peak,
        )  # fmt: skip
        self._count += len(rows)

    def result(self) -> dict[str, dict[str, float | None]]:
        """{signal: {initial, final, peak, t_peak, rms, late_rms}}; empty when nothing was
        added; ``late_rms`` None for a run that stopped before its second half."""
        if self._count == 0:
            return {}
        rms = np.sqrt(self._sum_sq / self._count)
        late = np.sqrt(self._late_sum_sq / max(self._late_count, 1))
        return {
            name: {
                "initial": float(self._initial[i]),
                "final": float(self._final[i]),
                "peak": float(self._peak[i]),
                "t_peak": float(self._t_peak[i]),
                "rms": float(rms[i]),
                "late_rms": float(late[i]) if self._late_count else None,
            }
            for i, name in enumerate(self.names)
        }


@jit
def _accumulate_rows(rows, cols, t_col, first, late_from, initial, final, sum_sq, late_sum_sq,
                     peak, t_peak):  # fmt: skip
    """One block into the running values of columns ``cols``: the first row's (if ``first``),
    the last row's, Σ x² and Σ x² from ``late_from`` [s] on, and the first largest |x| with
    its time (a later block must beat it strictly); returns the block's rows from
    ``late_from`` on. The sums run on from the previous block's, one row after another, so
    they do not depend on where the blocks end: a run in a Monte Carlo's slabs and the same
    run alone get the same metrics, bit for bit."""
    n = rows.shape[0]
    late_rows = 0
    for i in range(n):
        if rows[i, t_col] >= late_from:
            late_rows += 1
    start = n - late_rows  # t increases along the rows
    for j in range(len(cols)):
        c = cols[j]
        if first:
            initial[j] = rows[0, c]
        final[j] = rows[n - 1, c]
        total = sum_sq[j]
        late = late_sum_sq[j]
        best = peak[j]
        at = -1
        for i in range(n):
            x = rows[i, c]
            total += x * x
            if i >= start:
                late += x * x
            if abs(x) > best:
                best = abs(x)
                at = i
        sum_sq[j] = total
        late_sum_sq[j] = late
        if at >= 0:
            peak[j] = best
            t_peak[j] = rows[at, t_col]
    return late_rows
