"""The forms a robot's log comes in, each opened as a list of parts read in order.

- one MCAP file (a diffobs run, another tool's log, or one file of a rosbag2 bag): read by
  :mod:`diffobs.core.record.indexed` through its message indexes, else by
  :mod:`diffobs.core.record.scan`, one record at a time;
- a rosbag2 directory (what ``ros2 bag record`` writes): its ``metadata.yaml`` names the
  storage (mcap or sqlite3), the files in order (a split bag: ``--max-bag-size``,
  ``--max-bag-duration``) and the compression (``file``: each file zstd-compressed whole,
  decompressed here to a temporary file a block at a time; ``message``: each message's
  data zstd-compressed, decompressed as it is read);
- a sqlite3 file (``.db3``, ROS 2's storage before Iron) and a ROS 1 ``.bag``: read by the
  ``rosbags`` library (no ROS installation), a topic's messages from its index or query.

Each part lists its connections (topic, ROS type, encoding, message definition) and reads
the raw messages of some topics with their log times; :mod:`.recording` joins the parts into
one recording and decodes. No form is read whole into memory.
"""

from __future__ import annotations

import contextlib
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
import zstandard

from ..errors import InputFileError
from ..record.indexed import IndexedFile, open_indexed
from ..record.read import Contents, check_mcap_file, read_mcap
from ..record.scan import MCAP_MAGIC
from .part_readers import IndexedReader, PartReader, Read, RosbagsReader, ScannedReader

Wanted = Callable[[str, str], bool] | None  # (message encoding, type name) → keep its messages
SQLITE_MAGIC = b"SQLite format 3\x00"
ROS1_MAGIC = b"#ROSBAG V2.0\n"
ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"


@dataclass(frozen=True)
class Connection:
    """One topic of a part, as its file declares it."""

    topic: str
    type: str  # as the file names it: nav_msgs/msg/Odometry, or a diffobs schema's name
    encoding: str  # json (a diffobs run), cdr (ROS 2) or ros1
    definition: tuple[str, str] | None  # (ros2msg | ros2idl | ros1msg, text), None if absent
    count: int | None  # messages, where the file's index tells it without reading them


@dataclass
class Part:
    """One file of a recording: its connections, and the raw messages of some topics."""

    path: Path
    connections: dict[str, Connection]
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    truncated: str | None = None  # how a cut MCAP ends (the messages up to the cut are read)
    library: str = ""  # the MCAP header's library and profile
    profile: str = ""
    _reader: PartReader = field(repr=False, kw_only=True)
    _decompress_messages: bool = False

    def read(self, topics: list[str]) -> dict[str, Read]:
        """The raw messages of ``topics`` (each a topic this part has) and their log times."""
        out = self._reader.read(topics)
        if self._decompress_messages:
            out = {t: (_unzstd(self.path, t, data), times) for t, (data, times) in out.items()}
        return {t: (data, np.asarray(times, dtype=np.int64)) for t, (data, times) in out.items()}

    def first(self, topic: str) -> bytes | None:
        """One raw message of ``topic`` (a topic this part has), read alone: what its
        messages hold, without reading them all."""
        data = self._reader.first(topic)
        if data is not None and self._decompress_messages:
            data = _unzstd(self.path, topic, [data])[0]
        return data

    @property
    def attachments(self) -> list:
        """The MCAP file's attachments (none for the other forms)."""
        return self._reader.attachments

    def close(self) -> None:
        self._reader.close()

    def time_range(self) -> tuple[int, int] | None:
        """The earliest and latest log time [ns], from the indexes where there are some."""
        return self._reader.time_range()


@dataclass
class Bag:
    """A recording as given: its form, its parts in order, and what it says of itself."""

    path: Path
    form: str  # "MCAP file", "rosbag2 directory", "sqlite3 file", "ROS 1 bag"
    storage: str  # mcap | sqlite3 | rosbag1
    parts: list[Part]
    compression: str = "none"  # as metadata.yaml gives it: "zstd, file", "zstd, message"
    files: list[Path] = field(default_factory=list)  # as given (before any decompression)
    _stack: contextlib.ExitStack = field(default_factory=contextlib.ExitStack, repr=False)

    def close(self) -> None:
        for part in self.parts:
            part.close()
        self._stack.close()


