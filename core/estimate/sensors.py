"""The measurements beyond the pose that robots log, read as :class:`~.series.Series`
(docs/recordings.md):

- wheel speeds φ̇_R, φ̇_L [rad/s]: a sensor_msgs/JointState's velocity, the wheels picked
  as for the torques; a JointState without velocities but with positions gives them by
  differencing the positions at their own stamps, (φ_i − φ_{i−1})/(t_i − t_{i−1}) from t_i
  on (as ``diff_drive_controller`` does), said in a note;
- the gyro's ω [rad/s]: a sensor_msgs/Imu's angular_velocity.z, with its variance
  (angular_velocity_covariance[8]; −1 in the first entry is ROS's "not provided");
- the body twist v, ω: nav_msgs/Odometry's twist (in its child frame) or a
  geometry_msgs/TwistStamped or TwistWithCovarianceStamped (v = linear.x, ω = angular.z),
  with the variances an Odometry gives (twist.covariance[0], [35]).

A variance the message does not give is held as −1 (:data:`NOT_GIVEN`); an estimate that
takes a standard deviation from the recording (``auto``) refuses it in one line.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputFileError
from .recording import Recording
from .series import Series, checked
from .sources import joint_values, json_series, refuse_kinds, sample_times, stamp_ns

WHEEL_TYPES = ("sensor_msgs/JointState",)
IMU_TYPES = ("sensor_msgs/Imu",)
TWIST_TYPES = (
    "nav_msgs/Odometry",
    "geometry_msgs/TwistStamped",
    "geometry_msgs/TwistWithCovarianceStamped",
)
WHEEL_FIELDS = ("phi_dot_r", "phi_dot_l")
GYRO_FIELDS = ("omega", "var_omega")
TWIST_FIELDS = ("v", "omega", "var_v", "var_omega")
NOT_GIVEN = -1.0


def _variance(cov, i: int) -> float:
    """Entry i of a ROS covariance, or NOT_GIVEN where it says "not provided" (−1 first)
    or is not positive (unknown)."""
    if len(cov) <= i or cov[0] == -1.0 or not cov[i] > 0.0:
        return NOT_GIVEN
    return float(cov[i])


def wheel_speed_series(
    rec: Recording, name: str, joints: tuple[str, str] | None, time: str, notes: list[str]
) -> Series:
    """φ̇_R, φ̇_L from ``name``: a JointState's velocity, else its positions differenced."""
    topic = rec.topic(name, "wheel speeds")
    found = json_series(rec, topic, WHEEL_FIELDS, "wheel speeds")
    if found is not None:
        return found
    if topic.type not in WHEEL_TYPES:
        refuse_kinds(rec, topic, "wheel speeds", WHEEL_TYPES, WHEEL_FIELDS)
    first = rec.first_message(topic)
    if first is not None and len(first.velocity) == 0:
        if len(first.position) == 0:
            raise InputFileError(
                str(rec.path),
                f"{topic.name}: its JointState messages have neither velocities nor positions, "
                "so no wheel speeds",
            )
        stamps, rows = joint_values(rec, topic, joints, "position")
        t, source = sample_times(rec, topic, stamps, time)
        phi = checked(str(rec.path), Series(topic.name, t, np.asarray(rows, float).reshape(-1, 2),
                                            WHEEL_FIELDS, source))  # fmt: skip
        rates = np.diff(phi.values, axis=0) / (np.diff(phi.t_ns)[:, None] / 1e9)
        notes.append(
            f"{topic.name}: no velocities; the wheel speeds are its positions differenced at "
            "their stamps"
        )
        return checked(str(rec.path), Series(topic.name, phi.t_ns[1:], rates, WHEEL_FIELDS,
                                             source))  # fmt: skip
    stamps, rows = joint_values(rec, topic, joints, "velocity")
    t, source = sample_times(rec, topic, stamps, time)
    values = np.asarray(rows, dtype=float).reshape(-1, 2)
    return checked(str(rec.path), Series(topic.name, t, values, WHEEL_FIELDS, source))


def gyro_series(rec: Recording, name: str, time: str) -> Series:
    """ω and its variance from ``name``: an Imu's angular velocity about z."""
    topic = rec.topic(name, "gyro")
    found = json_series(rec, topic, GYRO_FIELDS[:1], "gyro")
    if found is not None:
        return _with_unknown_variances(found, GYRO_FIELDS)
    if topic.type not in IMU_TYPES:
        refuse_kinds(rec, topic, "gyro", IMU_TYPES, GYRO_FIELDS[:1])
    return _stamped(rec, topic, time, GYRO_FIELDS, _gyro_row)


def _gyro_row(m) -> tuple[float, float]:
    return m.angular_velocity.z, _variance(m.angular_velocity_covariance, 8)


def twist_series(rec: Recording, name: str, time: str) -> Series:
    """v, ω and their variances from ``name``: an Odometry's or a TwistStamped's twist."""
    topic = rec.topic(name, "twist")
    found = json_series(rec, topic, TWIST_FIELDS[:2], "twist")
    if found is not None:
        return _with_unknown_variances(found, TWIST_FIELDS)
    if topic.type not in TWIST_TYPES:
        refuse_kinds(rec, topic, "twist", TWIST_TYPES, TWIST_FIELDS[:2])
    return _stamped(rec, topic, time, TWIST_FIELDS, _twist_row)


def _twist_row(m) -> tuple[float, float, float, float]:
    """v, ω of a TwistStamped, or with their variances of a Twist with covariance."""
    if hasattr(m.twist, "covariance"):  # Odometry, TwistWithCovarianceStamped
        twist, cov = m.twist.twist, m.twist.covariance
    else:
        twist, cov = m.twist, ()
    return twist.linear.x, twist.angular.z, _variance(cov, 0), _variance(cov, 35)


def _stamped(rec: Recording, topic, time: str, fields: tuple[str, ...], row) -> Series:
    """``row(message)`` of every message of ``topic`` at its stamps, checked."""
    messages = rec.messages(topic)
    stamps = [stamp_ns(m.header) for m in messages]
    t, source = sample_times(rec, topic, stamps, time)
    values = np.asarray([row(m) for m in messages], dtype=float).reshape(-1, len(fields))
    return checked(str(rec.path), Series(topic.name, t, values, fields, source))


def _with_unknown_variances(series: Series, fields: tuple[str, ...]) -> Series:
    """A contract channel's values, its variances not given."""
    n = len(series.t_ns)
    extra = np.full((n, len(fields) - len(series.columns)), NOT_GIVEN)
    return Series(series.topic, series.t_ns, np.hstack([series.values, extra]), fields,
                  series.time_source)  # fmt: skip


def pose_variances(rec: Recording, name: str) -> np.ndarray | None:
    """The variances of x, y and the yaw each message of a pose topic gives (its covariance's
    entries 0, 7 and 35; NOT_GIVEN where not positive), or None for a type that has none."""
    topic = rec.topic(name.partition(":")[0], "pose")
    if topic.type not in ("geometry_msgs/PoseWithCovarianceStamped", "nav_msgs/Odometry"):
        return None
    cov = [m.pose.covariance for m in rec.messages(topic)]
    return np.array([[_variance(c, 0), _variance(c, 7), _variance(c, 35)] for c in cov])
