"""A run read a chunk at a time into columns (reports/read/columns.py) against the whole
channel's parse it replaces: the same arrays bit for bit, so the same metrics and the same
decimated points in every figure; and ``diffobs info`` from the summary alone, its text
that of the whole read."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import matplotlib
import numpy as np
import pytest
from diffobs.core import channel_counts, read_mcap
from diffobs.core.record.indexed import open_indexed
from diffobs.reports.read.columns import ColumnReader
from diffobs.reports.read.describe import describe_run
from diffobs.reports.read.runfile import _columns, open_run, run_label
from diffobs.reports.run_page.figure_set import figures_for
from diffobs.reports.run_page.metrics import run_metrics, velocity_error_fit
from diffobs.reports.style import PAPER_RC


def _whole(path) -> dict[str, dict[str, np.ndarray]]:
    """Each signal channel parsed whole from its messages' bytes, as the reader did before."""
    contents, _ = read_mcap(path)
    out = {}
    for channel_id, channel in contents.channels.items():
        schema = contents.schemas.get(channel.schema_id)
        if schema is not None and schema.name.startswith("foxglove."):
            continue
        out[channel.topic] = _columns(contents.messages.get(channel_id, []))
    return out


def _same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    assert list(a) == list(b)  # the same keys, in the order the messages give them
    for key in a:
        assert a[key].dtype == b[key].dtype and a[key].tobytes() == b[key].tobytes(), key


