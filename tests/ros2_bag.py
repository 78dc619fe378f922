"""ROS 2 recordings for the estimate's tests, written with mcap-ros2-support's own Writer.

The message definitions are ROS 2's (common_interfaces, in the concatenated form rosbag2
stores as a channel's schema: the type itself, then each dependency after a line of '='
and ``MSG: package/Type``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

from mcap_ros2.writer import Writer

_SEP = "=" * 80 + "\n"
_DEFS = {
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    "geometry_msgs/Pose": "Point position\nQuaternion orientation\n",
    "geometry_msgs/PoseWithCovariance": "Pose pose\nfloat64[36] covariance\n",
    "geometry_msgs/Twist": "Vector3 linear\nVector3 angular\n",
    "geometry_msgs/TwistWithCovariance": "Twist twist\nfloat64[36] covariance\n",
    "geometry_msgs/Transform": "Vector3 translation\nQuaternion rotation\n",
    "geometry_msgs/TransformStamped": (
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"
    ),
}
_TYPES = {
    "geometry_msgs/msg/PoseStamped": (
        "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
        ["std_msgs/Header", "geometry_msgs/Pose", "geometry_msgs/Point",
         "geometry_msgs/Quaternion"],
    ),
    "geometry_msgs/msg/PoseWithCovarianceStamped": (
        "std_msgs/Header header\ngeometry_msgs/PoseWithCovariance pose\n",
        ["std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose",
         "geometry_msgs/Point", "geometry_msgs/Quaternion"],
    ),
    "sensor_msgs/msg/JointState": (
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
        "float64[] effort\n",
        ["std_msgs/Header"],
    ),
    "nav_msgs/msg/Odometry": (
        "std_msgs/Header header\nstring child_frame_id\n"
        "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
        ["std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose",
         "geometry_msgs/Point", "geometry_msgs/Quaternion", "geometry_msgs/TwistWithCovariance",
         "geometry_msgs/Twist", "geometry_msgs/Vector3"],
    ),
    "tf2_msgs/msg/TFMessage": (
        "geometry_msgs/TransformStamped[] transforms\n",
        ["geometry_msgs/TransformStamped", "std_msgs/Header", "geometry_msgs/Transform",
         "geometry_msgs/Vector3", "geometry_msgs/Quaternion"],
    ),
}  # fmt: skip


def msgdef(datatype: str) -> str:
    main, deps = _TYPES[datatype]
    return main + "".join(f"{_SEP}MSG: {d}\n{_DEFS[d]}" for d in deps)


def header(t_ns: int, frame: str = "world") -> dict:
    return {
        "stamp": {"sec": t_ns // 1_000_000_000, "nanosec": t_ns % 1_000_000_000},
        "frame_id": frame,
    }


def quaternion(theta: float) -> dict:
    return {"x": 0.0, "y": 0.0, "z": math.sin(theta / 2), "w": math.cos(theta / 2)}


def pose(x: float, y: float, theta: float) -> dict:
    return {"position": {"x": x, "y": y, "z": 0.0}, "orientation": quaternion(theta)}


def pose_stamped(t_ns: int, x: float, y: float, theta: float) -> dict:
    return {"header": header(t_ns), "pose": pose(x, y, theta)}


def pose_with_covariance(t_ns: int, x: float, y: float, theta: float) -> dict:
    return {"header": header(t_ns), "pose": {"pose": pose(x, y, theta), "covariance": [0.0] * 36}}


def joint_state(t_ns: int, efforts: dict[str, float]) -> dict:
    names = list(efforts)
    return {
        "header": header(t_ns, ""),
        "name": names,
        "position": [0.0] * len(names),
        "velocity": [0.0] * len(names),
        "effort": [efforts[n] for n in names],
    }


def odometry(t_ns: int, x: float, y: float, theta: float, v: float, omega: float) -> dict:
    zero = {"x": 0.0, "y": 0.0, "z": 0.0}
    return {
        "header": header(t_ns, "odom"),
        "child_frame_id": "base_link",
        "pose": {"pose": pose(x, y, theta), "covariance": [0.0] * 36},
        "twist": {
            "twist": {"linear": {**zero, "x": v}, "angular": {**zero, "z": omega}},
            "covariance": [0.0] * 36,
        },
    }


def tf_message(t_ns: int, parent: str, child: str, x: float, y: float, theta: float) -> dict:
    transform = {"translation": {"x": x, "y": y, "z": 0.0}, "rotation": quaternion(theta)}
    return {
        "transforms": [
            {"header": header(t_ns, parent), "child_frame_id": child, "transform": transform}
        ]
    }


def write_bag(path: Path, messages: Iterable[tuple[str, str, int, dict]]) -> Path:
    """``(topic, datatype, log_time_ns, message)`` entries, in the order given."""
    schemas: dict[str, object] = {}
    with open(path, "wb") as stream, Writer(stream) as writer:
        for topic, datatype, log_time, message in messages:
            if datatype not in schemas:
                schemas[datatype] = writer.register_msgdef(datatype, msgdef(datatype))
            writer.write_message(topic, schemas[datatype], message, log_time=log_time)
    return path
