"""One run of one spec, streamed to ``OUT.mcap.part`` and renamed to ``OUT.mcap`` when whole."""

from __future__ import annotations

import fcntl
import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .checks import CheckEvaluator, CheckResult
from ..errors import DiffobsError, InputFileError, WriteError, cannot_create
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
from ..record.writer import FastRunWriter
from ..record.contract import ContractEncoder
from .metrics import RunningStats
from ..record.provenance import created_ns, provenance, version
from ..signals import (
    CHANNELS,
    ERROR_SIGNALS,
    absent_fields,
    REGULATION_SIGNALS,
    TARGET_TOPICS,
    channel_fields,
)
from ..sim.simulate import Simulation
from ..spec.load import LoadedSpec
from ..spec.model import Spec

Progress = Callable[[int, int], None]  # (ticks done, ticks in all)


@dataclass(frozen=True)
class RunResult:
    path: Path
    status: str  # ok | diverged | interrupted
    t_reached: float
    summary: dict

    @property
    def failed_checks(self) -> list[dict]:
        return [c for c in self.summary.get("checks", []) if not c["passed"]]

    @property
    def exit_code(self) -> int:
        return 0 if self.status == "ok" and not self.failed_checks else 1


def has_target(spec: Spec) -> bool:
    return spec.controller.kind != "position-feedback"


def topics_of(spec: Spec) -> list[str]:
    """The contract channels a run of ``spec`` writes."""
    return [t for t in CHANNELS if has_target(spec) or t not in TARGET_TOPICS]


def summary_signals(spec: Spec) -> tuple[str, ...]:
    """The error signals a run of ``spec`` logs (the finite-difference baseline has fewer)."""
    absent = absent_fields(spec.observer.kind)
    errors = tuple(s for s in ERROR_SIGNALS if s not in absent)
    return errors + (REGULATION_SIGNALS if has_target(spec) else ())


def run_spec(
    loaded: LoadedSpec,
    out: Path,
    *,
    variant: str = "base",
    progress: Progress | None = None,
    should_stop: Callable[[], bool] | None = None,
    command: list[str] | None = None,
    on_start: Callable[[], None] | None = None,
    where: dict[str, str] | None = None,
) -> RunResult:
    """Simulate ``loaded.spec`` and write every signal to ``out`` (via ``out.part``).

    ``where`` goes into the file's provenance (a cluster's scheduler and worker)."""
    spec = loaded.spec
    out = Path(out)
    part = out.with_name(out.name + ".part")
    stream = open_exclusive(part, out)
    tally = RunTally(spec, variant)
    if on_start:
        on_start()
    sim = Simulation(spec, should_stop=should_stop or (lambda: False))
    try:
        with stream:
            record = _RunRecord(stream, loaded, variant, command, sim, where)
            for first, rows in sim:
                record.block(first, rows)
                tally.add(rows)
                if progress:
                    progress(sim.ticks_done, sim.grid.n_ticks)
            results, summary = tally.summary(sim)
            record.finish(results, summary)
            # rename while still holding the lock, so no second run slips in between
            stream.flush()
            os.replace(part, out)
    except OSError as exc:
        if isinstance(exc, DiffobsError):
            raise
        raise write_failed(part, out, exc) from None
    return RunResult(path=out, status=sim.status, t_reached=sim.t_reached, summary=summary)


class RunTally:
    """What a run's summary is made of, fed its blocks of rows: the metrics of its error
    signals and its checks."""

    def __init__(self, spec: Spec, variant: str = "base") -> None:
        self.spec, self.variant = spec, variant
        self._stats = RunningStats(summary_signals(spec))
        checks, self._unavailable = _split_checks(spec)
        self._evaluator = CheckEvaluator(checks, variant)

    def add(self, rows: np.ndarray) -> None:
        self._stats.add(rows)
        self._evaluator.add(rows)

    def summary(self, sim: Simulation) -> tuple[list[CheckResult], dict]:
        """The checks' results and the run's summary (``diffobs.summary``), once ``sim`` ended."""
        results = self._evaluator.results(complete=sim.status == "ok") + self._unavailable
        return results, {
            "status": sim.status,
            "variant": self.variant,
            "t_end": sim.t_reached,
            "duration": self.spec.duration,
            "ticks": sim.ticks_done,
            "metrics": self._stats.result(),
            "checks": [r.as_dict() for r in results],
        }


