"""``diffobs recover``: an indexed, readable copy of a run a killed process left as ``.part``."""

from __future__ import annotations

import json
import os
from pathlib import Path

from diffobs.core import InputFileError, read_mcap
from mcap.writer import CompressionType, Writer

from .runfile import open_run


def recover(part: Path, out: Path) -> tuple[int, str | None]:
    """Copy every message up to the last complete chunk of ``part`` into ``out`` (indexed).

    The copy keeps the schemas, channels, metadata and attachments; ``diffobs.summary`` says
    ``truncated`` (or keeps the original summary if the file was whole). Returns the number
    of messages copied and the truncation note.
    """
    part, out = Path(part), Path(out)
    run = open_run(part)  # refuses what is not a diffobs MCAP, or is corrupt
    if out.resolve() == part.resolve():
        raise InputFileError(str(out), "the copy must not overwrite the file it recovers")
    contents, note = read_mcap(part, keep_order=True)
    tmp = out.with_name(out.name + ".part")
    with open(tmp, "wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile=contents.header.profile, library=contents.header.library)
        schema_ids = {
            old: writer.register_schema(s.name, s.encoding, s.data)
            for old, s in contents.schemas.items()
        }
        channel_ids = {
            old: writer.register_channel(
                c.topic, c.message_encoding, schema_ids.get(c.schema_id, 0), dict(c.metadata)
            )
            for old, c in contents.channels.items()
        }
        for a in contents.attachments:
            writer.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for name, record in contents.metadata.items():
            if name != "diffobs.summary":
                writer.add_metadata(name, record)
        for channel_id, sequence, log_time, publish_time, data in contents.ordered:
            writer.add_message(channel_ids[channel_id], log_time, data, publish_time, sequence)
        summary = dict(run.summary)
        if note:
            summary.update(
                status="truncated",
                t_end=contents.last_time / 1e9,
                recovered_from=part.name,
                note=note,
            )
        writer.add_metadata(
            "diffobs.summary",
            {
                "status": summary.get("status", "unknown"),
                "t_end": repr(summary.get("t_end", 0.0)),
                "json": json.dumps(summary, sort_keys=True, allow_nan=False),
            },
        )
        writer.finish()
    os.replace(tmp, out)
    return len(contents.ordered), note
