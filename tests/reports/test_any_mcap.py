"""A diffobs run rewritten by mcap's own Writer, in each layout the MCAP specification allows,
reads back as the original: the same spec, summary, channels and signals, the same checks,
and the same report page but for the file's name."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.reports import open_run, render_report
from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer

LAYOUTS = {
    "lz4": {"compression": CompressionType.LZ4},
    "uncompressed": {"compression": CompressionType.NONE},
    "unchunked": {"use_chunking": False},
    "chunks-of-4-KiB": {"chunk_size": 4096},
    "no-index-no-summary": {
        "index_types": IndexType.NONE,
        "repeat_channels": False,
        "repeat_schemas": False,
        "use_statistics": False,
        "use_summary_offsets": False,
    },
    "no-crcs": {"enable_crcs": False},
    "data-crcs": {"enable_data_crcs": True},
}


def rewrite(original: Path, out: Path, metadata_last: bool = False, **layout) -> Path:
    """Every schema, channel, message, metadata record and attachment of ``original``,
    written by mcap's Writer with ``layout`` (metadata and attachments first or last)."""
    with open(original, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
        attachments = list(reader.iter_attachments())
        messages = list(reader.iter_messages(log_time_order=False))
    with open(out, "wb") as stream:
        writer = Writer(stream, **layout)
        writer.start(profile="", library="another tool 1.0")
        schema_ids = {
            i: writer.register_schema(s.name, s.encoding, s.data)
            for i, s in summary.schemas.items()
        }
        channel_ids = {
            i: writer.register_channel(c.topic, c.message_encoding, schema_ids[c.schema_id])
            for i, c in summary.channels.items()
        }

        def extras() -> None:
            for name, record in metadata:
                writer.add_metadata(name, record)
            for a in attachments:
                writer.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)

        if not metadata_last:
            extras()
        for _, channel, m in messages:
            writer.add_message(
                channel_ids[channel.id], m.log_time, m.data, m.publish_time, m.sequence
            )
        if metadata_last:
            extras()
        writer.finish()
    return out


def _same_run(a, b) -> None:
    assert (a.spec, a.summary, a.provenance, a.source_text) == (
        b.spec,
        b.summary,
        b.provenance,
        b.source_text,
    )
    assert a.counts == b.counts and a.fields == b.fields and a.truncated is b.truncated is None
    for topic in a.counts:
        if topic.startswith(("/robot", "/observer", "/control", "/regulation")):
            ours, theirs = a.signals(topic), b.signals(topic)
            assert list(ours) == list(theirs)
            for field in ours:
                np.testing.assert_array_equal(ours[field], theirs[field])
    assert a.raw == b.raw  # every message, byte for byte


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_every_layout_reads_back_as_the_original(tmp_path, closed_loop_mcap, name):
    copy = rewrite(closed_loop_mcap, tmp_path / f"{name}.mcap", **LAYOUTS[name])
    _same_run(open_run(closed_loop_mcap), open_run(copy))


def test_metadata_and_attachments_after_the_messages(tmp_path, closed_loop_mcap):
    copy = rewrite(closed_loop_mcap, tmp_path / "late.mcap", metadata_last=True)
    _same_run(open_run(closed_loop_mcap), open_run(copy))


@pytest.mark.parametrize("name", ["lz4", "unchunked", "no-index-no-summary"])
def test_the_same_checks_and_report_page(tmp_path, closed_loop_mcap, name):
    copy = rewrite(closed_loop_mcap, tmp_path / "copy.mcap", **LAYOUTS[name])
    copy = copy.rename(tmp_path / "rewritten-run-b.mcap")
    original = tmp_path / "original-run-a.mcap"
    original.write_bytes(closed_loop_mcap.read_bytes())
    pages = []
    for path in (original, copy):
        out = tmp_path / f"{path.stem}.html"
        render_report([open_run(path)], out)
        pages.append(out.read_text(encoding="utf-8").replace(path.stem, "RUN"))
    assert pages[0] == pages[1]
    tables = []
    for path in (original, copy):
        result = CliRunner().invoke(main, ["checks", str(path)])
        tables.append((result.exit_code, result.output.replace(path.stem, "RUN").split()))
    assert tables[0] == tables[1]