def _cut(path, tmp_path):
    """The first 60 % of the file's bytes: a ``.part`` whose last chunk is cut short."""
    data = path.read_bytes()
    part = tmp_path / "cut.mcap.part"
    part.write_bytes(data[: len(data) * 6 // 10])
    return part


@pytest.mark.parametrize("name", ["closed_loop_mcap", "open_loop_mcap", "open_mc"])
def test_columns_are_the_whole_channels_parse_bit_for_bit(name, request):
    path = request.getfixturevalue(name)
    assert len(open_indexed(path).chunks) > 2  # the columns are built across chunks
    run, whole = open_run(path), _whole(path)
    for topic, columns in whole.items():
        _same(run.signals(topic), columns)
    assert {t: len(m) for t, m in run.raw.items()} == run.counts  # the bytes, on demand
    assert channel_counts(path) is not None


def test_a_cut_file_reads_the_same_columns(closed_loop_mcap, tmp_path):
    part = _cut(closed_loop_mcap, tmp_path)
    assert channel_counts(part) is None  # no statistics: the arrays grow as they are read
    run, whole = open_run(part), _whole(part)
    assert run.truncated and run.counts["/robot/state"] == len(whole["/robot/state"]["t"]) > 1000
    for topic, columns in whole.items():
        _same(run.signals(topic), columns)


def _as_before(run):
    """``run`` with the columns of the whole channel's parse in place of the streamed ones."""
    return dataclasses.replace(run, _cache=_whole(run.path), _failed={})


def test_the_metrics_are_those_of_the_whole_arrays(closed_loop_mcap):
    run = open_run(closed_loop_mcap)
    before = _as_before(run)
    assert run_metrics(run) == run_metrics(before)  # bit for bit: dataclasses of floats
    assert velocity_error_fit(run) == velocity_error_fit(before)
    assert run_metrics(run)  # there are some to compare


def _points(run) -> list[tuple[str, np.ndarray, np.ndarray]]:
    out = []
    for definition in figures_for([run]):
        with matplotlib.rc_context(PAPER_RC):
            fig = definition.build([run], [run_label(run, [run])])
        for ax in fig.axes:
            for line in ax.lines:
                out.append((definition.key, np.asarray(line.get_xdata(), float),
                            np.asarray(line.get_ydata(), float)))  # fmt: skip
    return out


@pytest.mark.parametrize("name", ["closed_loop_mcap", "open_loop_mcap"])
def test_every_figure_draws_the_points_of_the_whole_arrays(name, request):
    """ "Unchanged at the resolution drawn": every line of every figure holds the very points
    (min/max per pixel column, the fitted bound) that decimating the whole arrays gives."""
    run = open_run(request.getfixturevalue(name))
    now, before = _points(run), _points(_as_before(run))
    assert len(now) == len(before) > 5
    for (key, x, y), (key_before, x_before, y_before) in zip(now, before, strict=True):
        assert key == key_before
        assert x.tobytes() == x_before.tobytes() and y.tobytes() == y_before.tobytes(), key


@pytest.mark.parametrize("name", ["closed_loop_mcap", "open_mc"])
def test_info_from_the_summary_is_the_whole_reads(name, request):
    path = request.getfixturevalue(name)
    brief = open_run(path, summary_only=True)
    assert describe_run(brief) == describe_run(open_run(path))
    assert brief.counts == {t: len(m) for t, m in brief.raw.items()}
    with pytest.raises(ValueError, match="summary only"):
        brief.signals(next(iter(brief.counts)))


def test_info_of_a_cut_file_counts_what_it_holds(closed_loop_mcap, tmp_path):
    part = _cut(closed_loop_mcap, tmp_path)
    brief, whole = open_run(part, summary_only=True), open_run(part)
    assert brief.truncated == whole.truncated and "last complete chunk" in brief.truncated
    assert brief.counts == whole.counts and describe_run(brief) == describe_run(whole)


def _feed(blocks: list[list[bytes]], counts=None) -> dict[str, np.ndarray] | Exception:
    """``blocks`` through a ColumnReader, each as one chunk's messages on channel 1."""
    reader = ColumnReader(counts)
    channel = SimpleNamespace(schema_id=1)
    contents = SimpleNamespace(channels={1: channel}, schemas={}, messages={})
    for block in blocks:
        contents.messages = {1: list(block)}
        reader.take(contents)
    return reader.columns(1)


def _whole_or_error(messages: list[bytes]):
    try:
        return _columns(messages)
    except (ValueError, TypeError) as exc:
        return exc


@pytest.mark.parametrize(
    "blocks",
    [
        [[b'{"t":0,"a":1}', b'{"t":1,"a":2}'], [b'{"t":2,"a":3}']],  # uniform
        [[b'{"t":0,"a":1}', b'{"t":1,"a":2}'], [b'{"t":2}']],  # a key missing later
        [[b'{"t":0}'], [b'{"t":1,"b":5}', b'{"b":6,"t":2}']],  # keys in another order
        [[b'{"t":0,"a":null}'], [b'{"t":1,"a":2}']],  # null among numbers: refused
        [[b'{"t":0,"a":null}'], [b'{"t":1}']],  # ... but a nan where the keys differ
    ],
)
@pytest.mark.parametrize("counts", [None, {1: 3}, {1: 1}])  # unknown, right, too few
def test_blocks_give_the_whole_parse(blocks, counts):
    got = _feed(blocks, counts)
    want = _whole_or_error([m for block in blocks for m in block])
    if isinstance(want, Exception):
        assert type(got) is type(want) and str(got) == str(want)
    else:
        assert list(got) == list(want)
        for key in want:
            np.testing.assert_array_equal(got[key], want[key])


def test_channels_on_the_same_ticks_share_one_array(closed_loop_mcap):
    run = open_run(closed_loop_mcap)
    ticks = run.signals("/robot/state")["t"]
    assert all(run.signals(t)["t"] is ticks for t in ("/control", "/observer/error"))


def test_a_channel_whose_ticks_part_from_the_first_keeps_its_own():
    reader = ColumnReader()
    contents = SimpleNamespace(
        channels={1: SimpleNamespace(schema_id=1), 2: SimpleNamespace(schema_id=1)},
        schemas={},
        messages={},
    )
    for first, second in (([0, 1], [0, 1]), ([2, 3], [2, 5]), ([4], [6])):
        contents.messages = {
            1: [b'{"t":%d}' % t for t in first],
            2: [b'{"t":%d}' % t for t in second],
        }
        reader.take(contents)
    assert reader.columns(1)["t"].tolist() == [0, 1, 2, 3, 4]
    assert reader.columns(2)["t"].tolist() == [0, 1, 2, 5, 6]
