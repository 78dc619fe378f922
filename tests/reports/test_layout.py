"""The shipped Foxglove layout: the classic exported format, and every topic and message path
it names exists in the files of both paper scenarios."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.reports import open_run
from diffobs.reports.layout import SHIPPED, build_layout, message_paths, topics


def test_shipped_layout_is_the_built_one():
    assert json.loads(SHIPPED.read_text(encoding="utf-8")) == build_layout()


def test_layout_has_the_classic_shape():
    layout = build_layout()
    assert set(layout) >= {"configById", "layout"}
    panels = set(layout["configById"])
    assert "3D!robot" in panels and "RosOut!log" in panels
    assert sum(p.startswith("Plot!") for p in panels) == 6
    assert layout["configById"]["3D!robot"]["followTf"] == "world"

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(layout["layout"])) == sorted(panels)


def test_cli_writes_the_layout(tmp_path):
    out = tmp_path / "layout.json"
    result = CliRunner().invoke(main, ["layout", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert json.loads(out.read_text(encoding="utf-8")) == build_layout()


def test_every_named_topic_and_path_exists_in_the_paper_runs(open_loop_mcap, closed_loop_mcap):
    layout = build_layout()
    runs = [open_run(open_loop_mcap), open_run(closed_loop_mcap)]
    present = set().union(*(run.counts for run in runs))
    missing = [t for t in topics(layout) if t not in present]
    assert not missing, missing
    for path in message_paths(layout):
        topic, field = path.split(".", 1)
        carriers = [run for run in runs if topic in run.counts]
        assert carriers, path
        for run in carriers:
            assert field in run.signals(topic), f"{path} not in {run.path.name}"
    # the closed-loop plots are fed by the closed-loop run only
    assert "/regulation/error" in runs[1].counts and "/regulation/error" not in runs[0].counts


@pytest.mark.parametrize("topic", ["/scene", "/path/true", "/path/estimated", "/log", "/tf"])
def test_the_3d_topics_are_in_both_runs(open_loop_mcap, closed_loop_mcap, topic):
    for path in (open_loop_mcap, closed_loop_mcap):
        assert open_run(path).counts.get(topic, 0) > 0
