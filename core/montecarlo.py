"""Monte Carlo: N runs of one spec in parallel, reduced to statistics per log tick.

The runs (drawn by ``experiment.load_experiment``: each with its own values of the varied
keys and its own noise seed) are split into batches over a process pool. A worker simulates
its runs, keeps the first K as full MCAPs, and writes their error signals straight into one
(N, ticks, signals) float64 array in shared memory (an anonymous shared mmap the forked
workers inherit; nothing is pickled back but the index rows), each run into its own
contiguous row. It holds N·ticks·signals·8 bytes: 960 MB for 1000 runs × 20 001 ticks ×
6 signals; refused past ``MAX_BYTES``.

The statistics are then computed by a pool again, a range of ticks per task (copied to
(ticks, signals, N) so each group of N values is contiguous), and written by the parent to
``<name>-mc.mcap``: per tick and per error signal the mean, the (population) std, the 5th,
50th and 95th percentiles (numpy's linear interpolation, bit for bit, by
:func:`~diffobs.core.group_stats.group_statistics`) and max |·| over the runs, on ``/mc/<topic>``.
If a run diverged (or the command was stopped), there are no statistics over N runs and no
file; the index lists every run that ran.
"""

from __future__ import annotations

import json
import mmap
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from . import group_stats
from .batch import (
    BatchResult,
    Report,
    index_row,
    map_in_pool,
    worker_stop,
    workers_for,
    write_index,
)
from .errors import SpecError
from .experiment import Experiment, PlannedRun
from .group_stats import group_statistics
from .json_rows import encode_rows, template
from .mcap_fast import FastRunWriter
from .mcap_out import ChannelDef
from .provenance import created_ns, provenance, version
from .run import run_spec, spec_record, summary_record, summary_signals
from .signals import COL, REGULATION_SIGNALS, UNITS
from .simulate import load_kernel
from .timing import timing

STATS = ("mean", "std", "p05", "p50", "p95", "max_abs")
MAX_BYTES = 8 * 2**30  # the signals of every run, held in memory for the percentiles
BATCH = 8  # runs per task: large enough to amortise the process hop, small to balance
STATS_TICKS = 500  # ticks per statistics task: its (ticks, signals, runs) copy is 24 MB

_VALUES: np.ndarray | None = None  # the shared (runs, ticks, signals) array, seen by workers


def mc_topic(signal: str) -> str:
    return "/mc/regulation/error" if signal in REGULATION_SIGNALS else "/mc/observer/error"


def mc_fields(signals: Sequence[str]) -> dict[str, list[tuple[str, str, str]]]:
    """``/mc/<topic>`` → its ``(field, signal, stat)``: fields ``<signal>_<stat>`` after ``t``."""
    out: dict[str, list[tuple[str, str, str]]] = {}
    for signal in signals:
        out.setdefault(mc_topic(signal), []).extend(
            (f"{signal}_{stat}", signal, stat) for stat in STATS
        )
    return out


def run_monte_carlo(
    experiment: Experiment,
    out_dir: Path,
    *,
    workers: int | None = None,
    report: Report | None = None,
    command: list[str] | None = None,
    should_stop: Callable[[], bool] = lambda: False,
) -> BatchResult:
    """Run the Monte Carlo into ``out_dir/<name>/``. If ``should_stop()`` turns true the
    batches not started are dropped; then, or if a run diverged, no statistics file is
    written (it would not be over N runs; ``BatchResult.statistics`` is None) and the index
    lists what ran."""
    mc = experiment.monte_carlo
    runs = list(experiment.runs)
    folder = Path(out_dir) / experiment.name
    folder.mkdir(parents=True, exist_ok=True)
    grids = {timing(r.loaded.spec) for r in runs}
    if len(grids) != 1:
        raise SpecError(
            str(experiment.base.path),
            "monte_carlo.vary",
            "the runs must share one time grid: do not vary duration, dt or rates",
        )
    (grid,) = grids
    signals = summary_signals(experiment.base.spec)
    size = len(runs) * grid.n_ticks * len(signals) * 8
    if size > MAX_BYTES:
        raise SpecError(
            str(experiment.base.path),
            "monte_carlo.runs",
            f"{len(runs)} runs × {grid.n_ticks} ticks need {size / 2**30:.1f} GiB; "
            "lower log.rate_hz or the number of runs",
        )
    rows: list[dict | None] = [None] * len(runs)
    batches = [runs[i : i + BATCH] for i in range(0, len(runs), BATCH)]
    workers = workers or workers_for(len(batches))
    done = 0

    def collect(batch_result) -> None:
        nonlocal done
        for index, row in batch_result:
            rows[index] = row
            done += 1
            if report:
                report(done, len(runs), row)

    global _VALUES
    _VALUES = shared_array((len(runs), grid.n_ticks, len(signals)))
    load_kernel()  # once here, not in every worker
    try:
        args = [(batch, str(folder), mc.keep, signals, command) for batch in batches]
        map_in_pool(_simulate_batch, args, lambda i, result: collect(result), workers, should_stop)
        finished = [row for row in rows if row is not None]
        stats_file = None
        if len(finished) == len(runs) and all(r["status"] == "ok" for r in finished):
            stats_file = folder / f"{experiment.name}-mc.mcap"
            write_statistics(
                stats_file, experiment, signals, grid.tick_ns, finished, command, workers
            )
    finally:
        _VALUES = None
    write_index(folder, experiment, finished)
    return BatchResult(folder, finished, stats_file)


