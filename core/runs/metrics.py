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
        _accumulate_rows(
            rows, self._cols, COL["t"], self._count == 0,
            self._initial, self._final, self._sum_sq, self._peak, self._t_peak,
        )  # fmt: skip
        self._count += len(rows)
        late = rows[np.searchsorted(rows[:, COL["t"]], self.late_from) :][:, self._cols]
        self._late_count += len(late)
        self._late_sum_sq += np.einsum("ij,ij->j", late, late)

    def result(self) -> dict[str, dict[str, float]]:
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
def _accumulate_rows(rows, cols, t_col, first, initial, final, sum_sq, peak, t_peak):
    """One block into the running values of columns ``cols``: the first row's (if ``first``),
    the last row's, Σ x², and the first largest |x| with its time (a later block must beat
    it strictly)."""
    n = rows.shape[0]
    for j in range(len(cols)):
        c = cols[j]
        if first:
            initial[j] = rows[0, c]
        final[j] = rows[n - 1, c]
        total = 0.0
        best = peak[j]
        at = -1
        for i in range(n):
            x = rows[i, c]
            total += x * x
            if abs(x) > best:
                best = abs(x)
                at = i
        sum_sq[j] += total
        if at >= 0:
            peak[j] = best
            t_peak[j] = rows[at, t_col]
