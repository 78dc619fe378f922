"""core/runs/metrics.py: a run's metrics do not depend on where its blocks end."""

import numpy as np
import pytest
from diffobs.core import COL
from diffobs.core.runs.metrics import RunningStats
from diffobs.core.signals import N_COLUMNS

NAMES = ("v_bar", "theta_bar")


def _rows(n: int) -> np.ndarray:
    rng = np.random.default_rng(5)
    rows = rng.standard_normal((n, N_COLUMNS)) * np.exp(-np.linspace(0, 5, n))[:, None]
    rows[:, COL["t"]] = np.arange(n) * 1e-3
    return rows


def _metrics(rows: np.ndarray, cuts) -> dict:
    stats = RunningStats(NAMES, late_from=0.5)
    for a, b in zip([0, *cuts], [*cuts, len(rows)], strict=True):
        stats.add(rows[a:b])
    return stats.result()


def test_blocks_anywhere_give_the_same_metrics_bit_for_bit():
    """1001 rows whole, in blocks of 256, of 1 and 999, and cut at the late window's start
    (t = 0.5 s, row 500): the same floats, as a Monte Carlo's slabs and a run alone need."""
    rows = _rows(1001)
    whole = _metrics(rows, [])
    for cuts in ([256, 512, 768], [1, 1000], [500], [499, 501]):
        assert _metrics(rows, cuts) == whole, cuts
    for i, name in enumerate(NAMES):  # and they are the sums they name
        column, late = rows[:, COL[name]], rows[500:, COL[name]]
        m = whole[name]
        assert m["rms"] == pytest.approx(np.sqrt(np.mean(column**2)), rel=1e-13)
        assert m["late_rms"] == pytest.approx(np.sqrt(np.mean(late**2)), rel=1e-13)
        assert m["peak"] == np.abs(column).max() and m["final"] == column[-1], i