def open_bag(path: str | Path, wanted: Wanted = None) -> Bag:
    """``path`` opened in whichever form it is (bad input: one line, exit 2). ``wanted``
    (a message encoding and type name → whether its messages may be read) spares memory
    where a file must be scanned whole; None: every topic."""
    path = Path(path)
    if path.is_dir():
        return _directory(path, wanted)
    if not path.exists():
        raise InputFileError(str(path), "no such file or directory")
    head = _head(path)
    if head.startswith(SQLITE_MAGIC):
        return Bag(path, "sqlite3 file", "sqlite3", [_rosbags_part(path, ros1=False)],
                   files=[path])  # fmt: skip
    if head.startswith(ROS1_MAGIC):
        return Bag(path, "ROS 1 bag", "rosbag1", [_rosbags_part(path, ros1=True)], files=[path])
    if path.suffix == ".db3" and head:
        raise InputFileError(str(path), "not a sqlite3 bag (no SQLite header at its start)")
    if path.suffix == ".bag" and head:
        raise InputFileError(str(path), "not a ROS 1 bag (no '#ROSBAG V2.0' at its start)")
    check_mcap_file(path)  # names what is wrong with it, if anything
    return Bag(path, "MCAP file", "mcap", [_mcap_part(path, wanted)], files=[path])


def _head(path: Path) -> bytes:
    try:
        with open(path, "rb") as stream:
            return stream.read(len(SQLITE_MAGIC))
    except OSError as exc:
        raise InputFileError(str(path), f"cannot read it ({exc.strerror or exc})") from None


def _mcap_part(path: Path, wanted: Wanted, decompress_messages: bool = False) -> Part:
    """An MCAP file, through its indexes, else scanned (keeping the messages of the channels
    ``wanted`` accepts: an unindexed file is read once)."""
    indexed = open_indexed(path)
    truncated = None
    reader: IndexedFile | Contents
    if indexed is None:
        accept = None if wanted is None else (
            lambda channel, schema: wanted(channel.message_encoding, schema.name if schema else "")
        )  # fmt: skip
        reader, truncated = read_mcap(path, times=True, wanted=accept)
        part_reader: PartReader = ScannedReader(reader)
    else:
        reader, part_reader = indexed, IndexedReader(path, indexed)
    connections = {}
    for channel in sorted(reader.channels.values(), key=lambda c: c.id):
        if channel.topic in connections:
            raise InputFileError(
                str(path),
                f"two channels on {channel.topic}: the file holds two streams of one topic "
                "(a merged file?); split it, e.g. with `mcap filter`",
            )
        schema = reader.schemas.get(channel.schema_id)
        definition = None
        if schema is not None and schema.encoding in ("ros2msg", "ros2idl") and schema.data:
            definition = (schema.encoding, schema.data.decode(errors="replace"))
        count = reader.count(channel.id)
        connections[channel.topic] = Connection(
            channel.topic, schema.name if schema else "", channel.message_encoding, definition,
            count,
        )  # fmt: skip
    header = reader.header
    return Part(
        path, connections, reader.metadata, truncated,
        header.library if header else "", header.profile if header else "",
        _reader=part_reader, _decompress_messages=decompress_messages,
    )  # fmt: skip


def _rosbags_part(path: Path, ros1: bool, decompress_messages: bool = False) -> Part:
    """A sqlite3 or ROS 1 file, opened with rosbags."""
    if ros1:
        from rosbags.rosbag1 import Reader
    else:
        from rosbags.rosbag2 import Reader  # type: ignore[assignment]  # as rosbag1's
    what = "ROS 1 bag" if ros1 else "sqlite3 bag"
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:  # the library's errors, sqlite's (apsw) for a broken database
        raise InputFileError(str(path), f"not a readable {what} ({exc})") from None
    connections: dict[str, Connection] = {}
    for c in reader.connections:
        known = connections.get(c.topic)
        if known is not None and known.type != c.msgtype:
            raise InputFileError(
                str(path), f"{c.topic} holds two types, {known.type} and {c.msgtype}"
            )
        definition = None
        if c.msgdef.data.strip():
            definition = ("ros1msg" if ros1 else f"ros2{c.msgdef.format.name.lower()}",
                          c.msgdef.data)  # fmt: skip
        count = c.msgcount + (known.count if known else 0)  # type: ignore[operator]  # a bag's: int
        connections[c.topic] = Connection(
            c.topic, c.msgtype, "ros1" if ros1 else _serialization(c), definition, count
        )
    return Part(
        path, connections, _reader=RosbagsReader(path, reader),
        _decompress_messages=decompress_messages,
    )  # fmt: skip


