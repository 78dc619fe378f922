"""A recording to estimate over, in any form :mod:`.bags` opens, its files joined into one
stream per topic and its topics listed by type.

Two kinds of message are understood: a diffobs run's own (``json`` messages of the run
contract, docs/mcap.md) and ROS's (ROS 2 ``cdr``, ROS 1 serialisation), decoded by rosbags'
generated deserialisers with the definitions the file carries, or, where it carries none
(ROS 2 bags before Iron), with rosbags' standard definitions of the type (said in a note).
A topic named on the command line that the recording lacks, or whose type cannot be used,
is refused in one line that lists what the recording has.

A split bag's files are read in order as one stream per topic; where a topic's next file
starts before the last one ends (an overlap), or long after it (a gap), a warning names both
files, and an overlap's messages are taken in log-time order, a message repeated in both
files once.
"""

from __future__ import annotations

import hashlib
import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import orjson

from ..errors import InputFileError
from .bags import Bag, Connection, Wanted, open_bag
from .series import GAP_PERIODS


@dataclass(frozen=True)
class Topic:
    name: str
    type: str  # "geometry_msgs/PoseStamped", or "diffobs <schema>" for the run contract
    encoding: str  # the messages' encoding: json, cdr or ros1


@dataclass
class Recording:
    path: Path
    bag: Bag
    topics: dict[str, Topic]
    warnings: list[str] = field(default_factory=list)  # gaps and overlaps between files
    notes: list[str] = field(default_factory=list)  # definitions taken from rosbags
    _connections: dict[str, Connection] = field(default_factory=dict, repr=False)
    _read: dict[str, tuple[list[bytes], np.ndarray]] = field(default_factory=dict, repr=False)
    _decoders: dict[str, object] = field(default_factory=dict, repr=False)

    def close(self) -> None:
        self.bag.close()

    def __enter__(self) -> Recording:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def truncated(self) -> str | None:
        cut = [f"{p.path.name}: {p.truncated}" for p in self.bag.parts if p.truncated]
        return "; ".join(cut) if cut else None

    @property
    def is_diffobs_run(self) -> bool:
        return any("diffobs.spec" in part.metadata for part in self.bag.parts)

    def listing(self) -> str:
        """The topics and their types, for a message naming what the recording has."""
        what = "the file" if len(self.bag.files) == 1 and not self.path.is_dir() else "the bag"
        if not self.topics:
            return f"{what} has no channels"
        shown = ", ".join(f"{t.name} ({t.type})" for t in self.topics.values())
        return f"{what} has {shown}"

    def topic(self, name: str, what: str) -> Topic:
        if name not in self.topics:
            raise InputFileError(
                str(self.path), f"no topic {name} for the {what}; {self.listing()}"
            )
        return self.topics[name]

    def load(self, topics: list[Topic]) -> None:
        """Read the raw messages of ``topics`` from every file in one pass over each."""
        wanted = [t.name for t in topics if t.name not in self._read]
        if not wanted:
            return
        pieces: dict[str, list[tuple[Path, list[bytes], np.ndarray]]] = {t: [] for t in wanted}
        for part in self.bag.parts:
            here = [t for t in wanted if t in part.connections]
            for name, (data, times) in part.read(here).items():
                pieces[name].append((part.path, data, times))
        for name, found in pieces.items():
            self._read[name] = self._joined(name, found)

    def _joined(self, topic: str, pieces) -> tuple[list[bytes], np.ndarray]:
        pieces = [p for p in pieces if len(p[2])]
        if len(pieces) <= 1:
            return (pieces[0][1], pieces[0][2]) if pieces else ([], np.zeros(0, np.int64))
        data = [m for _, d, _ in pieces for m in d]
        times = np.concatenate([t for _, _, t in pieces])
        overlap = False
        for (a, _, ta), (b, _, tb) in zip(pieces, pieces[1:], strict=False):
            step = np.median(np.diff(ta)) if len(ta) > 1 else 0
            if tb[0] <= ta[-1]:
                overlap = True
                self.warnings.append(
                    f"{topic}: {b.name} starts at t = {tb[0] / 1e9:.9f} s, before "
                    f"{a.name} ends (t = {ta[-1] / 1e9:.9f} s): the files overlap; their "
                    "messages are taken in log-time order"
                )
            elif step and tb[0] - ta[-1] > GAP_PERIODS * step:
                self.warnings.append(
                    f"{topic}: no message for {(tb[0] - ta[-1]) / 1e9:.6g} s between "
                    f"{a.name} (ends t = {ta[-1] / 1e9:.9f} s) and {b.name} (starts t = "
                    f"{tb[0] / 1e9:.9f} s)"
                )
        if overlap:
            order = np.argsort(times, kind="stable")
            times = times[order]
            data = [data[i] for i in order]
            keep = [0, *(i for i in range(1, len(data))
                         if times[i] != times[i - 1] or data[i] != data[i - 1])]  # fmt: skip
            times, data = times[keep], [data[i] for i in keep]
        return data, times

    def _raw(self, topic: Topic) -> tuple[list[bytes], np.ndarray]:
        self.load([topic])
        return self._read[topic.name]

    def log_times(self, topic: Topic) -> np.ndarray:
        return self._raw(topic)[1].astype(np.int64)

    def first_message(self, topic: Topic):
        """One message of ``topic`` decoded (None if it has none), without reading the rest:
        what a topic's messages hold, for ``diffobs info`` and the choice of topics."""
        if topic.name in self._read:
            data = self._read[topic.name][0][:1]
        else:
            found = (p.first(topic.name) for p in self.bag.parts if topic.name in p.connections)
            data = [d for d in found if d is not None][:1]
        return self._decoded(topic, data)[0] if data else None

    def messages(self, topic: Topic) -> list:
        """Every message of ``topic`` decoded: dicts for JSON, message objects for ROS."""
        return self._decoded(topic, self._raw(topic)[0])

    def _decoded(self, topic: Topic, data: list[bytes]) -> list:
        """The raw messages ``data`` of ``topic`` decoded (bad data: one line, exit 2)."""
        try:
            if topic.encoding == "json":
                return orjson.loads(b"[" + b",".join(data) + b"]")
            if topic.encoding in ("cdr", "ros1"):
                decode = self._decoder(topic)
                return [decode(message) for message in data]
        except InputFileError:
            raise
        except Exception as exc:  # a broken message or definition, whatever the decoder raised
            raise InputFileError(
                str(self.path), f"{topic.name}: a {topic.type} message does not decode ({exc})"
            ) from None
        raise InputFileError(
            str(self.path),
            f"{topic.name}: messages encoded as {topic.encoding!r} cannot be read "
            "(json of a diffobs run, ROS 2 cdr, or ROS 1)",
        )

    def _decoder(self, topic: Topic):
        decode = self._decoders.get(topic.name)
        if decode is None:
            decode = self._decoders[topic.name] = _ros_decoder(
                self, self._connections[topic.name], topic
            )
        return decode


