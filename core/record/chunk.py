"""The byte layout of an MCAP chunk as diffobs builds it, and a chunk's compression.

The constants are mcap's ``Writer`` defaults and the record layouts of the MCAP
specification, so :class:`~diffobs.core.record.writer.FastRunWriter` writes the bytes mcap's
own Writer would.
"""

from __future__ import annotations

import struct
import threading
import zlib

import numpy as np

CHUNK_SIZE = 1024 * 1024  # mcap Writer's default chunk_size (uncompressed bytes)
ZSTD_LEVEL = 3  # zstandard.compress's default, which mcap's Writer uses

# Message record: opcode, record length, channel_id, sequence, log_time, publish_time, data
MESSAGE = struct.Struct("<BQHIQQ")
MESSAGE_HEADER = MESSAGE.size  # 31
MESSAGE_FIELDS = MESSAGE_HEADER - 9  # 22: the record length without the data
MESSAGE_DTYPE = np.dtype(  # the same header as a packed numpy record, for many at once
    [
        ("opcode", "u1"),
        ("length", "<u8"),
        ("channel_id", "<u2"),
        ("sequence", "<u4"),
        ("log_time", "<u8"),
        ("publish_time", "<u8"),
    ]
)
assert MESSAGE_DTYPE.itemsize == MESSAGE_HEADER
# Chunk record up to its data: opcode, length, start, end, uncompressed size and crc,
# compression (length-prefixed "zstd"), compressed size
CHUNK = struct.Struct("<BQQQQII4sQ")
CHUNK_FIELDS = CHUNK.size - 9
COMPRESSION = "zstd"


class Compression:
    """One finished chunk: its uncompressed bytes, compressed (with the CRC) off the main thread."""

    def __init__(self, compressor, data: bytes, background: bool) -> None:
        self.data = data
        self.compressed = b""
        self.crc = 0
        self._compressor = compressor
        self._error: BaseException | None = None
        self._thread = None
        if background:
            self._thread = threading.Thread(target=self._run, name="mcap-zstd", daemon=True)
            self._thread.start()
        else:
            self._run()

    def _run(self) -> None:
        try:
            self.compressed = self._compressor.compress(self.data)
            self.crc = zlib.crc32(self.data)
        except BaseException as exc:  # re-raised on the writing thread
            self._error = exc

    def result(self) -> tuple[bytes, int]:
        if self._thread is not None:
            self._thread.join()
        if self._error is not None:
            raise self._error
        return self.compressed, self.crc
