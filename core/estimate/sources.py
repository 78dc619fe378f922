"""The three signals an estimate reads from a recording, whatever wrote it: the measured
pose (x, y, θ), the wheel torques (τ1 right, τ2 left) and, where there is one, the truth
(x, y, θ, v, ω).

A diffobs run supplies them on its contract channels (``/robot/measurement``, ``/control``,
``/robot/state``). ROS 2 supplies them as:

- pose: geometry_msgs/PoseStamped, geometry_msgs/PoseWithCovarianceStamped,
  nav_msgs/Odometry (its pose), or tf2_msgs/TFMessage (``/tf:PARENT:CHILD``: the transforms
  from PARENT to CHILD, as published, not composed along the tree); θ is the yaw;
- torques: sensor_msgs/JointState effort, the wheels picked by joint name;
- truth: nav_msgs/Odometry (v = twist.linear.x, ω = twist.angular.z, in the child frame).

Times are whole nanoseconds: a message's header stamp (``header``, for messages that have
one) or its log time (``log``; the contract channels have no header and always use it).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InputFileError
from .recording import Recording, Topic, ros_type
from .series import Series, checked, yaw_of

POSE_TYPES = (
    "geometry_msgs/PoseStamped",
    "geometry_msgs/PoseWithCovarianceStamped",
    "nav_msgs/Odometry",
    "tf2_msgs/TFMessage",
)
EFFORT_TYPES = ("sensor_msgs/JointState",)
TRUTH_TYPES = ("nav_msgs/Odometry",)
POSE_FIELDS, EFFORT_FIELDS, TRUTH_FIELDS = ("x", "y", "theta"), ("tau1", "tau2"), (
    "x", "y", "theta", "v", "omega",
)  # fmt: skip


SENSOR_TYPES = (
    "sensor_msgs/Imu",
    "geometry_msgs/TwistStamped",
    "geometry_msgs/TwistWithCovarianceStamped",
)  # read by :mod:`.sensors`, with JointState and Odometry


def understood(encoding: str, type_name: str) -> bool:
    """Whether the estimate can read messages of this encoding and type: a diffobs run's
    JSON channel, or a ROS type of those above (the rest of a scanned file is not kept)."""
    known = POSE_TYPES + EFFORT_TYPES + TRUTH_TYPES + SENSOR_TYPES
    return encoding == "json" or ros_type(type_name) in known


def stamp_ns(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _refuse_type(rec: Recording, topic: Topic, what: str, accepted: Sequence[str]) -> None:
    fields = {"pose": POSE_FIELDS, "torques": EFFORT_FIELDS}.get(what, TRUTH_FIELDS)
    refuse_kinds(rec, topic, what, accepted, fields)


def refuse_kinds(
    rec: Recording, topic: Topic, what: str, accepted: Sequence[str], fields: Sequence[str]
) -> None:
    raise InputFileError(
        str(rec.path),
        f"{topic.name} is {topic.type}, which cannot give the {what}; accepted: "
        f"{', '.join(accepted)}, or a diffobs run's channel with fields {', '.join(fields)}",
    )


def json_series(rec: Recording, topic: Topic, fields: Sequence[str], what: str) -> Series | None:
    """The contract channel's fields, at the messages' log times; None if not JSON."""
    if topic.encoding != "json":
        return None
    path, objects = str(rec.path), rec.messages(topic)
    wrong = next((i for i, o in enumerate(objects) if not isinstance(o, dict)), None)
    if wrong is not None:
        raise InputFileError(path, f"{topic.name}: message {wrong} is not a JSON object")
    keys = list(objects[0]) if objects else []
    missing = [f for f in fields if f not in keys]
    if missing:
        raise InputFileError(
            path,
            f"{topic.name} has no field {', '.join(missing)} for the {what} "
            f"(fields: {', '.join(keys) or 'none'})",
        )
    try:
        if all(list(o) == keys for o in objects):  # a contract channel: one layout throughout
            table = np.array([list(o.values()) for o in objects], dtype=float)
            values = table.reshape(-1, len(keys))[:, [keys.index(f) for f in fields]]
        else:
            values = np.array([[o[f] for f in fields] for o in objects], dtype=float)
    except (KeyError, TypeError, ValueError):
        bad = next(i for i, o in enumerate(objects) if not _numbers(o, fields))
        raise InputFileError(
            path, f"{topic.name}: message {bad} lacks a number for one of {', '.join(fields)}"
        ) from None
    series = Series(topic.name, rec.log_times(topic), values.reshape(-1, len(fields)),
                    tuple(fields), "log")  # fmt: skip
    return checked(path, series)


def _numbers(o: dict, fields: Sequence[str]) -> bool:
    return all(isinstance(o.get(f), int | float) and not isinstance(o.get(f), bool) for f in fields)


def sample_times(
    rec: Recording, topic: Topic, stamps: list[int], time: str
) -> tuple[np.ndarray, str]:
    if time == "log":
        return rec.log_times(topic), "log"
    return np.asarray(stamps, dtype=np.int64), "header"


def _pose_of(pose) -> tuple[float, float, float, float, float, float]:
    p, q = pose.position, pose.orientation
    return p.x, p.y, q.x, q.y, q.z, q.w


def pose_series(rec: Recording, spec: str, time: str) -> Series:
    """The measured pose from ``spec``: a topic, or ``/tf:PARENT:CHILD``."""
    name, _, frames = spec.partition(":")
    topic = rec.topic(name, "pose")
    found = json_series(rec, topic, POSE_FIELDS, "pose")
    if found is not None:
        return found
    if topic.type not in POSE_TYPES:
        _refuse_type(rec, topic, "pose", POSE_TYPES)
    if topic.type == "tf2_msgs/TFMessage":
        return _tf_series(rec, topic, frames, time)
    stamps, rows = [], []
    for m in rec.messages(topic):
        stamps.append(stamp_ns(m.header))
        rows.append(_pose_of(m.pose if topic.type == "geometry_msgs/PoseStamped" else m.pose.pose))
    return _planar(rec, topic, stamps, rows, time)


def _planar(rec, topic, stamps, rows, time, extra=None) -> Series:
    """x, y, yaw (and ``extra`` columns) of (x, y, qx, qy, qz, qw) rows."""
    a = np.asarray(rows, dtype=float).reshape(-1, 6)
    columns = [a[:, 0], a[:, 1], yaw_of(a[:, 2], a[:, 3], a[:, 4], a[:, 5])]
    names: tuple[str, ...] = POSE_FIELDS
    if extra is not None:
        columns += list(np.asarray(extra, dtype=float).reshape(-1, 2).T)
        names = TRUTH_FIELDS
    t, source = sample_times(rec, topic, stamps, time)
    return checked(str(rec.path), Series(topic.name, t, np.column_stack(columns), names, source))


def _tf_series(rec: Recording, topic: Topic, frames: str, time: str) -> Series:
    parent, _, child = frames.partition(":")
    if not parent or not child:
        raise InputFileError(
            str(rec.path),
            f"--pose {topic.name}: a TFMessage topic needs its frames, {topic.name}:PARENT:CHILD "
            "(e.g. /tf:world:base_link)",
        )
    stamps, rows, log, seen = [], [], [], set()
    log_times = rec.log_times(topic)
    for m, t_log in zip(rec.messages(topic), log_times, strict=True):
        for tf in m.transforms:
            seen.add(f"{tf.header.frame_id}:{tf.child_frame_id}")
            if tf.header.frame_id == parent and tf.child_frame_id == child:
                tr, q = tf.transform.translation, tf.transform.rotation
                stamps.append(stamp_ns(tf.header))
                log.append(int(t_log))
                rows.append((tr.x, tr.y, q.x, q.y, q.z, q.w))
    if not rows:
        raise InputFileError(
            str(rec.path),
            f"{topic.name} has no transform {parent} → {child}; it has "
            f"{', '.join(sorted(seen)) or 'none'} (PARENT:CHILD)",
        )
    a = np.asarray(rows, dtype=float)
    values = np.column_stack([a[:, 0], a[:, 1], yaw_of(a[:, 2], a[:, 3], a[:, 4], a[:, 5])])
    t = np.asarray(log if time == "log" else stamps, dtype=np.int64)
    name = f"{topic.name}:{parent}:{child}"
    return checked(str(rec.path), Series(name, t, values, POSE_FIELDS, time))


def effort_series(rec: Recording, name: str, joints: tuple[str, str] | None, time: str) -> Series:
    """τ1 (right), τ2 (left) from ``name``: a contract /control, or a JointState's effort."""
    topic = rec.topic(name, "torques")
    found = json_series(rec, topic, EFFORT_FIELDS, "torques")
    if found is not None:
        return found
    if topic.type not in EFFORT_TYPES:
        _refuse_type(rec, topic, "torques", EFFORT_TYPES)
    stamps, rows = joint_values(rec, topic, joints, "effort")
    t, source = sample_times(rec, topic, stamps, time)
    values = np.asarray(rows, dtype=float).reshape(-1, 2)
    return checked(str(rec.path), Series(topic.name, t, values, EFFORT_FIELDS, source))


