"""``diffobs.load`` and ``diffobs.simulate`` (api/): one Run, from a file or from memory,
with the same channels, values, spec and summary; errors that name the file."""

from __future__ import annotations

import sys
import warnings

import diffobs
import numpy as np
import pytest
from click.testing import CliRunner
from diffobs.cli.main import main

CASES = [
    ("paper_open_loop.yaml", ("duration=1",)),
    ("paper_closed_loop.yaml", ("duration=1",)),  # a target: /regulation/error
    ("paper_open_loop", ("duration=1", "observer={kind: ekf}")),  # a name; other fields
]


def diffobs_run(spec: str, overrides, out) -> None:
    """``diffobs run SPEC --set … -o OUT``, the real command (exit 1: a check failed)."""
    args = ["run", spec, *(a for item in overrides for a in ("--set", item)), "-o", str(out)]
    result = CliRunner().invoke(main, [*args, "-q"])
    assert result.exit_code in (0, 1), result.output


@pytest.fixture(scope="module")
def open_loop(tmp_path_factory):
    """A short open-loop run: its file, as ``diffobs run`` writes it."""
    out = tmp_path_factory.mktemp("runs") / "open-loop.mcap"
    diffobs_run("paper_open_loop.yaml", ["duration=1"], out)
    return out


@pytest.mark.parametrize("spec, overrides", CASES)
def test_a_simulated_run_is_the_file_diffobs_run_writes(tmp_path, monkeypatch, spec, overrides):
    diffobs_run(spec, overrides, tmp_path / "run.mcap")
    from_file = diffobs.load(tmp_path / "run.mcap")
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the EKF's unused initial values
        in_memory = diffobs.simulate(spec, *overrides)
    assert list(here.iterdir()) == []  # no file written, not even runs/
    assert in_memory.path is None and from_file.path == tmp_path / "run.mcap"
    assert in_memory.topics == from_file.topics
    assert {"/robot/state", "/observer/error", "/control"} <= set(in_memory.topics)
    for topic in in_memory.topics:
        ours, theirs = in_memory.channel(topic), from_file.channel(topic)
        assert list(ours) == list(theirs) and next(iter(ours)) == "t", topic
        for field in ours:  # bit for bit: the file's decimals read back as the same floats
            assert ours[field].dtype == theirs[field].dtype == np.float64
            assert ours[field].tobytes() == theirs[field].tobytes(), (topic, field)
    assert in_memory.summary == from_file.summary and in_memory.spec == from_file.spec
    final = in_memory.summary["metrics"]["v_bar"]["final"]
    assert final == in_memory.channel("/observer/error")["v_bar"][-1]


def test_the_summary_and_spec_are_the_files_records(open_loop):
    run = diffobs.load(open_loop)
    assert run.name == "paper-open-loop" and run.variant == "base" and run.status == "ok"
    assert run.spec["observer"]["a1"] == 7 and run.spec["duration"] == 1.0
    assert [c["name"] for c in run.summary["checks"]][0] == "v̄ stays near zero under noise"
    assert "/tf" not in run.topics and "/log" not in run.topics  # Foxglove's, not signals


def test_a_channels_arrays_are_a_record_not_a_buffer(open_loop):
    run = diffobs.load(open_loop)
    t = run.channel("/robot/state")["t"]
    assert len(t) == 1001 and t[0] == 0.0 and t[-1] == 1.0
    with pytest.raises(ValueError, match="read-only"):
        t[0] = 5.0
    assert run.channel("/robot/state")["t"][0] == 0.0


def test_an_unknown_channel_names_the_file_and_what_is_there(open_loop):
    with pytest.raises(KeyError) as caught:
        diffobs.load(open_loop).channel("observer/error")
    message = str(caught.value)
    assert str(open_loop) in message and "did you mean '/observer/error'?" in message, message
    assert "/robot/state, /robot/measurement" in message, message


def test_the_repr_says_what_the_run_is(open_loop):
    text = repr(diffobs.load(open_loop))
    first, outcome, *channels = text.splitlines()
    assert first == f"<diffobs.Run 'paper-open-loop' (base) from {open_loop}>", text
    assert outcome.startswith("  ok, t = 0 … 1 s, 1001 ticks; checks: 1 of 4 passed"), text
    assert channels[0].split() == ["/robot/state", "t", "x", "y", "theta", "v", "omega"], text
    simulated = repr(diffobs.simulate("paper_open_loop.yaml", "duration=0.1", "checks=[]"))
    assert simulated.splitlines()[:2] == [
        "<diffobs.Run 'paper-open-loop' (base) simulated in memory>",
        "  ok, t = 0 … 0.1 s, 101 ticks",
    ], simulated


def test_to_pandas_is_the_channel_indexed_by_t(open_loop):
    run = diffobs.load(open_loop)
    frame = run.to_pandas("/observer/error")
    channel = run.channel("/observer/error")
    assert frame.index.name == "t" and list(frame.columns) == list(channel)[1:]
    assert np.array_equal(frame.index.to_numpy(), channel["t"])
    assert np.array_equal(frame["v_bar"].to_numpy(), channel["v_bar"])
    frame.loc[0.0, "v_bar"] = 99.0  # the frame's own copy
    assert run.channel("/observer/error")["v_bar"][0] != 99.0
    assert frame.attrs == {"run": "paper-open-loop", "topic": "/observer/error"}


