"""mcap's own ``Writer`` (tests/reference_writer.py), faster: the same MCAP, built in bulk.

mcap's ``Writer.add_message`` builds a dataclass, seeks back in a ``BytesIO`` and updates a
dict of ``MessageIndex`` objects for every message. :class:`FastRunWriter` takes a
block of messages at once: their 31-byte Message headers are one packed numpy record array
(sequence numbers, offsets and the chunk boundary come from cumulative sums), interleaved with
the data by one ``bytes.join``; each channel's message index is kept as numpy arrays of
``(log_time, offset)`` and packed in one call when the chunk ends. The rare records (header,
schemas, channels, metadata, attachments, indexes, statistics, footer) go through
``mcap.records``.

The layout is mcap's ``Writer(compression=ZSTD)`` with its defaults, decision for decision,
so the file is byte for byte the one mcap's ``Writer`` writes: a chunk ends
right after the message that takes its uncompressed size past 1 MiB; schemas and channels
open the first chunk and are repeated in the summary; metadata and attachments are written
to the data section when they are added (before the chunk being built); zstd at level 3
(``zstandard.compress``'s default); CRCs of chunks and summary, no data-section CRC (0, as
mcap's default ``enable_data_crcs=False``).

A finished chunk is compressed (and its CRC taken) on a background thread while the next is
built; zstandard and zlib release the GIL. At most one chunk is in flight, and it is written to
the stream before anything that follows it (the next chunk, metadata, an attachment, the
summary), so the record order is unchanged; only the moment a chunk reaches the stream is later
(by up to one chunk) than with mcap's Writer.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Sequence
from io import BufferedWriter, RawIOBase
from typing import BinaryIO, cast

import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import MCAP0_MAGIC

from .chunk import (
    CHUNK,
    CHUNK_FIELDS,
    CHUNK_SIZE,
    COMPRESSION,
    MESSAGE_DTYPE,
    MESSAGE_FIELDS,
    MESSAGE_HEADER,
    ZSTD_LEVEL,
    Compression,
)
from .contract import LIBRARY_PREFIX, PROFILE, ChannelDef


class FastRunWriter:
    """An MCAP writer (zstd chunks) for one run's channels over a binary stream.

    Same interface, semantics and output as tests/reference_writer.py's ``RunWriter``.
    """

    #: Compress finished chunks on a background thread (False: inline, as mcap's Writer does).
    BACKGROUND_COMPRESSION = True

    def __init__(self, stream: BinaryIO, channels: Sequence[ChannelDef], library: str) -> None:
        self._wrapped = isinstance(stream, RawIOBase)  # as mcap's Writer does
        self._stream = BufferedWriter(stream) if self._wrapped else stream
        self._offset = self._stream.tell()  # file offsets as mcap's Writer takes them (tell())
        self._compressor = zstandard.ZstdCompressor(level=ZSTD_LEVEL)
        self._pending: tuple[Compression, dict[int, list[tuple[np.ndarray, np.ndarray]]]] | None
        self._pending = None
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._ids: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self._counts: dict[int, int] = {}  # per channel, in the order of first message
        self._start_time = 0
        self._end_time = 0
        self._chunk_indexes: list[ChunkIndex] = []
        self._attachment_indexes: list[AttachmentIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []

        builder = RecordBuilder()
        Header(PROFILE, f"{LIBRARY_PREFIX} {library}").write(builder)
        self._write(MCAP0_MAGIC + builder.end())

        for channel in channels:
            schema = Schema(
                id=len(self._schemas) + 1,
                name=channel.schema_name,
                encoding="jsonschema",
                data=channel.schema,
            )
            self._schemas.append(schema)
            record = Channel(
                id=len(self._channels) + 1,
                topic=channel.topic,
                message_encoding="json",
                schema_id=schema.id,
                metadata={},
            )
            self._channels.append(record)
            self._ids[channel.topic] = record.id
            self._sequence[record.id] = 0
            schema.write(builder)
            record.write(builder)
        opening = builder.end()  # schemas and channels open the first chunk
        # the chunk being built: its byte strings, size, and message index per channel
        # ({channel_id: [(log_times, offsets), ...]}, in order of first message)
        self._parts: list[bytes] = [opening]
        self._size = len(opening)
        self._index: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}

    # --- messages

    def write_ticks(
        self,
        times_ns: Sequence[int],
        dense: Sequence[tuple[str, Sequence[bytes]]],
        sparse: Sequence[tuple[int, str, bytes]] = (),
    ) -> None:
        """Tick ``i`` at ``times_ns[i]``: message ``i`` of every dense ``(topic, messages)``,
        then the sparse ``(i, topic, message)`` entries of that tick (sorted by ``i``)."""
        ids = self._ids
        dense_ids = [(ids[topic], messages) for topic, messages in dense]
        sparse = sorted(sparse, key=lambda entry: entry[0])
        n = len(times_ns)
        for _, messages in dense_ids:
            if len(messages) < n:  # RunWriter fails on messages[i] too, after writing some
                raise IndexError("write_ticks: fewer dense messages than ticks")
        channel_ids = [channel_id for channel_id, _ in dense_ids]
        k = len(channel_ids)
        # the messages in file order, as three flat lists
        if not sparse:
            flat_ids = channel_ids * n
            flat_times = [time_ns for time_ns in times_ns for _ in range(k)]
            columns = [messages[:n] for _, messages in dense_ids]
            flat_data = [m for row in zip(*columns, strict=True) for m in row]
        else:
            flat_ids, flat_times, flat_data = [], [], []
            columns = [messages for _, messages in dense_ids]
            s = 0
            ns = len(sparse)
            for i, time_ns in enumerate(times_ns):
                if k:
                    flat_ids += channel_ids
                    flat_times += [time_ns] * k
                    flat_data += [column[i] for column in columns]
                while s < ns and sparse[s][0] == i:
                    flat_ids.append(ids[sparse[s][1]])
                    flat_times.append(time_ns)
                    flat_data.append(sparse[s][2])
                    s += 1
        self._add(flat_ids, flat_times, flat_data)

    def write_message(self, topic: str, time_ns: int, data: bytes) -> None:
        self._add((self._ids[topic],), (time_ns,), (data,))

    def _add(self, ids: Sequence[int], times: Sequence[int], datas: Sequence[bytes]) -> None:
        """Append messages (log_time = publish_time) to the chunk, ending chunks as they fill."""
        n = len(datas)
        if len(ids) != n or len(times) != n:
            raise ValueError("_add: ids, times and datas differ in length")
        if n == 0:
            return
        ids64 = np.asarray(ids, dtype=np.int64)
        times64 = np.asarray(times, dtype=np.int64)
        lengths = np.fromiter(map(len, datas), dtype=np.int64, count=n)
        records = lengths + MESSAGE_HEADER
        total = np.cumsum(records)  # total[i]: the bytes of messages 0 … i
        start = 0
        while start < n:
            # mcap ends the chunk after the message that takes it past CHUNK_SIZE: the first
            # j ≥ start with size + total[j] − total[start − 1] > CHUNK_SIZE
            before = int(total[start - 1]) if start else 0
            last = int(np.searchsorted(total, CHUNK_SIZE - self._size + before, side="right"))
            stop = min(last + 1, n)
            part = slice(start, stop)
            self._append(ids64[part], times64[part], datas[part], lengths[part], records[part])
            if last < n:
                self._end_chunk()
            start = stop

    def _append(self, ids, times, datas, lengths, records) -> None:
        """Messages that all go into the chunk being built: their records, packed at once."""
        m = len(datas)
        offsets = self._size + np.cumsum(records) - records
        sequence = np.empty(m, dtype=np.int64)
        _, first = np.unique(ids, return_index=True)
        for channel_id in ids[np.sort(first)].tolist():  # in order of first message
            where = np.flatnonzero(ids == channel_id)
            base = self._sequence[channel_id]
            sequence[where] = base + np.arange(len(where))
            self._sequence[channel_id] = base + len(where)
            self._index.setdefault(channel_id, []).append((times[where], offsets[where]))
        header = np.empty(m, dtype=MESSAGE_DTYPE)
        header["opcode"] = Opcode.MESSAGE.value
        header["length"] = lengths + MESSAGE_FIELDS
        header["channel_id"] = ids
        header["sequence"] = sequence
        header["log_time"] = times
        header["publish_time"] = times
        heads = header.tobytes()
        pieces: list[bytes | None] = [None] * (2 * m)
        size = MESSAGE_HEADER
        pieces[0::2] = [heads[i : i + size] for i in range(0, len(heads), size)]
        pieces[1::2] = datas
        self._parts.append(b"".join(cast("list[bytes]", pieces)))  # every slot filled above
        self._size += int(records.sum())

    # --- chunks

    def _end_chunk(self) -> None:
        """Hand the chunk being built to compression, and write the one before it."""
        if not self._index:  # no messages: nothing is written (schemas/channels wait)
            return
        data = b"".join(self._parts)
        index = self._index
        self._parts = []
        self._size = 0
        self._index = {}
        self._write_pending()
        job = Compression(self._compressor, data, self.BACKGROUND_COMPRESSION)
        self._pending = (job, index)

    def _write_pending(self) -> None:
        if self._pending is None:
            return
        job, pieces_by_channel = self._pending
        self._pending = None
        compressed, crc = job.result()
        uncompressed_size = len(job.data)
        index = {
            channel_id: (
                np.concatenate([times for times, _ in pieces]),
                np.concatenate([offsets for _, offsets in pieces]),
            )
            for channel_id, pieces in pieces_by_channel.items()
        }
        start = int(min(times.min() for times, _ in index.values()))
        end = int(max(times.max() for times, _ in index.values()))

        chunk_start = self._offset
        head = CHUNK.pack(
            Opcode.CHUNK.value,
            CHUNK_FIELDS + len(compressed),
            start,
            end,
            uncompressed_size,
            crc,
            len(COMPRESSION),
            COMPRESSION.encode(),
            len(compressed),
        )
        self._write(head)
        self._write(compressed)
        chunk_length = len(head) + len(compressed)

        index_start = self._offset
        records = []
        offsets = {}
        length = 0
        counts = self._counts
        for channel_id, (times, message_offsets) in index.items():
            entries = np.empty(2 * len(times), dtype="<u8")
            entries[0::2] = times
            entries[1::2] = message_offsets
            n = len(entries)
            record = (
                struct.pack("<BQHI", Opcode.MESSAGE_INDEX.value, 6 + 8 * n, channel_id, 8 * n)
                + entries.tobytes()
            )
            offsets[channel_id] = index_start + length
            records.append(record)
            length += len(record)
            counts[channel_id] = counts.get(channel_id, 0) + n // 2
        self._write(b"".join(records))

        if not self._chunk_indexes:
            self._start_time = start
        self._start_time = min(self._start_time, start)
        self._end_time = max(self._end_time, end)
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=start,
                message_end_time=end,
                chunk_start_offset=chunk_start,
                chunk_length=chunk_length,
                message_index_offsets=offsets,
                message_index_length=length,
                compression=COMPRESSION,
                compressed_size=len(compressed),
                uncompressed_size=uncompressed_size,
            )
        )

    def _write(self, data: bytes) -> None:
        self._stream.write(data)
        self._offset += len(data)

    # --- metadata, attachments

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._write_pending()  # a finished chunk comes first, as with mcap's Writer
        builder = RecordBuilder()
        Metadata(name=name, metadata=data).write(builder)
        record = builder.end()
        self._metadata_indexes.append(
            MetadataIndex(offset=self._offset, length=len(record), name=name)
        )
        self._write(record)

    def add_attachment(self, name: str, media_type: str, data: bytes, create_time: int) -> None:
        self._write_pending()
        attachment = Attachment(
            create_time=create_time, log_time=0, name=name, media_type=media_type, data=data
        )
        builder = RecordBuilder()
        attachment.write(builder)
        record = builder.end()
        self._attachment_indexes.append(
            AttachmentIndex(
                offset=self._offset,
                length=len(record),
                create_time=create_time,
                log_time=0,
                data_size=len(data),
                name=name,
                media_type=media_type,
            )
        )
        self._write(record)

    # --- the end

    def finish(self) -> None:
        """Write the last chunk, DataEnd, the summary, the footer and the closing magic (the
        stream is left open, as with mcap's Writer)."""
        self._end_chunk()
        self._write_pending()
        builder = RecordBuilder()
        DataEnd(0).write(builder)
        self._write(builder.end())

        summary_start = self._offset
        summary = RecordBuilder()
        offsets: list[SummaryOffset] = []

        def group(opcode: Opcode, records) -> None:
            start = summary.count
            for record in records:
                record.write(summary)
            offsets.append(SummaryOffset(opcode, summary_start + start, summary.count - start))

        statistics = Statistics(
            attachment_count=len(self._attachment_indexes),
            channel_count=len(self._channels),
            channel_message_counts=dict(self._counts),
            chunk_count=len(self._chunk_indexes),
            message_count=sum(self._counts.values()),
            message_end_time=self._end_time,
            message_start_time=self._start_time,
            metadata_count=len(self._metadata_indexes),
            schema_count=len(self._schemas),
        )
        group(Opcode.SCHEMA, self._schemas)
        group(Opcode.CHANNEL, self._channels)
        group(Opcode.STATISTICS, [statistics])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.ATTACHMENT_INDEX, self._attachment_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        summary_data = summary.end()

        summary_crc = zlib.crc32(summary_data)
        summary_crc = zlib.crc32(
            struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start),
            summary_crc,
        )
        self._write(summary_data)
        builder = RecordBuilder()
        Footer(summary_start, summary_offset_start, summary_crc).write(builder)
        self._write(builder.end() + MCAP0_MAGIC)
        if self._wrapped:
            self._stream.flush()