def joint_values(
    rec: Recording, topic: Topic, joints: tuple[str, str] | None, field: str
) -> tuple[list[int], list[tuple[float, float]]]:
    """The header stamps and the (right, left) wheels' ``field`` (effort, velocity or
    position) of a JointState topic's messages."""
    messages = rec.messages(topic)
    names = list(dict.fromkeys(n for m in messages[:1] for n in m.name))
    right, left = joints or _wheel_joints(rec, topic, names)
    stamps, rows = [], []
    for i, m in enumerate(messages):
        position = {n: k for k, n in enumerate(m.name)}  # the order may change per message
        if right not in position or left not in position:
            raise InputFileError(
                str(rec.path),
                f"{topic.name}: message {i} has no joint {right if right not in position else left}"
                f"; its joints: {', '.join(m.name) or 'none'} (--joints RIGHT,LEFT)",
            )
        values = getattr(m, field)
        if len(values) != len(m.name):
            raise InputFileError(
                str(rec.path),
                f"{topic.name}: message {i} has {len(values)} {field} values for "
                f"{len(m.name)} joints",
            )
        stamps.append(stamp_ns(m.header))
        rows.append((values[position[right]], values[position[left]]))
    return stamps, rows


def _wheel_joints(rec: Recording, topic: Topic, names: list[str]) -> tuple[str, str]:
    """The one joint named right and the one named left, else a refusal naming the joints."""
    right = [n for n in names if "right" in n.lower()]
    left = [n for n in names if "left" in n.lower()]
    if len(right) == 1 and len(left) == 1:
        return right[0], left[0]
    raise InputFileError(
        str(rec.path),
        f"{topic.name}: which joints are the wheels? give --joints RIGHT,LEFT; "
        f"its joints: {', '.join(names) or 'none'}",
    )


