"""The reference MCAP writer of a run: mcap's own Writer behind the interface of
:class:`diffobs.core.record.writer.FastRunWriter` (tests/core/record/test_writer.py)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import BinaryIO

from diffobs.core.record.contract import LIBRARY_PREFIX, PROFILE, ChannelDef
from mcap.writer import CompressionType, Writer


class RunWriter:
    """An MCAP writer (zstd chunks) for one run's channels over a binary stream.

    Runs write through :class:`diffobs.core.record.writer.FastRunWriter`, which has this
    interface; this plain wrapper of mcap's own Writer is the reference tests/core/record/
    test_writer.py compares its bytes with.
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