def _serialization(connection) -> str:
    return getattr(connection.ext, "serialization_format", "cdr") or "cdr"


def _unzstd(path: Path, topic: str, data: list[bytes]) -> list[bytes]:
    """Messages of a bag compressed per message (rosbag2's ``compression_mode: message``)."""
    decompressor = zstandard.ZstdDecompressor()
    try:
        return [decompressor.decompress(d) for d in data]
    except zstandard.ZstdError as exc:
        raise InputFileError(
            str(path), f"{topic}: a message does not decompress as zstd ({exc})"
        ) from None


def _directory(path: Path, wanted: Wanted) -> Bag:
    """A rosbag2 directory, by its metadata.yaml (rosbag2's own format, versions 1 to 9)."""
    metadata_file = path / "metadata.yaml"
    if not metadata_file.is_file():
        raise InputFileError(
            str(path),
            "a directory without metadata.yaml, so not a rosbag2 bag; give the bag's directory "
            "(the one `ros2 bag record` wrote), or one of its .mcap or .db3 files",
        )
    try:
        meta = yaml.safe_load(metadata_file.read_text(encoding="utf-8"))
        info = meta["rosbag2_bagfile_information"]
        storage = str(info["storage_identifier"])
        files = [str(f) for f in info["relative_file_paths"]]
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise InputFileError(str(metadata_file), f"cannot read it ({exc})") from None
    except (KeyError, TypeError):
        raise InputFileError(
            str(metadata_file),
            "not a rosbag2 metadata file: it needs rosbag2_bagfile_information with "
            "storage_identifier and relative_file_paths",
        ) from None
    if storage not in ("mcap", "sqlite3"):
        raise InputFileError(
            str(metadata_file), f"storage_identifier {storage!r} cannot be read (mcap, sqlite3)"
        )
    mode = str(info.get("compression_mode") or "none").lower()
    fmt = str(info.get("compression_format") or "")
    if mode not in ("", "none", "file", "message"):
        raise InputFileError(
            str(metadata_file), f"compression_mode {mode!r} is not rosbag2's (none, file, message)"
        )
    if mode in ("file", "message") and fmt != "zstd":
        raise InputFileError(
            str(metadata_file), f"compression_format {fmt!r} cannot be read (rosbag2 writes zstd)"
        )
    if not files:
        raise InputFileError(str(metadata_file), "relative_file_paths lists no file")
    bag = Bag(path, "rosbag2 directory", storage, [],
              f"{fmt}, {mode}" if mode in ("file", "message") else "none")  # fmt: skip
    try:
        for name in files:
            file = path / Path(name).name
            if not file.is_file():
                raise InputFileError(
                    str(metadata_file), f"relative_file_paths names {name}, which is not in {path}"
                )
            bag.files.append(file)
            if mode == "file":
                file = _decompressed(file, bag._stack)
            if storage == "mcap":
                if _head(file)[: len(MCAP_MAGIC)] != MCAP_MAGIC:
                    check_mcap_file(file)
                bag.parts.append(_mcap_part(file, wanted, decompress_messages=mode == "message"))
            else:
                bag.parts.append(_rosbags_part(file, False, decompress_messages=mode == "message"))
    except BaseException:
        bag.close()
        raise
    return bag


def _decompressed(file: Path, stack: contextlib.ExitStack) -> Path:
    """A file of a bag compressed whole, decompressed (a block at a time) to a temporary
    file that lives as long as the bag is open."""
    if _head(file)[:4] != ZSTD_MAGIC:
        raise InputFileError(str(file), "the bag's files are compressed (zstd), this one is not")
    folder = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="diffobs-bag-")))
    out = folder / file.with_suffix("").name
    try:
        with open(file, "rb") as source, open(out, "wb") as target:
            zstandard.ZstdDecompressor().copy_stream(source, target)
    except zstandard.ZstdError as exc:
        raise InputFileError(str(file), f"does not decompress as zstd ({exc})") from None
    return out
