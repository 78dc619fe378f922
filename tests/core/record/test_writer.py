"""FastRunWriter (core/record/writer.py) against RunWriter (tests/reference_writer.py, mcap's
Writer): the same calls give the same MCAP, byte for byte, and every reader sees the same
messages, statistics and indexes."""

from __future__ import annotations

import io
import json
import shutil
import struct
import subprocess
import zlib
from pathlib import Path

import numpy as np
import pytest
import zstandard
from diffobs.core.record.contract import ChannelDef, ContractEncoder
from diffobs.core.record.foxglove import (
    INFO,
    LOG,
    TF,
    PathsAndScene,
    TfEncoder,
    foxglove_channels,
    log_message,
)
from diffobs.core.record.writer import FastRunWriter
from diffobs.core.signals import CHANNELS, COL, COLUMNS
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, Message, MessageIndex
from mcap.stream_reader import StreamReader
from reference_writer import RunWriter

NODE_DIR = Path(__file__).resolve().parents[2] / "node"
NODE = shutil.which("node")
NODE_READY = NODE is not None and (NODE_DIR / "node_modules" / "@mcap" / "core").is_dir()

T_SCHEMA = json.dumps(
    {"type": "object", "properties": {"t": {"type": "number"}}, "required": ["t"]}
).encode()
SYNTHETIC = [ChannelDef(f"/syn/{i}", f"test.syn{i}", T_SCHEMA) for i in range(3)] + [
    ChannelDef("/syn/sparse", "test.sparse", T_SCHEMA),
    ChannelDef("/syn/unused", "test.unused", T_SCHEMA),  # registered, never written
]
TICK_NS = 1_000_000


class InlineFastRunWriter(FastRunWriter):
    BACKGROUND_COMPRESSION = False


def _t(time_ns: int) -> bytes:
    return json.dumps({"t": time_ns / 1e9}).encode()


def _drive_synthetic(writer, n_ticks: int = 20_000, blocks: int = 4) -> None:
    """3 dense channels × n_ticks, sparse messages, metadata/attachments before, between, after."""
    writer.add_attachment("spec.yaml", "application/yaml", b"duration: 20\n", 1_700_000_000)
    writer.add_metadata("test.first", {"a": "1", "b": "two"})
    writer.write_message("/syn/sparse", 0, _t(0))
    per_block = n_ticks // blocks
    for b in range(blocks):
        times = [(b * per_block + i) * TICK_NS for i in range(per_block)]
        dense = [(f"/syn/{j}", [_t(t) for t in times]) for j in range(3)]
        sparse = [(i, "/syn/sparse", _t(times[i])) for i in range(per_block - 1, -1, -97)]
        sparse += [(0, "/syn/sparse", _t(times[0]))]  # two on one tick, unsorted input
        writer.write_ticks(times, dense, sparse)
        writer.add_metadata(f"test.block{b}", {"block": str(b)})
    end = (n_ticks - 1) * TICK_NS
    writer.write_message("/syn/sparse", end, _t(end))
    writer.add_attachment("note.txt", "text/plain", b"late attachment", 0)
    writer.add_metadata("test.last", {})
    writer.finish()


def _real_channels():
    contract = [ContractEncoder(topic) for topic in CHANNELS]
    return contract, [e.channel() for e in contract] + foxglove_channels(False)


def _drive_real(writer, contract, n_ticks: int = 3000, block: int = 500) -> None:
    """The contract channels, /tf, paths/scene and /log as core/runs/output.py writes them."""
    rng = np.random.default_rng(7)
    tf = TfEncoder()
    scene = PathsAndScene(TICK_NS, n_ticks, None)
    writer.add_metadata("diffobs.spec", {"spec": "{}"})
    writer.write_message(LOG, 0, log_message(0, INFO, "start"))
    for first in range(0, n_ticks, block):
        rows = rng.normal(size=(block, len(COLUMNS)))
        times = [(first + i) * TICK_NS for i in range(block)]
        rows[:, COL["t"]] = np.array(times) / 1e9
        dense = [(e.topic, e.encode(rows)) for e in contract]
        tf_true, tf_est = tf.encode(times, rows)
        dense += [(TF, tf_true), (TF, tf_est)]
        writer.write_ticks(times, dense, scene.block(first, times, rows))
    end = (n_ticks - 1) * TICK_NS
    writer.write_message(LOG, end, log_message(end, INFO, "end"))
    writer.add_metadata("diffobs.summary", {"status": "ok"})
    writer.finish()


