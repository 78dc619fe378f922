"""A ROS 2 recording of a run gives the estimate its contract channels give.

The run (the paper's open loop, turned to start near θ = π with ω(0) > 0, so its heading
crosses ±π) is written again with mcap-ros2-support's Writer as a robot would record it:
``/mocap/pose`` PoseStamped (the measured pose, yaw in (−π, π]), ``/joint_states`` JointState
with the wheels' effort among another joint's, in an order shuffled per message, and
``/odom`` Odometry as the truth; header stamps on a wall clock, log times later by a
transport delay. The estimate from it must equal the one from the run's own channels to
1e-9: the yaw made continuous on θ̂(0)'s branch, header stamps as times, joints by name.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from diffobs.core import Sources, load_spec, plan_estimate, run_estimate, run_spec
from diffobs.reports.read.runfile import open_run
from ros2_bag import (
    joint_state,
    odometry,
    pose_stamped,
    pose_with_covariance,
    tf_message,
    write_bag,
)

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
TURNED = ["duration=3", "initial.theta=3.0", "initial.omega=2.0", "initial.theta_hat=3.1"]
EPOCH = 1_760_000_000_123_456_789  # header stamps [ns]: a wall clock, not 0
DELAY = {"/mocap/pose": 3_000_000, "/joint_states": 1_000_000, "/odom": 2_000_000, "/tf": 0}
JOINTS = ("right_wheel_joint", "left_wheel_joint")


def _ros2_copy(run_path: Path, bag: Path, tf: bool = False) -> Path:
    run = open_run(run_path)
    m, c, s = (run.signals(t) for t in ("/robot/measurement", "/control", "/robot/state"))
    ticks = np.rint(m["t"] * 1e9).astype(np.int64)
    rng = np.random.default_rng(7)
    messages = []
    for i, t in enumerate(ticks):
        stamp = EPOCH + int(t)
        efforts = {"caster_joint": 0.5, JOINTS[0]: c["tau1"][i], JOINTS[1]: c["tau2"][i]}
        order = rng.permutation(list(efforts))
        pose = (m["x"][i], m["y"][i], m["theta"][i])
        messages += [
            ("/mocap/pose", "geometry_msgs/msg/PoseStamped", stamp + DELAY["/mocap/pose"],
             pose_stamped(stamp, *pose)),
            ("/joint_states", "sensor_msgs/msg/JointState", stamp + DELAY["/joint_states"],
             joint_state(stamp, {n: efforts[n] for n in order})),
            ("/odom", "nav_msgs/msg/Odometry", stamp + DELAY["/odom"],
             odometry(stamp, s["x"][i], s["y"][i], s["theta"][i], s["v"][i], s["omega"][i])),
        ]  # fmt: skip
        if tf:
            messages.append(("/tf", "tf2_msgs/msg/TFMessage", stamp,
                             tf_message(stamp, "world", "base_link", *pose)))  # fmt: skip
            messages.append(("/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", stamp,
                             pose_with_covariance(stamp, *pose)))  # fmt: skip
    messages.sort(key=lambda entry: entry[2])  # a recorder writes in log-time order
    return write_bag(bag, messages)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ros2")
    loaded = load_spec(SPEC, TURNED)
    run_spec(loaded, folder / "run.mcap")
    _ros2_copy(folder / "run.mcap", folder / "bag.mcap", tf=True)
    run_estimate(plan_estimate(loaded, folder / "run.mcap", Sources()), folder / "own.mcap")
    return loaded, folder


def _estimate(recorded, name: str, sources: Sources):
    loaded, folder = recorded
    out = folder / f"{name}.mcap"
    run_estimate(plan_estimate(loaded, folder / "bag.mcap", sources), out)
    return open_run(folder / "own.mcap"), open_run(out)


def _assert_same(own, ros, topics=("/observer/estimate", "/observer/error")):
    for topic in topics:
        a, b = own.signals(topic), ros.signals(topic)
        assert list(a) == list(b)
        for field in a:
            np.testing.assert_allclose(b[field], a[field], rtol=0, atol=1e-9, err_msg=field)


def test_the_heading_crosses_pi(recorded):
    _, folder = recorded
    theta = open_run(folder / "run.mcap").signals("/robot/measurement")["theta"]
    assert theta.min() < np.pi < theta.max()


def test_pose_stamped_joint_state_and_odometry(recorded):
    sources = Sources(pose="/mocap/pose", effort="/joint_states", truth="/odom", joints=JOINTS)
    own, ros = _estimate(recorded, "ros", sources)
    _assert_same(own, ros)
    record = ros.estimate
    assert record["origin_ns"] == EPOCH and record["pose"]["time"] == "header"
    assert record["torques"]["joints"] == list(JOINTS)


def test_the_wheels_found_by_name_and_the_pose_from_tf(recorded):
    sources = Sources(pose="/tf:world:base_link", effort="/joint_states", truth="/odom")
    own, ros = _estimate(recorded, "tf", sources)
    _assert_same(own, ros)
    assert ros.estimate["pose"]["topic"] == "/tf:world:base_link"


def test_a_pose_with_covariance(recorded):
    sources = Sources(pose="/amcl_pose", effort="/joint_states", truth="/odom", joints=JOINTS)
    own, ros = _estimate(recorded, "amcl", sources)
    _assert_same(own, ros)


def test_log_times_shift_the_inputs(recorded):
    """--time log: the pose arrives 3 ms after its stamp, the torques 1 ms. The origin is the
    pose's first arrival, and at each 1 ms tick the latest torques are those stamped 2 ms
    later than the pose: each input exactly as it arrived."""
    sources = Sources(pose="/mocap/pose", effort="/joint_states", truth="/odom", time="log")
    own, ros = _estimate(recorded, "log", sources)
    assert ros.estimate["origin_ns"] == EPOCH + DELAY["/mocap/pose"]
    assert ros.estimate["pose"]["time"] == "log"
    shift = (DELAY["/mocap/pose"] - DELAY["/joint_states"]) // 1_000_000  # ticks
    used, logged = ros.signals("/control"), own.signals("/control")
    n = len(used["t"])
    assert np.array_equal(used["tau1"], logged["tau1"][shift : shift + n])
    pose, measured = ros.signals("/robot/measurement"), own.signals("/robot/measurement")
    assert np.array_equal(pose["x"], measured["x"][:n])
