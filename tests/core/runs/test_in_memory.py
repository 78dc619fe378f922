"""A run held in memory is the run its file holds: the same channels, values and summary."""

from __future__ import annotations

import pytest
from diffobs.core import load_spec, run_in_memory, run_spec
from diffobs.reports import open_run


@pytest.mark.parametrize(
    "spec, overrides",
    [
        ("paper_open_loop.yaml", ["duration=0.5"]),
        ("paper_closed_loop.yaml", ["duration=0.5"]),  # with /regulation/error
        ("paper_open_loop.yaml", ["duration=0.5", "observer={kind: ekf}"]),  # other fields
    ],
)
def test_the_arrays_are_the_files_values_bit_for_bit(experiments, tmp_path, spec, overrides):
    loaded = load_spec(experiments / spec, overrides)
    held = run_in_memory(loaded)
    run_spec(loaded, tmp_path / "run.mcap")
    file = open_run(tmp_path / "run.mcap")
    assert list(held.channels) == [t for t in file.counts if t in held.channels]
    for topic in held.channels:
        ours, theirs = held.channel(topic), file.signals(topic)
        assert list(ours) == list(theirs), topic
        for field, values in ours.items():
            assert values.tobytes() == theirs[field].tobytes(), (topic, field)
    assert held.ticks == file.counts["/robot/state"] == 501
    assert held.summary == file.summary and held.spec == file.spec


def test_a_stopped_run_is_interrupted_as_its_file_says(experiments, tmp_path):
    loaded = load_spec(experiments / "paper_open_loop.yaml", ["duration=0.5"])
    held = run_in_memory(loaded, should_stop=lambda: True)
    run_spec(loaded, tmp_path / "run.mcap", should_stop=lambda: True)
    assert held.summary == open_run(tmp_path / "run.mcap").summary
    assert held.summary["status"] == "interrupted" and held.ticks == 0
