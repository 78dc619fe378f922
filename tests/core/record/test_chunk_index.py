"""core/record/chunk_index.py: a chunk's messages cut where its message indexes say, the
same as walking its records (and as mcap's StreamReader), and None for indexes that do not
tile the chunk exactly."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from diffobs.core import load_spec, run_spec
from diffobs.core.record.chunk_index import by_index
from diffobs.core.record.scan import RECORD, Scan, _read_chunk, chunk_records, scan
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, IndexType, Writer


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> Path:
    spec = Path(__file__).resolve().parents[3] / "experiments" / "paper_closed_loop.yaml"
    out = tmp_path_factory.mktemp("chunk_index") / "run.mcap"
    run_spec(load_spec(spec, ["duration=3", "checks=[]"]), out)
    return out


def _chunks(path: Path) -> list[tuple[bytes, list[bytes]]]:
    """Each chunk's records, decompressed, and the bodies of the message indexes after it."""
    data = path.read_bytes()
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    out = []
    for index in summary.chunk_indexes:
        body = index.chunk_start_offset + RECORD.size
        records = chunk_records(data, body, index.chunk_start_offset + index.chunk_length)
        bodies = []
        pos = index.chunk_start_offset + index.chunk_length
        while pos < len(data) and data[pos] == Opcode.MESSAGE_INDEX:
            (length,) = struct.unpack_from("<Q", data, pos + 1)
            bodies.append(data[pos + RECORD.size : pos + RECORD.size + length])
            pos += RECORD.size + length
        out.append((records, bodies))
    return out


def _walked(records: bytes) -> dict[int, list[bytes]]:
    """The chunk's messages by the record walk (no indexes given)."""
    into = Scan(ordered=False)
    chunk = struct.pack("<QQQI", 0, 0, len(records), 0) + struct.pack("<I", 0)
    chunk += struct.pack("<Q", len(records)) + records  # uncompressed, no CRC
    _read_chunk(chunk, lambda record: None, into)
    return into.messages


def _stream_reader(path: Path) -> dict[str, list[bytes]]:
    topics, out = {}, {}
    with open(path, "rb") as stream:
        for record in StreamReader(stream, validate_crcs=True).records:
            if isinstance(record, Channel):
                topics[record.id] = record.topic
            elif isinstance(record, Message):
                out.setdefault(topics[record.channel_id], []).append(record.data)
    return out


def _scanned(path: Path) -> dict[str, list[bytes]]:
    topics = {}

    def on_record(record):
        if isinstance(record, Channel):
            topics[record.id] = record.topic

    into = scan(path, on_record, Scan(ordered=False))
    assert into.complete
    return {topics[c]: m for c, m in into.messages.items()}


def test_every_chunk_but_the_first_is_cut_as_walked(written):
    chunks = _chunks(written)
    assert len(chunks) >= 3
    cut = [by_index(records, bodies) for records, bodies in chunks]
    assert cut[0] is None  # it also holds the schemas and channels: walked
    assert all(c is not None for c in cut[1:])
    for (records, _), messages in zip(chunks[1:], cut[1:], strict=True):
        assert messages == _walked(records)


def test_a_scan_gives_mcaps_messages(written):
    assert _scanned(written) == _stream_reader(written)


def _foreign(path: Path, index_types: IndexType) -> Path:
    """Three channels written by mcap's own Writer, interleaved unevenly, in small chunks."""
    with open(path, "wb") as stream:
        writer = Writer(
            stream, chunk_size=4096, compression=CompressionType.LZ4, index_types=index_types
        )
        writer.start()
        schema = writer.register_schema("s", "jsonschema", b"{}")
        ids = [writer.register_channel(f"/c{i}", "json", schema) for i in range(3)]
        for n in range(2000):
            channel = ids[(n * n) % 3]
            data = b'{"n":%d,"pad":"%s"}' % (n, b"x" * (n % 17))
            writer.add_message(channel, n, data, n, sequence=n)
        writer.finish()
    return path


@pytest.mark.parametrize("index_types", [IndexType.ALL, IndexType.CHUNK, IndexType.NONE])
def test_another_writers_file_reads_the_same(tmp_path, index_types):
    """With message indexes (cut by them), without (walked), without any index."""
    path = _foreign(tmp_path / "foreign.mcap", index_types)
    assert _scanned(path) == _stream_reader(path)
    if index_types == IndexType.NONE:
        return  # no chunk index to find the chunks by here: the scan above is the test
    chunks = _chunks(path)
    assert len(chunks) > 5
    if index_types == IndexType.ALL:
        assert sum(by_index(r, b) is not None for r, b in chunks) >= len(chunks) - 1
    else:
        assert all(not bodies for _, bodies in chunks)


def _tampered(bodies: list[bytes], change) -> list[bytes]:
    """The first index's entries changed by ``change(entries)`` (a copy of them)."""
    channel_id, length = struct.unpack_from("<HI", bodies[0])
    entries = np.frombuffer(bodies[0], "<u8", offset=6, count=length // 8).copy()
    entries = change(entries.reshape(-1, 2)).reshape(-1)
    first = struct.pack("<HI", channel_id, entries.nbytes) + entries.tobytes()
    return [first, *bodies[1:]]


@pytest.mark.parametrize(
    "change",
    [
        lambda e: np.concatenate([e[:, :], e[-1:, :]]),  # a message indexed twice
        lambda e: e[:-1],  # a message not indexed
        lambda e: e + np.array([0, 1], "<u8"),  # every offset one byte late
        lambda e: np.concatenate([e[:1] + np.array([0, 9], "<u8"), e[1:]]),  # one off
    ],
)
def test_indexes_that_do_not_tile_the_chunk_are_refused(written, change):
    records, bodies = _chunks(written)[1]
    assert by_index(records, bodies) is not None
    assert by_index(records, _tampered(bodies, change)) is None


def test_indexes_of_the_wrong_channel_or_broken_are_refused(written):
    records, bodies = _chunks(written)[1]
    a, b = bodies[0], bodies[1]
    swapped = [b[:2] + a[2:], a[:2] + b[2:], *bodies[2:]]  # each index under the other's id
    assert by_index(records, swapped) is None
    assert by_index(records, [bodies[0][:-3], *bodies[1:]]) is None  # a cut index
    assert by_index(records, [bodies[0], *bodies]) is None  # one channel indexed twice
    assert by_index(records, []) is None
