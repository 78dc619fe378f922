"""A recording to estimate over: any MCAP file, read once, its topics listed by type.

Two kinds of channel are understood: a diffobs run's own (``json`` messages of the run
contract, docs/mcap.md) and ROS 2's (``cdr`` messages with ``ros2msg`` schemas), decoded
with mcap-ros2-support. A topic named on the command line that the file lacks, or whose
type cannot be used, is refused in one line that lists what the file has.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import orjson

from ..errors import InputFileError
from ..record.indexed import IndexedFile, open_indexed
from ..record.read import Contents, check_mcap_file, read_mcap
from ..record.scan import Corrupt


@dataclass(frozen=True)
class Topic:
    name: str
    channel_id: int
    type: str  # "geometry_msgs/PoseStamped", or "diffobs <schema>" for the run contract
    encoding: str  # the channel's message encoding: json, cdr, …


@dataclass
class Recording:
    path: Path
    contents: Contents | IndexedFile
    truncated: str | None
    topics: dict[str, Topic]
    _decoders: dict[int, object] = field(default_factory=dict, repr=False)
    _read: dict[int, tuple[list[bytes], np.ndarray]] = field(default_factory=dict, repr=False)

    def _channel(self, channel_id: int) -> tuple[list[bytes], np.ndarray]:
        """A channel's messages and log times [ns], read once."""
        if channel_id not in self._read:
            if isinstance(self.contents, IndexedFile):
                try:
                    self._read[channel_id] = self.contents.messages(channel_id)
                except Corrupt as exc:
                    raise InputFileError(str(self.path), f"corrupt MCAP: {exc}") from None
            else:
                times = self.contents.times.get(channel_id, [])
                data = self.contents.messages.get(channel_id, [])
                self._read[channel_id] = data, np.asarray(times, dtype=np.int64)
        return self._read[channel_id]

    @property
    def is_diffobs_run(self) -> bool:
        return "diffobs.spec" in self.contents.metadata

    def sha256(self) -> str:
        digest = hashlib.sha256()
        with open(self.path, "rb") as stream:
            for block in iter(lambda: stream.read(1 << 20), b""):
                digest.update(block)
        return digest.hexdigest()

    def listing(self) -> str:
        """The topics and their types, for a message naming what the file has."""
        if not self.topics:
            return "the file has no channels"
        shown = ", ".join(f"{t.name} ({t.type})" for t in self.topics.values())
        return f"the file has {shown}"

    def topic(self, name: str, what: str) -> Topic:
        if name not in self.topics:
            raise InputFileError(
                str(self.path), f"no topic {name} for the {what}; {self.listing()}"
            )
        return self.topics[name]

    def log_times(self, topic: Topic) -> np.ndarray:
        return self._channel(topic.channel_id)[1].astype(np.int64)

    def messages(self, topic: Topic) -> list:
        """Every message of ``topic`` decoded: dicts for JSON, objects for ROS 2 CDR."""
        data = self._channel(topic.channel_id)[0]
        try:
            if topic.encoding == "json":
                return orjson.loads(b"[" + b",".join(data) + b"]")
            if topic.encoding == "cdr":
                decode = self._cdr_decoder(topic)
                return [decode(message) for message in data]
        except Exception as exc:  # a broken message or schema, whatever the decoder raised
            raise InputFileError(
                str(self.path), f"{topic.name}: a {topic.type} message does not decode ({exc})"
            ) from None
        raise InputFileError(
            str(self.path),
            f"{topic.name}: messages encoded as {topic.encoding!r} cannot be read "
            "(json of a diffobs run, or ROS 2 cdr)",
        )

    def _cdr_decoder(self, topic: Topic):
        decoder = self._decoders.get(topic.channel_id)
        if decoder is None:
            from mcap_ros2.decoder import DecoderFactory

            channel = self.contents.channels[topic.channel_id]
            schema = self.contents.schemas.get(channel.schema_id)
            decoder = DecoderFactory().decoder_for("cdr", schema)
            if decoder is None:
                raise InputFileError(
                    str(self.path),
                    f"{topic.name}: cdr messages without a ros2msg schema cannot be decoded",
                )
            self._decoders[topic.channel_id] = decoder
        return decoder


def ros_type(schema_name: str) -> str:
    """``geometry_msgs/msg/PoseStamped`` → ``geometry_msgs/PoseStamped`` (either spelling)."""
    package, _, rest = schema_name.partition("/")
    return f"{package}/{rest.rpartition('/')[2]}" if rest else schema_name


def open_recording(path: str | Path) -> Recording:
    """Read ``path`` (any valid MCAP): through its message indexes where it has them
    (:mod:`diffobs.core.record.indexed`), else every record."""
    path = Path(path)
    check_mcap_file(path)
    contents = open_indexed(path)
    truncated = None
    if contents is None:
        contents, truncated = read_mcap(path, times=True)
    topics: dict[str, Topic] = {}
    for channel_id, channel in sorted(contents.channels.items()):
        if channel.topic in topics:
            raise InputFileError(
                str(path),
                f"two channels on {channel.topic}: the file holds two streams of one topic "
                "(a merged file?); split it, e.g. with `mcap filter`",
            )
        schema = contents.schemas.get(channel.schema_id)
        if channel.message_encoding == "json" and schema is not None:
            kind = f"diffobs {schema.name}" if "diffobs.spec" in contents.metadata else schema.name
        elif schema is not None:
            kind = ros_type(schema.name)
        else:
            kind = "no schema"
        topics[channel.topic] = Topic(channel.topic, channel_id, kind, channel.message_encoding)
    return Recording(path, contents, truncated, topics)
