"""The bench's bound on the Monte Carlo's fixed cost (bench_pipeline.fixed_cost_max), checked
against the two targets it is derived from: at s = s_max the window of CPU P that meets both
closes to one point, where W = s + P/c is 3.2 s and E = (s + P)/W is 1.8."""

import pytest

from bench.bench_pipeline import fixed_cost_max


def _window(s: float, c: float) -> tuple[float, float]:
    """The P [s] of CPU beyond s for which E ≥ 1.8 (lower end) and W ≤ 3.2 s (upper end)."""
    return 0.8 * s * c / (c - 1.8), c * (3.2 - s)


@pytest.mark.parametrize("c", [1.85, 1.89, 1.95, 2.0])
def test_the_window_closes_at_the_bound(c):
    s = fixed_cost_max(c)
    low, high = _window(s, c)
    assert low == pytest.approx(high, rel=1e-12)
    assert s + high / c == pytest.approx(3.2, rel=1e-12)  # the wall target, met exactly
    assert (s + low) / (s + low / c) == pytest.approx(1.8, rel=1e-12)  # the efficiency's
    low, high = _window(1.01 * s, c)  # a fixed cost 1 % above: no P meets both
    assert low > high


def test_known_values():
    assert fixed_cost_max(2.0) == pytest.approx(0.64, rel=1e-12)  # 3.2·0.2/1, perfect use
    assert fixed_cost_max(1.89) == pytest.approx(3.2 * 0.09 / 0.89, rel=1e-12)  # 0.3236 s
    assert fixed_cost_max(1.8) == 0.0
    assert fixed_cost_max(1.5) == 0.0
