"""Read a diffobs run back from its MCAP file: metadata, channel counts and signal arrays.

The file is read front to back once (``diffobs.core.read_mcap``) with chunk CRCs checked, so
the same code reads a whole file and the ``.part`` of a killed run: a file that ends early (no
summary section, a last chunk cut short) yields every message up to its last complete chunk
and says where it was cut; a chunk whose CRC does not match, or that does not decompress, is
a corrupt file. Each chunk's signal messages become float columns as it is read
(:mod:`.columns`), so a run's memory is its values, not its messages' bytes; with
``summary_only`` the messages are not kept at all (``diffobs info``: the counts come from the
file's statistics, see ``diffobs.core.file_summary``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import orjson
from diffobs.core import (
    CHANNELS,
    DEFAULT_OBSERVER,
    SENSOR_TOPICS,
    SMOOTHED_TOPIC,
    InputFileError,
    channel_counts,
    check_mcap_file,
    file_summary,
    metadata_of,
    read_mcap,
)

from .columns import ColumnReader


class NotADiffobsRun(InputFileError):
    """A valid MCAP file that holds no diffobs run (no ``diffobs.spec`` metadata)."""

    def __init__(self, path: str) -> None:
        super().__init__(path, "a valid MCAP, but not a diffobs run (no diffobs.spec metadata)")

    def __reduce__(self):
        return type(self), (self.path,)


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
    schemas: dict[str, str] = field(default_factory=dict)  # topic → its schema's name
    truncated: str | None = None  # where and how the file ends early, None if whole
    sources: tuple[tuple[str, str], ...] = ()  # (file name, text) of each spec file, as source_text
    mc_record: dict[str, str] = field(default_factory=dict)  # diffobs.mc of a Monte Carlo file
    firsts: dict[str, bytes] = field(default_factory=dict, repr=False)  # topic → its first message
    _raw: dict[str, list[bytes]] | None = field(default=None, repr=False)  # see ``raw``
    _cache: dict[str, dict[str, np.ndarray]] = field(default_factory=dict, repr=False)
    _failed: dict[str, Exception] = field(default_factory=dict, repr=False)  # did not parse
    summary_only: bool = False  # opened for what ``diffobs info`` prints: no signals

    @property
    def raw(self) -> dict[str, list[bytes]]:
        """Every message of every channel as bytes, in file order: the file read once more on
        first use (what is kept of a run is its signals as columns, not its bytes)."""
        if self._raw is None:
            contents, _ = read_mcap(self.path)
            self._raw = {
                channel.topic: contents.messages.get(channel_id, [])
                for channel_id, channel in contents.channels.items()
            }
        return self._raw

    def has(self, topic: str, field: str | None = None) -> bool:
        """Whether the run logged messages on ``topic`` (and, if given, that field of it)."""
        return self.counts.get(topic, 0) > 0 and (
            field is None or field in self.fields.get(topic, [])
        )

    @property
    def missing(self) -> list[str]:
        """The contract channels a run of its spec writes that this file lacks (after
        ``mcap filter``, say): the figures on them are not drawn. None for a Monte Carlo's
        statistics file, whose channels are others."""
        if "/mc/observer/error" in self.counts:
            return []
        if self.is_estimate:
            expected = self.estimate.get("channels", [])
            return [t for t in expected if not self.has(t)]
        controller = self.spec.get("controller", {})
        target = "target" in controller  # output- and state-feedback regulate to one
        sensors = self.spec.get("sensors") or {}
        expected = [t for t in CHANNELS if (target or t != "/regulation/error")
                    and (t not in SENSOR_TOPICS or sensors.get(SENSOR_TOPICS[t]))
                    and t != SMOOTHED_TOPIC]  # fmt: skip
        return [t for t in expected if not self.has(t)]

    @property
    def is_estimate(self) -> bool:
        """Written by ``diffobs estimate`` over a recording, not by a simulation."""
        return "estimate" in self.spec_record

    @property
    def estimate(self) -> dict:
        """What an estimate read: the recording, its topics and time sources, the hold."""
        if not self.is_estimate:
            return {}
        return record_json(self.path, "diffobs.spec", {"json": self.spec_record["estimate"]})

    @property
    def name(self) -> str:
        return self.spec.get("name", self.path.stem)

    @property
    def title(self) -> str:
        """What its page is titled: an estimate after its recording and observer
        (``day1: kinematic-ekf estimate``), a run after its spec and its observer's short
        name (``paper-open-loop — EKF on the model``)."""
        recording = self.estimate.get("recording") if self.is_estimate else None
        if not recording:
            from diffobs.core import DEFAULT_OBSERVER, observer_labels  # the registry: on use

            kind = str(self.spec.get("observer", {}).get("kind", DEFAULT_OBSERVER))
            return f"{self.name} — {observer_labels().get(kind, kind)}"
        kind = self.spec.get("observer", {}).get("kind", "")
        return f"{recording}: {kind} estimate".replace(":  estimate", ": estimate")

    @property
    def status(self) -> str:
        return self.summary.get("status", "truncated" if self.truncated else "unknown")

    def signals(self, topic: str) -> dict[str, np.ndarray]:
        """Every field of ``topic`` as a float array over the run's log ticks."""
        if topic not in self._cache:
            if topic not in self.counts:
                raise KeyError(f"{self.path} has no channel {topic}")
            if self.summary_only:
                raise ValueError(f"{self.path} was opened for its summary only (summary_only)")
            try:
                if topic in self._failed:
                    raise self._failed[topic]
                self._cache[topic] = _columns(self.raw.get(topic, []) if self.counts[topic] else [])
            except (ValueError, TypeError, AttributeError, LookupError) as exc:  # not flat
                raise InputFileError(
                    str(self.path), f"a message on {topic} is not a flat JSON object ({exc})"
                ) from None
        return self._cache[topic]


