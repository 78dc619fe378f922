"""Walk an MCAP file's records front to back, the messages of each chunk in bulk.

mcap's ``StreamReader`` builds a ``Message`` object through a byte stream for every message,
most of a report's time for a long run. :func:`scan` reads the file a record at a time (one
chunk in memory at once, whatever the file's size), checks and decompresses each chunk, and
cuts its Message records apart straight into a list of data per channel: where the chunk's
Message Index records tile it, at the offsets they give (:mod:`.chunk_index`), otherwise
with one ``struct`` call each (and then, when asked, into full ``(channel_id, sequence,
log_time, publish_time, data)`` tuples in file order; channels in ``skip`` are only
counted). The rare records (header, schemas, channels, metadata, attachments, footer) are
parsed by ``mcap.records``; the message indexes after a chunk are read with it, other index,
statistics and summary offset records are skipped unread (the reports need none of them).

A file that ends inside a record raises :class:`Truncated` with the byte where that record
starts (what came before it has been delivered); a chunk whose CRC does not match or that does
not decompress raises :class:`Corrupt`.
"""

from __future__ import annotations

import io
import os
import struct
import zlib
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, BinaryIO, Protocol

import lz4.frame
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, DataEnd, Footer, Header, Metadata, Schema

from .chunk_index import by_index

MCAP_MAGIC = b"\x89MCAP0\r\n"
RECORD = struct.Struct("<BQ")  # opcode, record length
_MESSAGE = struct.Struct("<HIQQ")  # channel_id, sequence, log_time, publish_time
CHUNK_HEADER = struct.Struct("<QQQI")  # a chunk's start and end time, uncompressed size, CRC


class _Parsed(Protocol):
    """A record class of ``mcap.records``, read by its static ``read`` (unannotated in mcap)."""

    @staticmethod
    def read(stream: ReadDataStream) -> Any: ...


PARSED: dict[int, _Parsed] = {
    Opcode.HEADER: Header,
    Opcode.FOOTER: Footer,
    Opcode.SCHEMA: Schema,
    Opcode.CHANNEL: Channel,
    Opcode.METADATA: Metadata,
    Opcode.ATTACHMENT: Attachment,
    Opcode.DATA_END: DataEnd,
}

# A chunk may declare at most this many times its compressed size (plus 1 MiB): JSON rows
# compress some tenfold, and the bound keeps a hostile file from making the reader allocate
# gigabytes for a few bytes (decompression is also capped at the declared size).
MAX_RATIO = 256
Message = tuple[int, int, int, int, bytes]  # channel_id, sequence, log_time, publish_time, data
_CHANNEL_OF = struct.Struct("<BQH")  # a record's opcode and length, and a message's channel
_LOG_TIME = struct.Struct("<15xQ")  # a message record's log_time (after opcode, length, ids)


class Truncated(Exception):
    """The file ends inside the record that starts at byte ``at``."""

    def __init__(self, at: int, size: int) -> None:
        super().__init__(f"the file ends at byte {size} inside the record at byte {at}")
        self.at = at


class Corrupt(Exception):
    """A chunk fails its CRC or does not decompress."""


class Scan:
    """What :func:`scan` has read so far (all of it unless it raised)."""

    def __init__(self, ordered: bool, times: bool = False) -> None:
        self.messages: dict[int, list[bytes]] = {}  # channel_id → data, in file order
        self.times: dict[int, list[int]] | None = {} if times else None  # and their log_time
        self.ordered: list[Message] | None = [] if ordered else None
        self.last_time = 0  # the latest log_time of a message read [ns]
        self.first_time: int | None = None  # the earliest, where messages are skipped
        self.complete = False  # the footer was reached
        self.skip: set[int] = set()  # channels whose messages are only counted, not kept
        self.sink: Callable[[Message], None] | None = None  # each message, kept nowhere
        self.skipped: dict[int, int] = {}  # channel_id → messages counted
        self.on_chunk: Callable[[], None] | None = None  # after each chunk's messages are kept


