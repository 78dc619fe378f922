"""Foxglove layouts (the classic exported format: ``configById`` + ``layout``) for diffobs runs.

A 3D panel on ``world`` seen from above, x to the right and y up as the paper draws the
plane (the robot, its estimate, their paths, the target), Plot panels for the paper's
Figs. 1–7 from the message paths of docs/mcap.md, titled as the apps read titles
(:data:`TITLE_KEYS`), and a Log panel on ``/log``.

- :func:`build_layout` with no run: the generic layout, every figure, the view on the
  paper's closed-loop region. The shipped copy is ``foxglove_layout.json`` beside this file.
- With one run: only the figures whose signals the run has, the view framed on its path.
- With several runs: each signal of every run in one panel, labelled by run, from the
  runs' topics under ``/<label>`` (the side-by-side file of :mod:`.side_by_side`: Foxglove
  merges the topics of files opened together, so it cannot tell two runs apart itself).

The plots a run's observer declares (``plots`` of its declaration, by key:
:data:`.layout_plots.OBSERVER_PLOTS`) follow the paper's: a filter's v̂ and ω̂ with ±2σ over
the truth, its NIS and NEES over their 95 % χ² bands, computed by the layout's User Scripts
from the run's own channels (:mod:`.layout_plots`); the run's file is unchanged. The generic
layout has the plots of every registered observer.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ..read.runfile import RunFile
from .layout_plots import DERIVED, SCRIPT_ROOT, observer_panels, plot_path, script

SHIPPED = Path(__file__).with_name("foxglove_layout.json")
# The config key a panel's title is read from: Foxglove's, and Lichtblick's after its rename
# (Lichtblick: packages/suite-base/src/util/layout.ts, PANEL_TITLE_CONFIG_KEY). Both are set.
TITLE_KEYS = ("foxglovePanelTitle", "lichtblickPanelTitle")


def _titled(title: str) -> dict[str, str]:
    return dict.fromkeys(TITLE_KEYS, title)


# (panel id, title, [(topic, field, label)]) in the paper's order.
Series = tuple[str, str, str]
PLOTS: tuple[tuple[str, str, tuple[Series, ...]], ...] = (
    (
        "Plot!fig1",
        "Fig. 1 — noise n(t) added to θ and z",
        (
            ("/robot/measurement", "noise_x", "n_x"),
            ("/robot/measurement", "noise_y", "n_y"),
            ("/robot/measurement", "noise_theta", "n_θ"),
        ),
    ),
    (
        "Plot!fig2",
        "Figs. 2 and 5 — v̄ and ω̄",
        (("/observer/error", "v_bar", "v̄ [m/s]"), ("/observer/error", "omega_bar", "ω̄ [rad/s]")),
    ),
    (
        "Plot!fig3",
        "Fig. 3 — position errors z̃ (closed loop)",
        (("/regulation/error", "x_err", "x̃ [m]"), ("/regulation/error", "y_err", "ỹ [m]")),
    ),
    (
        "Plot!fig4",
        "Fig. 4 — angular error θ̃ (closed loop)",
        (("/regulation/error", "theta_err", "θ̃ [rad]"),),
    ),
    (
        "Plot!fig6",
        "Fig. 6 — θ̄ and r̄_v",
        (("/observer/error", "theta_bar", "θ̄ [rad]"), ("/observer/error", "r_v_bar", "r̄_v")),
    ),
    (
        "Plot!fig7",
        "Fig. 7 — torques τ",
        (("/control", "tau1", "τ1 [N·m]"), ("/control", "tau2", "τ2 [N·m]")),
    ),
    (  # the simulated sensors, as a JointState's velocity and an Imu's angular_velocity.z
        "Plot!sensors",
        "Wheel encoders and gyro (JointState velocity, Imu angular_velocity.z)",
        (
            ("/sensors/wheels", "phi_dot_r", "φ̇_R [rad/s]"),
            ("/sensors/wheels", "phi_dot_l", "φ̇_L [rad/s]"),
            ("/sensors/gyro", "omega", "ω gyro [rad/s]"),
        ),
    ),
)

THREE_D = "3D!robot"
LOG = "RosOut!log"
PATH_TOPICS = ("/path/true", "/path/estimated")
PATH_STYLE = {  # (line width [m], colour) of each path: the report's blue and vermillion
    "/path/true": (0.03, "#0072b2ff"),
    "/path/estimated": (0.02, "#d55e00cc"),
}
MARGIN = 1.25  # the view's height over the path's extent
MIN_VIEW_M = 1.0  # the smallest view height [m]: a robot body is 0.36 m long
PANEL_ASPECT = 0.9  # the 3D panel's width over its height in this layout, about


@dataclass(frozen=True)
class View:
    """What the 3D view frames: the centre of the plane's region and its height [m]."""

    x: float
    y: float
    height: float

    @staticmethod
    def of_extent(x_lo: float, x_hi: float, y_lo: float, y_hi: float) -> View:
        height = max(y_hi - y_lo, (x_hi - x_lo) / PANEL_ASPECT, MIN_VIEW_M) * MARGIN
        return View(0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi), height)


