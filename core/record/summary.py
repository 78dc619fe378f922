"""What a file holds, without its messages: its rare records and each channel's count.

``diffobs info`` prints a run's metadata and how many messages each channel holds; reading
every message for that makes its memory grow with the run's length. :func:`file_summary`
walks the file's top-level records once: the header, metadata and attachments as they come,
each chunk checked (its CRC and its decompression, one chunk in memory at a time, the
messages never cut apart), and from the summary section the schemas, the channels and the
Statistics record's count of each channel. A file without them (cut short, no summary, no
statistics, a message outside the chunks) is counted by :func:`~.read.read_mcap` keeping no
message, which also says where a cut file ends.
"""

from __future__ import annotations

import io
import os
import struct
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Statistics

from .read import Contents, check_mcap_file, read_mcap, read_whole
from .scan import (
    MCAP_MAGIC,
    PARSED,
    RECORD,
    Truncated,
    chunk_records,
    has_magic,
    parse_record,
    top_records,
)


def file_summary(path: str | Path) -> tuple[Contents, str | None]:
    """The file's rare records and channel counts (``contents.count(channel_id)``), no
    message kept; a note if it ends early, as :func:`~.read.read_mcap` gives; a chunk that
    fails its CRC or does not decompress is a corrupt file (exit 2)."""
    path = Path(path)
    check_mcap_file(path)
    with read_whole(path):
        contents = _from_statistics(path)
    if contents is not None:
        return contents, None
    return read_mcap(path, wanted=lambda *_: False)


def _from_statistics(path: Path) -> Contents | None:
    """The walk of the module's text; None where the file has no whole summary to read."""
    contents = Contents(ordered=False)
    statistics = None
    with open(path, "rb") as stream:
        if not has_magic(stream):
            return None
        try:
            for opcode, length in top_records(stream):
                if opcode == Opcode.CHUNK:
                    chunk_records(stream.read(length), 0, length)  # checked, then let go
                elif opcode == Opcode.MESSAGE:
                    return None
                elif opcode == Opcode.STATISTICS:
                    statistics = Statistics.read(ReadDataStream(io.BytesIO(stream.read(length))))
                elif opcode in PARSED:
                    contents.keep(parse_record(opcode, stream.read(length)))
                    if opcode == Opcode.FOOTER:
                        break
            else:
                return None  # no footer
        except Truncated:
            return None
    if statistics is None or not contents.channels or contents.header is None:
        return None
    counts = statistics.channel_message_counts
    if any(channel_id not in contents.channels for channel_id in counts):
        return None
    contents.skipped = {channel_id: counts.get(channel_id, 0) for channel_id in contents.channels}
    contents.last_time = statistics.message_end_time
    contents.complete = True
    return contents


_FOOTER = struct.Struct("<BQQQI")  # the Footer record: opcode, length, summary start,
# summary offset start, summary CRC; then the closing magic


def channel_counts(path: str | Path) -> dict[int, int] | None:
    """Each channel's message count from the Statistics record of the file's summary section,
    reached from its footer (nothing else is read); None for a file without one (cut short,
    no summary, no statistics). A reader sizes its arrays with it, and checks nothing by it."""
    try:
        with open(path, "rb") as stream:
            size = os.fstat(stream.fileno()).st_size
            at = size - len(MCAP_MAGIC) - _FOOTER.size
            if at < len(MCAP_MAGIC):
                return None
            stream.seek(at)
            tail = stream.read(_FOOTER.size + len(MCAP_MAGIC))
            opcode, length, start, offsets, _ = _FOOTER.unpack_from(tail)
            if opcode != Opcode.FOOTER or tail[_FOOTER.size :] != MCAP_MAGIC or not start:
                return None
            stop = offsets or at
            if not len(MCAP_MAGIC) <= start <= stop <= at:
                return None
            stream.seek(start)
            section = stream.read(stop - start)
    except OSError:
        return None
    pos = 0
    while pos + RECORD.size <= len(section):
        opcode, length = RECORD.unpack_from(section, pos)
        body = pos + RECORD.size
        if body + length > len(section):
            return None
        if opcode == Opcode.STATISTICS:
            try:
                record = Statistics.read(ReadDataStream(io.BytesIO(section[body : body + length])))
            except (ValueError, struct.error, EOFError):
                return None
            return dict(record.channel_message_counts)
        pos = body + length
    return None
