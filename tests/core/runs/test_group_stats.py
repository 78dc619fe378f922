"""core/runs/group_stats.py against numpy: mean, std, max |·| and percentiles, bit for bit."""

import numpy as np
import pytest
from diffobs.core.runs.group_stats import group_statistics, percentiles

Q = [5, 50, 95]
RNG = np.random.default_rng(20261214)


def _cases(n: int):
    normal = RNG.standard_normal((40, n))
    yield "normal", normal
    yield "ties", np.round(normal, 1)
    outlier = normal.copy()
    outlier[:, 0] = 1e9  # one far value puts the rest in one bucket: a plain sort
    yield "outlier", outlier
    yield "constant", np.full((3, n), -2.5)
    yield "tiny spread", 1.0 + 1e-15 * RNG.standard_normal((5, n))
    yield "subnormal spread", 1e-310 * RNG.standard_normal((5, n))
    yield "heavy tails", RNG.standard_cauchy((40, n))
    yield "two values", RNG.choice([-1.0, 3.0], size=(20, n))


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 20, 101, 128, 129, 1000, 1003, 4097])
def test_equals_numpy_bit_for_bit(n):
    for name, values in _cases(n):
        ours = percentiles(values, Q)
        theirs = np.percentile(values, Q, axis=-1)
        assert ours.shape == theirs.shape == (3, len(values))
        np.testing.assert_array_equal(ours, theirs, err_msg=f"{name}, n = {n}")
        stats = group_statistics(values, Q)
        np.testing.assert_array_equal(stats["mean"], values.mean(axis=-1), err_msg=name)
        np.testing.assert_array_equal(stats["std"], values.std(axis=-1), err_msg=name)
        np.testing.assert_array_equal(stats["max_abs"], np.abs(values).max(axis=-1))


def test_other_percentiles_and_the_ends():
    values = RNG.standard_normal((30, 257))
    q = [0, 1, 33.3, 50, 99.9, 100]
    np.testing.assert_array_equal(percentiles(values, q), np.percentile(values, q, axis=-1))


def test_empty_groups_are_refused():
    with pytest.raises(ValueError, match="empty"):
        percentiles(np.empty((3, 0)), Q)