def run_label(run: RunFile, runs: Sequence[RunFile]) -> str:
    """How a run is named in a comparison: its variant (spec name) or, if those clash, its
    file; among runs of several observers, a run of the paper's whose name does not say so
    is marked ``(paper's I&I)`` (a study's base variant is named after the study)."""
    names = [r.name for r in runs]
    label = run.name if names.count(run.name) == 1 else run.path.stem
    kinds = {_observer(r) for r in runs}
    words = set(label.lower().replace("_", "-").split("-"))
    if len(kinds) > 1 and _observer(run) == DEFAULT_OBSERVER and not words & {"ii", "i&i"}:
        label += " (paper's I&I)"
    return label.replace("$", r"\$")


def _observer(run: RunFile) -> str:
    given = run.spec.get("observer")
    return str(given.get("kind", DEFAULT_OBSERVER)) if isinstance(given, dict) else DEFAULT_OBSERVER


def _columns(messages: list[bytes]) -> dict[str, np.ndarray]:
    """Flat JSON objects of numbers → one float array per key (keys in first-seen order).

    One ``orjson.loads`` of all messages at once; a key missing from some messages gives an
    array of the messages that have it, as the per-message reading did."""
    if not messages:
        return {}
    objects = orjson.loads(b"[" + b",".join(messages) + b"]")
    keys = list(dict.fromkeys(k for o in objects[:1] for k in o))
    if all(list(o) == keys for o in objects):
        return {k: np.fromiter((o[k] for o in objects), float, len(objects)) for k in keys}
    columns: dict[str, list[float]] = {}
    for o in objects:
        for key, value in o.items():
            columns.setdefault(key, []).append(value)
    return {k: np.asarray(v, dtype=float) for k, v in columns.items()}


