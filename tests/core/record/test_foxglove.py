"""The Foxglove messages: /tf, paths and scene match the logged state; the log tells the run."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from diffobs.core import load_spec, run_spec
from diffobs.core.record.foxglove import MAX_POSES, TF_MAX_PER_FRAME, TF_RATE_HZ, tf_stride
from mcap.reader import make_reader

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"


def _messages(path: Path) -> dict[str, list[tuple[int, dict]]]:
    out: dict[str, list[tuple[int, dict]]] = {}
    with open(path, "rb") as stream:
        for _, channel, message in make_reader(stream).iter_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    return out


@pytest.fixture(scope="module")
def closed(tmp_path_factory):
    loaded = load_spec(EXPERIMENTS / "paper_closed_loop.yaml", ["duration=3"])
    path = run_spec(loaded, tmp_path_factory.mktemp("fx") / "closed.mcap").path
    return _messages(path)


def _ns(stamp: dict) -> int:
    return stamp["sec"] * 1_000_000_000 + stamp["nsec"]


@pytest.mark.parametrize("tick", [0, 10, 770, 1500, 2990, 3000])
def test_tf_poses_equal_the_logged_state(closed, tick):
    """/tf every tenth tick of 1 kHz (100 Hz, TF_RATE_HZ) and at the last, both frames."""
    state = closed["/robot/state"][tick][1]
    measured = closed["/robot/measurement"][tick][1]
    estimate = closed["/observer/estimate"][tick][1]
    assert len(closed["/tf"]) == 2 * 301
    (t_true, tf_true), (t_est, tf_est) = closed["/tf"][2 * (tick // 10) : 2 * (tick // 10) + 2]
    assert (
        t_true == t_est == tick * 1_000_000 == _ns(tf_true["timestamp"]) == _ns(tf_est["timestamp"])
    )
    assert (tf_true["parent_frame_id"], tf_true["child_frame_id"]) == ("world", "base_link")
    assert (tf_est["parent_frame_id"], tf_est["child_frame_id"]) == ("world", "base_link_est")
    assert (tf_true["translation"]["x"], tf_true["translation"]["y"]) == (state["x"], state["y"])
    assert (tf_est["translation"]["x"], tf_est["translation"]["y"]) == (
        measured["x"],
        measured["y"],
    )
    for tf, theta in ((tf_true, state["theta"]), (tf_est, estimate["theta_hat"])):
        q = tf["rotation"]
        assert (q["x"], q["y"]) == (0.0, 0.0)
        assert q["z"] == math.sin(theta / 2) and q["w"] == math.cos(theta / 2)
        assert math.atan2(q["z"], q["w"]) * 2 == pytest.approx(theta, abs=1e-15)


def test_paths_end_at_the_current_pose(closed):
    states = {t: m for t, m in closed["/robot/state"]}
    paths = closed["/path/true"]
    assert [t for t, _ in paths] == [0, 1_000_000_000, 2_000_000_000, 3_000_000_000]
    for time_ns, path in paths:
        assert _ns(path["timestamp"]) == time_ns and path["frame_id"] == "world"
        last = path["poses"][-1]["position"]
        assert (last["x"], last["y"]) == (states[time_ns]["x"], states[time_ns]["y"])
    assert len(paths[-1][1]["poses"]) == 31  # 10 Hz over 3 s, both ends
    estimated = closed["/path/estimated"][-1][1]["poses"]
    measured = {t: m for t, m in closed["/robot/measurement"]}
    first = estimated[0]["position"]
    assert (first["x"], first["y"]) == (measured[0]["x"], measured[0]["y"])


def test_scene_has_both_robots_and_the_target(closed):
    (_, first), *_ = closed["/scene"]
    entities = {e["id"]: e for e in first["entities"]}
    assert set(entities) == {"robot", "robot_estimate", "target"}
    assert entities["robot"]["frame_id"] == "base_link" and entities["robot"]["frame_locked"]
    assert entities["robot_estimate"]["frame_id"] == "base_link_est"
    assert entities["robot"]["cubes"][0]["color"] != entities["robot_estimate"]["cubes"][0]["color"]
    arrow = entities["target"]["arrows"][0]["pose"]
    assert arrow["position"]["x"] == 4 and arrow["position"]["y"] == 3
    assert math.atan2(arrow["orientation"]["z"], arrow["orientation"]["w"]) * 2 == pytest.approx(
        -math.pi / 6
    )


def test_log_tells_start_checks_and_end(closed):
    (t0, start), *checks, (t1, end) = closed["/log"]
    assert t0 == 0 and start["message"].startswith("run started: paper-closed-loop (base)")
    assert t1 == 3_000_000_000 and end["message"].startswith("run finished at t = 3 s")
    assert start["level"] == end["level"] == 2  # INFO
    # the shipped spec's 7 checks, each with its verdict; at 3 s the regulation is not done
    assert len(checks) == 7 and all(t == t1 for t, _ in checks)
    verdicts = {m["message"].split(": ")[1]: (m["level"], m["message"]) for _, m in checks}
    assert verdicts["x̃ regulated"][0] == 3 and "check FAILED" in verdicts["x̃ regulated"][1]
    assert verdicts["r_v stays bounded by r_v(0)"][0] == 2  # passed: INFO
    assert end["message"].endswith("checks 1/7 passed")


def test_path_messages_stay_bounded(tmp_path):
    """Past MAX_POSES samples the history halves, so a path message never outgrows it."""
    loaded = load_spec(
        EXPERIMENTS / "paper_open_loop.yaml",
        ["duration=250", "log.rate_hz=10", "integrator.dt=1e-2", "noise.std=0", "noise.rate_hz=10"],
    )
    messages = _messages(run_spec(loaded, tmp_path / "long.mcap").path)
    sizes = [len(path["poses"]) for _, path in messages["/path/true"]]
    assert max(sizes) <= MAX_POSES + 1 and sizes[-1] > MAX_POSES // 2
    assert len(sizes) == 251
    times = np.array([_ns(p["timestamp"]) for _, p in messages["/path/true"]])
    assert np.all(np.diff(times) == 1_000_000_000)


@pytest.mark.slow
def test_path_messages_are_the_bytes_json_dumps_gives(tmp_path):
    """A path message is joined from its poses' JSON, encoded once each (through thinning
    past MAX_POSES too); its bytes are those of json.dumps of the whole message."""
    loaded = load_spec(
        EXPERIMENTS / "paper_open_loop.yaml",
        ["duration=250", "log.rate_hz=100", "checks=[]", "noise={kind: none}"],
    )
    with open(run_spec(loaded, tmp_path / "long.mcap").path, "rb") as stream:
        paths = [
            message.data
            for _, channel, message in make_reader(stream).iter_messages(log_time_order=False)
            if channel.topic in ("/path/true", "/path/estimated")
        ]
    assert len(paths) == 2 * 251
    for data in paths:
        again = json.dumps(json.loads(data), separators=(",", ":"), allow_nan=False).encode()
        assert data == again
    assert MAX_POSES // 2 < len(json.loads(paths[-1])["poses"]) <= MAX_POSES + 1  # thinned


@pytest.mark.parametrize("rate_hz", [1, 10, 100, 1000, 10_000])
@pytest.mark.parametrize("duration", [0.01, 1, 20, 200, 3600, 10**6])
def test_tf_is_thinned_to_what_the_3d_panel_keeps(rate_hz, duration):
    """At most TF_RATE_HZ and at most TF_MAX_PER_FRAME (< the 3D panel's 10 000) a frame,
    over any run the spec allows, the last tick included."""
    tick_ns = round(1e9 / rate_hz)
    n_ticks = round(duration * rate_hz) + 1
    stride = tf_stride(tick_ns, n_ticks)
    published = len(range(0, n_ticks, stride)) + ((n_ticks - 1) % stride != 0)
    assert published <= TF_MAX_PER_FRAME < 10_000
    assert stride * tick_ns >= 1e9 / TF_RATE_HZ - tick_ns / 2  # no faster than TF_RATE_HZ
    if n_ticks <= TF_MAX_PER_FRAME and rate_hz <= TF_RATE_HZ:
        assert stride == 1  # a short, slow run keeps every tick


@pytest.mark.slow
def test_a_200_s_run_keeps_tf_within_the_3d_panels_history(tmp_path):
    loaded = load_spec(
        EXPERIMENTS / "paper_closed_loop.yaml",
        ["duration=200", "integrator.dt=0.001", "noise={kind: none}", "checks=[]"],
    )
    messages = _messages(run_spec(loaded, tmp_path / "long.mcap").path)
    frames = [m["child_frame_id"] for _, m in messages["/tf"]]
    assert len(frames) == 2 * len(set(t for t, _ in messages["/tf"]))
    for frame in ("base_link", "base_link_est"):
        assert 2000 < frames.count(frame) <= 10_000, frame
    assert messages["/tf"][-1][0] == 200 * 1_000_000_000  # the last tick is there
