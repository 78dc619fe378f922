"""A rosbag2 bag as a robot records it, written by rosbags' own writer: a run of the paper's
open loop as ``/odom`` (Odometry, 100 Hz, the truth), ``/tf`` (odom → base_link, 100 Hz, the
measured pose), ``/joint_states`` (the wheels' effort, 200 Hz) and ``/scan`` (LaserScan, 360
beams, 10 Hz), and, if asked, a 640×480 rgb8 camera at 15 Hz (about 14 MB a second), every
topic interleaved into rosbag2's chunks of 1 MiB as ``ros2 bag record`` writes them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import Stores, get_typestore

STORE = get_typestore(Stores.ROS2_HUMBLE)
EPOCH = 1_760_000_000_000_000_000  # ns: a wall clock
ESTIMATE_ARGS = ["--pose", "/tf:odom:base_link", "--effort", "/joint_states", "--truth", "/odom"]
RATES = {"/odom": 100, "/tf": 100, "/joint_states": 200, "/scan": 10, "/camera/image_raw": 15}


def _t(name: str):
    return STORE.types[name]


def _header(t_ns: int, frame: str):
    stamp = _t("builtin_interfaces/msg/Time")(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
    return _t("std_msgs/msg/Header")(stamp=stamp, frame_id=frame)


def _quaternion(theta: float):
    return _t("geometry_msgs/msg/Quaternion")(x=0.0, y=0.0, z=math.sin(theta / 2),
                                             w=math.cos(theta / 2))  # fmt: skip


def _messages(state: dict[str, np.ndarray], control: dict[str, np.ndarray], camera: bool):
    """(topic, type, log time, message) in log-time order; ``state`` and ``control`` are the
    run's /robot/state and /control at 1 kHz."""
    n = len(state["t"])
    v3, zeros36 = _t("geometry_msgs/msg/Vector3"), np.zeros(36)
    image = np.random.default_rng(0).integers(0, 256, 640 * 480 * 3, dtype=np.uint8)  # a frame
    ranges = np.full(360, 2.0, dtype=np.float32)
    out = []
    for topic, hz in RATES.items():
        if topic == "/camera/image_raw" and not camera:
            continue
        for i in range(0, n, 1000 // hz):
            t = EPOCH + int(round(state["t"][i] * 1e9))
            x, y, theta = state["x"][i], state["y"][i], state["theta"][i]
            if topic == "/odom":
                pose = _t("geometry_msgs/msg/Pose")(
                    position=_t("geometry_msgs/msg/Point")(x=x, y=y, z=0.0),
                    orientation=_quaternion(theta),
                )
                twist = _t("geometry_msgs/msg/Twist")(
                    linear=v3(x=state["v"][i], y=0.0, z=0.0),
                    angular=v3(x=0.0, y=0.0, z=state["omega"][i]),
                )
                message = _t("nav_msgs/msg/Odometry")(
                    header=_header(t, "odom"), child_frame_id="base_link",
                    pose=_t("geometry_msgs/msg/PoseWithCovariance")(pose=pose, covariance=zeros36),
                    twist=_t("geometry_msgs/msg/TwistWithCovariance")(twist=twist,
                                                                      covariance=zeros36),
                )  # fmt: skip
            elif topic == "/tf":
                transform = _t("geometry_msgs/msg/Transform")(
                    translation=v3(x=x, y=y, z=0.0), rotation=_quaternion(theta)
                )
                message = _t("tf2_msgs/msg/TFMessage")(transforms=[
                    _t("geometry_msgs/msg/TransformStamped")(
                        header=_header(t, "odom"), child_frame_id="base_link", transform=transform
                    )
                ])  # fmt: skip
            elif topic == "/joint_states":
                message = _t("sensor_msgs/msg/JointState")(
                    header=_header(t, ""), name=["right_wheel_joint", "left_wheel_joint"],
                    position=np.zeros(2), velocity=np.zeros(2),
                    effort=np.array([control["tau1"][i], control["tau2"][i]]),
                )  # fmt: skip
            elif topic == "/scan":
                message = _t("sensor_msgs/msg/LaserScan")(
                    header=_header(t, "laser"), angle_min=-math.pi, angle_max=math.pi,
                    angle_increment=2 * math.pi / 360, time_increment=0.0, scan_time=0.1,
                    range_min=0.1, range_max=10.0, ranges=ranges, intensities=ranges,
                )  # fmt: skip
            else:
                message = _t("sensor_msgs/msg/Image")(
                    header=_header(t, "camera"), height=480, width=640, encoding="rgb8",
                    is_bigendian=0, step=640 * 3, data=image,
                )  # fmt: skip
            out.append((topic, message.__msgtype__, t + 500_000, message))
    out.sort(key=lambda m: m[2])
    return out


def write(path: Path, state, control, camera: bool, compressed: bool = False) -> Path:
    """The bag at ``path`` (a rosbag2 directory, storage mcap; chunks zstd-compressed if
    ``compressed``), from the run's /robot/state and /control."""
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    if compressed:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        connections = {}
        for topic, msgtype, log_time, message in _messages(state, control, camera):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=STORE)
            writer.write(connections[topic], log_time, STORE.serialize_cdr(message, msgtype))
    return path


def size_mb(path: Path) -> float:
    return sum(f.stat().st_size for f in path.iterdir()) / 2**20