def open_run(path: str | Path, summary_only: bool = False) -> RunFile:
    """Open a run written by diffobs; a missing file, a non-MCAP or a foreign MCAP is refused.

    With ``summary_only``, what ``diffobs info`` prints: the metadata, attachments and each
    channel's count, read from the file's summary and statistics (every chunk's CRC still
    checked, one chunk at a time) or, for a file without them, counted by a scan that keeps
    no message; :meth:`RunFile.signals` then refuses."""
    path = Path(path)
    check_mcap_file(path)
    if "diffobs.spec" not in (metadata_of(path) or {}):  # refused before reading its chunks
        raise NotADiffobsRun(str(path))
    reader = None if summary_only else ColumnReader(channel_counts(path))
    if summary_only:
        contents, truncated = file_summary(path)
    else:
        contents, truncated = read_mcap(path, on_chunk=reader.take)
        reader.finish(contents)
    metadata = contents.metadata
    library = contents.header.library if contents.header else ""
    if "diffobs.spec" not in metadata:  # whatever wrote the file: mcap's tools keep metadata
        raise NotADiffobsRun(str(path))
    counts, fields, schemas, firsts, cache, failed = {}, {}, {}, {}, {}, {}
    for channel_id, channel in contents.channels.items():
        if channel.topic in counts:  # `mcap merge` of two runs: two channels on one topic
            raise InputFileError(
                str(path),
                f"two channels on {channel.topic}: the file holds more than one run (merged?); "
                "give the runs as separate files (diffobs report A.mcap B.mcap compares them)",
            )
        counts[channel.topic] = contents.count(channel_id)
        if reader is not None and reader.is_columns(channel_id):
            columns = reader.columns(channel_id)
            counts[channel.topic] = reader.channels[channel_id].count
            firsts[channel.topic] = reader.channels[channel_id].first
            if isinstance(columns, Exception):
                failed[channel.topic] = columns
            else:
                cache[channel.topic] = _shared_ticks(columns, cache.values())
        schema = contents.schemas.get(channel.schema_id)
        schemas[channel.topic] = schema.name if schema is not None else ""
        try:
            fields[channel.topic] = list(json.loads(schema.data).get("properties", {}))
        except (AttributeError, ValueError, RecursionError):
            fields[channel.topic] = []
    spec_record = metadata["diffobs.spec"]
    summary_record = metadata.get("diffobs.summary", {})
    sources = tuple(
        (a.name, a.data.decode("utf-8", "replace"))
        for a in contents.attachments
        if a.media_type == "application/yaml"
    )
    summary = record_json(path, "diffobs.summary", summary_record) if summary_record else {}
    if truncated and not summary:
        summary = {
            "status": "truncated",
            "t_end": contents.last_time / 1e9,
            "metrics": {},
            "checks": [],
        }
    return RunFile(
        path=path,
        spec=record_json(path, "diffobs.spec", spec_record),
        provenance=metadata.get("diffobs.provenance", {}),
        summary=summary,
        spec_record=spec_record,
        counts=counts,
        library=library,
        source_text="\n".join(text for _, text in sources),
        fields=fields,
        schemas=schemas,
        truncated=truncated,
        sources=sources,
        mc_record=metadata.get("diffobs.mc", {}),
        firsts=firsts,
        _cache=cache,
        _failed=failed,
        summary_only=summary_only,
    )


def _shared_ticks(columns: dict[str, np.ndarray], others) -> dict[str, np.ndarray]:
    """``columns`` with its ``t`` the very array of an earlier channel's equal ``t`` (every
    channel of a run is logged on the same ticks: one copy of them, not one a channel)."""
    t = columns.get("t")
    for other in others:
        same = other.get("t")
        if t is not None and same is not None and len(same) == len(t) and np.array_equal(same, t):
            columns["t"] = same
            break
    return columns


def record_json(path: Path, name: str, record: dict[str, str]) -> dict:
    """The ``json`` entry of metadata record ``name``, a JSON object; anything else (not
    JSON, nested past the parser's depth, not an object) is a broken file, exit 2."""
    try:
        value = json.loads(record.get("json", "{}"))
    except (ValueError, RecursionError) as exc:
        reason = "nested too deep" if isinstance(exc, RecursionError) else str(exc)
        raise InputFileError(
            str(path), f"metadata {name}: json is not valid JSON ({reason})"
        ) from None
    if not isinstance(value, dict):
        raise InputFileError(str(path), f"metadata {name}: json is not a JSON object")
    return value
