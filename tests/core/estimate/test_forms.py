"""The same recording in every form a ROS user has gives the same estimate.

A run of the paper's open loop is recorded as a robot would (``/mocap/pose`` PoseStamped,
``/joint_states`` JointState, ``/odom`` Odometry as the truth, header stamps on a wall clock,
log times a transport delay later) and written by rosbags' own writers in every form of
tests/ros_forms.py. The estimate over each must equal the one over the single MCAP to 1e-9,
and that one the estimate over the run's own contract channels (the decoding is right, not
only the same everywhere).
"""

from __future__ import annotations

import hashlib
import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.core import Sources, load_spec, plan_estimate, run_estimate, run_spec
from diffobs.reports.read.runfile import open_run
from ros_forms import write_every_form, write_rosbag2

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
SHORT = ["duration=3", "log.rate_hz=200"]
EPOCH = 1_760_000_000_123_456_789
SOURCES = Sources(pose="/mocap/pose", effort="/joint_states", truth="/odom")
FORMS = ["mcap-dir", "sqlite-dir", "db3", "split", "storage-zstd", "file-zstd", "message-zstd",
         "ros1"]  # fmt: skip


def _entries(run_path: Path):
    run = open_run(run_path)
    m, c, s = (run.signals(t) for t in ("/robot/measurement", "/control", "/robot/state"))
    out = []
    for i, t in enumerate(np.rint(m["t"] * 1e9).astype(np.int64)):
        stamp = EPOCH + int(t)
        pose = (m["x"][i], m["y"][i], m["theta"][i])
        efforts = {"right_wheel": c["tau1"][i], "left_wheel": c["tau2"][i]}
        truth = {"pose": (s["x"][i], s["y"][i], s["theta"][i]), "v": s["v"][i],
                 "omega": s["omega"][i]}  # fmt: skip
        out += [
            ("/mocap/pose", "geometry_msgs/msg/PoseStamped", stamp + 3_000_000,
             {"stamp_ns": stamp, "frame": "world", "pose": pose}),
            ("/joint_states", "sensor_msgs/msg/JointState", stamp + 1_000_000,
             {"stamp_ns": stamp, "effort": efforts}),
            ("/odom", "nav_msgs/msg/Odometry", stamp + 2_000_000,
             {"stamp_ns": stamp, "frame": "odom", **truth}),
        ]  # fmt: skip
    out.sort(key=lambda e: e[2])
    return out


@pytest.fixture(scope="module")
def forms(tmp_path_factory):
    folder = tmp_path_factory.mktemp("forms")
    loaded = load_spec(SPEC, SHORT)
    run_spec(loaded, folder / "run.mcap")
    entries = _entries(folder / "run.mcap")
    paths = write_every_form(folder, entries, split_at_ns=EPOCH + 1_500_000_000)
    run_estimate(plan_estimate(loaded, folder / "run.mcap", Sources()), folder / "own.mcap")
    run_estimate(plan_estimate(loaded, paths["mcap"], SOURCES), folder / "single.mcap")
    return loaded, folder, paths, entries


def _signals(path: Path, topic: str) -> dict[str, np.ndarray]:
    return open_run(path).signals(topic)


def _assert_same(a: Path, b: Path) -> None:
    for topic in ("/observer/estimate", "/observer/error", "/robot/measurement", "/control"):
        x, y = _signals(a, topic), _signals(b, topic)
        assert list(x) == list(y), topic
        assert len(x["t"]) > 500, topic
        for field in x:
            np.testing.assert_allclose(y[field], x[field], rtol=0, atol=1e-9,
                                       err_msg=f"{topic} {field}")  # fmt: skip


def test_the_single_mcap_gives_the_runs_own_estimate(forms):
    _, folder, _, _ = forms
    _assert_same(folder / "own.mcap", folder / "single.mcap")


@pytest.mark.parametrize("form", FORMS)
def test_every_form_gives_the_single_mcaps_estimate(forms, form):
    loaded, folder, paths, _ = forms
    plan = plan_estimate(loaded, paths[form], SOURCES)
    assert plan.warnings == [] and plan.notes == []
    out = folder / f"{form}-estimate.mcap"
    run_estimate(plan, out)
    _assert_same(folder / "single.mcap", out)
    record = open_run(out).estimate
    assert record["origin_ns"] == EPOCH
    assert record["pose"]["samples"] == 601 and record["torques"]["samples"] == 601
    files = [paths[form]] if paths[form].is_file() else sorted(
        p for p in paths[form].iterdir() if p.name != "metadata.yaml"
    )  # fmt: skip
    assert record["files"] == [f.name for f in files]
    digest = hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest()
    assert record["sha256"] == digest  # as `cat FILES | sha256sum` gives it


def test_the_split_bag_is_one_recording_of_two_files(forms):
    _, _, paths, _ = forms
    files = sorted(p.name for p in paths["split"].glob("*.mcap"))
    assert files == ["split_0.mcap", "split_1.mcap"]
    result = CliRunner().invoke(main, ["info", str(paths["split"])])
    assert result.exit_code == 0, result.output
    assert "split_0.mcap, split_1.mcap" in result.output
    assert "/mocap/pose" in result.output and "601" in result.output


def test_a_bag_without_definitions_is_decoded_with_the_standard_ones(forms, tmp_path):
    """A sqlite3 bag as ROS 2 before Iron wrote it: schema version 3, no message_definitions."""
    loaded, folder, paths, _ = forms
    old = _humble(Path(shutil.copy(paths["db3"], tmp_path / "humble.db3")))
    plan = plan_estimate(loaded, old, SOURCES)
    assert len(plan.notes) == 3 and all("no definition" in n for n in plan.notes), plan.notes
    assert "ROS 2 Humble" in plan.notes[0]
    run_estimate(plan, tmp_path / "humble-estimate.mcap")
    _assert_same(folder / "single.mcap", tmp_path / "humble-estimate.mcap")