def shared_array(shape: tuple[int, ...]) -> np.ndarray:
    """A zeroed float64 array in anonymous shared memory: processes forked after see it."""
    size = int(np.prod(shape)) * 8
    return np.frombuffer(mmap.mmap(-1, max(size, 8)), dtype=np.float64)[: size // 8].reshape(shape)


def _simulate_batch(batch: list[PlannedRun], folder: str, keep: int, signals, command):
    """Simulate ``batch``, each run's error signals straight into its row of the shared array."""
    values = _VALUES
    columns = [COL[s] for s in signals]
    out = []
    for run in batch:
        path = Path(folder) / f"{run.stem}.mcap" if run.index < keep else None
        mine = values[run.index]

        def into_shared(first, block, mine=mine):
            mine[first : first + len(block)] = block[:, columns]

        result = run_spec(
            run.loaded,
            path,
            variant=run.variant,
            command=command,
            should_stop=worker_stop(),
            on_block=into_shared,
        )
        row = index_row(run, path.name if path else "", result.summary)
        row["kept"] = path is not None
        out.append((run.index, row))
    return out


def statistics(values: np.ndarray) -> dict[str, np.ndarray]:
    """Per tick and signal, over the runs (the last axis of ``values``, (ticks, signals, runs)):
    the six ``STATS``, each equal to numpy's (:mod:`~diffobs.core.group_stats`)."""
    ticks, n_signals, n_runs = values.shape
    stats = group_statistics(values.reshape(-1, n_runs), [5, 50, 95])
    p05, p50, p95 = stats.pop("percentiles").reshape(3, ticks, n_signals)
    out = {name: array.reshape(ticks, n_signals) for name, array in stats.items()}
    return {**out, "p05": p05, "p50": p50, "p95": p95}


def _statistics_messages(start: int, stop: int, signals, tick_ns: int):
    """The ``/mc/<topic>`` messages of ticks ``start … stop − 1`` (in a worker)."""
    stats = statistics(np.ascontiguousarray(_VALUES[:, start:stop].transpose(1, 2, 0)))
    times = [tick * tick_ns for tick in range(start, stop)]
    dense = []
    for topic, entries in mc_fields(signals).items():
        table = np.empty((stop - start, len(entries) + 1))
        table[:, 0] = [t / 1e9 for t in times]
        for j, (_, signal, stat) in enumerate(entries, start=1):
            table[:, j] = stats[stat][:, signals.index(signal)]
        pattern = template(["t"] + [name for name, _, _ in entries])
        dense.append((topic, encode_rows(pattern, table)))
    return times, dense


def write_statistics(
    path: Path,
    experiment: Experiment,
    signals,
    tick_ns: int,
    rows: list[dict],
    command,
    workers: int,
) -> None:
    """``path`` from the shared array; the pool computes tick ranges, written here in order."""
    n_ticks = _VALUES.shape[1]
    fields = mc_fields(signals)
    channels = []
    for topic, entries in fields.items():
        names = ["t"] + [name for name, _, _ in entries]
        schema = {
            "title": "diffobs" + topic.replace("/", "."),
            "description": f"Monte Carlo statistics over {len(rows)} runs, per log tick",
            "type": "object",
            "properties": {
                "t": {"type": "number", "description": "[s]"},
                **{
                    name: {
                        "type": "number",
                        "description": f"{stat} of {signal} [{UNITS.get(signal, '1')}]",
                    }
                    for name, signal, stat in entries
                },
            },
            "required": names,
            "additionalProperties": False,
        }
        channels.append(
            ChannelDef(topic, schema["title"], json.dumps(schema, sort_keys=True).encode())
        )
    created = created_ns()
    part = path.with_name(path.name + ".part")
    with open(part, "wb") as stream:
        writer = FastRunWriter(stream, channels, version("diffobs"))
        loaded = experiment.base
        for name, text in loaded.sources or ((loaded.path.name, loaded.text),):
            writer.add_attachment(name, "application/yaml", text.encode(), created)
        record = spec_record(loaded, "monte-carlo")
        record["monte_carlo"] = experiment.monte_carlo.model_dump_json()
        writer.add_metadata("diffobs.spec", record)
        writer.add_metadata("diffobs.provenance", provenance(command, created))
        ranges = [(a, min(a + STATS_TICKS, n_ticks)) for a in range(0, n_ticks, STATS_TICKS)]
        ready: dict[int, tuple] = {}
        written = 0

        def write_in_order(i: int, messages) -> None:
            nonlocal written
            ready[i] = messages
            while written in ready:
                writer.write_ticks(*ready.pop(written))
                written += 1

        args = [(a, b, signals, tick_ns) for a, b in ranges]
        group_stats.load_compiled()  # once here, not in every worker
        map_in_pool(
            _statistics_messages, args, write_in_order, min(workers, len(args)), lambda: False
        )
        if written != len(ranges):
            raise RuntimeError("Monte Carlo statistics: a tick range was not computed")
        failed = [r for r in rows if r["status"] != "ok" or not r["checks_passed"]]
        summary = {
            "status": "ok" if not failed else "failed",
            "kind": "monte-carlo",
            "runs": len(rows),
            "failed_runs": len(failed),
            "t_end": (n_ticks - 1) * tick_ns / 1e9,
            "metrics": {},
            "checks": [],
        }
        writer.add_metadata("diffobs.summary", summary_record(summary))
        writer.add_metadata("diffobs.mc", {"draws": json.dumps([r["overrides"] for r in rows])})
        writer.finish()
    os.replace(part, path)
