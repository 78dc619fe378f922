"""``observer.initial_estimate`` for the paper's observer and the finite-difference baseline:
the states start where v̂(0), ω̂(0) take the given values at the first measurement
(docs/design.md §The paper's observer, §Finite-difference baseline), checked on the logged
signals."""

from __future__ import annotations

import math

import pytest
from diffobs.core import SpecError, load_spec, run_in_memory

START = "observer.initial_estimate={v: -0.8, omega: 1.25}"


@pytest.mark.parametrize("noise", ["noise.shared=false", "noise={kind: none}"])
def test_the_paper_observer_starts_at_the_given_estimate(paper_open_loop_path, noise):
    run = run_in_memory(load_spec(paper_open_loop_path, ["duration=0.5", noise, START]))
    est, m = run.channel("/observer/estimate"), run.channel("/robot/measurement")
    assert abs(est["v_hat"][0] - (-0.8)) <= 1e-12 and abs(est["omega_hat"][0] - 1.25) <= 1e-12
    # eq. (11) read backwards on the logged first measurement and θ̂(0) = initial.theta_hat
    th_hat = run.spec["initial"]["theta_hat"]
    v_i = -0.8 - 9.0 * (m["x"][0] * math.cos(th_hat) + m["y"][0] * math.sin(th_hat))
    assert est["v_I"][0] == pytest.approx(v_i, abs=1e-14)
    assert est["omega_I"][0] == pytest.approx(1.25 - 7.0 * m["theta"][0], abs=1e-14)
    # the paper's own start is unchanged without it
    plain = run_in_memory(load_spec(paper_open_loop_path, ["duration=0.01", noise]))
    assert plain.channel("/observer/estimate")["v_I"][0] == 0.5


@pytest.mark.parametrize("noise", ["noise.shared=false", "noise={kind: none}"])
def test_the_finite_difference_baseline_starts_at_the_given_estimate(paper_open_loop_path, noise):
    spec = ["duration=0.5", noise, "observer.kind=finite-difference", "observer.cutoff_hz=3", START]
    run = run_in_memory(load_spec(paper_open_loop_path, spec))
    est = run.channel("/observer/estimate")
    assert abs(est["v_hat"][0] - (-0.8)) <= 1e-12 and abs(est["omega_hat"][0] - 1.25) <= 1e-12
    # and then its low-pass forgets the start at ω_c = 2π·3: the filter is linear, so the
    # difference of the pose rates decays as e^(−ω_c·t), and v̂ sees it along φ(θ_m(t))
    if "none" in noise:
        clean = run_in_memory(load_spec(paper_open_loop_path, [*spec[:-1]]))
        gap = est["v_hat"][-1] - clean.channel("/observer/estimate")["v_hat"][-1]
        th = run.channel("/robot/measurement")["theta"]
        expected = -0.8 * math.exp(-2 * math.pi * 3 * 0.5) * math.cos(th[-1] - th[0])
        assert gap == pytest.approx(expected, rel=1e-6)


def test_an_initial_estimate_without_both_values_is_refused(paper_open_loop_path):
    with pytest.raises(SpecError) as caught:
        load_spec(paper_open_loop_path, ["observer.initial_estimate={v: 1}"])
    assert caught.value.key == "observer.initial_estimate.omega"
