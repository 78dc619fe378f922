"""Some channels of an MCAP file, found through its message indexes: the records after each
chunk that give the offset and log time of every message of a channel in it.

:func:`~.scan.scan` walks every record of every chunk; an estimate needs three channels of a
recording that may hold a camera beside them (rosbag2 interleaves every topic into chunks of
about 1 MiB, so nearly every chunk holds some of each). :func:`open_indexed` walks only the
file's top-level records, seeking past each chunk and reading its message indexes; then
:meth:`IndexedFile.messages` reads the messages of the channels asked for and nothing else:

- from an uncompressed chunk (rosbag2's default), each message at its indexed offset, its
  header and data in one read (the next read guesses the length of the channel's last
  message); a chunk's CRC covers the whole chunk and is not checked then, as mcap's own
  indexed readers do not;
- from a compressed chunk, the chunk, checked and decompressed as
  :func:`~.scan.chunk_records` does, its messages cut out at their offsets, one chunk per
  core at a time; chunks holding none of the channels are never read.

So the memory is the messages asked for and a chunk per core, and the time is in proportion
to what is read. It applies only to a whole file whose every chunk has message indexes and
whose channels appear outside the chunks (in the summary, as mcap's and rosbag2's writers
repeat them); for any other file :func:`open_indexed` returns None and the caller scans.
"""

from __future__ import annotations

import os
import struct
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mcap.opcode import Opcode

from .chunk_index import MESSAGE_HEAD as _HEAD
from .chunk_index import index_entries, message_records
from .read import RareRecords
from .scan import (
    CHUNK_HEADER,
    PARSED,
    Corrupt,
    Truncated,
    chunk_records,
    has_magic,
    parse_record,
    top_records,
)

_LENGTH_CHANNEL = struct.Struct("<BQH")  # a Message record's opcode, length and channel id
_NAME = struct.Struct("<I")  # the length of a chunk's compression name
_RECORDS = struct.Struct("<Q")  # the byte length of a chunk's records

Read = tuple[list[bytes], np.ndarray]  # a channel's messages in file order, their log times


@dataclass
class Chunk:
    """Where a chunk lies in the file and what its message indexes say."""

    body: int  # the chunk record's body: [body, end) in the file
    end: int
    records_at: int  # where its records start in the file (if uncompressed)
    records_length: int
    compression: str
    indexes: dict[int, np.ndarray] = field(default_factory=dict)  # channel → (log_time, offset)


class IndexedFile(RareRecords):
    """The file's rare records and chunks, and each channel's messages on demand."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path
        self.chunks: list[Chunk] = []

    def count(self, channel_id: int) -> int:
        """The number of the channel's messages, from the indexes alone."""
        return sum(len(c.indexes.get(channel_id, ())) for c in self.chunks)

    def time_range(self) -> tuple[int, int] | None:
        """The earliest and latest log time of any message [ns], from the indexes alone."""
        spans = [
            (int(e[:, 0].min()), int(e[:, 0].max()))
            for c in self.chunks
            for e in c.indexes.values()
            if len(e)
        ]
        return (min(s for s, _ in spans), max(e for _, e in spans)) if spans else None

    def first(self, channel_id: int) -> bytes | None:
        """One message of the channel (the first its first chunk holds), read alone."""
        chunk = next((c for c in self.chunks if len(c.indexes.get(channel_id, ()))), None)
        if chunk is None:
            return None
        with open(self.path, "rb") as stream:
            data, _ = _cut(stream.fileno(), chunk, [channel_id])[channel_id]
        return data[0]

    def messages(self, channel_ids: Iterable[int]) -> dict[int, Read]:
        """The messages of ``channel_ids`` in file order, and their log times [ns]; a record
        that is not what its index says makes the file :class:`~.scan.Corrupt`."""
        wanted = sorted(set(channel_ids))
        found: dict[int, tuple[list[bytes], list[np.ndarray]]] = {c: ([], []) for c in wanted}
        chunks = [c for c in self.chunks if any(len(c.indexes.get(i, ())) for i in wanted)]
        if chunks:
            with (
                open(self.path, "rb") as stream,
                ThreadPoolExecutor(max_workers=min(len(chunks), os.cpu_count() or 1)) as pool,
            ):
                fd = stream.fileno()
                for cut in pool.map(lambda chunk: _cut(fd, chunk, wanted), chunks):
                    for channel_id, (data, times) in cut.items():
                        found[channel_id][0].extend(data)
                        found[channel_id][1].append(times)
        return {
            c: (data, np.concatenate(times) if times else np.zeros(0, dtype=np.uint64))
            for c, (data, times) in found.items()
        }


