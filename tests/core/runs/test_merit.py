"""The figures of merit (docs/design.md §Figures of merit): the settling time on an analytic
exponential, the late RMS against numpy on a logged array."""

from __future__ import annotations

import math

import numpy as np
import pytest
from diffobs.core import load_spec, run_in_memory
from diffobs.core.runs.merit import late_rms, second_half, settling_time


@pytest.mark.parametrize("rate", [0.5, 2.0, 9.13])
def test_settling_time_of_an_exponential_is_tau_ln_50(rate):
    """e(t) = e0·e^(−rate·t) reaches 2 % of e0 at ln(50)/rate. Linear interpolation of a
    convex curve between samples h apart errs in time by at most rate·h²/8 (the chord's gap
    e''·h²/8 over the slope |e'| = rate·e at the crossing)."""
    h = 1e-3
    t = np.arange(0.0, 20.0 + h / 2, h)
    e = -0.7 * np.exp(-rate * t)
    expected = math.log(50.0) / rate
    assert abs(settling_time(t, e) - expected) <= rate * h * h / 8 + 1e-12
    # without interpolation the answer would be off by up to one sample
    assert abs(settling_time(t, e) - expected) < h


def test_settling_time_is_the_last_crossing_not_the_first():
    """An error that dips below the bound and comes back settles at its last crossing."""
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    e = np.array([1.0, 0.01, 0.5, 0.03, 0.01, 0.0])
    # the bound is 0.02: last above at t = 3 (0.03), below at t = 4 (0.01): crosses at 3.5
    assert settling_time(t, e) == pytest.approx(3.5, abs=1e-15)


def test_settling_time_ends_never_starts_zero_or_already_settled():
    t = np.linspace(0.0, 1.0, 11)
    assert settling_time(t, np.r_[1.0, np.zeros(9), 0.5]) == math.inf  # ends above
    assert math.isnan(settling_time(t, np.r_[0.0, np.ones(10)]))  # e(0) = 0: nothing to settle
    assert settling_time(t, np.r_[1.0, np.full(10, 0.02)]) == pytest.approx(0.1, abs=1e-15)
    e = np.r_[1.0, np.full(10, 0.01)]
    # |e| ≤ 0.02 from the second sample: crosses between 0 and 0.1 where 1 − 0.99·s = 0.02
    assert settling_time(t, e) == pytest.approx(0.1 * 0.98 / 0.99, abs=1e-15)
    with pytest.raises(ValueError):
        settling_time(t, e[:-1])


def test_late_rms_includes_both_ends_of_its_window():
    t = np.array([9.0, 10.0, 15.0, 20.0, 21.0])
    e = np.array([100.0, 1.0, 2.0, 3.0, 100.0])
    assert late_rms(t, e, (10.0, 20.0)) == math.sqrt((1 + 4 + 9) / 3)
    with pytest.raises(ValueError, match="no sample"):
        late_rms(t, e, (30.0, 40.0))
    assert second_half(np.linspace(2.0, 6.0, 9)) == (4.0, 6.0)


def test_late_rms_of_a_run_equals_numpy_on_its_logged_array(paper_open_loop_path):
    """On the paper's open loop, the late RMS of v̄ over [10, 20] s is numpy's RMS of the
    10001 logged samples 10 ≤ t ≤ 20, and the summary's second-half RMS the same number."""
    run = run_in_memory(load_spec(paper_open_loop_path, ["noise.shared=false"]))
    err = run.channel("/observer/error")
    t, v = err["t"], err["v_bar"]
    window = (t >= 10.0) & (t <= 20.0)
    assert window.sum() == 10001
    expected = float(np.sqrt(np.mean(v[window] ** 2)))
    assert late_rms(t, v) == expected
    assert run.summary["metrics"]["v_bar"]["late_rms"] == pytest.approx(expected, rel=1e-12)