# The paper's closed-loop region: from z(0) = (0.1, 0.2) to the target z_d = (4, 3).
GENERIC_VIEW = View.of_extent(0.1, 4.0, 0.2, 3.0)


def run_view(runs: Sequence[RunFile]) -> View:
    """The region every run's true and measured path (and target) lies in."""
    xs, ys = [], []
    for run in runs:
        for topic in ("/robot/state", "/robot/measurement"):
            if run.has(topic, "x") and run.counts.get(topic):
                signals = run.signals(topic)
                xs += [float(signals["x"].min()), float(signals["x"].max())]
                ys += [float(signals["y"].min()), float(signals["y"].max())]
        target = None if run.is_estimate else run.spec.get("controller", {}).get("target")
        if target:
            xs.append(float(target["x"]))
            ys.append(float(target["y"]))
    if not xs:
        return GENERIC_VIEW
    return View.of_extent(min(xs), max(xs), min(ys), max(ys))


def _plot(title: str, paths: list[tuple[str, str]]) -> dict:
    return {
        **_titled(title),
        "paths": [
            {"value": value, "label": label, "enabled": True, "timestampMethod": "receiveTime"}
            for value, label in paths
        ],
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "showLegend": True,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": False,
        "isSynced": True,
        "xAxisVal": "timestamp",
        "sidebarDimension": 240,
    }


def _three_d(view: View, path_topics: Sequence[str], scene_topics: Sequence[str]) -> dict:
    """A top-down orthographic view: the camera's height of view is ``distance``, and a
    ``thetaOffset`` of 0 keeps world x to the right and y up."""
    topics: dict[str, dict] = {topic: {"visible": True} for topic in scene_topics}
    for topic in path_topics:
        width, colour = PATH_STYLE[topic[topic.index("/path/") :]]
        topics[topic] = {
            "visible": True,
            "type": "line",
            "lineWidth": width,
            "gradient": [colour, colour],
        }
    grid = 10 ** math.ceil(math.log10(view.height * 2))  # a round size covering the view
    return {
        **_titled("The robot (blue) and its estimate (orange) in the plane"),
        "followTf": "world",
        "followMode": "follow-none",
        "scene": {"transforms": {"showLabel": True, "axisScale": 0.5}},
        "cameraState": {
            "perspective": False,
            "distance": round(view.height, 3),
            "phi": 0,
            "thetaOffset": 0,
            "target": [0, 0, 0],
            "targetOffset": [round(view.x, 3), round(view.y, 3), 0],
            "targetOrientation": [0, 0, 0, 1],
            "fovy": 45,
            "near": 0.01,
            "far": 5000,
        },
        "topics": topics,
        "layers": {
            "grid": {
                "visible": True,
                "layerId": "foxglove.Grid",
                "instanceId": "grid",
                "frameId": "world",
                "size": grid,
                "divisions": 20,
                "lineWidth": 1,
                "color": "#248eff40",
                "position": [round(view.x, 3), round(view.y, 3), 0],
                "rotation": [0, 0, 0],
            }
        },
    }


def _stack(ids: list[str]):
    """A column of equally tall panels as nested Foxglove splits."""
    if len(ids) == 1:
        return ids[0]
    return {
        "first": ids[0],
        "second": _stack(ids[1:]),
        "direction": "column",
        "splitPercentage": 100 / len(ids),
    }


def topic_prefix(label: str) -> str:
    """``label`` as a topic prefix: letters, digits, ``_`` and ``-``, others as ``_``."""
    return "/" + "".join(c if c.isalnum() or c in "_-" else "_" for c in label)


