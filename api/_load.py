"""A run read back from the MCAP file diffobs wrote (:func:`load`), through the reports'
reader (``diffobs.reports.open_run``)."""

from __future__ import annotations

import os
from pathlib import Path

import orjson
from diffobs.reports import RunFile, open_run

from ._run import Run

FOXGLOVE = "foxglove."  # the schemas of Foxglove's 3D view and log: not signals


def load(path: str | os.PathLike) -> Run:
    """The run in the MCAP file at ``path``, as ``diffobs run`` wrote it (or a Monte Carlo, or
    ``diffobs estimate``); ``~`` is the home folder, as pandas reads it.

    A missing file, one that is not an MCAP, or another tool's MCAP is refused with an
    ``InputFileError`` (an ``OSError``) whose message starts with the file's name. A file cut
    short (the ``.part`` of a killed run) gives its messages up to the cut, with
    ``summary["status"]`` ``truncated`` unless the file says more."""
    file = open_run(Path(path).expanduser())
    topics = [t for t in file.counts if not file.schemas.get(t, "").startswith(FOXGLOVE)]
    return Run(
        spec=file.spec,
        summary=file.summary,
        fields={topic: fields_of(file, topic) for topic in topics},
        ticks={topic: file.counts[topic] for topic in topics},
        read=file.signals,
        path=file.path,
    )


def fields_of(file: RunFile, topic: str) -> list[str]:
    """The fields of ``topic`` in its messages' order (``t`` first, as docs/mcap.md lists
    them), from its first message; the schema's (sorted by name) if it has none, or if that
    message is not a JSON object (reading the channel then says so)."""
    message = file.firsts.get(topic)
    if message:
        try:
            first = orjson.loads(message)
        except orjson.JSONDecodeError:
            first = None
        if isinstance(first, dict):
            return list(first)
    return list(file.fields.get(topic, []))