class _RunRecord:
    """The MCAP of one run: its opening records, every block's messages, the closing log."""

    def __init__(self, stream, loaded: LoadedSpec, variant: str, command, sim: Simulation, where):
        spec = loaded.spec
        created = created_ns()
        self._tick_ns = sim.grid.tick_ns
        self._sim = sim
        self._contract = [
            ContractEncoder(t, channel_fields(t, spec.observer.kind)) for t in topics_of(spec)
        ]
        self._tf = TfEncoder(self._tick_ns, sim.grid.n_ticks)
        target = spec.controller.target.model_dump() if has_target(spec) else None
        self._scene = PathsAndScene(self._tick_ns, sim.grid.n_ticks, target)
        channels = [e.channel() for e in self._contract] + foxglove_channels(target is not None)
        self.writer = writer = FastRunWriter(stream, channels, version("diffobs"))
        for name, text in loaded.sources or ((loaded.path.name, loaded.text),):
            writer.add_attachment(name, "application/yaml", text.encode(), created)
        writer.add_metadata("diffobs.spec", spec_record(loaded, variant))
        writer.add_metadata("diffobs.provenance", {**provenance(command, created), **(where or {})})
        writer.write_message(LOG, 0, log_message(0, INFO, start_text(spec, variant)))

    def block(self, first: int, rows: np.ndarray) -> None:
        times = [(first + i) * self._tick_ns for i in range(len(rows))]
        dense = [(e.topic, e.encode(rows)) for e in self._contract]
        sparse = self._tf.block(first, times, rows) + self._scene.block(first, times, rows)
        self.writer.write_ticks(times, dense, sparse)

    def finish(self, results: list[CheckResult], summary: dict) -> None:
        writer = self.writer
        end_ns = max(self._sim.ticks_done - 1, 0) * self._tick_ns
        for result in results:
            level = INFO if result.passed else WARNING
            writer.write_message(LOG, end_ns, log_message(end_ns, level, check_text(result)))
        level = {"ok": INFO, "interrupted": WARNING}.get(summary["status"], ERROR)
        writer.write_message(LOG, end_ns, log_message(end_ns, level, end_text(summary)))
        writer.add_metadata("diffobs.summary", summary_record(summary))
        writer.finish()


def write_failed(part: Path, out: Path, exc: OSError) -> WriteError:
    """The error of a write that failed (a full disk, a quota): the partial file is removed,
    and the message says how far the file got."""
    try:
        written = part.stat().st_size
        part.unlink()
    except OSError:
        written = None
    got = f"after {written:,} bytes" if written is not None else "before its first bytes"
    reason = exc.strerror or str(exc)
    return WriteError(str(out), f"cannot write ({reason}) {got}; the partial file was removed")


def open_exclusive(part: Path, out: Path):
    """``part`` opened for writing, truncated, and locked against a second run aimed at ``out``.

    The lock (flock on the .part file itself) is released when the file is closed or the
    process dies, so a killed run leaves its .part readable and blocks nobody.
    """
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(part, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise cannot_create(str(out), exc) from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise InputFileError(
            str(out),
            "another diffobs run is writing this file now (its .part is locked); "
            "wait for it to finish or give another -o / --out-dir",
        ) from None
    os.ftruncate(fd, 0)
    return os.fdopen(fd, "wb")


def _split_checks(spec: Spec) -> tuple[tuple, list[CheckResult]]:
    """Checks this run can evaluate, and failing results for those on fields it lacks."""
    fields = absent_fields(spec.observer.kind)
    absent = [c for c in spec.checks if c.field in fields]
    results = [
        CheckResult(
            c.label,
            c.signal,
            c.kind,
            c.threshold,
            None,
            False,
            f"{c.signal} is not logged by the {spec.observer.kind} observer",
        )
        for c in absent
    ]
    return tuple(c for c in spec.checks if c not in absent), results


def start_text(spec: Spec, variant: str) -> str:
    return (
        f"run started: {spec.name} ({variant}), {spec.duration:g} s, controller "
        f"{spec.controller.kind}, observer {spec.observer.kind}, noise {spec.noise.kind}, "
        f"seed {spec.seed}"
    )


def check_text(result: CheckResult) -> str:
    return f"check {'passed' if result.passed else 'FAILED'}: {result.name}: {result.detail}"


def end_text(summary: dict) -> str:
    status, t_end = summary["status"], summary["t_end"]
    text = {"ok": "run finished", "interrupted": "run interrupted", "diverged": "run diverged"}
    parts = [f"{text.get(status, status)} at t = {t_end:g} s"]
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


def spec_record(loaded: LoadedSpec, variant: str = "base") -> dict[str, str]:
    spec = loaded.spec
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
