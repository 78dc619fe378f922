"""core/record/indexed.py gives the scanner's messages and log times, channel by channel, for
every layout and conformance variant it applies to (and declines the others); an index that
points at the wrong record makes the file corrupt, never wrong data."""

from __future__ import annotations

import struct
import sys
from pathlib import Path

import pytest
from diffobs.core.record.indexed import open_indexed
from diffobs.core.record.read import read_mcap
from diffobs.core.record.scan import Corrupt

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "reports"))
from test_any_mcap import LAYOUTS, VARIANTS, rewrite

ALL = {**{f"layout-{k}": v for k, v in LAYOUTS.items()}, **VARIANTS}


def _same_as_the_scan(path: Path) -> bool:
    """Whether the indexed reader applies; if it does, it must agree with the scan."""
    indexed = open_indexed(path)
    if indexed is None:
        return False
    scanned, note = read_mcap(path, times=True)
    assert note is None
    assert indexed.channels == scanned.channels and indexed.schemas == scanned.schemas
    assert indexed.metadata == scanned.metadata
    read = indexed.messages(scanned.channels)
    for channel_id in scanned.channels:
        messages, times = read[channel_id]
        assert messages == scanned.messages.get(channel_id, []), channel_id
        assert times.tolist() == scanned.times.get(channel_id, []), channel_id
    return True


def test_a_diffobs_run_is_read_through_its_indexes(open_loop_mcap):
    assert _same_as_the_scan(open_loop_mcap)


@pytest.mark.parametrize("name", sorted(ALL))
def test_every_layout_and_variant(tmp_path, open_loop_mcap, name):
    copy = rewrite(open_loop_mcap, tmp_path / f"{name}.mcap", **ALL[name])
    applies = _same_as_the_scan(copy)
    layout = ALL[name]
    chunked = layout.get("use_chunking", True)
    indexed = "index_types" not in layout or "MESSAGE" in str(layout["index_types"])
    repeated = layout.get("repeat_channels", True)  # channels outside the chunks
    assert applies == (chunked and indexed and repeated), name


def test_a_cut_file_is_left_to_the_scanner(tmp_path, open_loop_mcap):
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(open_loop_mcap.read_bytes()[:200_000])
    assert open_indexed(cut) is None


@pytest.mark.parametrize("layout", ["zstd", "uncompressed"])
def test_an_index_pointing_elsewhere_is_a_corrupt_file(tmp_path, open_loop_mcap, layout):
    """The first message index's first offset moved by one byte: not a message record,
    whether the chunk is decompressed whole or its messages read at their offsets."""
    source = open_loop_mcap
    if layout != "zstd":
        source = rewrite(open_loop_mcap, tmp_path / "plain.mcap", **LAYOUTS[layout])
    data = bytearray(source.read_bytes())
    pos = 8
    while True:
        opcode, length = struct.unpack_from("<BQ", data, pos)
        if opcode == 0x07:  # MessageIndex: channel id, entries length, (time, offset)…
            offset_at = pos + 9 + 2 + 4 + 8
            struct.pack_into(
                "<Q", data, offset_at, struct.unpack_from("<Q", data, offset_at)[0] + 1
            )
            channel_id = struct.unpack_from("<H", data, pos + 9)[0]
            break
        pos += 9 + length
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(bytes(data))
    indexed = open_indexed(broken)
    with pytest.raises(Corrupt, match="not a message"):
        indexed.messages([channel_id])


def test_counts_and_times_come_from_the_indexes(open_loop_mcap):
    indexed = open_indexed(open_loop_mcap)
    scanned, _ = read_mcap(open_loop_mcap, times=True)
    for channel_id in scanned.channels:
        assert indexed.count(channel_id) == len(scanned.messages.get(channel_id, []))
    every = [t for times in scanned.times.values() for t in times]
    assert indexed.time_range() == (min(every), max(every))