def scan(path: Path, on_record: Callable[[object], None], into: Scan) -> Scan:
    """Read ``path`` into ``into``; the parsed rare records go to ``on_record`` in file order.

    The file must start with the MCAP magic. On :class:`Truncated` or :class:`Corrupt`,
    ``into`` holds everything before the record in question.
    """
    with open(path, "rb") as stream:
        if not has_magic(stream):
            raise ValueError("no MCAP magic at the start")
        pending: tuple[bytes, list[bytes]] | None = None  # a chunk, and the indexes after it
        try:
            for opcode, length in top_records(stream):
                if pending is not None and opcode == Opcode.MESSAGE_INDEX:
                    pending[1].append(stream.read(length))
                    continue
                _chunk_done(pending, on_record, into)
                pending = None
                if opcode == Opcode.CHUNK:  # read once the message indexes after it are
                    pending = (stream.read(length), [])
                elif opcode == Opcode.MESSAGE:  # a message outside chunks (diffobs writes none)
                    _read_message(stream.read(length), into)
                elif opcode in PARSED:
                    on_record(parse_record(opcode, stream.read(length)))
                    if opcode == Opcode.FOOTER:
                        into.complete = True
                        return into
        except Truncated:
            _chunk_done(pending, on_record, into)  # a whole chunk before the cut counts
            raise
        _chunk_done(pending, on_record, into)
    return into


def has_magic(stream: BinaryIO) -> bool:
    """Whether the open file ``stream`` starts with the MCAP magic (read past it)."""
    return stream.read(len(MCAP_MAGIC)) == MCAP_MAGIC


def top_records(stream: BinaryIO) -> Iterator[tuple[int, int]]:
    """The ``(opcode, length)`` of each top-level record of the open file ``stream``, from
    just past its magic, the stream at the record's body; the next is found from the
    record's length, whatever the caller read of the body. A record cut by the file's end
    raises :class:`Truncated` at its first byte."""
    size = os.fstat(stream.fileno()).st_size
    pos = stream.tell()
    while pos < size:
        if pos + RECORD.size > size:
            raise Truncated(pos, size)
        opcode, length = RECORD.unpack(stream.read(RECORD.size))
        end = pos + RECORD.size + length
        if end > size:
            raise Truncated(pos, size)
        yield opcode, length
        if stream.tell() != end:
            stream.seek(end)
        pos = end


def _chunk_done(
    pending: tuple[bytes, list[bytes]] | None, on_record: Callable[[object], None], into: Scan
) -> None:
    """Read the chunk ``pending`` holds, with the message indexes that followed it, if any,
    and hand it to ``on_chunk``."""
    if pending is None:
        return
    _read_chunk(pending[0], on_record, into, pending[1])
    if into.on_chunk is not None:  # a reader may take the chunk's messages away
        into.on_chunk()


def _read_message(record: bytes, into: Scan) -> None:
    channel_id, sequence, log_time, publish_time = _MESSAGE.unpack_from(record)
    if channel_id in into.skip:
        into.skipped[channel_id] = into.skipped.get(channel_id, 0) + 1
        into.first_time = log_time if into.first_time is None else min(into.first_time, log_time)
        into.last_time = max(into.last_time, log_time)
        return
    if into.sink is not None:
        into.sink((channel_id, sequence, log_time, publish_time, record[_MESSAGE.size :]))
        into.last_time = max(into.last_time, log_time)
        return
    message = record[_MESSAGE.size :]
    into.messages.setdefault(channel_id, []).append(message)
    if into.times is not None:
        into.times.setdefault(channel_id, []).append(log_time)
    into.last_time = max(into.last_time, log_time)
    if into.ordered is not None:
        into.ordered.append((channel_id, sequence, log_time, publish_time, message))


def metadata_of(path: Path) -> dict[str, dict[str, str]] | None:
    """The file's top-level Metadata records by name, reading nothing but record headers and
    those records (chunks are sought past); None if it does not start with the MCAP magic."""
    found: dict[str, dict[str, str]] = {}
    with open(path, "rb") as stream:
        if not has_magic(stream):
            return None
        try:
            for opcode, length in top_records(stream):
                if opcode == Opcode.FOOTER:
                    break
                if opcode == Opcode.METADATA:
                    record = parse_record(opcode, stream.read(length))
                    found[record.name] = dict(record.metadata)
        except Truncated:
            pass  # the metadata before the cut
    return found


def parse_record(opcode: int, body: bytes) -> Any:
    return PARSED[opcode].read(ReadDataStream(io.BytesIO(body)))


