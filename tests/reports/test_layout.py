"""The Foxglove layouts: the classic exported format; panels titled as the app reads titles;
a run's layout names only what the run has and frames its path; a comparison reads every run
from its side-by-side file."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.reports import open_run
from diffobs.reports.foxglove.layout import (
    LOG,
    SHIPPED,
    THREE_D,
    TITLE_KEYS,
    build_layout,
    message_paths,
    topics,
)
from mcap.reader import make_reader


def _leaves(node):
    return [node] if isinstance(node, str) else _leaves(node["first"]) + _leaves(node["second"])


def _present(path) -> dict[str, list[str]]:
    """topic → the fields its schema declares, of an MCAP file."""
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    return {
        channel.topic: list(json.loads(summary.schemas[channel.schema_id].data)["properties"])
        for channel in summary.channels.values()
    }


def test_shipped_layout_is_the_built_one():
    assert json.loads(SHIPPED.read_text(encoding="utf-8")) == build_layout()


def test_layout_has_the_classic_shape_and_titled_panels():
    layout = build_layout()
    assert set(layout) >= {"configById", "layout"}
    panels = set(layout["configById"])
    assert THREE_D in panels and LOG in panels
    # the paper's six figures, then the four plots the shipped filters declare
    plots = [p for p in layout["configById"] if p.startswith("Plot!")]
    assert plots[6:] == ["Plot!filter_v", "Plot!filter_omega", "Plot!nis", "Plot!nees"]
    assert sorted(_leaves(layout["layout"])) == sorted(panels)
    for panel, config in layout["configById"].items():
        assert all(config[key] for key in TITLE_KEYS), panel
        assert "title" not in config, panel  # no code of the apps reads it
    titles = [layout["configById"][p][TITLE_KEYS[0]] for p in plots]
    assert titles[0].startswith("Fig. 1 ") and titles[5].startswith("Fig. 7 ")
    # each User Script in the apps' shape (types/panels.ts UserScript: name, sourceCode)
    assert set(layout["userNodes"]) == {"diffobs/observer/estimate", "diffobs/observer/error"}
    assert all(set(s) == {"name", "sourceCode"} for s in layout["userNodes"].values())


# The config keys each panel type reads, from the visualizer's source (Lichtblick, the
# open-source continuation of Foxglove Studio); a key outside them would be silently lost.
TITLES = {"foxglovePanelTitle", "lichtblickPanelTitle"}  # util/layout.ts PANEL_TITLE_CONFIG_KEY
READS = {
    # panels/Plot/utils/config.ts (PlotConfig), panels/Plot/Plot.tsx, Plot/PlotCoordinator.ts
    "Plot": {
        "paths",
        "minXValue",
        "maxXValue",
        "minYValue",
        "maxYValue",
        "showLegend",
        "legendDisplay",
        "showPlotValuesInLegend",
        "showXAxisLabels",
        "showYAxisLabels",
        "isSynced",
        "xAxisVal",
        "xAxisPath",
        "followingViewWidth",
        "sidebarDimension",
    },
    # panels/ThreeDeeRender/IRenderer.ts (RendererConfig)
    "3D": {
        "cameraState",
        "followTf",
        "followMode",
        "scene",
        "publish",
        "transforms",
        "topics",
        "layers",
        "imageMode",
    },
    # panels/Log/types.ts (Config)
    "RosOut": {"searchTerms", "minLogLevel", "topicToRender", "nameFilter"},
}
# panels/Plot/utils/config.ts (PlotPath: BasePlotPath and its additions)
PLOT_PATH = {"value", "enabled", "color", "label", "timestampMethod", "showLine", "lineSize"}
# panels/ThreeDeeRender/camera.ts (CameraState)
CAMERA = {
    "distance",
    "perspective",
    "phi",
    "target",
    "targetOffset",
    "targetOrientation",
    "thetaOffset",
    "fovy",
    "near",
    "far",
}
# ThreeDeeRender/renderables/SceneSettings.ts and IRenderer.ts (scene, scene.transforms)
SCENE = {"enableStats", "backgroundColor", "labelScaleFactor", "ignoreColladaUpAxis",
         "meshUpAxis", "transforms", "syncCamera", "topicsVisible"}  # fmt: skip
SCENE_TRANSFORMS = {"editable", "showLabel", "labelSize", "axisScale", "lineWidth", "lineColor",
                    "enablePreloading"}  # fmt: skip
# renderables/PoseArrays.ts (PosesInFrame topics) and SceneEntities.ts (SceneUpdate topics)
POSES_TOPIC = {"visible", "frameLocked", "type", "axisScale", "arrowScale", "lineWidth", "gradient"}
SCENE_TOPIC = {"visible", "frameLocked", "showOutlines", "color", "selectedIdVariable"}
# renderables/Grids.ts (a foxglove.Grid layer)
GRID = {"visible", "frameLocked", "label", "instanceId", "layerId", "order", "frameId", "size",
        "divisions", "lineWidth", "color", "position", "rotation"}  # fmt: skip


def _check_panel_keys(layout: dict) -> None:
    for panel, config in layout["configById"].items():
        kind = panel.split("!", 1)[0]
        assert set(config) <= READS[kind] | TITLES, (panel, set(config) - READS[kind] - TITLES)
        assert TITLES <= set(config), panel
        if kind == "Plot":
            for path in config["paths"]:
                assert set(path) <= PLOT_PATH, (panel, path)
        if kind == "3D":
            assert set(config["cameraState"]) <= CAMERA
            assert set(config["scene"]) <= SCENE
            assert set(config["scene"]["transforms"]) <= SCENE_TRANSFORMS
            for topic, settings in config["topics"].items():
                allowed = SCENE_TOPIC if topic.endswith("/scene") else POSES_TOPIC
                assert set(settings) <= allowed, (topic, settings)
            for layer in config["layers"].values():
                assert layer["layerId"] == "foxglove.Grid" and set(layer) <= GRID


def test_every_panel_uses_only_the_keys_its_panel_reads(open_loop_mcap, closed_loop_mcap):
    _check_panel_keys(build_layout())
    for path in (open_loop_mcap, closed_loop_mcap):
        _check_panel_keys(build_layout([open_run(path)]))
    runs = [open_run(open_loop_mcap), open_run(closed_loop_mcap)]
    _check_panel_keys(build_layout(runs, ["a", "b"]))


def test_the_view_is_from_above_x_right_y_up_on_the_paper_region():
    camera = build_layout()["configById"][THREE_D]["cameraState"]
    assert camera["perspective"] is False and camera["phi"] == 0 and camera["thetaOffset"] == 0
    x, y, _ = camera["targetOffset"]
    assert 0.1 < x < 4 and 0.2 < y < 3  # between z(0) and the target z_d = (4, 3)
    assert camera["distance"] >= 3.0  # the orthographic view's height covers 0.2 … 3


def test_cli_writes_the_generic_layout(tmp_path):
    out = tmp_path / "layout.json"
    result = CliRunner().invoke(main, ["layout", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert json.loads(out.read_text(encoding="utf-8")) == build_layout()


@pytest.mark.parametrize("name", ["open_loop_mcap", "closed_loop_mcap", "fd_open_loop_mcap"])
def test_a_runs_layout_names_only_what_the_run_has(request, tmp_path, name):
    path = request.getfixturevalue(name)
    out = tmp_path / "layout.json"
    result = CliRunner().invoke(main, ["layout", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output
    layout = json.loads(out.read_text(encoding="utf-8"))
    present = _present(path)
    for topic in topics(layout):
        assert topic in present, topic
    for value in message_paths(layout):
        topic, field = value.split(".", 1)
        assert field in present[topic], value
    plots = [p for p in layout["configById"] if p.startswith("Plot!")]
    closed = "/regulation/error" in present
    assert ("Plot!fig3" in plots) is closed and ("Plot!fig4" in plots) is closed
    assert ("Plot!fig6" in plots) is ("theta_bar" in present["/observer/error"])


def test_a_runs_view_frames_its_path(closed_loop_mcap):
    run = open_run(closed_loop_mcap)
    camera = build_layout([run])["configById"][THREE_D]["cameraState"]
    state = run.signals("/robot/state")
    x, y, _ = camera["targetOffset"]
    half = camera["distance"] / 2
    assert y - half <= state["y"].min() and state["y"].max() <= y + half
    assert x - half <= state["x"].min() and state["x"].max() <= x + half


def test_a_comparison_plots_every_run_from_the_side_by_side_file(
    tmp_path, open_loop_mcap, closed_loop_mcap
):
    out = tmp_path / "compare.json"
    result = CliRunner().invoke(
        main, ["layout", str(open_loop_mcap), str(closed_loop_mcap), "-o", str(out)]
    )
    assert result.exit_code == 0, result.output
    layout = json.loads(out.read_text(encoding="utf-8"))
    present = _present(tmp_path / "compare.mcap")
    assert "/tf" not in present and not any(t.endswith("/tf") for t in present)
    for value in message_paths(layout):
        topic, field = value.split(".", 1)
        assert field in present[topic], value
    fig2 = layout["configById"]["Plot!fig2"]["paths"]
    assert [p["label"] for p in fig2] == [
        "v̄ [m/s] (paper-open-loop)", "v̄ [m/s] (paper-closed-loop)",
        "ω̄ [rad/s] (paper-open-loop)", "ω̄ [rad/s] (paper-closed-loop)",
    ]  # fmt: skip
    fig3 = layout["configById"]["Plot!fig3"]["paths"]
    assert [p["value"] for p in fig3] == [
        "/paper-closed-loop/regulation/error.x_err",
        "/paper-closed-loop/regulation/error.y_err",
    ]
    with open(tmp_path / "compare.mcap", "rb") as stream:
        counts = {}
        for _, channel, _ in make_reader(stream).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert (
        counts["/paper-open-loop/observer/error"]
        == open_run(open_loop_mcap).counts["/observer/error"]
    )
    assert counts["/paper-closed-loop/control"] == open_run(closed_loop_mcap).counts["/control"]


def test_a_comparison_needs_a_file(open_loop_mcap, closed_loop_mcap):
    result = CliRunner().invoke(main, ["layout", str(open_loop_mcap), str(closed_loop_mcap)])
    assert result.exit_code == 2 and "give -o FILE.json" in result.output, result.output
