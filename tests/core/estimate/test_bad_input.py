"""``diffobs estimate`` on bad input, end to end through the CLI (click's CliRunner).

Small synthetic ROS 2 bags (200 samples at 1 kHz, 0.2 s) written in tmp_path, each broken one
way: a missing topic, a type that cannot give the pose, unknown or ambiguous wheel joints, one
sample, time going back or repeating, a file that is not an MCAP, /tf without (or with
absent) frames, no overlap of pose and torques, -o naming the recording, several candidate
pose topics. Each must be refused in ONE line ``Error: <file>: <reason>`` on stderr with exit 2,
no traceback, and no output (neither OUT.mcap nor OUT.mcap.part) left behind. A gap in an input
is only a warning: the estimate is written and its /log holds the warning.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner, Result
from diffobs.cli.main import main
from diffobs.reports.read.runfile import open_run
from ros2_bag import joint_state, odometry, pose_stamped, tf_message, write_bag

POSE_T = "geometry_msgs/msg/PoseStamped"
JOINTS_T = "sensor_msgs/msg/JointState"
ODOM_T = "nav_msgs/msg/Odometry"
TF_T = "tf2_msgs/msg/TFMessage"
T0 = 1_000_000_000  # the bags start at t = 1 s on the recording's clock
STEP = 1_000_000  # 1 kHz
N = 200  # 0.2 s
WHEELS = ("right_wheel", "left_wheel")
WARNING_LEVEL = 3  # foxglove.Log's WARNING


def _times(n: int = N, start: int = T0) -> list[int]:
    return [start + i * STEP for i in range(n)]


def _poses(times, topic: str = "/mocap/pose") -> list[tuple]:
    return [(topic, POSE_T, t, pose_stamped(t, 0.001 * i, 0.0, 0.0)) for i, t in enumerate(times)]


def _efforts(times, joints=WHEELS, topic: str = "/joint_states") -> list[tuple]:
    return [(topic, JOINTS_T, t, joint_state(t, {j: 0.01 for j in joints})) for t in times]


def _bag(tmp: Path, *streams: list[tuple], name: str = "bag.mcap") -> Path:
    """The streams' messages interleaved by log time."""
    messages = sorted((m for s in streams for m in s), key=lambda m: m[2])
    return write_bag(tmp / name, messages)


def _good(tmp: Path) -> Path:
    return _bag(tmp, _poses(_times()), _efforts(_times()))


def _estimate(tmp: Path, recording: Path, spec: Path, *args: str) -> Result:
    out = tmp / "out.mcap"
    argv = ["estimate", str(recording), "--spec", str(spec), "-o", str(out), *args]
    return CliRunner().invoke(main, argv)


def shown(result: Result) -> str:
    return (
        f"exit {result.exit_code}, exception {result.exception!r}\n"
        f"--- stdout\n{result.stdout}--- stderr\n{result.stderr}"
    )


def assert_refused(result: Result, tmp: Path, file: Path, *fragments: str) -> str:
    """Exit 2, one ``Error: <file>: `` line holding every fragment, no traceback, no output."""
    assert result.exit_code == 2, shown(result)
    assert isinstance(result.exception, SystemExit), shown(result)  # not a crash
    assert "Traceback" not in result.output, shown(result)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, shown(result)
    assert lines[0].startswith(f"Error: {file}: "), shown(result)
    for fragment in fragments:
        assert fragment in lines[0], f"{fragment!r} missing\n{shown(result)}"
    assert not (tmp / "out.mcap").exists(), shown(result)
    assert not (tmp / "out.mcap.part").exists(), shown(result)
    return lines[0]