def _write(path: Path, cls, drive, channels, *args) -> None:
    with open(path, "wb") as stream:
        drive(cls(stream, channels, "0.0.test"), *args)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fast")
    paths = {}
    for cls in (RunWriter, FastRunWriter, InlineFastRunWriter):
        paths[cls.__name__] = tmp / f"{cls.__name__}.mcap"
        _write(paths[cls.__name__], cls, _drive_synthetic, SYNTHETIC)
    return paths


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fast_real")
    contract, channels = _real_channels()
    paths = {}
    for cls in (RunWriter, FastRunWriter):
        paths[cls.__name__] = tmp / f"{cls.__name__}.mcap"
        _write(paths[cls.__name__], cls, _drive_real, channels, contract)
    return paths


def _read(path: Path):
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        messages = [
            (ch.topic, m.log_time, m.publish_time, m.sequence, m.data)
            for _, ch, m in reader.iter_messages(log_time_order=False)
        ]
        in_time_order = [(ch.topic, m.log_time, m.sequence) for _, ch, m in reader.iter_messages()]
        by_topic = {
            ch.topic: [
                (m.log_time, m.sequence, m.data)
                for _, _, m in reader.iter_messages(topics=[ch.topic], log_time_order=False)
            ]
            for ch in summary.channels.values()
        }
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
        attachments = [
            (a.name, a.media_type, a.create_time, a.log_time, a.data)
            for a in reader.iter_attachments()
        ]
    return header, summary, messages, in_time_order, by_topic, metadata, attachments


@pytest.mark.parametrize("which", ["synthetic", "real"])
def test_same_bytes_as_mcap_writer(which, request):
    paths = request.getfixturevalue(which)
    reference = paths["RunWriter"].read_bytes()
    for name, path in paths.items():
        assert path.read_bytes() == reference, name


@pytest.mark.parametrize("which", ["synthetic", "real"])
def test_readers_see_the_same_file(which, request):
    paths = request.getfixturevalue(which)
    reference = paths["RunWriter"].read_bytes()
    ref = _read(paths["RunWriter"])
    header, summary, messages, in_time_order, by_topic, metadata, attachments = ref
    for name in paths:
        # A file of the reference's bytes reads as the reference does (mcap's reader is
        # deterministic): only a file that differs is read again.
        got = ref if paths[name].read_bytes() == reference else _read(paths[name])
        assert got[0] == header and header.profile == "" and header.library == "diffobs 0.0.test"
        stats, ref_stats = got[1].statistics, summary.statistics
        assert stats.message_count == ref_stats.message_count == len(messages), name
        assert dict(stats.channel_message_counts) == dict(ref_stats.channel_message_counts)
        assert stats.message_start_time == ref_stats.message_start_time
        assert stats.message_end_time == ref_stats.message_end_time
        assert stats.chunk_count == ref_stats.chunk_count == len(got[1].chunk_indexes) > 1
        assert got[1].schemas == summary.schemas and got[1].channels == summary.channels
        assert got[2] == messages, name
        assert got[3] == in_time_order, name
        assert got[4] == by_topic, name
        assert sum(len(v) for v in by_topic.values()) == len(messages)
        assert got[5] == metadata and got[6] == attachments, name
    assert len(attachments) == (2 if which == "synthetic" else 0)
    sequences: dict[str, int] = {}
    for topic, log_time, publish_time, sequence, _ in messages:
        assert publish_time == log_time and sequence == sequences.get(topic, 0)
        sequences[topic] = sequence + 1


def _message_indexes(blob: bytes) -> list[MessageIndex]:
    """The MessageIndex records that make up ``blob``, and nothing else."""
    out, at = [], 0
    while at < len(blob):
        opcode, length = struct.unpack_from("<BQ", blob, at)
        assert opcode == 0x07
        out.append(MessageIndex.read(ReadDataStream(io.BytesIO(blob[at + 9 : at + 9 + length]))))
        at += 9 + length
    return out


