"""The run contract's channels (docs/mcap.md): their schemas and the JSON of their messages.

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

import numpy as np

from ..signals import CHANNELS, COL, UNITS
from .json_rows import encode_rows, template

PROFILE = ""  # plain JSON channels; Foxglove reads them without a profile
LIBRARY_PREFIX = "diffobs"


@dataclass(frozen=True)
class ChannelDef:
    topic: str
    schema_name: str
    schema: bytes  # the JSON Schema, encoded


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