def test_missing_topic_lists_the_topics_and_types(tmp_path, paper_open_loop_path):
    bag = _good(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--pose", "/nope")
    assert_refused(
        result, tmp_path, bag,
        "no topic /nope for the pose",
        "the file has",
        "/mocap/pose (geometry_msgs/PoseStamped)",
        "/joint_states (sensor_msgs/JointState)",
    )  # fmt: skip
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag.mcap"]  # nothing else written


def test_missing_effort_topic(tmp_path, paper_open_loop_path):
    bag = _good(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--effort", "/nope")
    assert_refused(result, tmp_path, bag, "no topic /nope for the torques", "/joint_states (")


def test_type_that_cannot_give_the_pose(tmp_path, paper_open_loop_path):
    bag = _good(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--pose", "/joint_states")
    assert_refused(
        result, tmp_path, bag,
        "/joint_states is sensor_msgs/JointState, which cannot give the pose",
        "accepted: geometry_msgs/PoseStamped, geometry_msgs/PoseWithCovarianceStamped, "
        "nav_msgs/Odometry, tf2_msgs/TFMessage",
    )  # fmt: skip


def test_type_that_cannot_give_the_torques(tmp_path, paper_open_loop_path):
    bag = _good(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--effort", "/mocap/pose")
    assert_refused(
        result, tmp_path, bag,
        "/mocap/pose is geometry_msgs/PoseStamped, which cannot give the torques",
        "accepted: sensor_msgs/JointState",
    )  # fmt: skip


def test_joints_not_in_the_joint_state(tmp_path, paper_open_loop_path):
    bag = _good(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--joints", "a,b")
    assert_refused(
        result, tmp_path, bag,
        "/joint_states: message 0 has no joint a",
        "its joints: right_wheel, left_wheel",
        "--joints RIGHT,LEFT",
    )  # fmt: skip


def test_ambiguous_wheel_joints_ask_for_joints(tmp_path, paper_open_loop_path):
    bag = _bag(tmp_path, _poses(_times()), _efforts(_times(), joints=("j1", "j2")))
    result = _estimate(tmp_path, bag, paper_open_loop_path)
    assert_refused(
        result, tmp_path, bag,
        "/joint_states: which joints are the wheels?",
        "give --joints RIGHT,LEFT",
        "its joints: j1, j2",
    )  # fmt: skip


def test_given_joints_pick_the_wheels(tmp_path, paper_open_loop_path):
    """The same bag with --joints is accepted (the refusal above is about the names only)."""
    bag = _bag(tmp_path, _poses(_times()), _efforts(_times(), joints=("j1", "j2")))
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--joints", "j1,j2",
                       "--set", "checks=[]")  # fmt: skip
    assert result.exit_code == 0, shown(result)
    assert (tmp_path / "out.mcap").is_file()


def test_one_pose_sample(tmp_path, paper_open_loop_path):
    bag = _bag(tmp_path, _poses(_times(1)), _efforts(_times()))
    result = _estimate(tmp_path, bag, paper_open_loop_path)
    assert_refused(result, tmp_path, bag, "/mocap/pose: 1 usable sample; at least two needed")


def _stamps_at(times, stamps) -> list[tuple]:
    """Pose messages logged at ``times`` (in order) whose header stamps are ``stamps``."""
    return [
        ("/mocap/pose", POSE_T, t, pose_stamped(s, 0.001 * i, 0.0, 0.0))
        for i, (t, s) in enumerate(zip(times, stamps, strict=True))
    ]


def test_time_going_back(tmp_path, paper_open_loop_path):
    times = _times()
    stamps = list(times)
    stamps[50] = times[48]  # earlier than message 49's
    bag = _bag(tmp_path, _stamps_at(times, stamps), _efforts(times))
    result = _estimate(tmp_path, bag, paper_open_loop_path)
    assert_refused(
        result, tmp_path, bag,
        "/mocap/pose: message 50 (t = 1.048000000 s, header time) goes back in time from "
        "message 49 (t = 1.049000000 s)",
        "try --time log",
    )  # fmt: skip


def test_time_going_back_is_fine_on_log_time(tmp_path, paper_open_loop_path):
    times = _times()
    stamps = list(times)
    stamps[50] = times[48]
    bag = _bag(tmp_path, _stamps_at(times, stamps), _efforts(times))
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--time", "log", "--set", "checks=[]")
    assert result.exit_code == 0, shown(result)


def test_repeated_stamp(tmp_path, paper_open_loop_path):
    times = _times()
    stamps = list(times)
    stamps[50] = stamps[49]
    bag = _bag(tmp_path, _stamps_at(times, stamps), _efforts(times))
    result = _estimate(tmp_path, bag, paper_open_loop_path)
    assert_refused(
        result, tmp_path, bag,
        "/mocap/pose: message 50 (t = 1.049000000 s, header time) repeats the stamp of "
        "message 49",
    )  # fmt: skip


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        (b"this is not an MCAP file\n", "not an MCAP file (no MCAP magic at its start)"),
        (b"", "an empty file, not an MCAP"),
        (None, "no such file"),
    ],
    ids=["not-mcap", "empty", "missing"],
)
def test_recording_not_an_mcap(tmp_path, paper_open_loop_path, content, reason):
    bag = tmp_path / "bag.mcap"
    if content is not None:
        bag.write_bytes(content)
    result = _estimate(tmp_path, bag, paper_open_loop_path)
    assert_refused(result, tmp_path, bag, reason)


def _tf_bag(tmp: Path) -> Path:
    tf = [("/tf", TF_T, t, tf_message(t, "world", "base_link", 0.001 * i, 0.0, 0.0))
          for i, t in enumerate(_times())]  # fmt: skip
    return _bag(tmp, tf, _efforts(_times()))


# Only --pose given (the brief's case; the effort topic is the bag's only JointState), and
# with --effort too (which works around the default-topic bug, see the report).
WITH_EFFORT = pytest.mark.parametrize(
    "extra", [(), ("--effort", "/joint_states")], ids=["pose-only", "with-effort"]
)


@WITH_EFFORT
def test_tf_without_frames(tmp_path, paper_open_loop_path, extra):
    bag = _tf_bag(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--pose", "/tf", *extra)
    assert_refused(
        result, tmp_path, bag,
        "--pose /tf: a TFMessage topic needs its frames, /tf:PARENT:CHILD",
        "/tf:world:base_link",
    )  # fmt: skip


@WITH_EFFORT
def test_tf_frames_not_present(tmp_path, paper_open_loop_path, extra):
    bag = _tf_bag(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--pose", "/tf:world:nope", *extra)
    assert_refused(
        result, tmp_path, bag,
        "/tf has no transform world → nope; it has world:base_link (PARENT:CHILD)",
    )  # fmt: skip


@WITH_EFFORT
def test_tf_with_frames_is_accepted(tmp_path, paper_open_loop_path, extra):
    bag = _tf_bag(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--pose", "/tf:world:base_link",
                       *extra, "--set", "checks=[]")  # fmt: skip
    assert result.exit_code == 0, shown(result)


def test_pose_and_torques_do_not_overlap(tmp_path, paper_open_loop_path):
    bag = _bag(tmp_path, _poses(_times()), _efforts(_times(start=T0 + 10**9)))
    result = _estimate(tmp_path, bag, paper_open_loop_path)
    assert_refused(
        result, tmp_path, bag,
        "/mocap/pose (1 s to 1.199 s) and /joint_states (2 s to 2.199 s) overlap for 0 s",
        "less than one log period (0.001 s): nothing to estimate",
    )  # fmt: skip


def test_a_gap_is_only_a_warning(tmp_path, paper_open_loop_path):
    times = _times()
    gapped = times[:100] + [t + 20 * STEP for t in times[100:]]  # 21 ms after message 99
    bag = _bag(tmp_path, _poses(gapped), _efforts(gapped))
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--set", "checks=[]")
    assert result.exit_code == 0, shown(result)
    assert "Traceback" not in result.output, shown(result)
    gap = "has no sample for 0.021 s after message 99 (its median interval is 0.001 s)"
    warnings = [line for line in result.stderr.splitlines() if line.startswith("warning:")]
    assert any(f"/mocap/pose {gap}" in w for w in warnings), shown(result)
    assert any(f"/joint_states {gap}" in w for w in warnings), shown(result)
    assert not any(line.startswith("Error:") for line in result.stderr.splitlines())
    out = tmp_path / "out.mcap"
    assert out.is_file() and not (tmp_path / "out.mcap.part").exists()
    run = open_run(out)
    logged = [json.loads(m) for m in run.raw["/log"]]
    warned = [m["message"] for m in logged if m["level"] == WARNING_LEVEL]
    assert any(f"/mocap/pose {gap}" in w for w in warned), logged
    assert any(f"/joint_states {gap}" in w for w in warned), logged


def test_a_short_pause_is_no_warning(tmp_path, paper_open_loop_path):
    bag = _good(tmp_path)
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--set", "checks=[]")
    assert result.exit_code == 0, shown(result)
    assert "warning:" not in result.stderr, shown(result)


def test_output_is_the_recording_itself(tmp_path, paper_open_loop_path):
    bag = _good(tmp_path)
    before = bag.read_bytes()
    argv = ["estimate", str(bag), "--spec", str(paper_open_loop_path), "-o", str(bag)]
    result = CliRunner().invoke(main, argv)
    assert_refused(result, tmp_path, bag, "is the recording itself; give another -o")
    assert bag.read_bytes() == before
    assert not (tmp_path / "bag.mcap.part").exists()


def test_several_candidate_pose_topics(tmp_path, paper_open_loop_path):
    odom = [("/odom", ODOM_T, t, odometry(t, 0.001 * i, 0.0, 0.0, 1.0, 0.0))
            for i, t in enumerate(_times())]  # fmt: skip
    bag = _bag(tmp_path, _poses(_times()), odom, _efforts(_times()))
    result = _estimate(tmp_path, bag, paper_open_loop_path)
    assert_refused(
        result, tmp_path, bag,
        "several topics could be the pose (/mocap/pose, /odom)",
        "give --pose",
        "/odom (nav_msgs/Odometry)",
    )  # fmt: skip


def test_several_candidate_pose_topics_resolved_by_pose(tmp_path, paper_open_loop_path):
    odom = [("/odom", ODOM_T, t, odometry(t, 0.001 * i, 0.0, 0.0, 1.0, 0.0))
            for i, t in enumerate(_times())]  # fmt: skip
    bag = _bag(tmp_path, _poses(_times()), odom, _efforts(_times()))
    result = _estimate(tmp_path, bag, paper_open_loop_path, "--pose", "/mocap/pose",
                       "--truth", "/odom", "--set", "checks=[]")  # fmt: skip
    assert result.exit_code == 0, shown(result)
