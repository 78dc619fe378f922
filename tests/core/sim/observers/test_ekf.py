"""The two Kalman filters (core/sim/observers/ekf.py, kinematic_ekf.py) against an
independent implementation of their definition (tests/kalman_reference.py: DOP853 between
updates, numpy for the update), fed the run's own logged noise; P symmetric and positive
(semi-)definite along long runs; the filters in the closed loop and over a recording."""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.core import COL, SpecError, load_spec, simulate_arrays
from diffobs.core.sim.simulate import Simulation
from kalman_reference import KINDS, reference_filter

# RK4 at dt = 1e-4 against DOP853 at rtol 1e-12: the filter's mean is smooth between updates,
# and its error is of the order of the kernel's against tests/reference.py (~1e-9).
AGREEMENT = 1e-8


def _spec(path, kind, *extra):
    return load_spec(path, [f"observer={{kind: {kind}}}", "checks=[]", *extra]).spec


def _against_reference(path, kind, duration, *extra):
    spec = _spec(path, kind, f"duration={duration}", *extra)
    rows = simulate_arrays(spec)
    noise = rows[:, [COL["noise_x"], COL["noise_y"], COL["noise_theta"]]]
    ref = reference_filter(spec.model_dump(mode="python"), rows[:, COL["t"]], noise)
    return np.abs(rows[:, [COL["v_hat"], COL["omega_hat"]]] - ref).max(axis=0)


@pytest.mark.parametrize("kind", KINDS)
def test_the_filter_is_its_definition(paper_open_loop_path, kind):
    """2 s of the paper's open loop with its noise drawn independently on x, y, θ."""
    errors = _against_reference(paper_open_loop_path, kind, 2, "noise.shared=false")
    assert errors.max() <= AGREEMENT, errors


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS)
def test_the_filter_is_its_definition_over_the_paper_open_loop(paper_open_loop_path, kind):
    """The whole 20 s of the paper's open loop, its noise drawn independently."""
    errors = _against_reference(paper_open_loop_path, kind, 20, "noise.shared=false")
    assert errors.max() <= AGREEMENT, errors


def _sensitivity(path, kind, *extra):
    """How far v̂, ω̂ move when P(0)'s first entry moves by one part in 10¹²."""

    def run(x):
        std = f"{{x: {x!r}, y: 0.1, theta: 0.1, v: 1, omega: 1}}"
        spec = _spec(path, kind, f"observer.initial_std={std}", "duration=2", *extra)
        return simulate_arrays(spec)[:, [COL["v_hat"], COL["omega_hat"]]]

    return float(np.abs(run(0.1) - run(0.1 * (1 + 1e-12))).max())


@pytest.mark.parametrize("kind", KINDS)
def test_the_papers_shared_noise_makes_the_filter_ill_conditioned(paper_open_loop_path, kind):
    """With the paper's one n(t) on x, y and θ, R = σ²·𝟙𝟙ᵀ is singular: the filter takes
    x_m − y_m and x_m − θ_m as exact, and its v̂, ω̂ amplify rounding: a change of 1e-12 in
    P(0) moves them by more than ten times AGREEMENT (1.1e-4 for the EKF, 2e-7 for the
    kinematic one, measured), where with independent noise it moves them by 1e-14. No two
    implementations can then agree to 1e-8; the kernel and the reference agree to within
    ten times what rounding alone moves."""
    shared = _sensitivity(paper_open_loop_path, kind)
    independent = _sensitivity(paper_open_loop_path, kind, "noise.shared=false")
    assert shared > 10 * AGREEMENT and independent < 1e-12, (shared, independent)
    errors = _against_reference(paper_open_loop_path, kind, 2)
    assert errors.max() <= 10 * shared, (errors, shared)


def _covariances(spec):
    """P after every block of the run (about once a second), from the state tuple."""
    sim = Simulation(spec)
    found = []
    for _ in sim:
        packed = np.array(sim.state[5 + 5 : 5 + 20])
        cov = np.empty((5, 5))
        cov[np.triu_indices(5)] = packed
        cov.T[np.triu_indices(5)] = packed
        found.append(cov)
    assert sim.status == "ok", sim.status
    return found


@pytest.mark.parametrize("kind", KINDS)
def test_p_stays_positive_definite_over_200_s(paper_open_loop_path, kind):
    """Independent noise on x, y, θ: P positive definite at every block of a 200 s run.
    The paper's shared noise: R is singular and so is P after a correction (x_m − y_m and
    x_m − θ_m are exact), positive semi-definite to rounding."""
    for shared, floor in (("false", 0.0), ("true", -1e-12)):
        spec = _spec(paper_open_loop_path, kind, "duration=200", "log.rate_hz=10",
                     f"noise.shared={shared}")  # fmt: skip
        for cov in _covariances(spec):
            eig = np.linalg.eigvalsh(cov)
            assert eig.min() > floor * eig.max(), (shared, eig)
        if shared == "false":
            assert eig.min() > 1e-12, eig  # not only non-negative: away from 0


