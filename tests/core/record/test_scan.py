"""core/record/scan.py against mcap's own StreamReader: the same messages, whole or cut."""

from __future__ import annotations

from pathlib import Path

import pytest
from diffobs.core import load_spec, run_spec
from diffobs.core.record.scan import Corrupt, Scan, Truncated, scan
from mcap.reader import make_reader
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader


@pytest.fixture(scope="module")
def written(tmp_path_factory, paper_closed_loop_path) -> Path:
    out = tmp_path_factory.mktemp("scan") / "run.mcap"
    run_spec(load_spec(paper_closed_loop_path, ["duration=3", "checks=[]"]), out)
    return out


@pytest.fixture(scope="module")
def paper_closed_loop_path() -> Path:
    return Path(__file__).resolve().parents[3] / "experiments" / "paper_closed_loop.yaml"


def _mcap_messages(path: Path) -> tuple[dict[str, list[bytes]], list[tuple]]:
    """Per topic and in file order, by mcap's StreamReader (stopping where it fails)."""
    topics, by_topic, ordered = {}, {}, []
    with open(path, "rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Channel):
                    topics[record.id] = record.topic
                elif isinstance(record, Message):
                    by_topic.setdefault(topics[record.channel_id], []).append(record.data)
                    ordered.append(
                        (record.channel_id, record.sequence, record.log_time,
                         record.publish_time, record.data)
                    )  # fmt: skip
        except Exception:  # a cut file: what came before is what counts
            pass
    return by_topic, ordered


def _ours(path: Path) -> tuple[dict[str, list[bytes]], Scan]:
    channels: dict[int, str] = {}

    def on_record(record):
        if isinstance(record, Channel):
            channels[record.id] = record.topic

    into = Scan(ordered=True)
    try:
        scan(path, on_record, into)
    except Truncated:
        pass
    return {channels[c]: data for c, data in into.messages.items()}, into


def test_a_whole_file_gives_mcaps_messages(written):
    theirs, ordered = _mcap_messages(written)
    ours, into = _ours(written)
    assert into.complete and ours == theirs
    assert into.ordered == ordered
    assert into.last_time == max(t for _, _, t, _, _ in ordered) == 3_000_000_000
    assert sum(map(len, ours.values())) > 6 * 3001  # the contract channels alone: 6 × 3001


def test_a_file_cut_inside_a_chunk_gives_every_earlier_chunk(written, tmp_path):
    data = written.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    theirs, _ = _mcap_messages(cut)
    ours, into = _ours(cut)
    assert not into.complete and ours == theirs
    assert 0 < sum(map(len, ours.values())) < sum(map(len, _ours(written)[0].values()))
    with pytest.raises(Truncated) as cut_at:
        scan(cut, lambda record: None, Scan(ordered=False))
    assert 0 < cut_at.value.at < len(data) // 2


def test_a_flipped_byte_in_a_chunk_is_corrupt(written, tmp_path):
    with open(written, "rb") as stream:
        chunk = make_reader(stream).get_summary().chunk_indexes[1]
    data = bytearray(written.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length // 2] ^= 0xFF  # in its compressed data
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(Corrupt, match="CRC|decompress"):
        scan(bad, lambda record: None, Scan(ordered=False))