def chunk_records(data: bytes, body: int, end: int) -> bytes:
    """The records of the chunk record ``data[body:end]``, checked and decompressed."""
    start_time, end_time, uncompressed_size, crc = CHUNK_HEADER.unpack_from(data, body)
    pos = body + CHUNK_HEADER.size
    (name_length,) = struct.unpack_from("<I", data, pos)
    compression = data[pos + 4 : pos + 4 + name_length].decode()
    pos += 4 + name_length
    (records_length,) = struct.unpack_from("<Q", data, pos)
    pos += 8
    if pos + records_length > end:
        raise Corrupt("a chunk's records run past the chunk")
    compressed = data[pos : pos + records_length]
    if compression and uncompressed_size > MAX_RATIO * len(compressed) + (1 << 20):
        raise Corrupt(
            f"a chunk declares {uncompressed_size:,} bytes from {len(compressed):,} compressed, "
            f"more than {MAX_RATIO}× (a compression bomb, or a broken file)"
        )
    if compression == "zstd":
        try:
            records = zstandard.ZstdDecompressor().decompress(
                compressed, max_output_size=uncompressed_size
            )
        except zstandard.ZstdError as exc:
            raise Corrupt(f"a chunk does not decompress ({exc})") from None
    elif compression == "lz4":
        try:
            records = lz4.frame.LZ4FrameDecompressor().decompress(
                compressed, max_length=uncompressed_size
            )
        except RuntimeError as exc:
            raise Corrupt(f"a chunk does not decompress ({exc})") from None
    elif compression == "":
        records = compressed
    else:
        raise Corrupt(
            f"a chunk is compressed with {compression!r}, which MCAP does not define "
            "(zstd, lz4 or none)"
        )
    if len(records) != uncompressed_size:
        raise Corrupt(f"a chunk holds {len(records)} bytes, its header says {uncompressed_size}")
    if crc != 0 and zlib.crc32(records) != crc:
        raise Corrupt(f"a chunk's CRC does not match (expected {crc}, got {zlib.crc32(records)})")
    return records


def _read_chunk(
    chunk: bytes, on_record: Callable[[object], None], into: Scan, indexes: Sequence[bytes] = ()
) -> None:
    """The chunk record's body ``chunk``: its schemas and channels to ``on_record``, its
    messages into ``into``: cut out where its message ``indexes`` say, when they tile it
    and nothing but the messages is asked for (:mod:`.chunk_index`), else walked."""
    end_time = CHUNK_HEADER.unpack_from(chunk)[1]
    records = chunk_records(chunk, 0, len(chunk))
    plain = into.sink is None and into.ordered is None and into.times is None and not into.skip
    cut = by_index(records, list(indexes)) if plain and indexes else None
    if cut is not None:
        for channel_id, messages in cut.items():
            into.messages.setdefault(channel_id, []).extend(messages)
        into.last_time = max(into.last_time, end_time)  # the chunk's latest log_time
        return
    store, times = into.messages, into.times
    header, fields = RECORD.size, RECORD.size + _MESSAGE.size
    unpack = _CHANNEL_OF.unpack_from
    pos, size, count = 0, len(records), 0
    while pos < size:
        opcode, length, channel_id = unpack(records, pos)
        stop = pos + header + length
        if stop > size:
            raise Corrupt("a record runs past the end of its chunk")
        if opcode == Opcode.MESSAGE and channel_id in into.skip:
            into.skipped[channel_id] = into.skipped.get(channel_id, 0) + 1
            t = _LOG_TIME.unpack_from(records, pos)[0]
            into.first_time = t if into.first_time is None else min(into.first_time, t)
            into.last_time = max(into.last_time, t)
        elif opcode == Opcode.MESSAGE and into.sink is not None:
            # A Message, which struct's tuple[Any, ...] does not show mypy; ignored, as a cast
            # would be one more call a message (here and for `ordered` below).
            into.sink((*_MESSAGE.unpack_from(records, pos + header), records[pos + fields : stop]))  # type: ignore[arg-type]
            into.last_time = max(into.last_time, _LOG_TIME.unpack_from(records, pos)[0])
        elif opcode == Opcode.MESSAGE:
            entries = store.get(channel_id)
            if entries is None:
                entries = store[channel_id] = []
            entries.append(records[pos + fields : stop])
            count += 1
            if times is not None:
                times.setdefault(channel_id, []).append(_LOG_TIME.unpack_from(records, pos)[0])
            if into.ordered is not None:
                into.ordered.append(
                    (*_MESSAGE.unpack_from(records, pos + header), records[pos + fields : stop])  # type: ignore[arg-type]
                )
        elif opcode in PARSED:
            on_record(parse_record(opcode, records[pos + header : stop]))
        pos = stop
    if count:
        into.last_time = max(into.last_time, end_time)  # the chunk's latest log_time
