"""Thin a signal for plotting without losing its extremes: min and max per pixel column."""

from __future__ import annotations

import numpy as np


def minmax_decimate(
    t: np.ndarray, y: np.ndarray, columns: int = 1000
) -> tuple[np.ndarray, np.ndarray]:
    """At most ``2·columns + 2`` points of (t, y): in each of ``columns`` equal time bins the
    sample with the smallest and the one with the largest y, in time order, plus both ends.

    Every returned point is a sample of the input (nothing is interpolated), so the peak and
    the trough of every bin, and hence of the whole signal, survive.
    """
    n = len(t)
    if n <= 2 * columns + 2:
        return t, y
    edges = np.linspace(0, n, columns + 1).astype(int)
    starts = edges[:-1]
    lo = np.minimum.reduceat(y, starts)
    hi = np.maximum.reduceat(y, starts)
    # index of the first min / max in each bin
    index = np.arange(n)
    bin_of = np.repeat(np.arange(columns), np.diff(edges))
    is_lo = y == lo[bin_of]
    is_hi = y == hi[bin_of]
    first_lo = np.full(columns, n)
    first_hi = np.full(columns, n)
    np.minimum.at(first_lo, bin_of[is_lo], index[is_lo])
    np.minimum.at(first_hi, bin_of[is_hi], index[is_hi])
    keep = np.unique(np.concatenate([[0, n - 1], first_lo, first_hi]))
    return t[keep], y[keep]
