"""What a recording can feed: the topics that could give each kind of signal an observer
reads (:mod:`diffobs.core.sim.observers.measurements`), which of them an estimate takes,
and which shipped estimators the recording can run (docs/recordings.md).

A topic is a candidate for a kind by its type (a diffobs run: its contract channels); a
JointState is a candidate for the torques if a message of it (one, read alone) has
efforts, for the wheel speeds if it has velocities or positions. An estimate takes, for
each kind its observer uses, the topic given on the command line, else the one candidate,
and refuses in one line where there is none (naming what this recording can feed instead)
or several.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..errors import InputFileError
from ..sim.observers import OBSERVERS
from ..sim.observers.measurements import WHAT
from .recording import Recording
from .sensors import IMU_TYPES, TWIST_TYPES, WHEEL_TYPES
from .sources import EFFORT_TYPES, POSE_TYPES

FLAGS = {
    "pose": "--pose",
    "torques": "--effort",
    "wheel_speeds": "--wheel-speeds",
    "gyro": "--gyro",
    "twist": "--twist",
}
_TYPES = {
    "pose": tuple(t for t in POSE_TYPES if t != "tf2_msgs/TFMessage"),  # tf needs its frames
    "torques": EFFORT_TYPES,
    "wheel_speeds": WHEEL_TYPES,
    "gyro": IMU_TYPES,
    "twist": TWIST_TYPES,
}
# What a recording lacks, in a phrase: "no torques (no JointState with efforts)".
WITHOUT = {
    "pose": "pose",
    "torques": "torques (no JointState with efforts)",
    "wheel_speeds": "wheel speeds (no JointState with velocities or positions)",
    "gyro": "gyro (no Imu)",
    "twist": "twist (no Odometry or TwistStamped)",
}
_CONTRACT = {
    "pose": "/robot/measurement",
    "torques": "/control",
    "wheel_speeds": "/sensors/wheels",
    "gyro": "/sensors/gyro",
}


def candidates(rec: Recording) -> dict[str, list[str]]:
    """For each kind, the topics that could give it (an empty list: none)."""
    if rec.is_diffobs_run or "/robot/measurement" in rec.topics:
        return {k: [_CONTRACT[k]] if _CONTRACT.get(k) in rec.topics else [] for k in FLAGS}
    found: dict[str, list[str]] = {kind: [] for kind in FLAGS}
    for topic in rec.topics.values():
        for kind, types in _TYPES.items():
            if topic.type in types and _joint_state_gives(rec, topic, kind):
                found[kind].append(topic.name)
    return found


def _joint_state_gives(rec: Recording, topic, kind: str) -> bool:
    """A JointState gives the torques if its first message has efforts, the wheel speeds if
    it has velocities or positions; any other type gives what its type says."""
    if topic.type != "sensor_msgs/JointState":
        return True
    m = rec.first_message(topic)  # one message read, not the topic
    if m is None:
        return False
    return bool(len(m.effort)) if kind == "torques" else bool(len(m.velocity) or len(m.position))


def feedable(found: Mapping[str, list[str]]) -> tuple[list[str], list[str]]:
    """The registered observers this recording can feed, each with the topics it would use,
    and those it cannot, each with why: two lists of phrases."""
    available = frozenset(k for k, topics in found.items() if topics)
    can, cannot = [], []
    for kind, observer in OBSERVERS.items():
        if observer.can_feed(available):
            uses = (observer.needs | observer.can_use) & available
            what = ", ".join(f"{k.replace('_', ' ')} {'/'.join(found[k])}" for k in _ordered(uses))
            can.append(f"{kind} ({what})")
        else:
            lacking = observer.needs - available
            named = [WITHOUT[k] for k in _ordered(lacking or observer.needs_one_of)]
            cannot.append(f"{kind}: no {' or '.join(named) if lacking else ', '.join(named)}")
    return can, cannot


def _ordered(kinds) -> list[str]:
    return [k for k in FLAGS if k in kinds]


def choose_topics(
    rec: Recording, given: Mapping[str, str | None], used: frozenset[str], observer: str
) -> dict[str, str]:
    """The topic of each kind the estimate reads: every kind in ``used`` (refused where the
    recording has none, or several and none is given), and the pose where it is not used
    but there is one to log. ``given`` holds the command line's topics by kind."""
    found = candidates(rec)
    chosen: dict[str, str] = {}
    for kind in FLAGS:
        name = given.get(kind)
        if name:
            chosen[kind] = name
            continue
        options = found[kind]
        if kind not in used:
            if kind == "pose" and len(options) == 1:
                chosen[kind] = options[0]
            continue
        if len(options) == 1:
            chosen[kind] = options[0]
        elif options:
            raise InputFileError(
                str(rec.path),
                f"several topics could be {WHAT[kind]} ({', '.join(options)}); give "
                f"{FLAGS[kind]}; {rec.listing()}",
            )
        else:
            can, _ = feedable(found)
            raise InputFileError(
                str(rec.path),
                f"{observer} needs {WHAT[kind]}, and the recording has none (give "
                f"{FLAGS[kind]}); it can feed {'; '.join(can) if can else 'no shipped estimator'}",
            )
    return chosen