def test_the_filters_close_the_loop(paper_closed_loop_path):
    """Fed to output feedback (eq. 30), each filter's v̂, ω̂ regulate the robot as the paper's
    observer does (the spec's bounds, its section IV-B claims)."""
    for kind in KINDS:
        spec = load_spec(
            paper_closed_loop_path,
            [f"observer={{kind: {kind}, measurement_noise: {{x: 0.001, y: 0.001, theta: 0.001}}}}",
             "duration=30"],
        ).spec  # fmt: skip
        rows = simulate_arrays(spec)
        final = rows[-1]
        assert abs(final[COL["x_err"]]) < 0.17 and abs(final[COL["y_err"]]) < 0.17, kind
        assert abs(final[COL["theta_err"]]) < 0.15, kind


def test_auto_needs_a_noise_to_take_r_from(paper_open_loop_path):
    with pytest.raises(SpecError) as caught:
        _spec(paper_open_loop_path, "ekf", "noise={kind: none}")
    assert caught.value.key == "observer.measurement_noise"
    assert "'auto' takes R from the run's noise" in str(caught.value)


def test_updates_must_fall_on_steps(paper_open_loop_path):
    with pytest.raises(SpecError) as caught:
        load_spec(
            paper_open_loop_path,
            ["observer={kind: ekf, update_hz: 3000, measurement_noise: {x: 0.01, y: 0.01, "
             "theta: 0.01}}", "noise={kind: none}"],
        )  # fmt: skip
    assert caught.value.key == "observer.update_hz"
    assert "1/(dt·update_hz) must be a whole number" in str(caught.value)


def test_noise_free_updates_at_update_hz(paper_open_loop_path):
    """With no noise the filter corrects at update_hz: 100 Hz leaves NIS constant for ten
    log ticks of 1 kHz at a time, and a new value at every tenth (v̂(0) is wrong, so every
    innovation is another)."""
    rows = simulate_arrays(
        load_spec(
            paper_open_loop_path,
            ["observer={kind: ekf, update_hz: 100, initial_estimate: {v: 0.5, omega: 0}, "
             "measurement_noise: {x: 0.01, y: 0.01, theta: 0.01}}", "noise={kind: none}",
             "duration=0.1"],
        ).spec
    )  # fmt: skip
    nis = rows[:, COL["nis"]]
    changes = np.flatnonzero(np.diff(nis) != 0.0) + 1
    assert list(changes) == list(range(10, 101, 10)), changes


def test_uniform_noise_takes_its_standard_deviation(paper_open_loop_path):
    """`auto` with uniform noise: σ = half_width/√3, the uniform law's standard deviation."""
    from diffobs.core.sim.observers import OBSERVERS

    spec = _spec(
        paper_open_loop_path, "ekf",
        "noise={kind: uniform, half_width: 0.03, rate_hz: 1000, shared: false}", "duration=2",
    )  # fmt: skip
    p = OBSERVERS["ekf"].params(spec)
    assert (p.r_xx, p.r_yy, p.r_tt) == pytest.approx((0.03**2 / 3,) * 3, rel=1e-15)
    assert (p.r_xy, p.r_xt, p.r_yt) == (0.0, 0.0, 0.0)
    rows = simulate_arrays(spec)
    late = rows[:, COL["t"]] >= 1.0
    assert np.sqrt(np.mean(rows[late, COL["v_bar"]] ** 2)) < 0.05


@pytest.mark.slow
def test_a_monte_carlo_of_1000_keeps_p_valid(paper_open_loop_path, tmp_path):
    """1000 runs of 2 s, each with its own noise seed and a drawn heading: every correction
    of every run found S positive definite and P positive semi-definite (a failed one ends
    its run diverged, and the Monte Carlo writes no statistics)."""
    from diffobs.core import load_experiment, run_monte_carlo

    spec = tmp_path / "mc.yaml"
    spec.write_text(
        f"extends: {paper_open_loop_path}\nname: ekf-mc\nduration: 2\nchecks: []\n"
        "integrator: {method: rk4, dt: 1.0e-3}\nnoise: {shared: false}\n"
        "observer: {kind: ekf}\n"
        "monte_carlo: {runs: 1000, keep: 0, vary: {initial.theta: {uniform: [0.3, 0.7]}}}\n",
        encoding="utf-8",
    )
    result = run_monte_carlo(load_experiment(spec), tmp_path / "out")
    assert [row["status"] for row in result.rows] == ["ok"] * 1000
    assert result.statistics is not None and result.statistics.is_file()


def test_the_filter_over_a_recording(paper_open_loop_path, tmp_path):
    """diffobs estimate with the EKF over a run's own log (the pose corrects at every
    sample): its late error is that of the filter running in the simulation, to the first
    order in the sample interval the hold costs."""
    from diffobs.core import Sources, plan_estimate, run_estimate, run_spec

    sets = ["observer={kind: ekf}", "checks=[]", "duration=10", "noise.shared=false"]
    log = run_spec(load_spec(paper_open_loop_path, sets), tmp_path / "run.mcap")
    plan = plan_estimate(load_spec(paper_open_loop_path, sets), log.path, Sources())
    estimate = run_estimate(plan, tmp_path / "estimate.mcap")
    assert estimate.status == "ok"
    run_rms = log.summary["metrics"]["v_bar"]["late_rms"]
    est_rms = estimate.summary["metrics"]["v_bar"]["late_rms"]
    assert 0.5 * run_rms < est_rms < 2.0 * run_rms, (run_rms, est_rms)
    assert "nees" in estimate.summary["metrics"]
