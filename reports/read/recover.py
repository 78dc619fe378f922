"""``diffobs recover``: an indexed, readable copy of a run a killed process left as ``.part``."""

from __future__ import annotations

import json
from pathlib import Path

from diffobs.core import InputFileError, check_mcap_file, metadata_of, read_mcap, run_file
from mcap.records import Attachment, Channel, Header, Metadata, Schema
from mcap.writer import CompressionType, Writer

from .runfile import NotADiffobsRun, record_json


def recover(part: Path, out: Path) -> tuple[int, str | None]:
    """Copy every message up to the last complete chunk of ``part`` into ``out`` (indexed).

    ``part`` is left as it is. The copy keeps the schemas, channels, metadata and
    attachments; ``diffobs.summary`` says ``truncated`` (or keeps the original summary if the
    file was whole). The messages stream
    from one file to the other a chunk at a time, so the memory is a chunk's whatever the
    run's length. Returns the number of messages copied and the truncation note.
    """
    part, out = Path(part), Path(out)
    check_mcap_file(part)
    metadata = metadata_of(part) or {}
    if "diffobs.spec" not in metadata:  # refused before anything is written
        raise NotADiffobsRun(str(part))
    record_json(part, "diffobs.spec", metadata["diffobs.spec"])
    if out.resolve() == part.resolve():
        raise InputFileError(str(out), "the copy must not overwrite the file it recovers")
    # Not OUT.part: for the default OUT (the .part without its suffix) that is the input.
    tmp = out.with_name(f".{out.name}.recovering")
    try:
        with run_file(out, part=tmp) as stream:
            copy = _Copy(Writer(stream, compression=CompressionType.ZSTD))
            contents, note = read_mcap(part, sink=copy.message, on_record=copy.record)
            copy.finish(part, note, contents.last_time)
    except BaseException:
        tmp.unlink(missing_ok=True)  # a copy half made is no recovery
        raise
    return copy.count, note


class _Copy:
    """The records of a run, written to ``writer`` as the scan reads them."""

    def __init__(self, writer: Writer) -> None:
        self.writer = writer
        self.schemas: dict[int, int] = {}
        self.channels: dict[int, int] = {}
        self.summary: dict = {}
        self.count = 0
        self._seen: set[tuple] = set()  # the summary section repeats schemas and channels

    def record(self, record) -> None:
        w = self.writer
        if isinstance(record, Header):
            w.start(profile=record.profile, library=record.library)
        elif isinstance(record, Schema) and record.id not in self.schemas:
            self.schemas[record.id] = w.register_schema(record.name, record.encoding, record.data)
        elif isinstance(record, Channel) and record.id not in self.channels:
            self.channels[record.id] = w.register_channel(
                record.topic, record.message_encoding, self.schemas.get(record.schema_id, 0),
                dict(record.metadata),
            )  # fmt: skip
        elif isinstance(record, Attachment):
            w.add_attachment(record.create_time, record.log_time, record.name,
                             record.media_type, record.data)  # fmt: skip
        elif isinstance(record, Metadata):
            if record.name == "diffobs.summary":
                self.summary = dict(record.metadata)
            else:
                w.add_metadata(record.name, dict(record.metadata))

    def message(self, message) -> None:
        channel_id, sequence, log_time, publish_time, data = message
        self.writer.add_message(self.channels[channel_id], log_time, data, publish_time, sequence)
        self.count += 1

    def finish(self, part: Path, note: str | None, last_time: int) -> None:
        summary = record_json(part, "diffobs.summary", self.summary) if self.summary else {}
        if note:
            summary.update(
                status="truncated", t_end=last_time / 1e9, recovered_from=part.name, note=note
            )
        self.writer.add_metadata(
            "diffobs.summary",
            {
                "status": summary.get("status", "unknown"),
                "t_end": repr(summary.get("t_end", 0.0)),
                "json": json.dumps(summary, sort_keys=True, allow_nan=False),
            },
        )
        self.writer.finish()
