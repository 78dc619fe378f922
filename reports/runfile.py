"""Read a diffobs run back from its MCAP file: metadata, channel counts and signal arrays."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from diffobs.core import InputFileError
from mcap.exceptions import McapError
from mcap.reader import make_reader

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
    source_text: str  # the spec file as written (the attachment), "" if absent
    fields: dict[str, list[str]]  # topic → the fields its schema declares
    _cache: dict[str, dict[str, np.ndarray]] = field(default_factory=dict, repr=False)

    def has(self, topic: str, field: str | None = None) -> bool:
        """Whether the run logged ``topic`` (and, if given, that field of it)."""
        return topic in self.counts and (field is None or field in self.fields.get(topic, []))

    @property
    def name(self) -> str:
        return self.spec.get("name", self.path.stem)

    def signals(self, topic: str) -> dict[str, np.ndarray]:
        """Every field of ``topic`` as a float array over the run's log ticks."""
        if topic not in self._cache:
            if topic not in self.counts:
                raise KeyError(f"{self.path} has no channel {topic}")
            columns: dict[str, list[float]] = {}
            with open(self.path, "rb") as stream:
                for _, _, message in make_reader(stream).iter_messages(topics=[topic]):
                    for key, value in json.loads(message.data).items():
                        columns.setdefault(key, []).append(value)
            self._cache[topic] = {k: np.asarray(v, dtype=float) for k, v in columns.items()}
        return self._cache[topic]


def open_run(path: str | Path) -> RunFile:
    """Open a run written by diffobs; a missing file, a non-MCAP or a foreign MCAP is refused."""
    path = Path(path)
    if not path.is_file():
        raise InputFileError(str(path), "no such file" if not path.exists() else "not a file")
    with open(path, "rb") as stream:
        if stream.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise InputFileError(str(path), "not an MCAP file (no MCAP magic at its start)")
        stream.seek(0)
        try:
            reader = make_reader(stream)
            header = reader.get_header()
            summary = reader.get_summary()
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
            attachments = [
                a for a in reader.iter_attachments() if a.media_type == "application/yaml"
            ]
        except (McapError, EOFError, ValueError, KeyError, OSError) as exc:
            raise InputFileError(str(path), f"unreadable MCAP: {exc}") from None
    if "diffobs.spec" not in metadata or not header.library.startswith("diffobs"):
        raise InputFileError(
            str(path), "an MCAP file not written by diffobs (no diffobs.spec metadata)"
        )
    counts: dict[str, int] = {}
    fields: dict[str, list[str]] = {}
    if summary is not None and summary.statistics is not None:
        for channel_id, channel in summary.channels.items():
            counts[channel.topic] = summary.statistics.channel_message_counts.get(channel_id, 0)
            schema = summary.schemas.get(channel.schema_id)
            try:
                fields[channel.topic] = list(json.loads(schema.data).get("properties", {}))
            except (AttributeError, ValueError):
                fields[channel.topic] = []
    spec_record = metadata["diffobs.spec"]
    summary_record = metadata.get("diffobs.summary", {})
    return RunFile(
        path=path,
        spec=json.loads(spec_record.get("json", "{}")),
        provenance=metadata.get("diffobs.provenance", {}),
        summary=json.loads(summary_record.get("json", "{}")) if summary_record else {},
        spec_record=spec_record,
        counts=counts,
        library=header.library,
        source_text=attachments[0].data.decode("utf-8", "replace") if attachments else "",
        fields=fields,
    )
