"""Foxglove's own message types, JSON-encoded, for the 3D view and the log (docs/mcap.md).

- ``/tf`` (foxglove.FrameTransform) at every log tick: ``world → base_link`` (the true pose)
  and ``world → base_link_est`` (the estimated pose: columns ``x_est``, ``y_est``,
  ``theta_est``, which the observer sets; the measured position with the paper's θ̂);
- ``/path/true`` and ``/path/estimated`` (foxglove.PosesInFrame) once a second and at the
  end: the path so far, sampled at 10 Hz and thinned by halves past ``MAX_POSES`` so memory
  and each message stay bounded and the file grows linearly with the run;
- ``/scene`` (foxglove.SceneUpdate) with the same cadence: a robot body (cube and heading
  arrow) locked to each frame, coloured apart, and the target pose of closed-loop runs;
- ``/log`` (foxglove.Log): run start, warnings, checks, the final status.

Timestamps are ``{sec, nsec}`` of simulation time, equal to the message's log_time. The
schemas are those of @foxglove/schemas 2.1.0, vendored in ``foxglove_schemas.json``.
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import numpy as np

from ..signals import COL
from .contract import ChannelDef
from .json_rows import number_rows

TF, PATH_TRUE, PATH_EST, SCENE, LOG = "/tf", "/path/true", "/path/estimated", "/scene", "/log"
WORLD, BASE, BASE_EST = "world", "base_link", "base_link_est"
PATH_PERIOD_S = 1.0  # how often paths and the scene are published [s]
# /tf: at most TF_RATE_HZ, and at most TF_MAX_PER_FRAME messages per frame over the whole run:
# Foxglove's and Lichtblick's 3D panel keeps 10 000 transforms a frame and warns past that
# (ThreeDeeRender/transforms/TransformTree.ts); between two it interpolates the pose.
TF_RATE_HZ = 100.0
TF_MAX_PER_FRAME = 9_000
PATH_SAMPLE_S = 0.1  # path history resolution before thinning [s]
MAX_POSES = 1000  # poses kept per path; past it every other one is dropped

# Log levels of foxglove.Log.
DEBUG, INFO, WARNING, ERROR = 1, 2, 3, 4

# The robot body drawn in the 3D view [m]: wheel track 2R = 0.314 m in the paper.
BODY = {"x": 0.36, "y": 0.30, "z": 0.12}
TRUE_COLOUR = {"r": 0.0, "g": 0.45, "b": 0.70, "a": 1.0}  # Okabe-Ito blue
EST_COLOUR = {"r": 0.84, "g": 0.37, "b": 0.0, "a": 0.55}  # vermillion, see-through
TARGET_COLOUR = {"r": 0.0, "g": 0.62, "b": 0.45, "a": 0.9}  # bluish green


@cache
def _schemas() -> dict:
    return json.loads(Path(__file__).with_name("foxglove_schemas.json").read_text("utf-8"))


def foxglove_channels(with_target: bool) -> list[ChannelDef]:
    del with_target  # the same channels either way; the target is one more scene entity
    types = {
        TF: "FrameTransform",
        PATH_TRUE: "PosesInFrame",
        PATH_EST: "PosesInFrame",
        SCENE: "SceneUpdate",
        LOG: "Log",
    }
    return [
        ChannelDef(
            topic,
            f"foxglove.{name}",
            json.dumps(_schemas()[f"foxglove.{name}"], sort_keys=True).encode(),
        )
        for topic, name in types.items()
    ]


def stamp(time_ns: int) -> dict[str, int]:
    sec, nsec = divmod(time_ns, 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def quaternion_of_yaw(theta: float) -> dict[str, float]:
    """The quaternion of a rotation by θ about z."""
    return {"x": 0.0, "y": 0.0, "z": math.sin(0.5 * theta), "w": math.cos(0.5 * theta)}


def _dumps(message: dict) -> bytes:
    return json.dumps(message, separators=(",", ":"), allow_nan=False).encode()


def tf_stride(tick_ns: int, n_ticks: int) -> int:
    """Log ticks between two /tf messages: at most TF_RATE_HZ, and no more than
    TF_MAX_PER_FRAME of them over ``n_ticks`` ticks (the first and the last tick included)."""
    by_rate = max(1, round(1e9 / (TF_RATE_HZ * tick_ns)))
    by_count = -(-(n_ticks - 1) // (TF_MAX_PER_FRAME - 2)) if n_ticks > 1 else 1
    return max(by_rate, by_count)


class TfEncoder:
    """The two FrameTransforms (true pose, estimate) of log rows, one message each per frame.
    :meth:`block` takes every ``stride``-th tick of a run and its last one (:func:`tf_stride`).
    """

    def __init__(self, tick_ns: int = 1, n_ticks: int = 1) -> None:
        self._stride = tf_stride(tick_ns, n_ticks)
        self._last_tick = n_ticks - 1

    def block(
        self, first_tick: int, times_ns: list[int], rows: np.ndarray
    ) -> list[tuple[int, str, bytes]]:
        """The /tf messages of one block: ``(index in block, TF, message)``, both frames."""
        ticks = np.arange(first_tick, first_tick + len(rows))
        kept = np.flatnonzero((ticks % self._stride == 0) | (ticks == self._last_tick))
        if not len(kept):
            return []
        true, est = self.encode([times_ns[i] for i in kept], rows[kept])
        return [(int(i), TF, m) for i, a, b in zip(kept, true, est, strict=True) for m in (a, b)]

    _TEMPLATE = (
        '{"timestamp":{"sec":%%d,"nsec":%%d},"parent_frame_id":"world","child_frame_id":"%s",'
        '"translation":{"x":%%s,"y":%%s,"z":0.0},"rotation":{"x":0.0,"y":0.0,"z":%%s,"w":%%s}}'
    )
    _FRAMES = ((BASE, "x", "y", "theta"), (BASE_EST, "x_est", "y_est", "theta_est"))

    def encode(self, times_ns: list[int], rows: np.ndarray) -> tuple[list[bytes], list[bytes]]:
        stamps = [divmod(t, 1_000_000_000) for t in times_ns]
        out = []
        for child, x, y, theta in self._FRAMES:
            pattern = (self._TEMPLATE % child).encode()
            half = 0.5 * rows[:, COL[theta]]
            columns = [rows[:, COL[x]], rows[:, COL[y]], np.sin(half), np.cos(half)]
            numbers = np.column_stack(columns)
            out.append(
                [
                    pattern % (sec, nsec, *row)
                    for (sec, nsec), row in zip(stamps, number_rows(numbers), strict=True)
                ]
            )
        return out[0], out[1]


class PathsAndScene:
    """Paths and the scene, published every ``PATH_PERIOD_S`` and at the last tick."""

    def __init__(self, tick_ns: int, n_ticks: int, target: dict | None) -> None:
        self._period = max(1, round(PATH_PERIOD_S * 1e9 / tick_ns))
        self._stride = max(1, round(PATH_SAMPLE_S * 1e9 / tick_ns))
        self._last_tick = n_ticks - 1
        self._target = target
        # Each path's poses so far, and each pose's JSON, encoded once: a path message is
        # those joined (JSON is compositional: the bytes json.dumps gives the whole).
        self._true: list[tuple[float, float, float]] = []
        self._est: list[tuple[float, float, float]] = []
        self._true_json: list[bytes] = []
        self._est_json: list[bytes] = []

    def block(
        self, first_tick: int, times_ns: list[int], rows: np.ndarray
    ) -> list[tuple[int, str, bytes]]:
        """The sparse messages of one block: ``(index in block, topic, message)``."""
        out = []
        ticks = range(first_tick, first_tick + len(rows))
        for i, tick in enumerate(ticks):
            sample = tick % self._stride == 0
            publish = tick % self._period == 0 or tick == self._last_tick
            if not (sample or publish):
                continue
            row = rows[i]
            true = (float(row[COL["x"]]), float(row[COL["y"]]), float(row[COL["theta"]]))
            est = (float(row[COL["x_est"]]), float(row[COL["y_est"]]), float(row[COL["theta_est"]]))
            if sample:
                self._remember(true, est)
            if publish:
                t = times_ns[i]
                out.append((i, PATH_TRUE, self._path(t, self._true, self._true_json, true)))
                out.append((i, PATH_EST, self._path(t, self._est, self._est_json, est)))
                out.append((i, SCENE, self._scene(t)))
        return out

    def _remember(self, true, est) -> None:
        self._true.append(true)
        self._est.append(est)
        self._true_json.append(_dumps(_pose(*true)))
        self._est_json.append(_dumps(_pose(*est)))
        if len(self._true) > MAX_POSES:
            self._true, self._est = self._true[::2], self._est[::2]
            self._true_json, self._est_json = self._true_json[::2], self._est_json[::2]
            self._stride *= 2

    @staticmethod
    def _path(time_ns: int, history: list, encoded: list[bytes], now: tuple) -> bytes:
        """The PosesInFrame of ``history`` (its poses' JSON ``encoded``), ending at ``now``:
        the bytes of ``_dumps`` of the whole message."""
        poses = encoded if history and history[-1] == now else [*encoded, _dumps(_pose(*now))]
        head = b'{"timestamp":' + _dumps(stamp(time_ns)) + b',"frame_id":"' + WORLD.encode()
        return head + b'","poses":[' + b",".join(poses) + b"]}"

    def _scene(self, time_ns: int) -> bytes:
        entities = [
            _robot(time_ns, "robot", BASE, TRUE_COLOUR, "true pose"),
            _robot(time_ns, "robot_estimate", BASE_EST, EST_COLOUR, "measured z, estimated θ̂"),
        ]
        if self._target is not None:
            t = self._target
            entity = _entity(time_ns, "target", WORLD, "target pose z_d, θ_d")
            entity["arrows"] = [_arrow(_pose(t["x"], t["y"], t["theta"], 0.01), TARGET_COLOUR)]
            entity["cubes"] = [
                {
                    "pose": _pose(t["x"], t["y"], t["theta"], 0.005),
                    "size": {"x": 0.12, "y": 0.12, "z": 0.01},
                    "color": TARGET_COLOUR,
                }
            ]
            entities.append(entity)
        return _dumps({"deletions": [], "entities": entities})


def log_message(time_ns: int, level: int, message: str) -> bytes:
    return _dumps(
        {
            "timestamp": stamp(time_ns),
            "level": level,
            "message": message,
            "name": "diffobs",
            "file": "",
            "line": 0,
        }
    )


def _pose(x: float, y: float, theta: float, z: float = 0.0) -> dict:
    return {"position": {"x": x, "y": y, "z": z}, "orientation": quaternion_of_yaw(theta)}


def _entity(time_ns: int, entity_id: str, frame: str, label: str) -> dict:
    return {
        "timestamp": stamp(time_ns),
        "frame_id": frame,
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": True,
        "metadata": [{"key": "shows", "value": label}],
        "arrows": [],
        "cubes": [],
        "spheres": [],
        "cylinders": [],
        "lines": [],
        "triangles": [],
        "texts": [],
        "models": [],
    }


def _arrow(pose: dict, colour: dict) -> dict:
    return {
        "pose": pose,
        "shaft_length": 0.3,
        "shaft_diameter": 0.03,
        "head_length": 0.12,
        "head_diameter": 0.08,
        "color": colour,
    }


def _robot(time_ns: int, entity_id: str, frame: str, colour: dict, label: str) -> dict:
    entity = _entity(time_ns, entity_id, frame, label)
    entity["cubes"] = [{"pose": _pose(0.0, 0.0, 0.0, BODY["z"] / 2), "size": BODY, "color": colour}]
    entity["arrows"] = [_arrow(_pose(0.0, 0.0, 0.0, BODY["z"] + 0.02), colour)]
    return entity
