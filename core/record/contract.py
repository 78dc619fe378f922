"""Write a run to MCAP: channels registered once, then messages tick by tick.

log_time = publish_time = simulation time in integer ns; every tick writes its messages on
every dense channel before the next tick, so log_time never decreases through the file. The
contract channels (docs/mcap.md) are JSON built from a per-channel ``%r`` template over Python
floats: ``repr`` is the shortest round-trip decimal, always valid JSON for finite values, and
the kernel stops a run before a non-finite value is logged.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import BinaryIO

import numpy as np
from mcap.writer import CompressionType, Writer

from ..signals import CHANNELS, COL, UNITS
from .json_rows import encode_rows, template

PROFILE = ""  # plain JSON channels; Foxglove reads them without a profile
LIBRARY_PREFIX = "diffobs"


@dataclass(frozen=True)
class ChannelDef:
    topic: str
    schema_name: str
    schema: bytes  # the JSON Schema, encoded


class RunWriter:
    """An MCAP writer (zstd chunks) for one run's channels over a binary stream.

    Runs write through :class:`~.writer.FastRunWriter`, which has this
    interface and writes the same bytes faster; this plain wrapper of mcap's own Writer is
    the reference the tests and the bench compare it with.
    """

    def __init__(self, stream: BinaryIO, channels: Sequence[ChannelDef], library: str) -> None:
        self._writer = Writer(stream, compression=CompressionType.ZSTD)
        self._writer.start(profile=PROFILE, library=f"{LIBRARY_PREFIX} {library}")
        self._ids: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        for channel in channels:
            schema_id = self._writer.register_schema(
                name=channel.schema_name, encoding="jsonschema", data=channel.schema
            )
            channel_id = self._writer.register_channel(
                topic=channel.topic, message_encoding="json", schema_id=schema_id
            )
            self._ids[channel.topic] = channel_id
            self._sequence[channel_id] = 0

    def write_ticks(
        self,
        times_ns: Sequence[int],
        dense: Sequence[tuple[str, Sequence[bytes]]],
        sparse: Sequence[tuple[int, str, bytes]] = (),
    ) -> None:
        """Tick ``i`` at ``times_ns[i]``: message ``i`` of every dense ``(topic, messages)``,
        then the sparse ``(i, topic, message)`` entries of that tick (sorted by ``i``)."""
        dense_ids = [(self._ids[topic], messages) for topic, messages in dense]
        sparse = sorted(sparse, key=lambda entry: entry[0])
        s = 0
        for i, time_ns in enumerate(times_ns):
            for channel_id, messages in dense_ids:
                self._add(channel_id, time_ns, messages[i])
            while s < len(sparse) and sparse[s][0] == i:
                self._add(self._ids[sparse[s][1]], time_ns, sparse[s][2])
                s += 1

    def write_message(self, topic: str, time_ns: int, data: bytes) -> None:
        self._add(self._ids[topic], time_ns, data)

    def _add(self, channel_id: int, time_ns: int, data: bytes) -> None:
        sequence = self._sequence[channel_id]
        self._sequence[channel_id] = sequence + 1
        self._writer.add_message(channel_id, time_ns, data, time_ns, sequence)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._writer.add_metadata(name, data)

    def add_attachment(self, name: str, media_type: str, data: bytes, create_time: int) -> None:
        self._writer.add_attachment(
            create_time=create_time, log_time=0, name=name, media_type=media_type, data=data
        )

    def finish(self) -> None:
        self._writer.finish()


# --- the contract channels (docs/mcap.md)

SCHEMA_PREFIX = "diffobs."


def schema_name(topic: str) -> str:
    """``/observer/error`` → ``diffobs.observer.error``."""
    return SCHEMA_PREFIX + topic.strip("/").replace("/", ".")


def channel_schema(topic: str, fields: Sequence[str] | None = None) -> dict:
    """The JSON Schema of one contract channel: an object of required, typed numbers."""
    fields = list(fields) if fields is not None else [name for name, _ in CHANNELS[topic]]
    return {
        "title": schema_name(topic),
        "description": f"diffobs {topic}; t is simulation time [s], log_time the same in ns",
        "type": "object",
        "properties": {
            name: {"type": "number", "description": f"[{UNITS.get(name, '1')}]"} for name in fields
        },
        "required": fields,
        "additionalProperties": False,
    }


class ContractEncoder:
    """Encodes blocks of log rows into one channel's JSON messages (all or some of its fields)."""

    def __init__(self, topic: str, fields: Sequence[tuple[str, str]] | None = None) -> None:
        fields = tuple(fields) if fields is not None else CHANNELS[topic]
        self.topic = topic
        self.fields = fields
        self._columns = np.array([COL[column] for _, column in fields])
        self._template = template([name for name, _ in fields])

    def channel(self) -> ChannelDef:
        schema = channel_schema(self.topic, [name for name, _ in self.fields])
        return ChannelDef(
            self.topic, schema_name(self.topic), json.dumps(schema, sort_keys=True).encode()
        )

    def encode(self, rows: np.ndarray) -> list[bytes]:
        return encode_rows(self._template, rows[:, self._columns])
