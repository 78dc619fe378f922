"""Read a diffobs run back from its MCAP file: metadata, channel counts and signal arrays.

The file is read front to back once with chunk CRCs checked, so the same code reads a whole
file and the ``.part`` of a killed run: a file that ends early (no summary section, a last
chunk cut short) yields every message up to its last complete chunk and says where it was
cut; a chunk whose CRC does not match, or that does not decompress, is a corrupt file.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import zstandard
from diffobs.core import InputFileError
from mcap.exceptions import McapError
from mcap.records import Attachment, Channel, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader

MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass
class RunFile:
    """One run's MCAP: ``spec``, ``provenance``, ``summary`` (dicts) and per-topic arrays."""

    path: Path
    spec: dict
    provenance: dict[str, str]
    summary: dict
    spec_record: dict[str, str]
    counts: dict[str, int]
    library: str
    source_text: str  # the spec files as written (the attachments, extends first)
    fields: dict[str, list[str]]  # topic → the fields its schema declares
    truncated: str | None = None  # where and how the file ends early, None if whole
    raw: dict[str, list[bytes]] = field(default_factory=dict, repr=False)
    _cache: dict[str, dict[str, np.ndarray]] = field(default_factory=dict, repr=False)

    def has(self, topic: str, field: str | None = None) -> bool:
        """Whether the run logged ``topic`` (and, if given, that field of it)."""
        return topic in self.counts and (field is None or field in self.fields.get(topic, []))

    @property
    def name(self) -> str:
        return self.spec.get("name", self.path.stem)

    @property
    def status(self) -> str:
        return self.summary.get("status", "truncated" if self.truncated else "unknown")

    def signals(self, topic: str) -> dict[str, np.ndarray]:
        """Every field of ``topic`` as a float array over the run's log ticks."""
        if topic not in self._cache:
            if topic not in self.counts:
                raise KeyError(f"{self.path} has no channel {topic}")
            columns: dict[str, list[float]] = {}
            for data in self.raw.get(topic, []):
                for key, value in json.loads(data).items():
                    columns.setdefault(key, []).append(value)
            self._cache[topic] = {k: np.asarray(v, dtype=float) for k, v in columns.items()}
        return self._cache[topic]


@dataclass
class _Contents:
    header: Header | None = None
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: dict[int, list[bytes]] = field(default_factory=dict)
    last_time: int = 0
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: list[Attachment] = field(default_factory=list)
    complete: bool = False
    ordered: list[Message] | None = None  # every message in file order, when asked for


def read_contents(path: Path, keep_order: bool = False) -> tuple[_Contents, str | None]:
    """Every record of the file, and a note if it ends early; corruption is an error."""
    size = path.stat().st_size
    contents = _Contents(ordered=[] if keep_order else None)
    with open(path, "rb") as stream:
        reader = StreamReader(stream, validate_crcs=True, record_size_limit=1 << 30)
        try:
            for record in reader.records:
                _keep(contents, record)
        except CRCValidationError as exc:
            raise InputFileError(
                str(path), f"corrupt MCAP: a chunk's CRC does not match ({exc})"
            ) from None
        except zstandard.ZstdError as exc:
            raise InputFileError(
                str(path), f"corrupt MCAP: a chunk does not decompress ({exc})"
            ) from None
        except (McapError, EOFError, struct.error, ValueError, OSError) as exc:
            if contents.header is None:
                raise InputFileError(str(path), f"unreadable MCAP: {exc}") from None
            where = stream.tell()
            note = (
                f"truncated: the file ends at byte {size} inside a record; read every message "
                f"up to its last complete chunk, t = {contents.last_time / 1e9:g} s "
                f"(stopped at byte {min(where, size)})"
            )
            return contents, note
    if not contents.complete:
        return contents, (
            f"truncated: no summary section after byte {size}; read every message, "
            f"up to t = {contents.last_time / 1e9:g} s"
        )
    return contents, None


def _keep(contents: _Contents, record) -> None:
    if isinstance(record, Header):
        contents.header = record
    elif isinstance(record, Schema):
        contents.schemas[record.id] = record
    elif isinstance(record, Channel):
        contents.channels[record.id] = record
    elif isinstance(record, Message):
        contents.messages.setdefault(record.channel_id, []).append(record.data)
        if contents.ordered is not None:
            contents.ordered.append(record)
        contents.last_time = max(contents.last_time, record.log_time)
    elif isinstance(record, Metadata):
        contents.metadata[record.name] = dict(record.metadata)
    elif isinstance(record, Attachment):
        contents.attachments.append(record)
    elif isinstance(record, DataEnd | Footer):
        contents.complete = contents.complete or isinstance(record, Footer)


def open_run(path: str | Path) -> RunFile:
    """Open a run written by diffobs; a missing file, a non-MCAP or a foreign MCAP is refused."""
    path = Path(path)
    if not path.is_file():
        raise InputFileError(str(path), "no such file" if not path.exists() else "not a file")
    with open(path, "rb") as stream:
        head = stream.read(len(MCAP_MAGIC))
    if not head:
        raise InputFileError(str(path), "an empty file, not an MCAP")
    if head != MCAP_MAGIC:
        raise InputFileError(str(path), "not an MCAP file (no MCAP magic at its start)")
    contents, truncated = read_contents(path)
    metadata = contents.metadata
    library = contents.header.library if contents.header else ""
    if "diffobs.spec" not in metadata or not library.startswith("diffobs"):
        raise InputFileError(
            str(path), "an MCAP file not written by diffobs (no diffobs.spec metadata)"
        )
    counts, fields, raw = {}, {}, {}
    for channel_id, channel in contents.channels.items():
        raw[channel.topic] = contents.messages.get(channel_id, [])
        counts[channel.topic] = len(raw[channel.topic])
        schema = contents.schemas.get(channel.schema_id)
        try:
            fields[channel.topic] = list(json.loads(schema.data).get("properties", {}))
        except (AttributeError, ValueError):
            fields[channel.topic] = []
    spec_record = metadata["diffobs.spec"]
    summary_record = metadata.get("diffobs.summary", {})
    yaml_attachments = [a for a in contents.attachments if a.media_type == "application/yaml"]
    summary = json.loads(summary_record["json"]) if summary_record else {}
    if truncated and not summary:
        summary = {
            "status": "truncated",
            "t_end": contents.last_time / 1e9,
            "metrics": {},
            "checks": [],
        }
    return RunFile(
        path=path,
        spec=json.loads(spec_record.get("json", "{}")),
        provenance=metadata.get("diffobs.provenance", {}),
        summary=summary,
        spec_record=spec_record,
        counts=counts,
        library=library,
        source_text="\n".join(a.data.decode("utf-8", "replace") for a in yaml_attachments),
        fields=fields,
        truncated=truncated,
        raw=raw,
    )
