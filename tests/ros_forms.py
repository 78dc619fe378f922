"""One recording written in every form a ROS user has, each by the rosbags library's own
writers (not by diffobs, nor by the mcap-ros2-support writer of tests/ros2_bag.py):

- ``bag.mcap``: the single MCAP file (a rosbag2 bag's file, taken out of its directory);
- ``mcap-dir/``, ``sqlite-dir/``: rosbag2 directories, storage mcap and sqlite3;
- ``bag.db3``: the sqlite3 file alone;
- ``split/``: a rosbag2 directory of two mcap files, the second starting mid-recording, its
  metadata.yaml listing both (as ``ros2 bag record --max-bag-duration`` writes it);
- ``storage-zstd/``, ``file-zstd/``, ``message-zstd/``: mcap bags compressed per chunk, per
  file and per message;
- ``bag.bag``: a ROS 1 bag (lz4 chunks), its messages ROS 1's (Header with seq).

The messages are built as rosbags message objects from (topic, type, log time, fields)
entries: Odometry, PoseStamped, JointState (efforts; or velocities, or positions, alone),
Imu and TwistStamped, the types the estimate reads.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import yaml
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import Stores, get_typestore

ROS2 = get_typestore(Stores.ROS2_HUMBLE)
ROS1 = get_typestore(Stores.ROS1_NOETIC)
Entry = tuple[str, str, int, dict]  # topic, ROS 2 type name, log time [ns], fields


def _header(store, fields: dict, seq: int):
    Time = store.types["builtin_interfaces/msg/Time"]
    Header = store.types["std_msgs/msg/Header"]
    stamp = Time(sec=fields["stamp_ns"] // 10**9, nanosec=fields["stamp_ns"] % 10**9)
    if store is ROS1:
        return Header(seq=seq, stamp=stamp, frame_id=fields.get("frame", ""))
    return Header(stamp=stamp, frame_id=fields.get("frame", ""))


def _pose(store, x: float, y: float, theta: float):
    t = store.types
    return t["geometry_msgs/msg/Pose"](
        position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
        orientation=t["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(theta / 2), w=math.cos(theta / 2)
        ),
    )


def message(store, msgtype: str, fields: dict, seq: int = 0):
    """A rosbags message object of ``msgtype`` from ``fields``."""
    t = store.types
    header = _header(store, fields, seq)
    if msgtype == "geometry_msgs/msg/PoseStamped":
        return t[msgtype](header=header, pose=_pose(store, *fields["pose"]))
    if msgtype == "sensor_msgs/msg/JointState":
        given = {k: fields[k] for k in ("effort", "velocity", "position") if k in fields}
        names = list(next(iter(given.values())))
        # efforts come with zero positions and velocities, as before, unless ``effort_only``
        with_effort = "effort" in given and not fields.get("effort_only")

        def values(key: str) -> np.ndarray:
            if key in given:
                return np.array([given[key][n] for n in names], dtype=float)
            return np.zeros(len(names) if with_effort else 0)

        return t[msgtype](header=header, name=names, effort=values("effort"),
                          velocity=values("velocity"), position=values("position"))  # fmt: skip
    if msgtype == "sensor_msgs/msg/Imu":
        v3 = t["geometry_msgs/msg/Vector3"]
        cov = np.zeros(9)
        variance = fields.get("var_omega")
        cov[8] = 0.0 if variance is None else variance
        if variance is None:
            cov[0] = -1.0  # ROS: not provided
        return t[msgtype](
            header=header,
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            orientation_covariance=np.full(9, 0.0),
            angular_velocity=v3(x=0.0, y=0.0, z=fields["omega"]),
            angular_velocity_covariance=cov,
            linear_acceleration=v3(x=0.0, y=0.0, z=9.81),
            linear_acceleration_covariance=np.zeros(9),
        )
    if msgtype == "geometry_msgs/msg/TwistStamped":
        v3 = t["geometry_msgs/msg/Vector3"]
        twist = t["geometry_msgs/msg/Twist"](
            linear=v3(x=fields["v"], y=0.0, z=0.0), angular=v3(x=0.0, y=0.0, z=fields["omega"])
        )
        return t[msgtype](header=header, twist=twist)
    if msgtype == "nav_msgs/msg/Odometry":
        v3 = t["geometry_msgs/msg/Vector3"]
        covariance = np.zeros(36)
        for i, key in ((0, "var_v"), (35, "var_omega")):
            covariance[i] = fields.get(key, 0.0)
        pose_cov = np.zeros(36)
        for i, key in ((0, "var_x"), (7, "var_y"), (35, "var_theta")):
            pose_cov[i] = fields.get(key, 0.0)
        twist = t["geometry_msgs/msg/Twist"](
            linear=v3(x=fields["v"], y=0.0, z=0.0), angular=v3(x=0.0, y=0.0, z=fields["omega"])
        )
        return t[msgtype](
            header=header,
            child_frame_id="base_link",
            pose=t["geometry_msgs/msg/PoseWithCovariance"](
                pose=_pose(store, *fields["pose"]), covariance=pose_cov
            ),
            twist=t["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=covariance),
        )
    raise ValueError(msgtype)


def write_rosbag2(path: Path, entries: Sequence[Entry], storage: str = "mcap",
                  compression: str = "none") -> Path:  # fmt: skip
    """A rosbag2 directory at ``path`` (storage mcap or sqlite3; compression none, storage,
    file or message, zstd)."""
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    writer = Writer2(path, version=9, storage_plugin=plugin)
    if compression != "none":
        writer.set_compression(CompressionMode[compression.upper()], CompressionFormat.ZSTD)
    with writer:
        connections = {}
        for topic, msgtype, log_time, fields in entries:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=ROS2)
            data = ROS2.serialize_cdr(message(ROS2, msgtype, fields), msgtype)
            writer.write(connections[topic], log_time, data)
    return path


def write_rosbag1(path: Path, entries: Sequence[Entry]) -> Path:
    writer = Writer1(path)
    writer.set_compression(Writer1.CompressionFormat.LZ4)
    with writer:
        connections = {}
        for seq, (topic, msgtype, log_time, fields) in enumerate(entries):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=ROS1)
            data = ROS1.serialize_ros1(message(ROS1, msgtype, fields, seq), msgtype)
            writer.write(connections[topic], log_time, data)
    return path


def write_split(path: Path, entries: Sequence[Entry], at_ns: int, shift_ns: int = 0,
                repeat_ns: int = 0) -> Path:  # fmt: skip
    """A rosbag2 mcap directory of two files, the messages before ``at_ns`` in the first;
    the second's log times moved by ``shift_ns`` (a gap between the files), and the second
    starting with the first's last ``repeat_ns`` again (an overlap)."""
    first = write_rosbag2(path.with_name(path.name + "-a"), [e for e in entries if e[2] < at_ns])
    later = [(t, m, log + shift_ns, f) for t, m, log, f in entries if log >= at_ns - repeat_ns]
    second = write_rosbag2(path.with_name(path.name + "-b"), later)
    path.mkdir()
    names = []
    infos = []
    for k, folder in enumerate((first, second)):
        (file,) = folder.glob("*.mcap")
        name = f"{path.name}_{k}.mcap"
        shutil.move(file, path / name)
        names.append(name)
        infos.append(yaml.safe_load((folder / "metadata.yaml").read_text())[
            "rosbag2_bagfile_information"])  # fmt: skip
        shutil.rmtree(folder)
    info = infos[0]
    info["relative_file_paths"] = names
    info["message_count"] = sum(i["message_count"] for i in infos)
    info["files"] = [f for i, n in zip(infos, names, strict=True) for f in
                     [{**i["files"][0], "path": n}]]  # fmt: skip
    counts = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    for other in infos[1]["topics_with_message_count"]:
        counts[other["topic_metadata"]["name"]]["message_count"] += other["message_count"]
    end = infos[1]["starting_time"]["nanoseconds_since_epoch"] + infos[1]["duration"]["nanoseconds"]
    info["duration"]["nanoseconds"] = end - info["starting_time"]["nanoseconds_since_epoch"]
    (path / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}))
    return path


def write_every_form(folder: Path, entries: Sequence[Entry], split_at_ns: int) -> dict[str, Path]:
    """Every form of ``entries`` under ``folder``, by name (see the module's text)."""
    forms = {
        "mcap-dir": write_rosbag2(folder / "mcap-dir", entries),
        "sqlite-dir": write_rosbag2(folder / "sqlite-dir", entries, storage="sqlite3"),
        "storage-zstd": write_rosbag2(folder / "storage-zstd", entries, compression="storage"),
        "file-zstd": write_rosbag2(folder / "file-zstd", entries, compression="file"),
        "message-zstd": write_rosbag2(folder / "message-zstd", entries, compression="message"),
        "split": write_split(folder / "split", entries, split_at_ns),
        "ros1": write_rosbag1(folder / "bag.bag", entries),
    }
    (mcap,) = forms["mcap-dir"].glob("*.mcap")
    forms["mcap"] = shutil.copy(mcap, folder / "bag.mcap")
    (db3,) = forms["sqlite-dir"].glob("*.db3")
    forms["db3"] = shutil.copy(db3, folder / "bag.db3")
    return {name: Path(p) for name, p in forms.items()}