def build_layout(runs: Sequence[RunFile] = (), labels: Sequence[str] = ()) -> dict:
    """The layout for ``runs`` (see the module's docstring); ``labels`` name the runs of a
    comparison, whose topics are read under ``topic_prefix(label)``."""
    if len(runs) > 1 and len(labels) != len(runs):
        raise ValueError("a comparison needs a label for every run")
    if len(runs) > 1:
        members = [(topic_prefix(lb), lb, run) for lb, run in zip(labels, runs, strict=True)]
    else:
        members = [("", "", runs[0] if runs else None)]
    config: dict[str, dict] = {}
    plots = []
    scripts: dict[str, dict] = {}
    for panel, title, series in (*PLOTS, *observer_panels(runs)):
        if panel == "Plot!sensors" and not any(
            r and r.has("/sensors/wheels") or r and r.has("/sensors/gyro") for _, _, r in members
        ):
            continue  # a run without the sensors, or the layout for any run
        paths = [
            (plot_path(prefix, topic, field), f"{symbol} ({name})" if name else symbol)
            for topic, field, symbol in series
            for prefix, name, run in members
            if run is None or run.has(topic, DERIVED.get(field, field))
        ]
        for topic, field, _ in series:
            for prefix, _, run in members:
                if field in DERIVED and (run is None or run.has(topic, DERIVED[field])):
                    scripts.setdefault(f"diffobs{prefix}{topic}", script(prefix, topic, run))
        if paths:
            config[panel] = _plot(title, paths)
            plots.append(panel)
    if len(runs) > 1:
        path_topics = [f"{prefix}{topic}" for prefix, _, _ in members for topic in PATH_TOPICS]
        scene_topics: list[str] = []  # the frames of two runs would clash in one tree
    else:
        run = members[0][2]
        path_topics = [t for t in PATH_TOPICS if run is None or run.has(t)]
        scene_topics = [t for t in ("/scene",) if run is None or run.has(t)]
    view = run_view(runs) if runs else GENERIC_VIEW
    config[THREE_D] = _three_d(view, path_topics, scene_topics)
    config[LOG] = {
        **_titled("Log"),
        "searchTerms": [],
        "minLogLevel": 1,
        "topicToRender": f"{members[0][0]}/log",
    }
    view_and_log = {"first": THREE_D, "second": LOG, "direction": "column", "splitPercentage": 75}
    if not plots:  # a file with none of the figures' signals (a Monte Carlo's statistics)
        return _document(config, view_and_log, scripts)
    half = (len(plots) + 1) // 2
    charts = (
        _stack(plots)
        if len(plots) < 3
        else {
            "first": _stack(plots[:half]),
            "second": _stack(plots[half:]),
            "direction": "row",
            "splitPercentage": 50,
        }
    )
    layout = {"first": view_and_log, "second": charts, "direction": "row", "splitPercentage": 40}
    return _document(config, layout, scripts)


def _document(config: dict, layout, scripts: dict | None = None) -> dict:
    """A layout file: the panels' configs, their arrangement and its User Scripts."""
    return {
        "configById": config,
        "globalVariables": {},
        "userNodes": scripts or {},
        "playbackConfig": {"speed": 1},
        "layout": layout,
    }


def layout_json(runs: Sequence[RunFile] = (), labels: Sequence[str] = ()) -> str:
    return json.dumps(build_layout(runs, labels), indent=2, ensure_ascii=False) + "\n"


def message_paths(layout: dict, scripts: bool = False) -> list[str]:
    """Every ``/topic.field`` of the runs' files a layout's Plot panels name (with
    ``scripts``, also those its User Scripts publish)."""
    return [
        p["value"]
        for key, c in layout["configById"].items()
        if key.startswith("Plot!")
        for p in c["paths"]
        if scripts or not p["value"].startswith(SCRIPT_ROOT)
    ]


def topics(layout: dict) -> list[str]:
    """Every topic a layout names (3D topics, the Log topic, the Plot paths' topics)."""
    named = list(layout["configById"][THREE_D]["topics"])
    named.append(layout["configById"][LOG]["topicToRender"])
    named += [path.split(".", 1)[0] for path in message_paths(layout)]
    return list(dict.fromkeys(named))
