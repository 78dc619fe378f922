"""Hostile MCAP files are refused fast, in one line, exit 2, naming the file: a chunk that
declares far more than it could hold (a compression bomb), a message nested thousands deep,
metadata that is not JSON. The bomb's refusal is bounded in the child's CPU time and memory."""

from __future__ import annotations

import json
import struct
import sys
from pathlib import Path

from child_usage import run_measured
from click.testing import CliRunner
from diffobs.cli.main import main
from mcap.reader import make_reader
from mcap.writer import Writer

DIFFOBS = Path(sys.executable).parent / "diffobs"
MAGIC = b"\x89MCAP0\r\n"


def _bomb(original: Path, out: Path) -> Path:
    """``original`` with its first chunk declaring 2⁴⁰ uncompressed bytes."""
    data = bytearray(original.read_bytes())
    pos = len(MAGIC)
    while data[pos] != 0x06:  # walk the records to the first Chunk
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        pos += 9 + length
    struct.pack_into("<Q", data, pos + 9 + 16, 1 << 40)  # after start_time, end_time
    out.write_bytes(bytes(data))
    return out


def _with(original: Path, out: Path, topic: str | None = None, data: bytes = b"", spec=None):
    """``original``'s metadata and channels, plus one message ``data`` on ``topic``, or with
    its diffobs.spec record's json replaced by ``spec``."""
    with open(original, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
    with open(out, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="hostile")
        ids = {}
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            sid = writer.register_schema(schema.name, schema.encoding, schema.data)
            ids[channel.topic] = writer.register_channel(channel.topic, "json", sid)
        for name, record in metadata:
            if name == "diffobs.spec" and spec is not None:
                record = {**record, "json": spec}
            writer.add_metadata(name, record)
        if topic:
            writer.add_message(ids[topic], 0, data, 0)
        writer.finish()
    return out


def _refused(result, *fragments) -> None:
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.output
    assert "Traceback" not in result.output
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def test_a_compression_bomb_is_refused_in_bounded_time_and_memory(tmp_path, open_loop_mcap):
    bomb = _bomb(open_loop_mcap, tmp_path / "bomb.mcap")
    result = run_measured([str(DIFFOBS), "report", str(bomb)])
    assert result["code"] == 2, result["stderr"]
    declared = f"Error: {bomb}: corrupt MCAP: a chunk declares 1,099,511,627,776 bytes"
    assert result["stderr"].startswith(declared), result["stderr"]
    assert "compression bomb" in result["stderr"] and "Traceback" not in result["stderr"]
    assert result["cpu_s"] < 10.0 and result["max_rss_kb"] < 1_000_000, result
    assert not list(tmp_path.glob("*.html"))


def test_a_message_nested_thousands_deep_is_refused(tmp_path, open_loop_mcap):
    deep = b"[" * 5000 + b"]" * 5000
    path = _with(open_loop_mcap, tmp_path / "deep.mcap", "/observer/error", deep)
    result = CliRunner().invoke(main, ["report", str(path), "-o", str(tmp_path / "r.html")])
    _refused(result, str(path), "/observer/error", "not a flat JSON object")
    assert not (tmp_path / "r.html").exists()


def test_spec_metadata_that_is_not_json_is_refused(tmp_path, open_loop_mcap):
    for name, text, why in [
        ("deep", "[" * 100_000 + "]" * 100_000, "nested too deep"),
        ("garbage", "{not json", "not valid JSON"),
        ("list", "[1, 2]", "not a JSON object"),
    ]:
        path = _with(open_loop_mcap, tmp_path / f"{name}.mcap", spec=text)
        _refused(CliRunner().invoke(main, ["info", str(path)]), str(path), "diffobs.spec", why)


def test_a_schema_that_is_not_json_leaves_its_fields_unknown(tmp_path, open_loop_mcap):
    out = tmp_path / "schema.mcap"
    with open(open_loop_mcap, "rb") as stream:
        reader = make_reader(stream)
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
    with open(out, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="hostile")
        sid = writer.register_schema("broken", "jsonschema", b"{not json")
        cid = writer.register_channel("/observer/error", "json", sid)
        for name, record in metadata:
            writer.add_metadata(name, record)
        writer.add_message(cid, 0, json.dumps({"t": 0.0, "v_bar": 1.0}).encode(), 0)
        writer.finish()
    result = CliRunner().invoke(main, ["info", str(out)])
    assert "Traceback" not in result.output and result.exit_code in (0, 2), result.output