def test_a_file_with_some_topics_gets_the_figures_it_can_fill(tmp_path, closed_loop_mcap):
    """As after ``mcap filter``: only /observer/error and /log kept. The report draws
    Figs. 2 and 6 and names the channels it lacks; no traceback."""
    with open(closed_loop_mcap, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
        kept = ("/observer/error", "/log")
        messages = [(c, m) for _, c, m in reader.iter_messages() if c.topic in kept]
    path = tmp_path / "filtered.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="mcap filter")
        ids = {}
        for channel in summary.channels.values():
            if channel.topic in kept:
                schema = summary.schemas[channel.schema_id]
                sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                ids[channel.id] = writer.register_channel(channel.topic, "json", sid)
        for name, record in metadata:
            writer.add_metadata(name, record)
        for channel, m in messages:
            writer.add_message(ids[channel.id], m.log_time, m.data, m.publish_time, m.sequence)
        writer.finish()
    run = open_run(path)
    assert run.missing == ["/robot/state", "/robot/measurement", "/observer/estimate",
                           "/control", "/regulation/error"]  # fmt: skip
    page = tmp_path / "filtered.html"
    result = CliRunner().invoke(main, ["report", str(path), "-o", str(page)])
    assert result.exit_code == 0, result.output
    html = page.read_text(encoding="utf-8")
    assert "this file lacks /robot/state, /robot/measurement" in html
    assert "Fig. 5" in html or "Fig. 2" in html
    assert "Fig. 7" not in html and "Fig. 3" not in html


def test_a_merged_file_of_two_runs_is_refused_in_one_line(
    tmp_path, open_loop_mcap, closed_loop_mcap
):
    """As after ``mcap merge``: both runs' channels in one file, the same topics twice."""
    path = tmp_path / "merged.mcap"
    with open(path, "wb") as out:
        writer = Writer(out)
        writer.start(profile="", library="mcap merge")
        for original in (open_loop_mcap, closed_loop_mcap):
            with open(original, "rb") as stream:
                reader = make_reader(stream)
                summary = reader.get_summary()
                for channel in summary.channels.values():
                    schema = summary.schemas[channel.schema_id]
                    sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                    writer.register_channel(channel.topic, "json", sid)
                for m in reader.iter_metadata():
                    writer.add_metadata(m.name, dict(m.metadata))
        writer.finish()
    for command in ("info", "report", "checks"):
        result = CliRunner().invoke(main, [command, str(path)])
        assert result.exit_code == 2, result.output
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "two channels on /robot/state" in lines[0], result.output


def _padded(path: Path, out: Path) -> Path:
    """``path`` (unchunked, no summary) with 7 bytes of padding after every Header, Schema,
    Channel, Metadata and Attachment record's fields, as the specification allows."""
    data = path.read_bytes()
    magic = data[:8]
    pos, parts = 8, [magic]
    while pos < len(data) - 8:
        opcode, length = struct.unpack_from("<BQ", data, pos)
        body = data[pos + 9 : pos + 9 + length]
        if opcode in (0x01, 0x03, 0x04, 0x09, 0x0C):  # header, schema, channel, attachment, meta
            body += b"\0" * 7
        parts.append(struct.pack("<BQ", opcode, len(body)) + body)
        pos += 9 + length
    parts.append(data[pos:])
    out.write_bytes(b"".join(parts))
    return out


def test_records_with_padding_read_back_as_the_original(tmp_path, closed_loop_mcap):
    plain = rewrite(
        closed_loop_mcap, tmp_path / "plain.mcap", use_chunking=False,
        **{k: v for k, v in LAYOUTS["no-index-no-summary"].items()},
    )  # fmt: skip
    padded = _padded(plain, tmp_path / "padded.mcap")
    assert padded.stat().st_size > plain.stat().st_size
    _same_run(open_run(closed_loop_mcap), open_run(padded))


def _variants() -> dict[str, dict]:
    """The record variants of the MCAP conformance suite that mcap's Writer makes, around a
    diffobs run's messages: chunked or not, crossed with each index alone or left out, no
    statistics, no summary offsets, no repeated schemas and channels."""
    flags = [IndexType.ATTACHMENT, IndexType.CHUNK, IndexType.MESSAGE, IndexType.METADATA]
    every = IndexType.ALL
    options: dict[str, dict] = {"all": {}}
    for flag in flags:
        options[f"only-{flag.name.lower()}-index"] = {"index_types": flag}
        options[f"no-{flag.name.lower()}-index"] = {"index_types": every & ~flag}
    options["no-statistics"] = {"use_statistics": False}
    options["no-summary-offsets"] = {"use_summary_offsets": False}
    options["no-repeated-records"] = {"repeat_schemas": False, "repeat_channels": False}
    return {
        f"{'chunked' if chunked else 'unchunked'}-{name}": {**option, "use_chunking": chunked}
        for chunked in (True, False)
        for name, option in options.items()
    }


VARIANTS = _variants()


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_the_conformance_record_variants_read_back(tmp_path, open_loop_mcap, name):
    copy = rewrite(open_loop_mcap, tmp_path / f"{name}.mcap", **VARIANTS[name])
    _same_run(open_run(open_loop_mcap), open_run(copy))
