"""No command reads a whole recording into memory: over a robot's bag with a 15 Hz camera
beside the topics it needs (benchmarks/robot_bag.py, about 270 MB for 20 s), ``diffobs
estimate`` peaks within 1.1× + 50 MiB of the same bag without the camera, gives the same
estimate, and ``diffobs info`` describes it from its indexes alone."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from child_usage import run_measured
from diffobs.core import load_spec, run_spec
from diffobs.reports.read.runfile import open_run

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))  # the repository's benchmarks/
from benchmarks import robot_bag

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
DIFFOBS = str(Path(sys.executable).parent / "diffobs")

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    folder = tmp_path_factory.mktemp("camera")
    run_spec(load_spec(SPEC, ["duration=20", "checks=[]", "log.rate_hz=1000"]), folder / "r.mcap")
    run = open_run(folder / "r.mcap")
    state, control = run.signals("/robot/state"), run.signals("/control")
    return {
        name: robot_bag.write(folder / name, state, control, camera=name == "camera")
        for name in ("camera", "plain")
    }


def test_the_camera_costs_the_estimate_no_memory(bags, tmp_path):
    assert robot_bag.size_mb(bags["camera"]) > 250 > 1 > robot_bag.size_mb(bags["plain"]) / 10
    peak = {}
    for name, bag in bags.items():
        out = tmp_path / f"{name}.mcap"
        done = run_measured([DIFFOBS, "estimate", str(bag), "--spec", str(SPEC),
                             *robot_bag.ESTIMATE_ARGS, "--set", "checks=[]", "-q", "-o",
                             str(out)], timeout=600)  # fmt: skip
        assert done["code"] == 0, done["stderr"]
        peak[name] = done["max_rss_kb"] / 1024
    assert peak["camera"] <= 1.1 * peak["plain"] + 50, peak
    a = open_run(tmp_path / "camera.mcap").signals("/observer/estimate")
    b = open_run(tmp_path / "plain.mcap").signals("/observer/estimate")
    assert len(a["t"]) == 20_001
    for field in a:
        assert np.array_equal(a[field], b[field]), field


def test_info_reads_the_indexes_alone(bags):
    peak = {}
    for name, bag in bags.items():
        done = run_measured([DIFFOBS, "info", str(bag)])
        assert done["code"] == 0, done["stderr"]
        assert "/camera/image_raw" in done["stdout"] or name == "plain"
        assert "pose         /odom (nav_msgs/Odometry)" in done["stdout"]  # tf needs its frames
        peak[name] = done["max_rss_kb"] / 1024
    assert peak["camera"] <= peak["plain"] + 20, peak
