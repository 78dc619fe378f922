"""Thin a signal (or a band) for plotting without losing its extremes: min and max per pixel
column."""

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


def band_decimate(
    t: np.ndarray, lo: np.ndarray, hi: np.ndarray, columns: int = 1000
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A band (t, lo ≤ hi) thinned to ``2·columns`` points that never shrinks.

    On the column grid of :func:`~diffobs.reports.decimate.minmax_decimate`, each column
    keeps its first and last tick with the column's smallest ``lo`` and largest ``hi``,
    widened to those of the neighbouring columns: a segment of a min/max-decimated line
    joins points of two neighbouring columns, so a line that lies in the full band lies in
    the thinned one. Every point is at a logged tick and every value is one of ``lo``
    (``hi``); a short signal is returned as it is.
    """
    n = len(t)
    if n <= 2 * columns + 2:
        return t, lo, hi
    edges = np.linspace(0, n, columns + 1).astype(int)
    low = np.minimum.reduceat(lo, edges[:-1])
    high = np.maximum.reduceat(hi, edges[:-1])
    low = np.minimum(low, np.minimum(np.r_[low[:1], low[:-1]], np.r_[low[1:], low[-1:]]))
    high = np.maximum(high, np.maximum(np.r_[high[:1], high[:-1]], np.r_[high[1:], high[-1:]]))
    ticks = np.column_stack([edges[:-1], edges[1:] - 1]).ravel()  # each column's two ends
    return t[ticks], np.repeat(low, 2), np.repeat(high, 2)
