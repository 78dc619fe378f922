"""A robot's log without torques, as a differential-drive robot under ROS records it, for the
estimate's tests: wheel encoders on ``/joint_states`` (JointState velocities, or positions
alone), ``/odom`` (Odometry: a noisy pose and body twist, with covariances) and ``/imu/data``
(Imu: the gyro's ω, with its variance), each at its own rate, from a noise-free run of the
paper's open loop (the truth), with noise drawn here.

The measurements are returned as arrays too, so a reference can use them without reading
the bag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EPOCH = 1_760_000_000_000_000_000
SIGMA = {"pose": 0.01, "twist": 0.02, "gyro": 0.005, "wheel": 0.05}


@dataclass
class RobotLog:
    entries: list  # (topic, type, log time, fields) for tests/ros_forms.py's writers
    t_ns: dict[str, np.ndarray]  # by kind, from EPOCH
    values: dict[str, np.ndarray]  # pose (x, y, θ), wheel (φ̇_R, φ̇_L), gyro (ω,), twist (v, ω)


def _at(t: np.ndarray, rate_hz: float, offset_s: float = 0.0) -> np.ndarray:
    """Sample instants [ns] at ``rate_hz`` from ``offset_s`` within the run's span."""
    times = np.arange(offset_s, t[-1] - 1e-9, 1.0 / rate_hz)
    return np.rint(times * 1e9).astype(np.int64)


def robot_log(
    state: dict[str, np.ndarray], r: float, b: float, seed: int = 3, positions: bool = False,
    imu_variance: float | None = SIGMA["gyro"] ** 2, rates=(50.0, 20.0, 70.0),
) -> RobotLog:  # fmt: skip
    """The log of the run whose ``/robot/state`` is ``state`` (wheel radius r, half axle b):
    wheels at rates[0] (``positions``: JointState positions alone, the wheel angles), odometry
    at rates[1], the gyro at rates[2]; ``imu_variance`` None: the Imu says "not provided"."""
    rng = np.random.default_rng(seed)
    t = state["t"]

    def truth(name: str, at_ns: np.ndarray) -> np.ndarray:
        return np.interp(at_ns / 1e9, t, state[name])

    wheel_t, odom_t, gyro_t = _at(t, rates[0]), _at(t, rates[1]), _at(t, rates[2])
    v, w = truth("v", wheel_t), truth("omega", wheel_t)
    phi_dot = np.column_stack([(v + b * w) / r, (v - b * w) / r])
    phi_dot += SIGMA["wheel"] * rng.standard_normal(phi_dot.shape)
    pose = np.column_stack([truth(k, odom_t) for k in ("x", "y", "theta")])
    pose += SIGMA["pose"] * rng.standard_normal(pose.shape)
    twist = np.column_stack([truth("v", odom_t), truth("omega", odom_t)])
    twist += SIGMA["twist"] * rng.standard_normal(twist.shape)
    gyro = truth("omega", gyro_t)[:, None] + SIGMA["gyro"] * rng.standard_normal((len(gyro_t), 1))
    angle = np.cumsum(phi_dot, axis=0) / rates[0]  # the wheel angles the speeds integrate to
    entries = []
    for i, ns in enumerate(wheel_t):
        stamp = EPOCH + int(ns)
        key = "position" if positions else "velocity"
        row = angle[i] if positions else phi_dot[i]
        wheels = {"right_wheel": row[0], "left_wheel": row[1]}
        entries.append(("/joint_states", "sensor_msgs/msg/JointState", stamp + 1_000_000,
                        {"stamp_ns": stamp, key: wheels}))  # fmt: skip
    for i, ns in enumerate(odom_t):
        stamp = EPOCH + int(ns)
        variances = {"var_x": SIGMA["pose"] ** 2, "var_y": SIGMA["pose"] ** 2,
                     "var_theta": SIGMA["pose"] ** 2, "var_v": SIGMA["twist"] ** 2,
                     "var_omega": SIGMA["twist"] ** 2}  # fmt: skip
        entries.append(("/odom", "nav_msgs/msg/Odometry", stamp + 2_000_000,
                        {"stamp_ns": stamp, "frame": "odom", "pose": tuple(pose[i]),
                         "v": twist[i, 0], "omega": twist[i, 1], **variances}))  # fmt: skip
    for i, ns in enumerate(gyro_t):
        stamp = EPOCH + int(ns)
        imu = {"stamp_ns": stamp, "omega": gyro[i, 0], "var_omega": imu_variance}
        entries.append(("/imu/data", "sensor_msgs/msg/Imu", stamp + 500_000, imu))
    entries.sort(key=lambda e: e[2])
    values = {"pose": pose, "wheel": angle if positions else phi_dot, "gyro": gyro, "twist": twist}
    return RobotLog(entries, {"pose": odom_t, "wheel": wheel_t, "gyro": gyro_t, "twist": odom_t},
                    values)  # fmt: skip