def test_chunks_and_message_indexes_are_valid(synthetic):
    """StreamReader with CRCs checked; every chunk's MessageIndex points at its messages, and
    the chunk indexes' offsets and lengths land on the Chunk and MessageIndex records."""
    path = synthetic["FastRunWriter"]
    data = path.read_bytes()
    stream = StreamReader(io.BytesIO(data), skip_magic=False, validate_crcs=True)
    dense, sparse, ends = 3 * 20_000, 4 * (52 + 1), 2
    assert sum(isinstance(r, Message) for r in stream.records) == dense + sparse + ends
    stream = StreamReader(io.BytesIO(data), validate_crcs=True, emit_chunks=True)
    chunks = [r for r in stream.records if isinstance(r, Chunk)]
    assert chunks and all(r.compression == "zstd" for r in chunks)
    assert all(r.uncompressed_size > 1024 * 1024 for r in chunks[:-1])
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    for chunk, index in zip(chunks, summary.chunk_indexes, strict=True):
        raw = StreamReader(
            io.BytesIO(data[index.chunk_start_offset :]), skip_magic=True, emit_chunks=True
        )
        assert next(iter(raw.records)) == chunk
        assert index.chunk_length == 9 + 8 * 4 + 4 + (4 + 4) + len(chunk.data)  # "zstd"
        inner = zstandard.ZstdDecompressor().decompress(
            chunk.data, max_output_size=chunk.uncompressed_size
        )
        assert zlib.crc32(inner) == chunk.uncompressed_crc
        assert len(inner) == chunk.uncompressed_size == index.uncompressed_size
        end = index.chunk_start_offset + index.chunk_length
        tail = data[end : end + index.message_index_length]
        indexes = _message_indexes(tail)
        assert {
            i.channel_id: end + sum(9 + 6 + 16 * len(j.records) for j in indexes[:k])
            for k, i in enumerate(indexes)
        } == index.message_index_offsets
        times = []
        for message_index in indexes:
            for log_time, offset in message_index.records:
                assert inner[offset] == 0x05  # a Message record
                channel_id = int.from_bytes(inner[offset + 9 : offset + 11], "little")
                assert channel_id == message_index.channel_id
                assert int.from_bytes(inner[offset + 15 : offset + 23], "little") == log_time
                times.append(log_time)
        assert (min(times), max(times)) == (chunk.message_start_time, chunk.message_end_time)
        assert (index.message_start_time, index.message_end_time) == (min(times), max(times))


def test_no_messages_and_streams(tmp_path):
    """Channels but no messages (no chunk at all), into a BytesIO and into a raw file."""
    out = {}
    for cls in (RunWriter, FastRunWriter):
        buffer = io.BytesIO()
        writer = cls(buffer, SYNTHETIC, "x")
        writer.add_metadata("only", {"k": "v"})
        writer.finish()
        out[cls] = buffer.getvalue()
    assert out[RunWriter] == out[FastRunWriter]
    with open(tmp_path / "raw.mcap", "wb", buffering=0) as raw:
        writer = FastRunWriter(raw, SYNTHETIC, "x")
        writer.add_metadata("only", {"k": "v"})
        writer.finish()
    assert (tmp_path / "raw.mcap").read_bytes() == out[RunWriter]
    summary = make_reader(io.BytesIO(out[FastRunWriter])).get_summary()
    assert summary.statistics.message_count == 0 and not summary.chunk_indexes


def test_write_ticks_edge_cases():
    """No dense channels (sparse only), empty blocks, dense lists longer than the ticks."""
    out = {}
    for cls in (RunWriter, FastRunWriter):
        buffer = io.BytesIO()
        writer = cls(buffer, SYNTHETIC, "x")
        writer.write_ticks([], [("/syn/0", [])])
        writer.write_ticks([5, 6], [], [(1, "/syn/sparse", _t(6)), (0, "/syn/sparse", _t(5))])
        writer.write_ticks([7, 8], [("/syn/0", [_t(7), _t(8), _t(9)])])
        writer.finish()
        out[cls] = buffer.getvalue()
    assert out[RunWriter] == out[FastRunWriter]


@pytest.mark.skipif(not NODE_READY, reason="Node packages not installed (cd tests/node && npm ci)")
@pytest.mark.parametrize("which", ["synthetic", "real"])
def test_node_checker_accepts_fast_files(which, request):
    path = request.getfixturevalue(which)["FastRunWriter"]
    result = subprocess.run(
        [NODE, str(NODE_DIR / "validate_mcap.mjs"), str(path)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=NODE_DIR,
    )
    assert result.returncode == 0, result.stdout + result.stderr
