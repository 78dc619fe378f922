"""Some channels of an MCAP file, found through its message indexes: the records after each
chunk that give the offset and log time of every message of a channel in it.

:func:`~.scan.scan` walks every record of every chunk; an estimate needs three channels of a
run's eight, so this reader walks only the file's top-level records, decompresses each chunk
once (checked as :func:`~.scan.chunk_records` checks it) and cuts out the messages of the
channels asked for, their lengths read from the records at the indexed offsets all at once.
It applies only to a whole file whose every chunk has message indexes and whose channels
appear outside the chunks (in the summary, as mcap's writers repeat them); for any other
file :func:`open_indexed` returns None and the caller scans.
"""

from __future__ import annotations

import os
import struct
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
from mcap.opcode import Opcode

from .read import RareRecords
from .scan import MCAP_MAGIC, PARSED, RECORD, Corrupt, chunk_records, parse_record

_INDEX = struct.Struct("<HI")  # a MessageIndex's channel id and the byte length of its entries
_HEAD = 1 + 8 + 2 + 4 + 8 + 8  # a Message record's opcode, length, channel, sequence, times


class IndexedFile(RareRecords):
    """The file's rare records, and each channel's messages and log times on demand."""

    def __init__(self, data: bytes) -> None:
        super().__init__()
        self._data = data
        self.chunks: list[tuple[int, int, dict[int, np.ndarray]]] = []  # body, end, indexes
        self._records: dict[int, bytes] = {}  # chunk number → its records, decompressed

    def _decompress(self) -> None:
        """Every chunk's records, once, on a thread per core (zstandard, lz4 and zlib's CRC
        release the GIL)."""
        if self._records or not self.chunks:
            return
        with ThreadPoolExecutor(max_workers=min(len(self.chunks), os.cpu_count() or 1)) as pool:
            done = pool.map(
                lambda chunk: chunk_records(self._data, chunk[0], chunk[1]), self.chunks
            )
            self._records = dict(enumerate(done))

    def messages(self, channel_id: int) -> tuple[list[bytes], np.ndarray]:
        """The channel's messages in file order, and their log times [ns]."""
        self._decompress()
        out: list[bytes] = []
        times = []
        for k, (_, _, indexes) in enumerate(self.chunks):
            entries = indexes.get(channel_id)
            if entries is None or not len(entries):
                continue
            records = self._records[k]
            entries = entries[np.argsort(entries[:, 1], kind="stable")]  # file order
            starts, stops = _bounds(records, entries[:, 1], channel_id)
            out += [records[a:b] for a, b in zip(starts.tolist(), stops.tolist(), strict=True)]
            times.append(entries[:, 0])
        return out, (np.concatenate(times) if times else np.zeros(0, dtype=np.uint64))


def _bounds(records: bytes, offsets: np.ndarray, channel_id: int):
    """The data of the Message records at ``offsets``: [start, stop) of each; a record that is
    not a message of ``channel_id``, or runs past the chunk, makes the file corrupt."""
    raw = np.frombuffer(records, dtype=np.uint8)
    size = len(raw)
    if len(offsets) and int(offsets.max()) + _HEAD > size:
        raise Corrupt("a message index points past its chunk")
    at = offsets.astype(np.int64)
    if not (raw[at] == Opcode.MESSAGE).all():
        raise Corrupt("a message index points at a record that is not a message")
    shifts = np.arange(8, dtype=np.uint64) * np.uint64(8)
    lengths = (raw[at[:, None] + 1 + np.arange(8)].astype(np.uint64) << shifts).sum(axis=1)
    channels = raw[at + 9].astype(np.int64) | (raw[at + 10].astype(np.int64) << 8)
    if not (channels == channel_id).all():
        raise Corrupt("a message index points at another channel's message")
    stops = at + 9 + lengths.astype(np.int64)
    if len(stops) and (stops.max() > size or (lengths < _HEAD - 9).any()):
        raise Corrupt("a message record runs past its chunk")
    return at + _HEAD, stops


def open_indexed(path: str | Path) -> IndexedFile | None:
    """The file read through its indexes, or None if it cannot be (see the module's text)."""
    data = Path(path).read_bytes()
    if not data.startswith(MCAP_MAGIC):
        return None
    found = IndexedFile(data)
    pos, size = len(MCAP_MAGIC), len(data)
    while pos < size:
        if pos + RECORD.size > size:
            return None
        opcode, length = RECORD.unpack_from(data, pos)
        body, end = pos + RECORD.size, pos + RECORD.size + length
        if end > size:
            return None
        if opcode == Opcode.CHUNK:
            found.chunks.append((body, end, {}))
        elif opcode == Opcode.MESSAGE_INDEX:
            if not found.chunks or length < _INDEX.size:
                return None
            channel_id, entries_length = _INDEX.unpack_from(data, body)
            if _INDEX.size + entries_length > length or entries_length % 16:
                return None
            entries = np.frombuffer(data, np.uint64, entries_length // 8, body + _INDEX.size)
            found.chunks[-1][2][channel_id] = entries.reshape(-1, 2)
        elif opcode == Opcode.MESSAGE:
            return None  # a message outside chunks: no index covers it
        elif opcode in PARSED:
            found.keep(parse_record(opcode, data[body:end]))
            if opcode == Opcode.FOOTER:
                break
        pos = end
    else:
        return None  # no footer: a cut file, which the scanner reads as far as it goes
    if any(not indexes for _, _, indexes in found.chunks) or not found.channels:
        return None
    return found