def _cut(fd: int, chunk: Chunk, wanted: list[int]) -> dict[int, tuple[list[bytes], np.ndarray]]:
    """The messages of ``wanted`` in ``chunk``, each channel's in file order."""
    entries = {}
    for channel_id in wanted:
        e = chunk.indexes.get(channel_id)
        if e is not None and len(e):
            entries[channel_id] = e[np.argsort(e[:, 1], kind="stable")]  # file order
    if chunk.compression:
        records = chunk_records(_pread(fd, chunk.end - chunk.body, chunk.body), 0,
                                chunk.end - chunk.body)  # fmt: skip
        out = {}
        for channel_id, e in entries.items():
            starts, stops = _bounds(records, e[:, 1], channel_id)
            data = [records[a:b] for a, b in zip(starts.tolist(), stops.tolist(), strict=True)]
            out[channel_id] = data, e[:, 0]
        return out
    return {c: (_read_at(fd, chunk, e[:, 1], c), e[:, 0]) for c, e in entries.items()}


def _read_at(fd: int, chunk: Chunk, offsets: np.ndarray, channel_id: int) -> list[bytes]:
    """The data of the Message records of ``channel_id`` at ``offsets`` in the uncompressed
    ``chunk``, read one record at a time."""
    out = []
    guess = _HEAD
    limit = chunk.records_length
    for offset in offsets.tolist():
        if offset + _HEAD > limit:
            raise Corrupt("a message index points past its chunk")
        at = chunk.records_at + offset
        record = _pread(fd, min(guess, limit - offset), at)
        opcode, length, channel = _LENGTH_CHANNEL.unpack_from(record)
        if opcode != Opcode.MESSAGE:
            raise Corrupt("a message index points at a record that is not a message")
        if channel != channel_id:
            raise Corrupt("a message index points at another channel's message")
        size = 9 + length
        if length < _HEAD - 9 or offset + size > limit:
            raise Corrupt("a message record runs past its chunk")
        if len(record) < size:
            record += _pread(fd, size - len(record), at + len(record))
        out.append(record[_HEAD:size])
        guess = size
    return out


def _pread(fd: int, length: int, at: int) -> bytes:
    data = os.pread(fd, length, at)
    if len(data) != length:
        raise Corrupt(f"the file ends inside a chunk (byte {at + len(data)})")
    return data


def _bounds(records: bytes, offsets: np.ndarray, channel_id: int):
    """The data of the Message records at ``offsets``: [start, stop) of each; a record that is
    not a message of ``channel_id``, or runs past the chunk, makes the file corrupt."""
    raw = np.frombuffer(records, dtype=np.uint8)
    if len(offsets) and int(offsets.max()) + _HEAD > len(raw):
        raise Corrupt("a message index points past its chunk")
    if not len(offsets):
        return offsets.astype(np.int64), offsets.astype(np.int64)
    if not (raw[offsets.astype(np.int64)] == Opcode.MESSAGE).all():
        raise Corrupt("a message index points at a record that is not a message")
    found = message_records(raw, offsets)
    if found is None:
        raise Corrupt("a message record runs past its chunk")
    _, channels, stops = found
    if not (channels == channel_id).all():
        raise Corrupt("a message index points at another channel's message")
    return offsets.astype(np.int64) + _HEAD, stops


def open_indexed(path: str | Path) -> IndexedFile | None:
    """The file's top-level records, read through its indexes, or None if it cannot be (see
    the module's text)."""
    path = Path(path)
    found = IndexedFile(path)
    with open(path, "rb") as stream:
        if not has_magic(stream):
            return None
        try:
            for opcode, length in top_records(stream):
                body = stream.tell()
                if opcode == Opcode.CHUNK:
                    chunk = _chunk(stream, body, body + length)
                    if chunk is None:
                        return None
                    found.chunks.append(chunk)
                elif opcode == Opcode.MESSAGE_INDEX:
                    entries = index_entries(stream.read(length)) if found.chunks else None
                    if entries is None:
                        return None
                    found.chunks[-1].indexes[entries[0]] = entries[1]
                elif opcode == Opcode.MESSAGE:
                    return None  # a message outside chunks: no index covers it
                elif opcode in PARSED:
                    found.keep(parse_record(opcode, stream.read(length)))
                    if opcode == Opcode.FOOTER:
                        break
            else:
                return None  # no footer: a cut file, which the scanner reads as far as it goes
        except Truncated:
            return None
    if any(not chunk.indexes for chunk in found.chunks) or not found.channels:
        return None
    return found


def _chunk(stream, body: int, end: int) -> Chunk | None:
    """The chunk whose record body is [body, end), its header read from ``stream`` (at
    ``body``); None if the header does not fit the record."""
    head = stream.read(min(CHUNK_HEADER.size + _NAME.size, end - body))
    if len(head) < CHUNK_HEADER.size + _NAME.size:
        return None
    (name_length,) = _NAME.unpack_from(head, CHUNK_HEADER.size)
    at = body + CHUNK_HEADER.size + _NAME.size + name_length + _RECORDS.size
    if at > end:
        return None
    rest = stream.read(name_length + _RECORDS.size)
    compression = rest[:name_length].decode(errors="replace")
    (records_length,) = _RECORDS.unpack_from(rest, name_length)
    if at + records_length > end:
        return None
    return Chunk(body, end, at, records_length, compression)