def _ros_decoder(rec: Recording, connection: Connection, topic: Topic):
    """A function of one raw message: rosbags' deserialiser of the connection's type, built
    from the definition the file carries, else from rosbags' standard one."""
    from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore

    ros1 = topic.encoding == "ros1"
    msgtype = connection.type
    if connection.definition is not None:
        kind, text = connection.definition
        store = get_typestore(Stores.EMPTY)
        try:
            types = (
                get_types_from_idl(text) if kind == "ros2idl" else get_types_from_msg(text, msgtype)
            )
            store.register(types)
        except Exception as exc:  # the library's parse errors of a definition
            raise InputFileError(
                str(rec.path), f"{topic.name}: its definition of {msgtype} does not parse ({exc})"
            ) from None
    else:
        store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
        if msgtype not in store.fielddefs:
            raise InputFileError(
                str(rec.path),
                f"{topic.name}: the file carries no definition of {msgtype} (ROS 2 bags before "
                "Iron carry none), and it is not a standard type: record it with a newer "
                "rosbag2, or convert it with the package's definitions (rosbags-convert)",
            )
        rec.notes.append(
            f"{topic.name}: the file carries no definition of {msgtype} (ROS 2 bags "
            f"before Iron carry none); decoded with rosbags' standard one "
            f"({'ROS 1 Noetic' if ros1 else 'ROS 2 Humble'})"
        )
    if ros1:
        return lambda raw: store.deserialize_ros1(raw, msgtype)
    return lambda raw: store.deserialize_cdr(raw, msgtype)


class Digest(threading.Thread):
    """The SHA-256 of a recording's files as given, in order (of the file itself for a single
    file), read a block at a time on a thread of its own: hashlib releases the GIL, so the
    hash of a large bag runs while the estimate loads and decodes (docs/performance.md)."""

    def __init__(self, files: list[Path]) -> None:
        super().__init__(name="recording-sha256", daemon=True)
        self.files = list(files)
        self._value: str | None = None
        self._error: OSError | None = None
        self.start()

    def run(self) -> None:
        digest = hashlib.sha256()
        try:
            for path in self.files:
                with open(path, "rb") as stream:
                    while block := stream.read(1 << 20):
                        digest.update(block)
        except OSError as exc:
            self._error = exc
            return
        self._value = digest.hexdigest()

    def result(self) -> str:
        self.join()
        if self._error is not None:
            raise InputFileError(
                str(self._error.filename), f"cannot read it ({self._error.strerror})"
            )
        return self._value  # type: ignore[return-value]  # set unless the read failed


def ros_type(schema_name: str) -> str:
    """``geometry_msgs/msg/PoseStamped`` → ``geometry_msgs/PoseStamped`` (either spelling)."""
    package, _, rest = schema_name.partition("/")
    return f"{package}/{rest.rpartition('/')[2]}" if rest else schema_name


def open_recording(path: str | Path, wanted: Wanted = None) -> Recording:
    """Open ``path``, in any form :func:`~.bags.open_bag` reads (bad input: exit 2); the
    caller closes it (:meth:`Recording.close`), or uses it in a ``with``."""
    bag = open_bag(path, wanted)
    try:
        return _recording(Path(path), bag)
    except BaseException:
        bag.close()
        raise


def _recording(path: Path, bag: Bag) -> Recording:
    diffobs = any("diffobs.spec" in part.metadata for part in bag.parts)
    topics: dict[str, Topic] = {}
    connections: dict[str, Connection] = {}
    for part in bag.parts:
        for name, c in part.connections.items():
            if c.encoding == "json":
                kind = f"diffobs {c.type}" if diffobs else c.type
            else:
                kind = ros_type(c.type) if c.type else "no schema"
            known = topics.get(name)
            if known is not None and known.type != kind:
                raise InputFileError(
                    str(path), f"{name} is {known.type} in one file and {kind} in {part.path.name}"
                )
            topics.setdefault(name, Topic(name, kind, c.encoding))
            if name not in connections or connections[name].definition is None:
                connections[name] = c
    return Recording(path, bag, topics, _connections=connections)
