"""The records of one run file, a simulated run's or an estimate's: its opening records,
every block's messages, the closing log and summary (docs/mcap.md).

What it writes is the :class:`~.channels.Layout` it is given: the contract channels with
their fields, then Foxglove's 3D view and log. Topics the layout marks ``covered_only`` (an
estimate's truth) are written at the ticks ``covered`` says, the others at every tick.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import BinaryIO

import numpy as np

from ..record.contract import ContractEncoder
from ..record.foxglove import (
    ERROR,
    INFO,
    LOG,
    WARNING,
    PathsAndScene,
    TfEncoder,
    foxglove_channels,
    log_message,
)
from ..record.provenance import created_ns, provenance, version
from ..record.writer import FastRunWriter
from ..spec.load import LoadedSpec
from .channels import Layout
from .checks import CheckResult

END_TEXT = {"ok": "finished", "interrupted": "interrupted", "diverged": "diverged"}


class RunOutput:
    """One output file's records, streamed to ``stream`` (from :func:`~.frame.run_file`).

    ``spec_record`` is ``diffobs.spec``, ``where`` is added to ``diffobs.provenance``;
    ``opening`` are the /log lines (level, text) at t = 0; ``noun`` names the file's kind
    in its closing line ("run", "estimate"); ``target`` is the target pose the 3D view
    draws, if any.
    """

    def __init__(
        self,
        stream: BinaryIO,
        loaded: LoadedSpec,
        layout: Layout,
        *,
        tick_ns: int,
        n_ticks: int,
        spec_record: dict[str, str],
        opening: Sequence[tuple[int, str]],
        command: list[str] | None = None,
        where: dict[str, str] | None = None,
        covered: np.ndarray | None = None,
        target: dict | None = None,
        noun: str = "run",
    ) -> None:
        created = created_ns()
        self._tick_ns, self._covered, self._noun = tick_ns, covered, noun
        encoders = [ContractEncoder(t, f) for t, f in layout.channels]
        self._periodic = {t: (period, start) for t, period, start in layout.periodic}
        apart = layout.covered_only | set(self._periodic) | layout.own_rows
        self._every = [e for e in encoders if e.topic not in apart]
        self._own = {e.topic: e for e in encoders if e.topic in layout.own_rows}
        self._sparse = [e for e in encoders if e.topic in layout.covered_only]
        self._sampled = [e for e in encoders if e.topic in self._periodic]
        self._tf = TfEncoder(tick_ns, n_ticks)
        self._scene = PathsAndScene(tick_ns, n_ticks, target)
        channels = [e.channel() for e in self._every + self._sparse + self._sampled]
        channels += [e.channel() for e in self._own.values()]
        channels += foxglove_channels(target is not None)
        self.writer = writer = FastRunWriter(stream, channels, version("diffobs"))
        for name, text in loaded.sources or ((loaded.path.name, loaded.text),):
            writer.add_attachment(name, "application/yaml", text.encode(), created)
        writer.add_metadata("diffobs.spec", spec_record)
        writer.add_metadata("diffobs.provenance", {**provenance(command, created), **(where or {})})
        for level, text in opening:
            writer.write_message(LOG, 0, log_message(0, level, text))

    def block(self, first: int, rows: np.ndarray, also: np.ndarray | None = None) -> None:
        """Ticks ``first …``: the layout's channels from ``rows``, its ``own_rows`` topics (an
        estimate's smoothed estimate) from the rows ``also`` of the same ticks."""
        times = [(first + i) * self._tick_ns for i in range(len(rows))]
        dense = [(e.topic, e.encode(rows)) for e in self._every]
        if also is not None:
            dense += [(e.topic, e.encode(also)) for e in self._own.values()]
        sparse = self._tf.block(first, times, rows) + self._scene.block(first, times, rows)
        if self._sparse:
            covered = None if self._covered is None else self._covered[first : first + len(rows)]
            if covered is None or covered.all():
                dense += [(e.topic, e.encode(rows)) for e in self._sparse]
            else:
                kept = np.flatnonzero(covered)
                for encoder in self._sparse:
                    messages = encoder.encode(rows[kept])
                    pairs = zip(kept, messages, strict=True)
                    sparse += [(int(i), encoder.topic, m) for i, m in pairs]
        for encoder in self._sampled:  # a sensor's channel, at its samples only
            period, start = self._periodic[encoder.topic]
            ticks = np.arange(first, first + len(rows))
            kept = np.flatnonzero((ticks >= start) & ((ticks - start) % period == 0))
            messages = encoder.encode(rows[kept])
            sparse += [(int(i), encoder.topic, m) for i, m in zip(kept, messages, strict=True)]
        self.writer.write_ticks(times, dense, sparse)

    def finish(self, results: list[CheckResult], summary: dict) -> None:
        writer = self.writer
        end_ns = max(summary["ticks"] - 1, 0) * self._tick_ns
        for result in results:
            level = INFO if result.passed else WARNING
            writer.write_message(LOG, end_ns, log_message(end_ns, level, check_text(result)))
        level = {"ok": INFO, "interrupted": WARNING}.get(summary["status"], ERROR)
        text = end_text(summary, self._noun)
        writer.write_message(LOG, end_ns, log_message(end_ns, level, text))
        writer.add_metadata("diffobs.summary", summary_record(summary))
        writer.finish()


def check_text(result: CheckResult) -> str:
    return f"check {'passed' if result.passed else 'FAILED'}: {result.name}: {result.detail}"


def end_text(summary: dict, noun: str = "run") -> str:
    status, t_end = summary["status"], summary["t_end"]
    parts = [f"{noun} {END_TEXT.get(status, status)} at t = {t_end:g} s"]
    metrics = summary["metrics"]
    if metrics:
        parts.append(f"final |v̄| = {abs(metrics['v_bar']['final']):.3g} m/s")
        parts.append(f"|ω̄| = {abs(metrics['omega_bar']['final']):.3g} rad/s")
    failed = [c for c in summary["checks"] if not c["passed"]]
    if summary["checks"]:
        parts.append(
            f"checks {len(summary['checks']) - len(failed)}/{len(summary['checks'])} passed"
        )
    return ", ".join(parts)


def spec_record(loaded: LoadedSpec, variant: str = "base", spec=None) -> dict[str, str]:
    """``diffobs.spec``: the spec as run (``spec``, by default the loaded one), its name,
    variant, file and ``--set`` overrides."""
    spec = spec or loaded.spec
    return {
        "name": spec.name,
        "variant": variant,
        "file": loaded.path.name,
        "overrides": json.dumps(list(loaded.overrides)),
        "json": json.dumps(spec.model_dump(mode="json"), sort_keys=True),
    }


def summary_record(summary: dict) -> dict[str, str]:
    return {
        "status": summary["status"],
        "t_end": repr(summary["t_end"]),
        "json": json.dumps(summary, sort_keys=True, allow_nan=False),
    }
