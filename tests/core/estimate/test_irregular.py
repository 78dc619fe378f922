"""Irregular samples: the pose at about 250 Hz and the torques at about 500 Hz, each with
its own jitter, none on the log ticks. The estimate must be the exact solution of the
observer driven by the held samples, which tests/reference.py computes independently
(DOP853 at rtol 1e-12 between breakpoints): RK4 steps split at every sample instant keep
fourth order, so halving dt divides the error by 16.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from diffobs.core import Sources, load_spec, plan_estimate, run_estimate, run_spec
from diffobs.reports.read.runfile import open_run
from reference import held_observer_solution
from ros2_bag import joint_state, odometry, pose_stamped, write_bag

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
DENSE = ["duration=1.2", "log.rate_hz=10000", "noise.std=0", "checks=[]"]
STEP_NS = 100_000  # the dense run's log interval: jittered samples are taken from it


def _jittered(rng, period_ns: int, jitter_ns: int, end_ns: int) -> np.ndarray:
    nominal = np.arange(0, end_ns - period_ns, period_ns)
    offsets = rng.integers(-jitter_ns // STEP_NS, jitter_ns // STEP_NS + 1, len(nominal))
    times = nominal + offsets * STEP_NS
    times[0] = 0
    return np.unique(np.clip(times, 0, end_ns))


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    folder = tmp_path_factory.mktemp("irregular")
    run_spec(load_spec(SPEC, DENSE), folder / "dense.mcap")
    dense = open_run(folder / "dense.mcap")
    m, c, s = (dense.signals(t) for t in ("/robot/measurement", "/control", "/robot/state"))
    end = int(round(m["t"][-1] * 1e9))
    rng = np.random.default_rng(3)
    pose_t = _jittered(rng, 4_000_000, 1_500_000, end)
    torque_t = _jittered(rng, 2_000_000, 500_000, end)
    messages = []
    for t in pose_t:
        i = t // STEP_NS
        messages.append(("/pose", "geometry_msgs/msg/PoseStamped", int(t),
                         pose_stamped(int(t), m["x"][i], m["y"][i], m["theta"][i])))  # fmt: skip
        messages.append(("/odom", "nav_msgs/msg/Odometry", int(t), odometry(
            int(t), s["x"][i], s["y"][i], s["theta"][i], s["v"][i], s["omega"][i])))  # fmt: skip
    for t in torque_t:
        i = t // STEP_NS
        efforts = {"wheel_left": c["tau2"][i], "wheel_right": c["tau1"][i]}
        messages.append(
            ("/joints", "sensor_msgs/msg/JointState", int(t), joint_state(int(t), efforts))
        )
    messages.sort(key=lambda entry: entry[2])
    write_bag(folder / "bag.mcap", messages)
    return folder, pose_t, torque_t, (m, c)


def _estimate(bag, dt: float):
    folder, *_ = bag
    loaded = load_spec(SPEC, ["checks=[]", f"integrator.dt={dt}", "log.rate_hz=1000"])
    out = folder / f"est-{dt:g}.mcap"
    sources = Sources(pose="/pose", effort="/joints", truth="/odom")
    run_estimate(plan_estimate(loaded, folder / "bag.mcap", sources), out)
    return loaded, open_run(out)


def _reference(bag, loaded, t_out):
    _, pose_t, torque_t, (m, c) = bag
    spec = loaded.spec.model_dump(mode="json")
    i, j = pose_t // STEP_NS, torque_t // STEP_NS
    pose = np.column_stack([m["x"][i], m["y"][i], m["theta"][i]])
    r = spec["robot"]
    u1 = (c["tau1"][j] + c["tau2"][j]) / (r["wheel_radius"] * r["mass"])
    u2 = 2 * r["half_axle"] * (c["tau1"][j] - c["tau2"][j]) / (r["wheel_radius"] * r["inertia"])
    return held_observer_solution(
        spec, pose_t / 1e9, pose, torque_t / 1e9, np.column_stack([u1, u2]), t_out
    )


def test_the_estimate_is_the_held_input_solution_to_fourth_order(bag):
    errors = []
    for dt in (1e-3, 5e-4):
        loaded, est = _estimate(bag, dt)
        e = est.signals("/observer/estimate")
        t = np.rint(e["t"] * 1e9) / 1e9
        ref = _reference(bag, loaded, t)
        errors.append(
            max(np.abs(e["v_hat"] - ref[:, 0]).max(), np.abs(e["omega_hat"] - ref[:, 1]).max())
        )
    assert errors[0] < 1e-7  # measured 1e-8
    assert 13 < errors[0] / errors[1] < 19, errors  # 2⁴ = 16


def test_irregular_samples_make_an_estimate_on_the_log_ticks(bag):
    _, est = _estimate(bag, 1e-4)
    e = est.signals("/observer/estimate")
    assert np.allclose(np.diff(e["t"]), 1e-3, rtol=0, atol=1e-12)
    assert est.estimate["pose"]["samples"] == len(bag[1])
    assert est.estimate["torques"]["samples"] == len(bag[2])
    error = est.signals("/observer/error")
    late = error["t"] > 0.8
    assert np.abs(error["v_bar"][late]).max() < 0.05  # from 2.7 m/s at t = 0
    assert np.abs(error["omega_bar"][late]).max() < 0.05  # from 4.0 rad/s
