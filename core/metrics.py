"""Streaming statistics of the logged signals for ``diffobs.summary``: final, peak |·|, RMS."""

from __future__ import annotations

import math

import numpy as np

from .signals import COL


class RunningStats:
    """Accumulates initial, final, peak |·| and RMS of some columns over blocks of rows."""

    def __init__(self, names: tuple[str, ...]) -> None:
        self.names = names
        self._cols = [COL[n] for n in names]
        self._count = 0
        self._sum_sq = np.zeros(len(names))
        self._peak = np.zeros(len(names))
        self._initial = np.full(len(names), math.nan)
        self._final = np.full(len(names), math.nan)
        self._t_peak = np.zeros(len(names))

    def add(self, rows: np.ndarray) -> None:
        if not len(rows):
            return
        # one contiguous row per signal (4x faster to reduce than the strided columns)
        values = rows.T[self._cols]
        if self._count == 0:
            self._initial = values[:, 0].copy()
        self._count += len(rows)
        self._sum_sq += np.einsum("ij,ij->i", values, values)
        self._final = values[:, -1].copy()
        magnitude = np.abs(values, out=values)
        at = magnitude.argmax(axis=1)
        block_peak = magnitude[range(len(self._cols)), at]
        better = block_peak > self._peak
        self._peak = np.where(better, block_peak, self._peak)
        self._t_peak = np.where(better, rows[at, COL["t"]], self._t_peak)

    def result(self) -> dict[str, dict[str, float]]:
        """{signal: {initial, final, peak, t_peak, rms}}; empty when nothing was added."""
        if self._count == 0:
            return {}
        rms = np.sqrt(self._sum_sq / self._count)
        return {
            name: {
                "initial": float(self._initial[i]),
                "final": float(self._final[i]),
                "peak": float(self._peak[i]),
                "t_peak": float(self._t_peak[i]),
                "rms": float(rms[i]),
            }
            for i, name in enumerate(self.names)
        }
