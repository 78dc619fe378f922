"""Percentiles along the last axis, equal to numpy's (``method="linear"``) bit for bit, fast.

A Monte Carlo's statistics need the 5th, 50th and 95th percentile over N runs at every tick
and signal: 120 000 groups of 1000 values for 1000 runs × 20 s at 1 kHz. ``np.percentile``
partitions each group (~40 µs a group here, 5 s in all); :func:`percentiles` finds the six
order statistics it needs by one bucket pass (~3 µs a group) and then interpolates with
numpy's own formula, so the result is the same float64.

Selection: with ``lo, hi`` the group's min and max, value x goes to bucket
``⌊(x − lo)·B/(hi − lo)⌋``. Rounded subtraction and multiplication are monotone, so bucket
order is value order: the k-th smallest value lies in the bucket where the running count
passes k, at rank k minus the count before it. Only those buckets' values are gathered and
sorted. Whatever the distribution this is exact; only the speed depends on it (all values in
one bucket is a plain sort).
"""

from __future__ import annotations

import numpy as np
from numba import njit


def percentiles(values: np.ndarray, q) -> np.ndarray:
    """``np.percentile(values, q, axis=-1)`` for finite float64 ``values`` of shape (G, N)."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    groups, n = values.shape
    if n == 0:
        raise ValueError("percentiles of an empty set")
    # numpy's steps for method="linear" (numpy/lib/_function_base_impl.py: percentile,
    # _quantile, _get_indexes, _get_gamma, _lerp), in the same float64 operations.
    quantiles = np.true_divide(np.asarray(q, dtype=np.float64), 100)
    virtual = (n - 1) * quantiles
    previous = np.floor(virtual)
    following = previous + 1
    above = virtual >= n - 1
    previous[above] = -1
    following[above] = -1
    below = virtual < 0
    previous[below] = 0
    following[below] = 0
    gamma = (virtual - previous).reshape(-1, 1)
    lower = previous.astype(np.intp) % n
    upper = following.astype(np.intp) % n
    ranks = np.unique(np.concatenate([lower, upper]))
    picked = np.empty((groups, len(ranks)))
    _order_statistics(values, ranks.astype(np.int64), picked)
    a = picked[:, np.searchsorted(ranks, lower)].T
    b = picked[:, np.searchsorted(ranks, upper)].T
    diff_b_a = b - a
    result = np.add(a, diff_b_a * gamma)
    np.subtract(b, diff_b_a * (1 - gamma), out=result, where=np.broadcast_to(gamma >= 0.5, a.shape))
    return result


def load_compiled() -> None:
    """Load the compiled selection into this process (before forking workers that use it)."""
    _order_statistics(np.zeros((1, 1)), np.zeros(1, np.int64), np.empty((1, 1)))


@njit(cache=True, boundscheck=False)
def _order_statistics(values, ranks, out):
    """``out[g, j]`` = the ``ranks[j]``-th smallest (0-based) of ``values[g]``; ranks ascending."""
    groups, n = values.shape
    n_ranks = len(ranks)
    n_buckets = 16
    while n_buckets < n // 2 and n_buckets < 4096:  # ~2 values a bucket
        n_buckets *= 2
    counts = np.zeros(n_buckets, np.int64)
    needed = np.zeros(n_buckets, np.bool_)
    bucket = np.empty(n, np.int64)
    gathered = np.empty(n)
    rank_bucket = np.empty(n_ranks, np.int64)
    rank_before = np.empty(n_ranks, np.int64)  # values in buckets below rank_bucket
    for g in range(groups):
        row = values[g]
        lo = row[0]
        hi = row[0]
        for i in range(1, n):
            x = row[i]
            if x < lo:
                lo = x
            if x > hi:
                hi = x
        if lo == hi:  # all equal (numpy would return one of them: the same value)
            for j in range(n_ranks):
                out[g, j] = lo
            continue
        scale = n_buckets / (hi - lo)
        if not scale < np.inf:  # hi − lo below ~1e-305: one bucket, a plain sort
            scale = 0.0
        counts[:] = 0
        for i in range(n):
            b = int((row[i] - lo) * scale)
            if b >= n_buckets:
                b = n_buckets - 1
            bucket[i] = b
            counts[b] += 1
        # the bucket of every rank, and how many values lie below it
        j = 0
        below = 0
        for b in range(n_buckets):
            c = counts[b]
            while j < n_ranks and ranks[j] < below + c:
                rank_bucket[j] = b
                rank_before[j] = below
                needed[b] = True
                j += 1
            below += c
            if j == n_ranks:
                break
        m = 0
        for i in range(n):
            if needed[bucket[i]]:
                gathered[m] = row[i]
                m += 1
        chosen = gathered[:m]
        chosen.sort()
        # in the sorted gathered values a bucket starts after the needed buckets below it
        offset = 0
        previous = rank_bucket[0]
        for j in range(n_ranks):
            b = rank_bucket[j]
            if b != previous:
                offset += counts[previous]
                previous = b
            out[g, j] = chosen[offset + ranks[j] - rank_before[j]]
            needed[b] = False
