"""Write a run's signals to MCAP: the DESIGN §3 channels, JSON-encoded, with jsonschema schemas.

log_time = publish_time = simulation time in integer ns; each tick writes one message on
every channel, so log_time never decreases through the file. JSON is built from a per-channel
``%r`` template over Python floats: ``repr`` is the shortest round-trip decimal, always valid
JSON for finite values, and the kernel stops a run before a non-finite value is logged.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import BinaryIO

import numpy as np
from mcap.writer import CompressionType, Writer

from .signals import CHANNELS, COL, UNITS

SCHEMA_PREFIX = "diffobs."
PROFILE = ""  # plain JSON channels; Foxglove reads them without a profile
LIBRARY_PREFIX = "diffobs"


def schema_name(topic: str) -> str:
    """``/observer/error`` → ``diffobs.observer.error``."""
    return SCHEMA_PREFIX + topic.strip("/").replace("/", ".")


def channel_schema(topic: str) -> dict:
    """The JSON Schema of one contract channel: an object of required, typed numbers."""
    fields = [name for name, _ in CHANNELS[topic]]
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


@dataclass(frozen=True)
class _Channel:
    topic: str
    columns: np.ndarray
    template: str  # '{"t":%r,"x":%r,...}'


def _channel(topic: str) -> _Channel:
    fields = CHANNELS[topic]
    template = "{" + ",".join(f'"{name}":%r' for name, _ in fields) + "}"
    return _Channel(topic, np.array([COL[col] for _, col in fields]), template)


class RunWriter:
    """An MCAP writer for one run's contract channels over a binary stream."""

    def __init__(self, stream: BinaryIO, topics: Sequence[str], tick_ns: int, library: str) -> None:
        self._writer = Writer(stream, compression=CompressionType.ZSTD)
        self._writer.start(profile=PROFILE, library=f"{LIBRARY_PREFIX} {library}")
        self._tick_ns = tick_ns
        self._channels = [_channel(topic) for topic in topics]
        self._ids: list[int] = []
        for topic in topics:
            schema_id = self._writer.register_schema(
                name=schema_name(topic),
                encoding="jsonschema",
                data=json.dumps(channel_schema(topic), sort_keys=True).encode(),
            )
            self._ids.append(
                self._writer.register_channel(
                    topic=topic, message_encoding="json", schema_id=schema_id
                )
            )

    def write_block(self, first_tick: int, rows: np.ndarray) -> None:
        """Write ``rows`` (log ticks ``first_tick …``), every channel at every tick."""
        encoded = [
            [(c.template % tuple(values)).encode() for values in rows[:, c.columns].tolist()]
            for c in self._channels
        ]
        add = self._writer.add_message
        ids = self._ids
        for i in range(len(rows)):
            time_ns = (first_tick + i) * self._tick_ns
            seq = first_tick + i
            for channel_id, messages in zip(ids, encoded, strict=True):
                add(channel_id, time_ns, messages[i], time_ns, seq)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._writer.add_metadata(name, data)

    def add_attachment(self, name: str, media_type: str, data: bytes, create_time: int) -> None:
        self._writer.add_attachment(
            create_time=create_time, log_time=0, name=name, media_type=media_type, data=data
        )

    def finish(self) -> None:
        self._writer.finish()
