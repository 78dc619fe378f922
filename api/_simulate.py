"""A spec simulated in memory (:func:`simulate`): the :class:`~._run.Run` whose file
``diffobs run`` would write for it, without writing the file."""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import diffobs.core as core

from ._run import Run


def simulate(spec: str | os.PathLike, *overrides: str | Mapping[str, Any], **keys: Any) -> Run:
    """Simulate the spec of one run at ``spec`` (a file, or a shipped spec's name such as
    ``"paper_open_loop.yaml"``, as the command line finds it), patched by ``overrides`` as
    ``--set`` takes them (``"duration=1"``, ``"noise.std=0"``) or as mappings of dotted key
    to value (``{"noise.std": 0}``), then by ``keys`` (``duration=1``, ``noise={"std": 0}``:
    a mapping value patches the keys it names, as a dotted key does), and keep every
    signal.

    The run's channels, fields and values are those of the file ``diffobs run`` writes for
    the same spec and overrides, and its ``spec`` and ``summary`` are that file's. It holds 40
    floats per log tick (20 s at 1 kHz: 6.4 MB): write a long run with ``diffobs run`` and
    :func:`~diffobs.load` it. A bad spec or override raises ``SpecError`` (a ``ValueError``)
    naming the file and line or the override; what the spec gives and the run does not use
    is a warning."""
    overrides = as_overrides(overrides, keys)
    path = spec_path(spec)
    experiment = core.load_experiment(path, overrides)
    if not experiment.is_single:
        raise core.SpecError(
            str(path),
            None,
            f"describes {len(experiment.runs)} runs (variants, a sweep or a Monte Carlo), and "
            "simulate runs one: `diffobs run SPEC --out-dir DIR` runs them all, then "
            f"diffobs.load_experiment('DIR/{experiment.name}') reads their index",
        )
    loaded = experiment.runs[0].loaded
    for note in loaded.notes:
        warnings.warn(f"{path}: {note}", stacklevel=2)
    arrays = core.run_in_memory(loaded)
    return Run(
        spec=arrays.spec,
        summary=arrays.summary,
        fields={topic: [name for name, _ in f] for topic, f in arrays.channels.items()},
        ticks=dict.fromkeys(arrays.channels, arrays.ticks),
        read=arrays.channel,
    )


def as_overrides(given: tuple, keys: Mapping[str, Any]) -> tuple[str, ...]:
    """The ``--set`` strings of :func:`simulate`'s overrides: strings as they are, each
    mapping's and then ``keys``' entries as ``KEY=VALUE`` with the value as JSON (which YAML
    reads), a mapping value flattened into dotted keys."""
    out: list[str] = []

    def add(key: str, value: Any) -> None:
        if isinstance(value, Mapping) and value:
            for sub, inner in value.items():
                add(f"{key}.{sub}", inner)
            return
        out.append(f"{key}={json.dumps(value, ensure_ascii=False)}")

    for item in [*given, keys]:
        if isinstance(item, str):
            out.append(item)
        elif isinstance(item, Mapping):
            for key, value in item.items():
                add(str(key), value)
        else:
            raise TypeError(
                f"overrides are KEY=VALUE strings, as --set takes them (e.g. 'duration=1'), "
                f"or mappings of key to value, not {item!r}"
            )
    return tuple(out)


def spec_path(spec: str | os.PathLike) -> Path:
    """``spec`` itself, or the shipped spec of that name (with or without ``.yaml``) when no
    such file exists: what the command line runs (``cli/commands/_common.py``)."""
    path = Path(spec).expanduser()
    if path.exists():
        return path
    return core.example_path(path.name) or path
