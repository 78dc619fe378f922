"""The logs robots keep: no torques; wheel encoders, a gyro and wheel odometry's twist.

A noise-free run of the paper's open loop is the truth; tests/robot_log.py records it as a
robot under ROS does (JointState velocities or positions, Odometry with covariances, Imu),
written by rosbags' own writers. Checked here:

- the kinematic EKF fusing pose, wheel speeds, gyro and twist agrees with an independent
  continuous-discrete filter written from docs/design.md §Measurements of a filter (mean and
  covariance by scipy's DOP853 at rtol 1e-12 between the samples, each update by numpy's
  solve in Joseph form), to 1e-8;
- every form of the bag (ROS 2 mcap, sqlite3, split, compressed; ROS 1) gives that estimate;
- wheel odometry is the encoder arithmetic v̂ = r(φ̇_R + φ̇_L)/2, ω̂ = r(φ̇_R − φ̇_L)/(2b),
  from velocities and from positions differenced at their stamps;
- a bag without torques runs the estimators that need none and refuses the others in one
  line; R comes from the recording, never from the spec's simulated noise.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from diffobs import load
from diffobs.cli.main import main
from diffobs.core import InputFileError, Sources, load_spec, plan_estimate, run_estimate, run_spec
from robot_log import EPOCH, SIGMA, robot_log
from ros_forms import write_every_form, write_rosbag1, write_rosbag2
from scipy.integrate import solve_ivp

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
TRUTH = ["duration=3", "noise={kind: none}", "checks=[]"]
FUSED = (
    "observer={kind: kinematic-ekf, measurements: {pose: true, wheel_speeds: {std: "
    + f"{SIGMA['wheel']:g}"
    + "}, gyro: {std: auto}, twist: {v_std: auto, omega_std: auto}}}"
)
ESTIMATE = ["checks=[]", "log.rate_hz=200"]


@pytest.fixture(scope="module")
def truth(tmp_path_factory):
    folder = tmp_path_factory.mktemp("robot")
    loaded = load_spec(SPEC, TRUTH)
    run_spec(loaded, folder / "truth.mcap")
    robot = loaded.spec.robot
    return folder, load(folder / "truth.mcap").channel("/robot/state"), robot


@pytest.fixture(scope="module")
def bag(truth):
    folder, state, robot = truth
    log = robot_log(state, robot.wheel_radius, robot.half_axle)
    return write_rosbag2(folder / "bag", log.entries), log


def _estimate(path, sets, tmp: Path, name: str, **sources):
    loaded = load_spec(SPEC, [*ESTIMATE, *sets], recording=True)
    plan = plan_estimate(loaded, path, Sources(**sources))
    result = run_estimate(plan, tmp / f"{name}.mcap")
    return result, load(tmp / f"{name}.mcap"), plan


# --- an independent filter over the same samples (docs/design.md §Measurements of a filter)


def _f(t, w, q):
    """Mean of the constant-velocity model and its covariance (row-major), Ṗ = FP + PFᵀ + Q."""
    X, Y, th, v, om = w[:5]
    P = w[5:].reshape(5, 5)
    F = np.zeros((5, 5))
    F[0, 2], F[0, 3] = -math.sin(th) * v, math.cos(th)
    F[1, 2], F[1, 3] = math.cos(th) * v, math.sin(th)
    F[2, 4] = 1.0
    Q = np.diag([0.0, 0.0, 0.0, q, q])
    return np.concatenate([[math.cos(th) * v, math.sin(th) * v, om, 0.0, 0.0],
                           (F @ P + P @ F.T + Q).ravel()])  # fmt: skip


def _update(x, P, H, z, R, angle=False):
    y = z - H @ x
    if angle:
        y[2] = (y[2] + math.pi) % (2 * math.pi) - math.pi
    S = H @ P @ H.T + R
    K = np.linalg.solve(S, H @ P).T
    A = np.eye(5) - K @ H
    return x + K @ y, A @ P @ A.T + K @ R @ K.T


def _reference(log, r, b, q, ticks_s, initial_std):
    """The filter's (v̂, ω̂, σ_v) at ``ticks_s`` (seconds from the estimate's t = 0)."""
    origin = max(log.t_ns[k][0] for k in ("pose", "wheel", "gyro"))
    end = min(log.t_ns[k][-1] for k in ("pose", "wheel", "gyro"))
    events = []  # (t, order, H, z, R, angle)
    sp, sw, sg, st = SIGMA["pose"], SIGMA["wheel"], SIGMA["gyro"], SIGMA["twist"]
    wheel_h = np.array([[0, 0, 0, 1 / r, b / r], [0, 0, 0, 1 / r, -b / r]])
    kinds = [
        ("pose", 0, np.hstack([np.eye(3), np.zeros((3, 2))]), sp**2 * np.eye(3), True),
        ("wheel", 1, wheel_h, sw**2 * np.eye(2), False),
        ("gyro", 2, np.array([[0, 0, 0, 0, 1.0]]), np.array([[sg**2]]), False),
        ("twist", 3, np.hstack([np.zeros((2, 3)), np.eye(2)]), st**2 * np.eye(2), False),
    ]
    for kind, order, H, R, angle in kinds:
        t = log.t_ns[kind] - origin
        first = int(np.searchsorted(t, 0, side="right")) - 1
        for i in range(max(first, 0), len(t)):
            if kind == "pose" and i == first:
                continue  # the start
            events.append((max(t[i], 0) / 1e9, order, H, log.values[kind][i], R, angle))
    events.sort(key=lambda e: (e[0], e[1]))
    pose_t = log.t_ns["pose"] - origin
    start = log.values["pose"][int(np.searchsorted(pose_t, 0, side="right")) - 1]
    x = np.array([*start, 0.0, 0.0])
    P = np.diag(np.square(initial_std))
    out, now, k = [], 0.0, 0
    ticks = [s for s in ticks_s if s <= (end - origin) / 1e9 + 1e-12]
    for tick in ticks:
        while True:
            upto = events[k][0] if k < len(events) and events[k][0] <= tick else tick
            if upto > now:
                sol = solve_ivp(_f, (now, upto), np.concatenate([x, P.ravel()]), args=(q,),
                                method="DOP853", rtol=1e-12, atol=1e-14)  # fmt: skip
                x, P = sol.y[:5, -1], sol.y[5:, -1].reshape(5, 5)
                now = upto
            if k < len(events) and events[k][0] <= tick:
                _, _, H, z, R, angle = events[k]
                x, P = _update(x, P, H, np.asarray(z, float), R, angle)
                P = 0.5 * (P + P.T)
                k += 1
                continue
            break
        out.append((x[3], x[4], math.sqrt(P[3, 3])))
    return np.array(out)


def test_the_fused_filter_against_an_independent_one(bag, tmp_path):
    path, log = bag
    result, run, plan = _estimate(path, [FUSED], tmp_path, "fused")
    assert result.status == "ok"
    assert plan.estimate_entry["used"] == ["pose", "wheel_speeds", "gyro", "twist"]
    e = run.channel("/observer/estimate")
    spec = plan.loaded.spec
    o = spec.observer
    d = o.initial_std
    ref = _reference(log, spec.robot.wheel_radius, spec.robot.half_axle, o.process_noise.v,
                     e["t"], (d.x, d.y, d.theta, d.v, d.omega))  # fmt: skip
    n = len(ref)
    assert n == len(e["t"])
    np.testing.assert_allclose(e["v_hat"][:n], ref[:, 0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(e["omega_hat"][:n], ref[:, 1], rtol=0, atol=1e-8)
    np.testing.assert_allclose(e["sigma_v"][:n], ref[:, 2], rtol=0, atol=1e-8)
    # the R it used is the recording's: the Imu's and the Odometry's covariances
    assert o.measurements.gyro.std == pytest.approx(SIGMA["gyro"], rel=1e-12)
    assert o.measurements.twist.v_std == pytest.approx(SIGMA["twist"], rel=1e-12)
    assert o.measurement_noise.x == pytest.approx(SIGMA["pose"], rel=1e-12)
    recorded = run.spec["observer"]
    assert recorded["measurements"]["gyro"]["std"] == pytest.approx(SIGMA["gyro"])
    assert recorded["measurement_noise"]["theta"] == pytest.approx(SIGMA["pose"])


def test_fusing_the_encoders_and_the_gyro_beats_the_pose_alone(bag, tmp_path, truth):
    """Over the same log, the encoders and the gyro cut the late error of v̂ and ω̂ (the pose
    at 20 Hz with σ = 0.01 sees v only through its differences)."""
    path, _ = bag
    state = truth[1]
    pose_only, run_p, _ = _estimate(path, ["observer.kind=kinematic-ekf"], tmp_path, "pose")
    fused, run_f, _ = _estimate(path, [FUSED], tmp_path, "fused2")

    def late_rms(run, name, truth_name):
        e = run.channel("/observer/estimate")
        late = e["t"] > 1.5
        err = e[name][late] - np.interp(e["t"][late], state["t"], state[truth_name])
        return float(np.sqrt(np.mean(err**2)))

    assert late_rms(run_f, "v_hat", "v") < 0.3 * late_rms(run_p, "v_hat", "v")
    assert late_rms(run_f, "omega_hat", "omega") < 0.3 * late_rms(run_p, "omega_hat", "omega")


def test_every_form_gives_the_same_estimate(truth, tmp_path):
    folder, state, robot = truth
    log = robot_log(state, robot.wheel_radius, robot.half_axle, rates=(50.0, 20.0, 50.0))
    forms = write_every_form(tmp_path / "forms", log.entries, EPOCH + 1_500_000_000)
    first = None
    for name in ("mcap", "mcap-dir", "sqlite-dir", "split", "message-zstd", "ros1"):
        result, run, _ = _estimate(forms[name], [FUSED], tmp_path, name)
        assert result.status == "ok", name
        v = run.channel("/observer/estimate")["v_hat"]
        if first is None:
            first = v
        np.testing.assert_array_equal(v, first, err_msg=name)


@pytest.mark.parametrize("positions", [False, True])
def test_wheel_odometry_is_the_encoder_arithmetic(truth, tmp_path, positions):
    folder, state, robot = truth
    r, b = robot.wheel_radius, robot.half_axle
    log = robot_log(state, r, b, positions=positions)
    path = write_rosbag1(tmp_path / "wheels.bag", log.entries)
    result, run, plan = _estimate(path, ["observer={kind: wheel-odometry}"], tmp_path, "wo")
    assert result.status == "ok"
    assert "/control" not in run.topics  # no torques read
    e = run.channel("/observer/estimate")
    t_ns = log.t_ns["wheel"]
    phi = log.values["wheel"]
    if positions:  # differenced at their own stamps, each speed from the later stamp on
        phi = np.diff(phi, axis=0) / (np.diff(t_ns)[:, None] / 1e9)
        t_ns = t_ns[1:]
    origin = plan.inputs.origin_ns - EPOCH
    held = np.searchsorted(t_ns - origin, np.rint(e["t"] * 1e9), side="right") - 1
    before = held < 0  # before the first speed (a difference needs two positions): v̂(0) = 0
    assert before.sum() == (4 if positions else 0)  # 20 ms at the 200 Hz log
    v = np.where(before, 0.0, r * (phi[held, 0] + phi[held, 1]) / 2)
    w = np.where(before, 0.0, r * (phi[held, 0] - phi[held, 1]) / (2 * b))
    np.testing.assert_allclose(e["v_hat"], v, rtol=0, atol=1e-12)
    np.testing.assert_allclose(e["omega_hat"], w, rtol=0, atol=1e-12)
    if positions:
        assert any("differenced" in note for note in plan.notes)


def _cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_a_bag_without_torques(bag, tmp_path):
    """The paper's observer and the model EKF refuse it in one line naming what is missing
    and what it can feed; the kinematic EKF runs on it with no flag."""
    path, _ = bag
    for sets in ([], ["--set", "observer={kind: ekf}"]):
        result = _cli("estimate", path, "--spec", SPEC, *sets, "-o", tmp_path / "x.mcap")
        assert result.exit_code == 2, result.output
        line = result.output.strip().splitlines()[-1]
        assert "needs the torques (a JointState's effort), and the recording has none" in line
        assert "kinematic-ekf (pose /odom, wheel speeds /joint_states, gyro /imu/data, twist " \
               "/odom)" in line  # fmt: skip
        assert "wheel-odometry (wheel speeds /joint_states)" in line
        assert not (tmp_path / "x.mcap").exists()
    result = _cli("estimate", path, "--spec", SPEC, "--set", "observer.kind=kinematic-ekf",
                  "-q", "-o", tmp_path / "k.mcap")  # fmt: skip
    assert result.exit_code in (0, 1), result.output  # 1: a claim of the spec's checks fails
    assert load(tmp_path / "k.mcap").spec["observer"]["kind"] == "kinematic-ekf"
    info = _cli("info", path).output
    no_torques = "no torques (no JointState with efforts)"
    assert f"cannot feed\n    immersion-invariance: {no_torques}\n    ekf: {no_torques}" in info
    assert "    gyro         /imu/data (sensor_msgs/Imu)" in info


def test_r_from_the_recording_or_a_refusal(truth, tmp_path):
    folder, state, robot = truth
    log = robot_log(state, robot.wheel_radius, robot.half_axle, imu_variance=None)
    path = write_rosbag2(tmp_path / "no-imu-cov", log.entries)
    gyro = "observer={kind: kinematic-ekf, measurements: {gyro: {std: auto}}}"
    with pytest.raises(InputFileError, match=r"/imu/data gives no omega variance \(−1: not "
                       r"provided, or 0\) for observer.measurements.gyro.std: auto"):  # fmt: skip
        _estimate(path, [gyro], tmp_path, "g")
    result, run, _ = _estimate(
        path, ["observer={kind: kinematic-ekf, measurements: {gyro: {std: 0.004}}}"], tmp_path, "g2"
    )
    assert result.status == "ok"
    # a pose without covariance: PoseStamped
    poses = [("/mocap", "geometry_msgs/msg/PoseStamped", t,
              {"stamp_ns": f["stamp_ns"], "pose": f["pose"]})
             for topic, _, t, f in log.entries if topic == "/odom"]  # fmt: skip
    plain = write_rosbag2(tmp_path / "plain", poses)
    with pytest.raises(InputFileError, match="carries no covariance, so measurement_noise 'auto'"):
        _estimate(plain, ["observer.kind=kinematic-ekf"], tmp_path, "p")
    # a diffobs run: its recorded noise, not the spec's
    noisy = load_spec(SPEC, ["duration=1", "checks=[]", "noise.std=0.03", "noise.shared=false"])
    run_spec(noisy, tmp_path / "noisy.mcap")
    _, _, plan = _estimate(tmp_path / "noisy.mcap", ["observer.kind=ekf"], tmp_path, "n")
    assert plan.loaded.spec.observer.measurement_noise.x == pytest.approx(0.03)
    assert plan.estimate_entry["noise_from"]["pose"] == "the recorded run's noise"
    with pytest.raises(InputFileError, match="a noise-free run: measurement_noise 'auto'"):
        _estimate(folder / "truth.mcap", ["observer.kind=ekf"], tmp_path, "nf")


def test_wrong_types_and_joint_states_without_speeds(bag, tmp_path):
    path, log = bag
    kinematic = ["observer={kind: kinematic-ekf, measurements: {gyro: {std: 0.01}}}"]
    with pytest.raises(InputFileError, match=r"/odom is nav_msgs/Odometry, which cannot give "
                       r"the gyro; accepted: sensor_msgs/Imu"):  # fmt: skip
        _estimate(path, kinematic, tmp_path, "w", gyro="/odom")
    efforts = [(t, m, s, {"stamp_ns": f["stamp_ns"], "effort_only": True,
                "effort": {"right_wheel": 0.0, "left_wheel": 0.0}}) if t == "/joint_states"
               else (t, m, s, f) for t, m, s, f in log.entries]  # fmt: skip
    bare = write_rosbag2(tmp_path / "efforts-only", efforts)
    wheels = ["observer={kind: wheel-odometry}"]
    needs = r"wheel-odometry needs the wheel speeds \(a JointState's velocity or position\)"
    with pytest.raises(InputFileError, match=needs + ", and the recording has none"):
        _estimate(bare, wheels, tmp_path, "e")
    with pytest.raises(InputFileError, match="/joint_states: its JointState messages have "
                       "neither velocities nor positions, so no wheel speeds"):  # fmt: skip
        _estimate(bare, wheels, tmp_path, "e", wheel_speeds="/joint_states")


def test_wheel_odometry_needs_no_pose(truth, tmp_path):
    """A log of the wheels alone: the estimate spans the wheel speeds, writes no measurement
    and no control, and reads as a run (report, info)."""
    folder, state, robot = truth
    log = robot_log(state, robot.wheel_radius, robot.half_axle)
    wheels = [e for e in log.entries if e[0] == "/joint_states"]
    path = write_rosbag2(tmp_path / "wheels-only", wheels)
    result, run, plan = _estimate(path, ["observer={kind: wheel-odometry}"], tmp_path, "wo")
    assert result.status == "ok"
    assert plan.estimate_entry["pose"] is None and plan.estimate_entry["torques"] is None
    assert "/robot/measurement" not in run.topics and "/control" not in run.topics
    e = run.channel("/observer/estimate")
    assert e["t"][-1] == pytest.approx((log.t_ns["wheel"][-1] - log.t_ns["wheel"][0]) / 1e9)
    page = tmp_path / "wo.html"
    assert _cli("report", tmp_path / "wo.mcap", "-o", page).exit_code == 0
    assert "wheel-odometry" in page.read_text(encoding="utf-8")
    assert (
        "inputs      wheel speeds /joint_states, no truth"
        in _cli("info", tmp_path / "wo.mcap").output
    )
