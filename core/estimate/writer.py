"""An estimate's MCAP and summary: the run contract's channels it can fill, Foxglove's 3D
view and log, and the metadata that says what was read and how (docs/mcap.md §Estimates).

Written: ``/robot/measurement`` (the pose as used, without noise fields: the recording's
noise is not known), ``/observer/estimate``, ``/control`` (u and τ as used) and, with a
truth, ``/robot/state`` and ``/observer/error`` at the ticks the truth spans. Without a
truth, the 3D view's ``base_link`` is the measured pose.
"""

from __future__ import annotations

import json
from dataclasses import replace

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
from ..runs.checks import CheckEvaluator, CheckResult
from ..runs.metrics import RunningStats
from ..runs.run import check_text, end_text, spec_record, summary_record
from ..signals import ERROR_SIGNALS, absent_fields, channel_fields

NOISE_FIELDS = frozenset({"noise_x", "noise_y", "noise_theta"})
BASE_TOPICS = ("/robot/measurement", "/observer/estimate", "/control")
TRUTH_TOPICS = ("/robot/state", "/observer/error")


def estimate_topics(has_truth: bool) -> list[str]:
    return [*BASE_TOPICS, *(TRUTH_TOPICS if has_truth else ())]


class EstimateRecord:
    """The output file: opening records, every block's messages, the closing log."""

    def __init__(self, stream, plan, command) -> None:
        loaded, inputs = plan.loaded, plan.inputs
        spec = loaded.spec
        self._tick_ns, self._covered = inputs.tick_ns, inputs.covered
        kind = spec.observer.kind
        self._base = [
            ContractEncoder(t, [f for f in channel_fields(t, kind) if f[0] not in NOISE_FIELDS])
            for t in BASE_TOPICS
        ]
        has_truth = inputs.truth is not None
        self._truth = [ContractEncoder(t, channel_fields(t, kind)) for t in TRUTH_TOPICS][
            : 2 if has_truth else 0
        ]
        self._tf = TfEncoder(self._tick_ns, inputs.n_ticks)
        self._scene = PathsAndScene(self._tick_ns, inputs.n_ticks, None)
        channels = [e.channel() for e in self._base + self._truth] + foxglove_channels(False)
        self.writer = writer = FastRunWriter(stream, channels, version("diffobs"))
        created = created_ns()
        for name, text in loaded.sources or ((loaded.path.name, loaded.text),):
            writer.add_attachment(name, "application/yaml", text.encode(), created)
        writer.add_metadata("diffobs.spec", estimate_spec_record(plan))
        writer.add_metadata("diffobs.provenance", provenance(command, created))
        r = plan.record
        truth = f", truth {r['truth']['topic']}" if r["truth"] else ", no truth"
        text = (
            f"estimate started: {spec.name}, observer {kind}, over {r['recording']} (pose "
            f"{r['pose']['topic']}, torques {r['torques']['topic']}{truth}), "
            f"{inputs.n_ticks} log ticks; inputs held at their latest sample"
        )
        writer.write_message(LOG, 0, log_message(0, INFO, text))

    def warn(self, text: str) -> None:
        self.writer.write_message(LOG, 0, log_message(0, WARNING, text))

    def block(self, first: int, rows: np.ndarray) -> None:
        times = [(first + i) * self._tick_ns for i in range(len(rows))]
        dense = [(e.topic, e.encode(rows)) for e in self._base]
        sparse = self._tf.block(first, times, rows) + self._scene.block(first, times, rows)
        covered = None if self._covered is None else self._covered[first : first + len(rows)]
        if covered is None or covered.all():
            dense += [(e.topic, e.encode(rows)) for e in self._truth]
        else:
            kept = np.flatnonzero(covered)
            for encoder in self._truth:
                messages = encoder.encode(rows[kept])
                sparse += [(int(i), encoder.topic, m) for i, m in zip(kept, messages, strict=True)]
        self.writer.write_ticks(times, dense, sorted(sparse, key=lambda entry: entry[0]))

    def finish(self, results: list[CheckResult], summary: dict, ticks: int) -> None:
        writer = self.writer
        end_ns = max(ticks - 1, 0) * self._tick_ns
        for result in results:
            level = INFO if result.passed else WARNING
            writer.write_message(LOG, end_ns, log_message(end_ns, level, check_text(result)))
        level = {"ok": INFO, "interrupted": WARNING}.get(summary["status"], ERROR)
        text = end_text(summary).replace("run ", "estimate ", 1)
        writer.write_message(LOG, end_ns, log_message(end_ns, level, text))
        writer.add_metadata("diffobs.summary", summary_record(summary))
        writer.finish()


def estimate_spec_record(plan) -> dict[str, str]:
    """``diffobs.spec`` of an estimate: the spec as used (its duration the estimate's span,
    no noise of its own), and under ``estimate`` the recording and how it was read."""
    inputs = plan.inputs
    spec = plan.loaded.spec
    duration = (inputs.n_ticks - 1) * inputs.tick_ns / 1e9
    used = spec.model_copy(update={"duration": duration, "noise": _no_noise()})
    record = spec_record(replace(plan.loaded, spec=used), "estimate")
    channels = estimate_topics(inputs.truth is not None)
    record["estimate"] = json.dumps({**plan.record, "channels": channels}, sort_keys=True)
    return record


def _no_noise():
    from ..spec.model import NoNoise

    return NoNoise(kind="none")


class EstimateTally:
    """The metrics (with a truth) and the checks of an estimate, fed its blocks of rows."""

    def __init__(self, spec, has_truth: bool) -> None:
        self.spec = spec
        absent = absent_fields(spec.observer.kind)
        signals = tuple(s for s in ERROR_SIGNALS if s not in absent) if has_truth else ()
        self._stats = RunningStats(signals)
        available = {
            "/robot/measurement": {"t", "x", "y", "theta"},
            "/observer/estimate": None,
            "/control": None,
            "/observer/error": None if has_truth else set(),
            "/robot/state": None if has_truth else set(),
            "/regulation/error": set(),
        }
        usable, self._unavailable, self.not_judged = [], [], []
        for c in spec.checks:
            fields = available.get(c.topic, set())
            if c.field in absent:  # as in a run of that observer: a failed check
                reason = f"{c.signal} is not logged by the {spec.observer.kind} observer"
                self._unavailable.append(
                    CheckResult(c.label, c.signal, c.kind, c.threshold, None, False, reason)
                )
            elif fields is not None and c.field not in fields:
                self.not_judged.append(c.label)  # needs a truth, or the simulated plant
            else:
                usable.append(c)
        self._evaluator = CheckEvaluator(tuple(usable))  # the spec's own checks

    def add(self, rows: np.ndarray, covered: np.ndarray | None) -> None:
        kept = rows if covered is None else rows[covered[: len(rows)]]
        self._stats.add(kept)
        self._evaluator.add(kept)

    def summary(self, status: str, t_end: float, ticks: int, duration: float):
        results = self._evaluator.results(complete=status == "ok") + self._unavailable
        return results, {
            "status": status,
            "variant": "estimate",
            "t_end": t_end,
            "duration": duration,
            "ticks": ticks,
            "metrics": self._stats.result(),
            "checks": [r.as_dict() for r in results],
            "not_judged": list(self.not_judged),
        }