def _humble(db3: Path) -> Path:
    """``db3`` made as rosbag2 wrote it before Iron: schema 3, no message definitions."""
    with sqlite3.connect(db3) as db:
        db.execute("DROP TABLE message_definitions")
        db.execute("UPDATE schema SET schema_version = 3")
    return db3


def _invoke(*args) -> object:
    return CliRunner().invoke(main, [str(a) for a in args])


def _refused(result, *fragments: str) -> str:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.output
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def _estimate_cli(recording: Path, out: Path):
    return _invoke("estimate", recording, "--spec", SPEC, "--pose", "/mocap/pose", "--effort",
                   "/joint_states", "--truth", "/odom", "-o", out)  # fmt: skip


def test_a_directory_without_metadata_is_refused(tmp_path):
    (tmp_path / "bag").mkdir()
    out = tmp_path / "out.mcap"
    _refused(_estimate_cli(tmp_path / "bag", out), str(tmp_path / "bag"), "without metadata.yaml")
    _refused(_invoke("info", tmp_path / "bag"), "without metadata.yaml")
    assert not list(tmp_path.glob("out.mcap*"))


def test_metadata_naming_a_missing_file_is_refused(forms, tmp_path):
    _, _, paths, _ = forms
    bag = Path(shutil.copytree(paths["split"], tmp_path / "split"))
    (bag / "split_1.mcap").unlink()
    out = tmp_path / "out.mcap"
    _refused(_estimate_cli(bag, out), "metadata.yaml", "split_1.mcap", "not in")
    assert not list(tmp_path.glob("out.mcap*"))


def test_a_db3_that_is_not_a_bag_is_refused(tmp_path):
    text = tmp_path / "notes.db3"
    text.write_text("hello\n")
    _refused(_estimate_cli(text, tmp_path / "o.mcap"), "notes.db3", "not a sqlite3 bag")
    other = tmp_path / "other.db3"
    with sqlite3.connect(other) as db:
        db.execute("CREATE TABLE t (x)")
    _refused(_estimate_cli(other, tmp_path / "o.mcap"), "other.db3", "not a readable sqlite3 bag")
    assert not list(tmp_path.glob("o.mcap*"))


def test_a_custom_type_without_definition_is_refused(tmp_path):
    """A type the standard definitions lack, in a bag that carries no definition of it: the
    estimate cannot take it (it reads standard types only) and says so, naming the types it
    takes, before anything is decoded."""
    bag = write_rosbag2(tmp_path / "custom", [], storage="sqlite3")
    (db3,) = bag.glob("*.db3")
    with sqlite3.connect(_humble(db3)) as db:
        db.execute(
            "INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles, "
            "type_description_hash) VALUES (1, '/wheels', 'acme_msgs/msg/Wheels', 'cdr', '', '')"
        )
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (1, 0, x'00010000')")
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (1, 1, x'00010000')")
    result = _invoke("estimate", db3, "--spec", SPEC, "--pose", "/wheels", "--effort",
                     "/wheels", "-o", tmp_path / "o.mcap")  # fmt: skip
    _refused(result, str(db3), "/wheels is acme_msgs/Wheels, which cannot give the pose",
             "accepted: geometry_msgs/PoseStamped")  # fmt: skip
    assert not (tmp_path / "o.mcap").exists()


def test_a_gap_or_overlap_between_files_is_a_warning_naming_both(forms, tmp_path):
    """A gap of 0.4 s between the files; an overlap, the second file repeating the first's
    last 0.1 s: each message once, so the estimate is the single file's."""
    from ros_forms import write_split

    loaded, folder, _, entries = forms
    cut = EPOCH + 1_500_000_000
    for name, shift, repeat in [("gap", 400_000_000, 0), ("overlap", 0, 100_000_000)]:
        bag = write_split(tmp_path / name, entries, cut, shift, repeat)
        plan = plan_estimate(loaded, bag, SOURCES)
        said = [w.removeprefix(f"{bag}: ") for w in plan.warnings]
        named = [w for w in said if f"{name}_0.mcap" in w and f"{name}_1.mcap" in w]
        assert len(named) == 3, plan.warnings  # one per topic read
        assert all(("overlap" in w) == (name == "overlap") for w in named), named
        if name == "overlap":
            assert len(plan.warnings) == 3, plan.warnings
            run_estimate(plan, tmp_path / "overlap-estimate.mcap")
            _assert_same(folder / "single.mcap", tmp_path / "overlap-estimate.mcap")


def test_info_describes_any_bag_and_names_the_estimates_topics(forms):
    _, _, paths, _ = forms
    for form in ("mcap", "sqlite-dir", "db3", "ros1", "file-zstd"):
        result = _invoke("info", paths[form])
        assert result.exit_code == 0, result.output
        out = result.output
        for fragment in ("nav_msgs/msg/Odometry", "sensor_msgs/msg/JointState", "601",
                         "duration", "pose", "torques"):  # fmt: skip
            assert fragment in out, (form, out)


def test_yaml_of_the_split_bag_is_rosbag2s(forms):
    """The test's split bag is what rosbag2 writes: its metadata lists both files in order."""
    _, _, paths, _ = forms
    info = yaml.safe_load((paths["split"] / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"]  # fmt: skip
    assert info["relative_file_paths"] == ["split_0.mcap", "split_1.mcap"]
    assert info["message_count"] == 3 * 601
