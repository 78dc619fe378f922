"""One interface over the three ways a part of a recording is read (:mod:`.bags`): an indexed
MCAP file, a scanned one and a rosbags database or bag.

A reader gives a topic's raw messages with their log times, one message alone, the part's
time range and its attachments, and closes. :class:`~.bags.Part` holds one and never asks
which it is, as mcap's own ``DecoderFactory`` lets a reader decode without knowing the
encoding.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import numpy as np

from ..errors import InputFileError
from ..record.indexed import IndexedFile
from ..record.read import Contents, read_whole

Read = tuple[list[bytes], np.ndarray]  # a topic's raw messages in order, their log times [ns]


class PartReader(Protocol):
    def read(self, topics: list[str]) -> dict[str, Read]:
        """The raw messages of ``topics`` (each a topic of the part) and their log times."""
        ...

    def first(self, topic: str) -> bytes | None:
        """One raw message of ``topic``, read alone."""
        ...

    def time_range(self) -> tuple[int, int] | None:
        """The earliest and latest log time [ns]; None for a part without messages."""
        ...

    @property
    def attachments(self) -> list: ...

    def close(self) -> None: ...


class IndexedReader:
    """An MCAP file read through its message indexes (:mod:`diffobs.core.record.indexed`)."""

    def __init__(self, path: Path, file: IndexedFile) -> None:
        self.path, self.file = path, file
        self.ids = {c.topic: c.id for c in file.channels.values()}

    def read(self, topics: list[str]) -> dict[str, Read]:
        ids = {t: self.ids[t] for t in topics}
        with read_whole(self.path):
            found = self.file.messages(ids.values())
        return {t: found[i] for t, i in ids.items()}

    def first(self, topic: str) -> bytes | None:
        with read_whole(self.path):
            return self.file.first(self.ids[topic])

    def time_range(self) -> tuple[int, int] | None:
        return self.file.time_range()

    @property
    def attachments(self) -> list:
        return list(self.file.attachments)

    def close(self) -> None:
        pass


class ScannedReader:
    """An MCAP file without indexes, scanned once (:func:`diffobs.core.record.read.read_mcap`):
    the messages kept are in memory."""

    def __init__(self, contents: Contents) -> None:
        self.contents = contents
        self.ids = {c.topic: c.id for c in contents.channels.values()}

    def read(self, topics: list[str]) -> dict[str, Read]:
        assert self.contents.times is not None  # read with times=True (bags._mcap_part)
        out = {}
        for t in topics:
            i = self.ids[t]
            times = np.asarray(self.contents.times.get(i, []), dtype=np.uint64)
            out[t] = list(self.contents.messages.get(i, [])), times
        return out

    def first(self, topic: str) -> bytes | None:
        return next(iter(self.contents.messages.get(self.ids[topic], [])), None)

    def time_range(self) -> tuple[int, int] | None:
        c = self.contents
        assert c.times is not None  # read with times=True (bags._mcap_part)
        times = [t for ts in c.times.values() for t in ts]
        if c.first_time is not None:
            times += [c.first_time, c.last_time]
        return (min(times), max(times)) if times else None

    @property
    def attachments(self) -> list:
        return list(self.contents.attachments)

    def close(self) -> None:
        pass


class RosbagsReader:
    """A sqlite3 database or a ROS 1 bag, through an open ``rosbags`` reader."""

    def __init__(self, path: Path, reader) -> None:
        self.path, self.reader = path, reader

    def _messages(self, topic: str):
        chosen = [c for c in self.reader.connections if c.topic == topic]
        try:
            for _, timestamp, raw in self.reader.messages(connections=chosen):
                yield timestamp, bytes(raw)
        except Exception as exc:  # the library's reader errors, and sqlite's
            raise InputFileError(
                str(self.path), f"{topic}: cannot read its messages ({exc})"
            ) from None

    def read(self, topics: list[str]) -> dict[str, Read]:
        out = {}
        for topic in topics:
            data, times = [], []
            for timestamp, raw in self._messages(topic):
                data.append(raw)
                times.append(timestamp)
            out[topic] = data, np.asarray(times, dtype=np.int64)
        return out

    def first(self, topic: str) -> bytes | None:
        return next((raw for _, raw in self._messages(topic)), None)

    def time_range(self) -> tuple[int, int] | None:
        r = self.reader
        if r.message_count == 0:
            return None
        return r.start_time, r.end_time - (r.end_time > r.start_time)

    @property
    def attachments(self) -> list:
        return []

    def close(self) -> None:
        self.reader.close()  # rosbags' readers hold the file open
