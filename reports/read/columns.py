"""A run's signal channels parsed into float columns as the file is read, a chunk at a time.

A run's channels are flat JSON objects of numbers, some 130 bytes a message; held as bytes
until a figure asks for them, every message of a long run is in memory at once (and again,
as Python objects, while one channel is parsed). :class:`ColumnReader` takes each chunk's
messages from the scan as soon as the chunk is read (``read_mcap``'s ``on_chunk``), parses
them into one float array a field and drops the bytes, so what stays is 8 bytes a value
and one chunk of bytes. Each field's array is allocated once at the channel's count where
the file's statistics give it (``diffobs.core.channel_counts``), and grown by doubling (then
trimmed) where they do not: no array is built of pieces, whose memory would stay with the
process beside the whole. The columns are those the whole channel's parse gives, bit for
bit: the same keys in the same order, a key missing from some messages giving the array
of the messages that have it, and a value that is not a number (``null``) refused where
the whole channel's parse refuses it.

Foxglove's channels (the 3D scene, the transforms, the paths, the log) are not signals and no
figure reads them: their messages are counted and let go (each ``/path`` message repeats the
path so far, so together they grow with the square of the run's length). Of every channel
the first message is kept (its fields in the order written).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import orjson

FOXGLOVE = "foxglove."  # the schemas whose messages stay bytes


class _Column:
    """One field's values so far, in an array filled from the front; a channel's ``t`` that
    has so far been the first channel's (``ticks``) holds no array of its own, one being
    made the moment it differs (every channel of a run is logged on the same ticks)."""

    def __init__(self, capacity: int, ticks: _Column | None = None) -> None:
        self.capacity = max(capacity, 1)
        self.ticks = ticks
        self.values = np.empty(0 if ticks is not None else self.capacity)
        self.fill = 0
        self._array: np.ndarray | None = None

    def extend(self, block: np.ndarray) -> None:
        end = self.fill + len(block)
        if self.ticks is not None:
            ticks = self.ticks
            if ticks.fill >= end and np.array_equal(ticks.values[self.fill : end], block):
                self.fill = end
                return
            self.values = np.empty(max(end, self.capacity))
            self.values[: self.fill] = ticks.values[: self.fill]
            self.ticks = None
        if end > len(self.values):
            grown = np.empty(max(end, 2 * len(self.values)))
            grown[: self.fill] = self.values[: self.fill]
            self.values = grown
        self.values[self.fill : end] = block
        self.fill = end

    def array(self) -> np.ndarray:
        if self._array is None:
            if self.ticks is not None:
                ticks = self.ticks.array()
                self._array = ticks if self.fill == len(ticks) else ticks[: self.fill].copy()
            elif self.fill == len(self.values):
                self._array = self.values
            else:
                self._array = self.values[: self.fill].copy()
        return self._array


@dataclass
class _Channel:
    """One channel's columns so far, in first-seen order of their keys."""

    expected: int = 0  # its count in the file's statistics, 0 if unknown
    ticks: _Column | None = None  # the first channel's ``t``, which this one's may be
    pieces: dict[str, _Column] = field(default_factory=dict)
    keys: list[str] | None = None  # the first block's keys, while every block has them alone
    uniform: bool = True  # every message so far has exactly ``keys``, in that order
    fast_error: Exception | None = None  # what a one-pass parse of uniform messages raised
    error: Exception | None = None  # a block that does not parse: the channel fails
    count: int = 0
    first: bytes | None = None


class ColumnReader:
    """Takes each chunk's messages off a ``read_mcap`` scan (pass :meth:`take` as
    ``on_chunk``) and keeps them as float columns, the Foxglove channels' only counted.
    :meth:`finish` parses what is left (messages outside chunks)."""

    def __init__(self, counts: dict[int, int] | None = None) -> None:
        self.counts = counts or {}  # channel id → its count, as the file's statistics say
        self.channels: dict[int, _Channel] = {}
        self.foxglove: dict[int, str] = {}  # the channels only counted → their schema's name

    def take(self, contents) -> None:
        for channel_id, messages in contents.messages.items():
            if not messages:
                continue
            if channel_id not in self.channels:
                channel = contents.channels.get(channel_id)
                schema = contents.schemas.get(channel.schema_id) if channel else None
                if schema is not None and schema.name.startswith(FOXGLOVE):
                    self.foxglove[channel_id] = schema.name
                ticks = next((c.pieces["t"] for c in self.channels.values()
                              if "t" in c.pieces), None)  # fmt: skip
                self.channels[channel_id] = _Channel(self.counts.get(channel_id, 0), ticks)
            channel = self.channels[channel_id]
            if channel_id in self.foxglove:
                channel.count += len(messages)
                channel.first = channel.first or messages[0]
            else:
                self._block(channel, messages)
            messages.clear()

    def finish(self, contents) -> None:
        self.take(contents)

    def columns(self, channel_id: int) -> dict[str, np.ndarray] | Exception:
        """The channel's columns (its pieces let go), or what made it not parse."""
        channel = self.channels[channel_id]
        if channel_id in self.foxglove:
            return TypeError(f"Foxglove's {self.foxglove[channel_id]}, not a channel of signals")
        if channel.error is not None:
            return channel.error
        if channel.uniform and channel.fast_error is not None:
            return channel.fast_error  # the one-pass parse refuses a null among numbers
        out = {}
        for key in list(channel.pieces):
            out[key] = channel.pieces.pop(key).array()
        return out

    def is_columns(self, channel_id: int) -> bool:
        return channel_id in self.channels

    @staticmethod
    def _block(channel: _Channel, messages: list[bytes]) -> None:
        channel.count += len(messages)
        if channel.first is None:
            channel.first = messages[0]
        if channel.error is not None:
            return
        try:
            _parse(channel, messages)
        except (ValueError, TypeError, AttributeError, LookupError) as exc:  # not flat objects
            channel.error = exc
            channel.pieces.clear()


def _parse(channel: _Channel, messages: list[bytes]) -> None:
    """One block of a channel's messages into its pieces (see the module's text)."""
    objects = orjson.loads(b"[" + b",".join(messages) + b"]")
    keys = list(dict.fromkeys(k for o in objects[:1] for k in o))
    if channel.keys is None:
        channel.keys = keys
    block = {}
    if channel.uniform and keys == channel.keys and all(list(o) == keys for o in objects):
        try:
            block = {k: np.fromiter((o[k] for o in objects), float, len(objects)) for k in keys}
        except (ValueError, TypeError) as exc:  # a one-pass parse would stop here
            channel.fast_error = channel.fast_error or exc
            block = {}
    else:
        channel.uniform = False
    if not block:
        values: dict[str, list] = {}
        for o in objects:
            for key, value in o.items():
                values.setdefault(key, []).append(value)
        block = {k: np.asarray(v, dtype=float) for k, v in values.items()}
    for key, array in block.items():
        column = channel.pieces.get(key)
        if column is None:
            ticks = channel.ticks if key == "t" else None
            column = channel.pieces[key] = _Column(channel.expected or 2 * len(array), ticks)
        column.extend(array)
