"""The simulated wheel encoders and gyro (docs/design.md §Simulated sensors), against what
their definition says independently of the kernel:

- the counts are ⌊φ·N/(2π)⌋ of the wheel angles φ_R, φ_L = (s ± b·(θ − θ(0)))/r, s = ∫v dt
  computed here by scipy's cumulative Simpson rule over the logged v (error ~h⁴, far below
  one count), so every count agrees but those within 1e-9 rad of an edge;
- the speeds are the counts' first differences over the period;
- the gyro is ω + bias + σ·w, w standard normal from ``SeedSequence(seed).spawn(3)[2]``;
- adding the sensors changes no other draw and no other signal; the blocks a run is cut into
  change nothing;
- the observers that use them, in a run, are exactly what ``diffobs estimate`` gives over
  that run's log (read back with no flags), and wheel odometry is the encoder arithmetic.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from diffobs import load
from diffobs.core import Sources, load_spec, plan_estimate, run_estimate, run_spec
from diffobs.core.signals import COL
from diffobs.core.sim.simulate import Simulation
from scipy.integrate import cumulative_simpson

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
N, WHEEL_HZ, GYRO = 4096, 100, {"std": 0.005, "bias": 0.02, "rate_hz": 200}
SENSORS = (
    f"sensors={{wheel_encoders: {{counts_per_rev: {N}, rate_hz: {WHEEL_HZ}}}, gyro: "
    f"{{std: {GYRO['std']}, bias: {GYRO['bias']}, rate_hz: {GYRO['rate_hz']}}}}}"
)
BASE = ["duration=4", "checks=[]", "noise.shared=false"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sensors")
    with_sensors = run_spec(load_spec(SPEC, [*BASE, SENSORS]), folder / "with.mcap")
    without = run_spec(load_spec(SPEC, BASE), folder / "without.mcap")
    return load(with_sensors.path), load(without.path), load_spec(SPEC, [*BASE, SENSORS]).spec


def test_the_counts_are_the_floor_of_the_exact_wheel_angles(runs):
    run, _, spec = runs
    r, b = spec.robot.wheel_radius, spec.robot.half_axle
    state = run.channel("/robot/state")
    arc = cumulative_simpson(state["v"], x=state["t"], initial=0.0)
    turn = b * (state["theta"] - state["theta"][0])
    wheels = run.channel("/sensors/wheels")
    at = np.rint(wheels["t"] * 1000).astype(int)  # the log ticks (1 kHz) of the samples
    step = 2 * math.pi / N
    for name, sign in (("phi_r", 1.0), ("phi_l", -1.0)):
        exact = (arc[at] + sign * turn[at]) / r
        counts = np.rint(wheels[name] / step)
        near_edge = np.abs(exact / step - np.round(exact / step)) < 1e-9 / step
        assert near_edge.sum() <= 2
        np.testing.assert_array_equal(counts[~near_edge], np.floor(exact / step)[~near_edge])
        assert np.ptp(counts) > 100  # the wheels turn by many counts
    # the speeds: the first difference of the counts over the period (from the 2nd sample)
    t_all = np.concatenate([[0.0], wheels["t"]])
    phi_r = np.concatenate([[0.0], wheels["phi_r"]])  # the counts at t = 0 are 0 here
    np.testing.assert_allclose(wheels["phi_dot_r"], np.diff(phi_r) * WHEEL_HZ, atol=1e-9)
    np.testing.assert_allclose(wheels["t"], t_all[1:], atol=0)
    assert wheels["t"][0] == pytest.approx(1 / WHEEL_HZ)


def test_the_gyro_is_omega_plus_bias_plus_its_own_stream(runs):
    run, _, spec = runs
    gyro = run.channel("/sensors/gyro")
    state = run.channel("/robot/state")
    at = np.rint(gyro["t"] * 1000).astype(int)
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(spec.seed).spawn(3)[2]))
    w = rng.standard_normal(len(at)) * GYRO["std"]
    np.testing.assert_allclose(gyro["omega"], state["omega"][at] + GYRO["bias"] + w,
                               rtol=0, atol=1e-15)  # fmt: skip
    assert len(at) == 4 * GYRO["rate_hz"] + 1


def test_the_sensors_change_no_other_signal(runs):
    with_sensors, without, _ = runs
    for topic in ("/robot/state", "/robot/measurement", "/observer/estimate", "/control"):
        a, b = with_sensors.channel(topic), without.channel(topic)
        for field in a:
            np.testing.assert_array_equal(a[field], b[field], err_msg=f"{topic}.{field}")
    assert "/sensors/wheels" not in without.topics


def test_blocks_do_not_change_the_sensors():
    spec = load_spec(SPEC, [*BASE, SENSORS, "duration=1"]).spec
    whole = np.concatenate([b.copy() for _, b in Simulation(spec)])
    pieces = np.concatenate([b.copy() for _, b in Simulation(spec, block_ticks=7)])
    for column in ("phi_r", "phi_l", "phi_dot_r", "gyro_omega"):
        np.testing.assert_array_equal(whole[:, COL[column]], pieces[:, COL[column]])


@pytest.mark.parametrize(
    ("observer", "within"),
    [
        ("observer={kind: wheel-odometry}", 0.0),
        ("observer={kind: kinematic-ekf, measurements: {wheel_speeds: {std: 0.063}, "
         "gyro: {std: auto}}}", 0.0),
        # the model's u: continuous in the run, held at its 1 kHz samples in the estimate,
        # a difference first order in the hold (measured 1.1e-5)
        ("observer={kind: ekf, measurements: {pose: false, wheel_speeds: {std: 0.063}, "
         "gyro: {std: auto}}}", 1e-4),
    ],
)  # fmt: skip
def test_a_run_and_the_estimate_over_its_log_agree(tmp_path, observer, within):
    """Bit for bit where the observer takes no torques: the same samples at the same
    instants, integrated by the same functions."""
    sets = [*BASE, SENSORS, observer]
    run = run_spec(load_spec(SPEC, sets), tmp_path / "run.mcap")
    assert run.status == "ok"
    plan = plan_estimate(load_spec(SPEC, sets, recording=True), run.path, Sources())
    assert {"wheel_speeds"} <= set(plan.estimate_entry["used"])
    estimate = run_estimate(plan, tmp_path / "estimate.mcap")
    a = load(run.path).channel("/observer/estimate")
    b = load(estimate.path).channel("/observer/estimate")
    for field in ("v_hat", "omega_hat"):
        np.testing.assert_allclose(a[field], b[field], rtol=0, atol=within)
    if "wheel-odometry" in observer:  # v̂ = r(φ̇_R + φ̇_L)/2 of the latest sample
        spec = load_spec(SPEC, sets).spec
        r, half = spec.robot.wheel_radius, spec.robot.half_axle
        w = load(run.path).channel("/sensors/wheels")
        ticks = np.rint(w["t"] * 1000).astype(int)
        np.testing.assert_allclose(a["v_hat"][ticks], r * (w["phi_dot_r"] + w["phi_dot_l"]) / 2,
                                   rtol=0, atol=1e-15)  # fmt: skip
        np.testing.assert_allclose(a["omega_hat"][ticks],
                                   r * (w["phi_dot_r"] - w["phi_dot_l"]) / (2 * half),
                                   rtol=0, atol=1e-15)  # fmt: skip
        assert np.all(a["v_hat"][: ticks[0]] == 0.0)  # initial_estimate until the first speed