def truth_series(rec: Recording, name: str, time: str) -> Series:
    """x, y, θ, v, ω from ``name``: a contract /robot/state, or an Odometry."""
    topic = rec.topic(name, "truth")
    found = json_series(rec, topic, TRUTH_FIELDS, "truth")
    if found is not None:
        return found
    if topic.type not in TRUTH_TYPES:
        _refuse_type(rec, topic, "truth", TRUTH_TYPES)
    stamps, rows, speeds = [], [], []
    for m in rec.messages(topic):
        stamps.append(stamp_ns(m.header))
        rows.append(_pose_of(m.pose.pose))
        speeds.append((m.twist.twist.linear.x, m.twist.twist.angular.z))
    return _planar(rec, topic, stamps, rows, time, extra=speeds)


def default_topics(
    rec: Recording, pose: bool = True, effort: bool = True
) -> tuple[str | None, str | None, str | None]:
    """Pose, torques and truth topics where none is given (``pose``, ``effort``: whether that
    default is wanted): a diffobs run's contract channels, or the one topic of each ROS 2
    type (no truth unless asked for)."""
    if rec.is_diffobs_run or "/robot/measurement" in rec.topics:
        truth = "/robot/state" if "/robot/state" in rec.topics else None
        return "/robot/measurement", "/control", truth

    def only(types: Sequence[str], what: str, flag: str) -> str | None:
        found = [t.name for t in rec.topics.values() if t.type in types]
        if len(found) == 1:
            return found[0]
        reason = (
            f"several topics could be the {what} ({', '.join(found)})"
            if found
            else (f"no topic of a type that gives the {what} ({', '.join(types)})")
        )
        raise InputFileError(str(rec.path), f"{reason}; give {flag}; {rec.listing()}")

    pose_types = tuple(t for t in POSE_TYPES if t != "tf2_msgs/TFMessage")
    return (
        only(pose_types, "pose", "--pose") if pose else None,
        only(EFFORT_TYPES, "torques", "--effort") if effort else None,
        None,
    )
