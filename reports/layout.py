"""The Foxglove layout (classic exported format: ``configById`` + ``layout``) for diffobs runs.

A 3D panel following ``world`` (the robot, its estimate, their paths, the target), Plot panels
for the paper's Figs. 1–7 built from the message paths of docs/mcap.md, and a Log panel on ``/log``.
The shipped copy is ``foxglove_layout.json`` beside this file; a test keeps the two equal.
"""

from __future__ import annotations

import json
from pathlib import Path

SHIPPED = Path(__file__).with_name("foxglove_layout.json")

# (panel id, title, [(message path, label)]) in the paper's order.
PLOTS: tuple[tuple[str, str, tuple[tuple[str, str], ...]], ...] = (
    (
        "Plot!fig1",
        "Fig. 1 — noise n(t) added to θ and z",
        (
            ("/robot/measurement.noise_x", "n_x"),
            ("/robot/measurement.noise_y", "n_y"),
            ("/robot/measurement.noise_theta", "n_θ"),
        ),
    ),
    (
        "Plot!fig2",
        "Figs. 2 and 5 — v̄ and ω̄",
        (("/observer/error.v_bar", "v̄ [m/s]"), ("/observer/error.omega_bar", "ω̄ [rad/s]")),
    ),
    (
        "Plot!fig3",
        "Fig. 3 — position errors z̃ (closed loop)",
        (("/regulation/error.x_err", "x̃ [m]"), ("/regulation/error.y_err", "ỹ [m]")),
    ),
    (
        "Plot!fig4",
        "Fig. 4 — angular error θ̃ (closed loop)",
        (("/regulation/error.theta_err", "θ̃ [rad]"),),
    ),
    (
        "Plot!fig6",
        "Fig. 6 — θ̄ and r̄_v",
        (("/observer/error.theta_bar", "θ̄ [rad]"), ("/observer/error.r_v_bar", "r̄_v")),
    ),
    (
        "Plot!fig7",
        "Fig. 7 — torques τ",
        (("/control.tau1", "τ1 [N·m]"), ("/control.tau2", "τ2 [N·m]")),
    ),
)

THREE_D = "3D!robot"
LOG = "RosOut!log"
SCENE_TOPICS = ("/scene", "/path/true", "/path/estimated")


def _plot(title: str, paths: tuple[tuple[str, str], ...]) -> dict:
    return {
        "title": title,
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


def _three_d() -> dict:
    return {
        "followTf": "world",
        "followMode": "follow-none",
        "scene": {"transforms": {"showLabel": True, "axisScale": 0.5}},
        "cameraState": {
            "perspective": False,
            "distance": 12,
            "phi": 0,
            "thetaOffset": 90,
            "target": [2, 1.5, 0],
            "targetOffset": [0, 0, 0],
            "targetOrientation": [0, 0, 0, 1],
            "fovy": 45,
            "near": 0.01,
            "far": 5000,
        },
        "topics": {
            "/scene": {"visible": True},
            "/path/true": {
                "visible": True,
                "type": "line",
                "lineWidth": 0.03,
                "gradient": ["#0072b2ff", "#0072b2ff"],
            },
            "/path/estimated": {
                "visible": True,
                "type": "line",
                "lineWidth": 0.02,
                "gradient": ["#d55e00cc", "#d55e00cc"],
            },
        },
        "layers": {
            "grid": {
                "visible": True,
                "layerId": "foxglove.Grid",
                "instanceId": "grid",
                "frameId": "world",
                "size": 10,
                "divisions": 20,
                "lineWidth": 1,
                "color": "#248eff40",
                "position": [0, 0, 0],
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


def build_layout() -> dict:
    config = {
        THREE_D: _three_d(),
        LOG: {"searchTerms": [], "minLogLevel": 1, "topicToRender": "/log"},
    }
    config.update({panel: _plot(title, paths) for panel, title, paths in PLOTS})
    plots = [panel for panel, _, _ in PLOTS]
    return {
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": {
            "first": {
                "first": THREE_D,
                "second": LOG,
                "direction": "column",
                "splitPercentage": 75,
            },
            "second": {
                "first": _stack(plots[:3]),
                "second": _stack(plots[3:]),
                "direction": "row",
                "splitPercentage": 50,
            },
            "direction": "row",
            "splitPercentage": 40,
        },
    }


def layout_json() -> str:
    return json.dumps(build_layout(), indent=2, ensure_ascii=False) + "\n"


def message_paths(layout: dict) -> list[str]:
    """Every ``/topic.field`` a layout's Plot panels name."""
    return [
        p["value"]
        for key, c in layout["configById"].items()
        if key.startswith("Plot!")
        for p in c["paths"]
    ]


def topics(layout: dict) -> list[str]:
    """Every topic a layout names (3D topics, the Log topic, the Plot paths' topics)."""
    named = list(layout["configById"][THREE_D]["topics"])
    named.append(layout["configById"][LOG]["topicToRender"])
    named += [path.split(".", 1)[0] for path in message_paths(layout)]
    return list(dict.fromkeys(named))