def test_to_pandas_of_the_whole_run_is_every_channel_on_the_ticks(open_loop):
    run = diffobs.load(open_loop)
    whole = run.to_pandas()
    columns = [f"{t[1:].replace('/', '_')}.{f}" for t in run.topics for f in run.channel(t)
               if f != "t"]  # fmt: skip
    assert list(whole.columns) == columns
    assert np.array_equal(whole.index.to_numpy(), run.channel("/robot/state")["t"])
    assert np.array_equal(whole["observer_error.v_bar"], run.channel("/observer/error")["v_bar"])
    by_time = run.to_pandas("/control", time="timedelta")
    ns = by_time.index.asi8  # whole nanoseconds, k·1 ms exactly
    assert ns[0] == 0 and (np.diff(ns) == 1_000_000).all()
    assert by_time.resample("100ms").mean().shape[0] == 11
    with pytest.raises(ValueError, match="'seconds' or 'timedelta'"):
        run.to_pandas(time="minutes")


def test_to_pandas_without_pandas_says_how_to_get_it(open_loop, monkeypatch):
    run = diffobs.load(open_loop)
    monkeypatch.setitem(sys.modules, "pandas", None)  # `import pandas` fails as if absent
    with pytest.raises(ImportError, match=r"pip install diffobs\[pandas\]"):
        run.to_pandas("/robot/state")
    assert len(run.channel("/robot/state")["t"]) == 1001  # the rest needs no pandas


def test_load_refuses_what_is_not_a_run_naming_the_file(tmp_path):
    with pytest.raises(diffobs.InputFileError) as missing:
        diffobs.load(tmp_path / "nope.mcap")
    assert str(missing.value) == f"{tmp_path / 'nope.mcap'}: no such file"
    assert isinstance(missing.value, OSError)
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(diffobs.InputFileError, match="notes.txt: not an MCAP file"):
        diffobs.load(tmp_path / "notes.txt")


def test_a_spec_file_here_comes_before_a_shipped_one(tmp_path, monkeypatch, experiments):
    """As on the command line: the path if it exists, else the shipped spec of that name."""
    monkeypatch.chdir(tmp_path)
    assert diffobs.simulate("paper_open_loop", "duration=0.01").name == "paper-open-loop"
    text = (experiments / "paper_open_loop.yaml").read_text()
    (tmp_path / "paper_open_loop.yaml").write_text(text.replace("paper-open-loop", "mine"))
    assert diffobs.simulate("paper_open_loop.yaml", "duration=0.01").name == "mine"


def test_simulate_refuses_an_experiment_and_says_what_reads_one():
    with pytest.raises(diffobs.SpecError) as caught:
        diffobs.simulate("noise_sweep.yaml")
    message = str(caught.value)
    assert message.startswith(str(diffobs.core.example_path("noise_sweep.yaml"))), message
    assert "describes 6 runs" in message and "diffobs.load_experiment('DIR/noise-sweep')" in message


def test_simulate_reports_a_bad_override_as_the_cli_does():
    with pytest.raises(diffobs.SpecError, match=r"^--set duration=-1: duration"):
        diffobs.simulate("paper_open_loop.yaml", "duration=-1")
    with pytest.raises(diffobs.SpecError, match="observer.a9: unknown key"):
        diffobs.simulate("paper_open_loop.yaml", "observer.a9=1")
    with pytest.raises(TypeError, match="KEY=VALUE strings, as --set takes them"):
        diffobs.simulate("paper_open_loop.yaml", 1)
    with pytest.raises(diffobs.SpecError, match="nope.yaml: no such file"):
        diffobs.simulate("nope.yaml")


def test_overrides_may_be_mappings_and_keywords():
    """A mapping of dotted keys, and keywords whose mapping values patch the keys they
    name, are the --set strings they spell: the same run to the bit."""
    by_string = diffobs.simulate(
        "paper_open_loop.yaml", "duration=0.05", "noise.std=0.02", "observer.a1=5", "seed=3"
    )
    by_mapping = diffobs.simulate(
        "paper_open_loop.yaml", {"duration": 0.05, "noise.std": 0.02}, observer={"a1": 5}, seed=3
    )
    assert by_mapping.spec == by_string.spec
    assert by_mapping.spec["observer"]["a3"] == 9.0  # patched, not replaced
    for topic in by_string.topics:
        for field, values in by_string.channel(topic).items():
            assert (by_mapping.channel(topic)[field] == values).all(), (topic, field)


def test_what_the_spec_gives_and_the_run_does_not_use_is_a_warning():
    with pytest.warns(UserWarning, match="initial.r_v: not used by the ekf observer"):
        diffobs.simulate("paper_open_loop.yaml", "duration=0.01", "observer={kind: ekf}")


def test_a_file_cut_short_gives_what_it_holds(open_loop_mcap, tmp_path):
    """The .part of a killed run: the messages up to its last whole chunk, status truncated."""
    data = open_loop_mcap.read_bytes()  # 6 s: several chunks
    part = tmp_path / "open.mcap.part"
    part.write_bytes(data[: len(data) * 2 // 3])
    run = diffobs.load(part)
    assert run.status == "truncated" and run.topics == diffobs.load(open_loop_mcap).topics
    state = run.channel("/robot/state")
    assert {len(values) for values in state.values()} == {len(state["t"])}
    assert 0 < len(state["t"]) < 6001


def test_a_path_may_start_at_home(open_loop, monkeypatch):
    monkeypatch.setenv("HOME", str(open_loop.parent))
    assert diffobs.load("~/open-loop.mcap").path == open_loop
