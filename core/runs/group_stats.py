"""Statistics of groups of values (the last axis), equal to numpy's bit for bit, fast.

A Monte Carlo's statistics are over N runs at every tick and signal: 120 000 groups of 1000
values for 1000 runs × 20 s at 1 kHz. numpy would partition each group for its percentiles
and make three temporaries for its std; :func:`group_statistics` makes one compiled pass per
group (docs/performance.md):

- mean and population std as numpy computes them over a contiguous axis: the sum by numpy's
  pairwise summation (``pairwise_sum`` in numpy/_core/src/umath/loops_utils.h.src: plain
  below 8 values, 8 interleaved partial sums up to 128, halves rounded down to a multiple of
  8 above), divided by N; std = sqrt(pairwise sum of (x − mean)² / N). The tests check this
  against the installed numpy;
- max |x| = max(|min|, |max|);
- percentiles (``method="linear"``) from the order statistics they need, found by a bucket
  pass and interpolated with numpy's own formula.

Selection: with ``lo, hi`` the group's min and max, value x goes to bucket
``⌊(x − lo)·B/(hi − lo)⌋``. Rounded subtraction and multiplication are monotone, so bucket
order is value order: the k-th smallest value lies in the bucket where the running count
passes k, at rank k minus the count before it. Only those buckets' values are gathered and
sorted. Whatever the distribution this is exact; only the speed depends on it (all values in
one bucket is a plain sort).
"""

from __future__ import annotations

import numpy as np

from ..sim.numba_jit import jit


def group_statistics(values: np.ndarray, q) -> dict[str, np.ndarray]:
    """For finite float64 ``values`` of shape (G, N), over the last axis: ``mean``, ``std``
    and ``max_abs`` (shape (G,)) and ``percentiles`` (shape (len(q), G)), each equal to
    numpy's ``mean``, ``std``, ``abs(...).max`` and ``percentile(..., q)``."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    groups, n = values.shape
    if n == 0:
        raise ValueError("statistics of an empty set")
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
    mean, std, max_abs = np.empty(groups), np.empty(groups), np.empty(groups)
    program = _pairwise_program(n)
    _group_pass(values, ranks.astype(np.int64), program, picked, mean, std, max_abs)
    a = picked[:, np.searchsorted(ranks, lower)].T
    b = picked[:, np.searchsorted(ranks, upper)].T
    diff_b_a = b - a
    result = np.add(a, diff_b_a * gamma)
    np.subtract(b, diff_b_a * (1 - gamma), out=result, where=np.broadcast_to(gamma >= 0.5, a.shape))
    return {"mean": mean, "std": std, "max_abs": max_abs, "percentiles": result}


def percentiles(values: np.ndarray, q) -> np.ndarray:
    """``np.percentile(values, q, axis=-1)`` for finite float64 ``values`` of shape (G, N)."""
    return group_statistics(values, q)["percentiles"]


def load_compiled() -> None:
    """Load the compiled pass into this process (before forking workers that use it)."""
    one = np.empty(1)
    ranks, program = np.zeros(1, np.int64), _pairwise_program(1)
    _group_pass(np.zeros((1, 1)), ranks, program, np.empty((1, 1)), one, one, one)
    slab = np.zeros((1, 1, 1, 8))
    scatter_runs(np.zeros((1, 1, 1)), np.ones(1, np.int64), np.zeros(1, np.int64), slab, 0)
    gather_groups(slab, 0, 1, np.empty((1, 1, 1)))


@jit
def scatter_runs(rows, counts, columns, slab, first):
    """Runs ``first … first + m − 1`` into a Monte Carlo slab: ``slab[s, t // 8, first + k,
    t % 8] = rows[k, t, columns[s]]`` for the ``counts[k]`` rows t of run k (m = len(counts)).

    The slab is (signals, ticks / 8, runs, 8): eight ticks of a run are one cache line, so
    eight consecutive runs written together fill 512 contiguous bytes (one run alone would
    touch a line every 64·N bytes, each a cache miss), and eight ticks of all runs are one
    contiguous block for :func:`gather_groups`."""
    for block in range((max(counts) + 7) >> 3):
        for k in range(len(counts)):
            for j in range(8):
                t = block * 8 + j
                if t < counts[k]:
                    for s in range(len(columns)):
                        slab[s, block, first + k, j] = rows[k, t, columns[s]]


@jit
def gather_groups(slab, start, stop, out):
    """``out[t − start, s, r]`` = tick t of signal s of run r in ``slab`` (:func:`scatter_runs`)
    for ``start ≤ t < stop``: the groups laid out for :func:`group_statistics`, each tick's
    N values of a signal contiguous."""
    n_signals, _, n_runs, _ = slab.shape
    for s in range(n_signals):
        for block in range(start >> 3, (stop + 7) >> 3):
            for r in range(n_runs):
                for j in range(8):
                    t = block * 8 + j
                    if start <= t < stop:
                        out[t - start, s, r] = slab[s, block, r, j]


def _pairwise_program(n: int) -> np.ndarray:
    """numpy's pairwise summation tree for n values, as a postfix program for
    :func:`_pairwise_sum`: rows ``(lo, count)`` push the block sum of ``a[lo : lo + count]``
    (count ≤ 128), rows ``(-1, 0)`` pop two sums and push theirs. (A compiled recursive
    function would be simpler, but numba's cache cannot load one: it crashes.)"""
    program: list[tuple[int, int]] = []

    def visit(lo: int, count: int) -> None:
        if count <= 128:
            program.append((lo, count))
            return
        half = count // 2
        half -= half % 8
        visit(lo, half)
        visit(lo + half, count - half)
        program.append((-1, 0))

    visit(0, n)
    return np.array(program, dtype=np.int64)


@jit
def _block_sum(a, lo, n):
    """numpy's pairwise_sum of ``a[lo : lo + n]`` for n ≤ 128 (plain below 8)."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@jit
def _pairwise_sum(a, program, stack):
    """Run a :func:`_pairwise_program` over ``a``; ``stack`` is scratch of its depth."""
    top = 0
    for k in range(len(program)):
        lo = program[k, 0]
        if lo >= 0:
            stack[top] = _block_sum(a, lo, program[k, 1])
            top += 1
        else:
            top -= 1
            stack[top - 1] = stack[top - 1] + stack[top]
    return stack[0]


@jit
def _group_pass(values, ranks, program, out, mean, std, max_abs):
    """Per group g: mean, std, max |·| and ``out[g, j]`` = the ``ranks[j]``-th smallest
    (0-based) of ``values[g]`` (ranks ascending)."""
    groups, n = values.shape
    squares = np.empty(n)
    stack = np.empty(len(program) + 1)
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
        lo, hi = row.min(), row.max()
        m = _pairwise_sum(row, program, stack) / n
        for i in range(n):
            d = row[i] - m
            squares[i] = d * d
        mean[g] = m
        std[g] = np.sqrt(_pairwise_sum(squares, program, stack) / n)
        max_abs[g] = max(abs(lo), abs(hi))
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
