"""Several runs in one MCAP, side by side: each run's channels under ``/<label>``.

Foxglove and Lichtblick merge the topics of files opened together, so two runs' signals on
``/observer/error`` would become one series. A comparison layout (:mod:`.layout`) reads
each run from its own prefix instead, from this file: every message of every run, its
topic prefixed, in time order. ``/tf`` and ``/scene`` are left out: the runs' frames
(``base_link``) would share one transform tree; their paths are kept.
"""

from __future__ import annotations

import heapq
import json
from collections.abc import Sequence
from pathlib import Path

from diffobs.core import InputFileError, read_mcap, run_file
from mcap.writer import CompressionType, Writer

from ..read.runfile import RunFile
from .layout import topic_prefix

LEFT_OUT = ("/tf", "/scene")


def write_side_by_side(runs: Sequence[RunFile], labels: Sequence[str], out: Path) -> int:
    """Write ``runs`` under ``topic_prefix(label)`` into ``out`` (via ``out.part``); returns the
    number of messages written. Metadata ``diffobs.comparison`` names the runs and files."""
    out = Path(out)
    if any(out.resolve() == run.path.resolve() for run in runs):
        raise InputFileError(str(out), "the comparison must not overwrite one of its runs")
    count = 0
    with run_file(out) as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile="", library="diffobs side-by-side")
        streams = []
        for run, label in zip(runs, labels, strict=True):
            contents, _ = read_mcap(run.path, keep_order=True)
            prefix = topic_prefix(label)
            ids = {}
            for old, channel in contents.channels.items():
                if channel.topic in LEFT_OUT:
                    continue
                schema = contents.schemas.get(channel.schema_id)
                schema_id = (
                    writer.register_schema(schema.name, schema.encoding, schema.data)
                    if schema
                    else 0
                )
                ids[old] = writer.register_channel(
                    prefix + channel.topic, channel.message_encoding, schema_id
                )
            streams.append(_renamed(contents.ordered, ids))
        sequence: dict[int, int] = {}
        for log_time, channel_id, publish_time, data in heapq.merge(*streams, key=lambda m: m[0]):
            n = sequence.get(channel_id, 0)
            writer.add_message(channel_id, log_time, data, publish_time, n)
            sequence[channel_id] = n + 1
            count += 1
        names = [run.path.name for run in runs]
        record = {"labels": json.dumps(list(labels)), "files": json.dumps(names)}
        writer.add_metadata("diffobs.comparison", record)
        writer.finish()
    return count


def _renamed(ordered: list, ids: dict[int, int]):
    """``(log_time, new channel id, publish_time, data)`` of the messages of kept channels."""
    for channel_id, _, log_time, publish_time, data in ordered:
        if channel_id in ids:
            yield log_time, ids[channel_id], publish_time, data
