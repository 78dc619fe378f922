"""Monte Carlo: N runs of one spec in parallel, reduced to statistics per log tick.

The runs (drawn by ``experiment.load_experiment``: each with its own values of the varied
keys and its own noise seed) are split into batches over a process pool. A worker simulates
its runs, keeps the first K as full MCAPs, and returns the error signals; the parent holds
them as an (N, ticks, signals) float64 array (N·ticks·signals·8 bytes: 960 MB for 1000
runs × 20 001 ticks × 6 signals; refused past ``MAX_BYTES``) and writes ``<name>-mc.mcap``:
per tick and per error signal the mean, the (population) std, the 5th, 50th and 95th
percentiles (numpy's linear interpolation) and max |·| over the runs, on ``/mc/<topic>``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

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
from .mcap_fast import FastRunWriter
from .mcap_out import ChannelDef
from .provenance import created_ns, provenance, version
from .run import run_spec, spec_record, summary_record, summary_signals
from .signals import COL, REGULATION_SIGNALS, UNITS
from .timing import timing

STATS = ("mean", "std", "p05", "p50", "p95", "max_abs")
MAX_BYTES = 8 * 2**30  # the signals of every run, held in memory for the percentiles
BATCH = 8  # runs per task: large enough to amortise the process hop, small to balance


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
    """Run the Monte Carlo; if ``should_stop()`` turns true, the batches not started are
    dropped, no statistics file is written (they would not be over N runs) and the index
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
    values = np.empty((len(runs), grid.n_ticks, len(signals)))
    rows: list[dict | None] = [None] * len(runs)
    batches = [runs[i : i + BATCH] for i in range(0, len(runs), BATCH)]
    workers = workers or workers_for(len(batches))
    done = 0

    def collect(batch_result) -> None:
        nonlocal done
        for index, series, row in batch_result:
            values[index] = series
            rows[index] = row
            done += 1
            if report:
                report(done, len(runs), row)

    args = [(batch, str(folder), mc.keep, signals, command) for batch in batches]
    map_in_pool(_simulate_batch, args, lambda i, result: collect(result), workers, should_stop)
    finished = [row for row in rows if row is not None]
    if len(finished) == len(runs):
        stats_file = folder / f"{experiment.name}-mc.mcap"
        write_statistics(stats_file, experiment, values, signals, grid.tick_ns, finished, command)
    write_index(folder, experiment, finished)
    return BatchResult(folder, finished)


def _simulate_batch(batch: list[PlannedRun], folder: str, keep: int, signals, command):
    columns = [COL[s] for s in signals]
    out = []
    for run in batch:
        series: list[np.ndarray] = []
        path = Path(folder) / f"{run.stem}.mcap" if run.index < keep else None
        result = run_spec(
            run.loaded,
            path,
            variant=run.variant,
            command=command,
            should_stop=worker_stop(),
            on_block=lambda first, rows, series=series: series.append(rows[:, columns].copy()),
        )
        row = index_row(run, path.name if path else "", result.summary)
        row["kept"] = path is not None
        out.append((run.index, np.concatenate(series), row))
    return out


def statistics(values: np.ndarray) -> dict[str, np.ndarray]:
    """Per tick and signal, over the runs (axis 0): the six statistics of ``STATS``."""
    p05, p50, p95 = np.percentile(values, [5, 50, 95], axis=0)
    return {
        "mean": values.mean(axis=0),
        "std": values.std(axis=0),
        "p05": p05,
        "p50": p50,
        "p95": p95,
        "max_abs": np.abs(values).max(axis=0),
    }


def write_statistics(
    path: Path,
    experiment: Experiment,
    values: np.ndarray,
    signals,
    tick_ns: int,
    rows: list[dict],
    command,
) -> None:
    fields = mc_fields(signals)
    channels = []
    for topic, entries in fields.items():
        names = ["t"] + [name for name, _, _ in entries]
        schema = {
            "title": "diffobs" + topic.replace("/", "."),
            "description": f"Monte Carlo statistics over {len(values)} runs, per log tick",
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
        block = 1000
        for start in range(0, values.shape[1], block):
            stats = statistics(values[:, start : start + block])
            n = stats["mean"].shape[0]
            times = [(start + i) * tick_ns for i in range(n)]
            dense = []
            for topic, entries in fields.items():
                table = np.empty((n, len(entries) + 1))
                table[:, 0] = [t / 1e9 for t in times]
                for j, (_, signal, stat) in enumerate(entries, start=1):
                    table[:, j] = stats[stat][:, signals.index(signal)]
                template = '{"t":%r,' + ",".join(f'"{name}":%r' for name, _, _ in entries) + "}"
                dense.append((topic, [(template % tuple(r)).encode() for r in table.tolist()]))
            writer.write_ticks(times, dense)
        failed = [r for r in rows if r["status"] != "ok" or not r["checks_passed"]]
        summary = {
            "status": "ok" if not failed else "failed",
            "kind": "monte-carlo",
            "runs": len(rows),
            "failed_runs": len(failed),
            "t_end": (values.shape[1] - 1) * tick_ns / 1e9,
            "metrics": {},
            "checks": [],
        }
        writer.add_metadata("diffobs.summary", summary_record(summary))
        writer.add_metadata("diffobs.mc", {"draws": json.dumps([r["overrides"] for r in rows])})
        writer.finish()
    os.replace(part, path)
