"""MCAP round trip: write a run to tmp_path, read it back with the mcap reader (as mcap's own
test_writer.py does)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from diffobs.core import CHANNELS, COL, SMOOTHED_TOPIC, load_spec, run_spec, simulate_arrays
from diffobs.core.signals import ERROR_SIGNALS, SENSOR_TOPICS, channel_fields
from diffobs.core.sim.observers import OBSERVERS
from mcap.reader import make_reader

# The paper's observer's fields: the contract's, less those only the Kalman filters have.
PAPER = OBSERVERS["immersion-invariance"].absent


def _read(path):
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        messages = [(ch.topic, sc, m) for sc, ch, m in reader.iter_messages(log_time_order=False)]
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = list(reader.iter_attachments())
    return summary, messages, metadata, attachments


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from pathlib import Path

    root = Path(__file__).resolve().parents[3] / "experiments"
    out = {}
    for name in ("paper_open_loop.yaml", "paper_closed_loop.yaml"):
        loaded = load_spec(root / name, ["duration=2", "log.rate_hz=500"])
        path = tmp_path_factory.mktemp("runs") / "run.mcap"
        result = run_spec(loaded, path)
        out[name] = (loaded, result, _read(path), simulate_arrays(loaded.spec))
    return out


@pytest.mark.parametrize("name", ["paper_open_loop.yaml", "paper_closed_loop.yaml"])
def test_every_channel_and_field_round_trips(runs, name):
    loaded, result, (summary, messages, _, _), rows = runs[name]
    closed = name == "paper_closed_loop.yaml"
    expected = [t for t in CHANNELS if (closed or t != "/regulation/error")
                and t not in SENSOR_TOPICS and t != SMOOTHED_TOPIC]  # fmt: skip
    counts = {
        ch.topic: summary.statistics.channel_message_counts[i] for i, ch in summary.channels.items()
    }
    foxglove = {"/tf", "/path/true", "/path/estimated", "/scene", "/log"}  # the Foxglove topics
    assert sorted(counts) == sorted([*expected, *foxglove])
    assert {counts[t] for t in expected} == {2 * 500 + 1}  # duration·rate + 1
    assert counts["/tf"] == 2 * (2 * 100 + 1)  # true and estimated pose at 100 Hz (TF_RATE_HZ)
    for topic in expected:
        fields = channel_fields(topic, PAPER)
        decoded = [json.loads(m.data) for t, _, m in messages if t == topic]
        assert [list(d) for d in decoded[:1]] == [[f for f, _ in fields]]
        for field, column in fields:
            values = np.array([d[field] for d in decoded])
            np.testing.assert_array_equal(values, rows[:, COL[column]], err_msg=f"{topic}.{field}")
        times = [m.log_time for t, _, m in messages if t == topic]
        assert (
            times == [round(d["t"] * 1e9) for d in decoded] == [i * 2_000_000 for i in range(1001)]
        )
        assert all(m.publish_time == m.log_time for t, _, m in messages if t == topic)


def test_schemas_are_jsonschema_objects(runs):
    _, _, (summary, _, _, _), _ = runs["paper_closed_loop.yaml"]
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        if channel.topic not in CHANNELS:
            assert schema.name.startswith("foxglove.")  # validated by tests/node
            continue
        assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
        body = json.loads(schema.data)
        assert body["type"] == "object"
        assert all(p["type"] == "number" for p in body["properties"].values())
        assert body["required"] == [f for f, _ in channel_fields(channel.topic, PAPER)]


def test_log_time_never_decreases(runs):
    _, _, (_, messages, _, _), _ = runs["paper_open_loop.yaml"]
    times = [m.log_time for _, _, m in messages]
    assert times == sorted(times)


def test_metadata_and_attachment(runs):
    loaded, result, (_, _, metadata, attachments), rows = runs["paper_open_loop.yaml"]
    assert set(metadata) == {"diffobs.spec", "diffobs.provenance", "diffobs.summary"}
    assert json.loads(metadata["diffobs.spec"]["json"]) == loaded.spec.model_dump(mode="json")
    assert json.loads(metadata["diffobs.spec"]["overrides"]) == ["duration=2", "log.rate_hz=500"]
    prov = metadata["diffobs.provenance"]
    for key in ("diffobs_version", "git_commit", "python", "numpy", "numba", "command", "created"):
        assert prov[key], key
    summary = json.loads(metadata["diffobs.summary"]["json"])
    assert summary["status"] == metadata["diffobs.summary"]["status"] == "ok"
    assert summary["t_end"] == 2.0
    late = rows[:, COL["t"]] >= 1.0  # the second half of the 2 s run
    for name in (s for s in ERROR_SIGNALS if s not in PAPER):
        column = rows[:, COL[name]]
        m = summary["metrics"][name]
        assert m["final"] == column[-1] and m["peak"] == np.abs(column).max()
        assert m["rms"] == pytest.approx(np.sqrt(np.mean(column**2)), rel=1e-12)
        assert m["late_rms"] == pytest.approx(np.sqrt(np.mean(column[late] ** 2)), rel=1e-12)
    (attachment,) = attachments
    assert attachment.name == "paper_open_loop.yaml"
    assert attachment.data.decode() == loaded.text
    assert not result.path.with_name(result.path.name + ".part").exists()


def test_same_spec_and_seed_give_identical_payloads(tmp_path, paper_open_loop_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    loaded = load_spec(paper_open_loop_path, ["duration=1"])
    first = run_spec(loaded, tmp_path / "a.mcap", command=["diffobs", "run"]).path
    second = run_spec(loaded, tmp_path / "b.mcap", command=["diffobs", "run"]).path
    payloads = [
        [(m.channel_id, m.log_time, m.data) for _, _, m in _read(p)[1]] for p in (first, second)
    ]
    assert payloads[0] == payloads[1]
    assert first.read_bytes() == second.read_bytes()  # SOURCE_DATE_EPOCH fixes provenance too
