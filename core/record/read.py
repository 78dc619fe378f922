"""Open any MCAP file for reading: the file checks, every record (:mod:`.scan`), and a note
when it ends early.

The reports read runs with it, and ``diffobs estimate`` reads recordings (a diffobs run or
another tool's log). A file that ends early (no summary section, a last chunk cut short)
yields every message up to its last complete chunk and says where it was cut; a chunk whose
CRC does not match, or that does not decompress, is a corrupt file (exit 2).
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from mcap.exceptions import McapError
from mcap.records import Attachment, Channel, Header, Metadata, Schema

from ..errors import InputFileError
from .scan import MCAP_MAGIC, Corrupt, Scan, Truncated, scan


def corrupt_file(path: str | Path, exc: Corrupt) -> InputFileError:
    """The one-line error of a file with a corrupt chunk (exit 2)."""
    return InputFileError(str(path), f"corrupt MCAP: {exc}")


@contextmanager
def read_whole(path: str | Path) -> Iterator[None]:
    """Reading ``path`` inside: a corrupt chunk is :func:`corrupt_file`'s error."""
    try:
        yield
    except Corrupt as exc:
        raise corrupt_file(path, exc) from None


class RareRecords:
    """The rare records of a file, as read: header, schemas, channels, metadata, attachments."""

    def __init__(self) -> None:
        self.header: Header | None = None
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.metadata: dict[str, dict[str, str]] = {}
        self.attachments: list[Attachment] = []

    def keep(self, record) -> None:
        if isinstance(record, Header):
            self.header = record
        elif isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            self.channels[record.id] = record
        elif isinstance(record, Metadata):
            self.metadata[record.name] = dict(record.metadata)
        elif isinstance(record, Attachment):
            self.attachments.append(record)


class Contents(Scan, RareRecords):
    """What :func:`~.scan.scan` reads (messages per channel, their log times and file order
    if asked) and the rare records kept; with ``wanted``, only the messages of the channels
    it accepts (given the channel and its schema) are kept, the others counted."""

    def __init__(self, ordered: bool, times: bool = False, wanted=None) -> None:
        Scan.__init__(self, ordered, times)
        RareRecords.__init__(self)
        self._wanted = wanted

    def keep(self, record) -> None:
        super().keep(record)
        if self._wanted is not None and isinstance(record, Channel):
            if not self._wanted(record, self.schemas.get(record.schema_id)):
                self.skip.add(record.id)

    def count(self, channel_id: int) -> int:
        return len(self.messages.get(channel_id, ())) + self.skipped.get(channel_id, 0)


def check_mcap_file(path: Path) -> None:
    """Refuse, in one line, a path that is not a readable file starting with the MCAP magic."""
    if not path.is_file():
        raise InputFileError(str(path), "no such file" if not path.exists() else "not a file")
    try:
        with open(path, "rb") as stream:
            head = stream.read(len(MCAP_MAGIC))
    except OSError as exc:
        raise InputFileError(str(path), f"cannot read it ({exc.strerror or exc})") from None
    if not head:
        raise InputFileError(str(path), "an empty file, not an MCAP")
    if head != MCAP_MAGIC:
        raise InputFileError(str(path), "not an MCAP file (no MCAP magic at its start)")


def read_mcap(
    path: str | Path,
    keep_order: bool = False,
    times: bool = False,
    wanted=None,
    sink=None,
    on_record=None,
    on_chunk=None,
) -> tuple[Contents, str | None]:
    """Every record of the file, and a note if it ends early; corruption is an error.

    With ``keep_order``, ``ordered`` holds every message as ``(channel_id, sequence,
    log_time, publish_time, data)`` in file order; with ``times``, ``times`` holds each
    channel's log times beside ``messages``; ``wanted`` as for :class:`Contents`. With
    ``sink``, each message goes to ``sink(message)`` as it is read and is kept nowhere (a
    copy streams); ``on_record`` sees each rare record after it is kept, and
    ``on_chunk(contents)`` runs after each chunk, its messages in ``contents.messages`` (it
    may empty those lists: a reader that keeps columns, not bytes, holds one chunk's)."""
    path = Path(path)
    check_mcap_file(path)
    size = path.stat().st_size
    contents = Contents(ordered=keep_order, times=times, wanted=wanted)
    contents.sink = sink
    if on_chunk is not None:
        contents.on_chunk = lambda: on_chunk(contents)

    def keep(record) -> None:
        contents.keep(record)
        if on_record is not None:
            on_record(record)

    try:
        scan(path, keep, contents)
    except Corrupt as exc:
        raise corrupt_file(path, exc) from None
    except (Truncated, McapError, EOFError, struct.error, ValueError, OSError) as exc:
        if contents.header is None:
            raise InputFileError(str(path), f"unreadable MCAP: {exc}") from None
        return contents, (
            f"truncated: the file ends at byte {size} inside a record; read every message "
            f"up to its last complete chunk, t = {contents.last_time / 1e9:g} s "
            f"(stopped at byte {exc.at if isinstance(exc, Truncated) else size})"
        )
    if not contents.complete:
        return contents, (
            f"truncated: the file ends at byte {size}, after its last complete chunk, with no "
            f"summary section; read every message, up to t = {contents.last_time / 1e9:g} s"
        )
    return contents, None
