"""Monte Carlo: N runs of one spec, reduced to statistics per log tick.

The runs (drawn by ``experiment.load_experiment``: each with its own values of the varied
keys and its own noise seed) advance together a slab of ticks at a time on one thread per
core (:mod:`~.slabs`); after each slab the threads compute the statistics of
its ticks and this module writes them to ``<name>-mc.mcap``: per tick and per error signal
the mean, the (population) std, the 5th, 50th and 95th percentiles (numpy's linear
interpolation, bit for bit, by :func:`~.group_stats.group_statistics`) and
max |·| over the runs, on ``/mc/<topic>``. The memory is two slab arrays of at most
``LOCAL_SLAB_BYTES`` each (up to 1365 runs of six signals; beyond, of ``MIN_SLAB_TICKS``),
whatever the duration, and each run's own state (its spec, simulation and tally).

The first K runs (``keep``) are also written whole as MCAPs, before the slabs start (their
index rows are their files' summaries). If a run diverged, or the command was stopped,
there are no statistics over N runs and no file; the index lists every run and how it
ended.
"""

from __future__ import annotations

import contextlib
import gc
import json
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DiffobsError, SpecError, WriteError
from ..record.contract import ChannelDef
from ..record.json_rows import encode_rows, template
from ..record.provenance import created_ns, provenance, version
from ..record.writer import FastRunWriter
from ..signals import REGULATION_SIGNALS, UNITS
from ..sim.timing import timing
from ..spec.experiment import Experiment
from .batch import BatchResult, Report, index_row, not_run_row, row_failed, workers_for, write_index
from .channels import ESTIMATE_STATISTICS, mc_signals
from .folder import experiment_folder
from .frame import made_whole, open_exclusive, part_of
from .group_stats import gather_groups, group_statistics
from .output import spec_record, summary_record
from .resume import monte_carlo_done, resumable
from .run import run_spec
from .slabs import SlabRunner
from .warm_up import warm_up

STATS = ("mean", "std", "p05", "p50", "p95", "max_abs")
SLAB_BYTES = 128 * 2**20  # one slab array of a cluster's Monte Carlo (core/cluster)
# One slab array here, every run's signals over its ticks; two alternate. 2 × 16 MiB keeps a
# 1000-run Monte Carlo under 300 MiB (docs/performance.md §Monte Carlo).
LOCAL_SLAB_BYTES = 16 * 2**20
MIN_SLAB_TICKS = 256  # shorter slabs and the Python between a run's blocks would dominate
MAX_SLAB_TICKS = 4096  # longer ones gain nothing, and each thread holds 8 runs' rows of one
MAX_BYTES = 8 * 2**30  # both slab arrays; refused beyond
GATHER_TICKS = 64  # ticks per statistics pass: their (ticks, signals, runs) copy stays in cache
Progress = Callable[[int, int], None]  # (slabs done, slabs in all)


def mc_topic(signal: str) -> str:
    if signal in REGULATION_SIGNALS:
        return "/mc/regulation/error"
    return "/mc/observer/estimate" if signal in ESTIMATE_STATISTICS else "/mc/observer/error"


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
    progress: Progress | None = None,
    command: list[str] | None = None,
    should_stop: Callable[[], bool] = lambda: False,
    slab_ticks: int | None = None,
    on_start: Callable[[], None] | None = None,
    resume: bool = False,
    note: Callable[[str], None] | None = None,
) -> BatchResult:
    """Run the Monte Carlo into ``out_dir/<name>/`` on ``workers`` threads (one per core).

    ``report(done, total, row)`` sees every run's index row at the end, ``progress`` every
    slab. If ``should_stop()`` turns true the runs stop where they are; then, or if a run
    diverged, no statistics file is written (``BatchResult.statistics`` is None) and the
    index lists how every run ended. ``slab_ticks`` overrides the slab length (tests).
    ``on_start()`` is called once the output folder is this command's
    (:func:`~.folder.experiment_folder`). With ``resume`` a whole Monte Carlo of the same
    plan is kept as it is; otherwise the runs written whole are kept and every run runs
    again, since the statistics need all of them (``note`` hears which).
    """
    runs = list(experiment.runs)
    folder = Path(out_dir) / experiment.name
    grids = {timing(r.loaded.spec) for r in runs}
    if len(grids) != 1:
        raise SpecError(
            str(experiment.base.path),
            "monte_carlo.vary",
            "the runs must share one time grid: do not vary duration, dt or rates",
        )
    (grid,) = grids
    signals = mc_signals(experiment.base.spec)
    length = slab_ticks or slab_length(
        grid.n_ticks, len(signals), len(runs), budget=LOCAL_SLAB_BYTES
    )
    size = 2 * len(signals) * len(runs) * length * 8
    if size > MAX_BYTES:
        raise SpecError(
            str(experiment.base.path),
            "monte_carlo.runs",
            f"{len(runs)} runs need {size / 2**30:.1f} GiB for their slabs of {length} ticks; "
            "lower the number of runs",
        )
    with experiment_folder(folder):
        kept = {}
        if resume:
            resumed = resumable(folder, experiment)
            whole = monte_carlo_done(folder, experiment, resumed)
            if whole is not None:
                return _kept_whole(experiment, folder, whole, resumed, report, note)
            kept = resumed.rows
            if note:
                keep = experiment.monte_carlo.keep  # type: ignore[union-attr]  # a Monte Carlo's
                kept_of = f"{len(kept)} of the {keep} runs written whole"
                note(f"resume: kept {kept_of}; all {len(runs)} runs run again for the statistics")
        if on_start:
            on_start()
        try:
            return _run_locked(experiment, runs, folder, grid, signals, length, workers, report,
                               progress, command, should_stop, kept)  # fmt: skip
        except OSError as exc:  # a full disk: the statistics file is gone, say what failed
            if isinstance(exc, DiffobsError):
                raise
            where = exc.filename or folder / f"{experiment.name}-mc.mcap"
            raise WriteError(
                str(where), f"cannot write ({exc.strerror or exc}); no statistics were kept"
            ) from None


def _kept_whole(experiment, folder, rows, resumed, report, note) -> BatchResult:
    """A resumed Monte Carlo that was whole: its index and statistics as they are."""
    if note:
        note(f"resume: kept all {len(rows)} runs and the statistics; nothing to run")
    statistics_path = folder / str(resumed.document["statistics"])
    write_index(folder, experiment, rows, statistics=statistics_path)
    if report:
        for done, row in enumerate(rows, start=1):
            report(done, len(rows), row)
    return BatchResult(folder, rows, statistics_path)


def _run_locked(
    experiment, runs, folder, grid, signals, length, workers, report, progress, command,
    should_stop, kept,
) -> BatchResult:  # fmt: skip
    """:func:`run_monte_carlo` once the checks have passed and the folder is locked; the
    ``kept`` runs' files (by plan index) are not written again."""
    mc = experiment.monte_carlo
    stop = threading.Event()
    threads = min(workers or workers_for(len(runs)), len(runs))
    runner = SlabRunner(runs, signals, grid.n_ticks, length, threads, stop)
    warm_up(runs[0].loaded.spec, monte_carlo=True)  # in this thread, before the threads
    kept = dict(kept)
    to_keep = iter([run for run in runs[: mc.keep] if run.index not in kept])  # for the threads

    def write_kept() -> None:
        for run in to_keep:
            if stop.is_set():
                return
            path = folder / f"{run.stem}.mcap"
            result = run_spec(
                run.loaded, path, variant=run.variant, command=command, should_stop=stop.is_set
            )
            kept[run.index] = {**index_row(run, path.name, result.summary), "kept": True}

    def on_slab(array: np.ndarray, lo: int, hi: int, first: int):
        return slab_messages(array, lo, hi, first, signals, grid.tick_ns)

    stats_file = StatisticsFile(
        folder / f"{experiment.name}-mc.mcap", experiment, signals, grid.tick_ns, command
    )
    # The runs' objects live until the end: the collector's passes over them would be
    # wasted (8 % of the time of 1000 runs); what the loop allocates is freed by refcount.
    gc.freeze()
    try:
        runner.run(
            write_kept,
            on_slab,
            lambda k, parts: _write_slab(stats_file, k, parts, progress, len(runner.slabs)),
            should_stop,
        )
    except BaseException:
        stats_file.discard()
        raise
    finally:
        gc.unfreeze()
    rows = []
    for run in runs:
        if run.index in kept:
            rows.append(kept[run.index])
            continue
        summary = runner.summary(run.index)
        row = not_run_row(run) if summary is None else index_row(run, "", summary)
        rows.append({**row, "kept": False})
    whole = not runner.broken and all(r["status"] == "ok" for r in rows)
    try:
        statistics_path = stats_file.finish(rows) if whole else None
        if not whole:
            stats_file.discard()
    except OSError:
        stats_file.discard()
        raise
    write_index(folder, experiment, rows, statistics=statistics_path)
    if report:
        for done, row in enumerate(rows, start=1):
            report(done, len(rows), row)
    return BatchResult(folder, rows, statistics_path)


def slab_length(n_ticks: int, n_signals: int, n_runs: int, budget: int = SLAB_BYTES) -> int:
    """Ticks per slab: as many as fit ``budget`` bytes, within ``MIN_SLAB_TICKS`` …
    ``MAX_SLAB_TICKS``, spread evenly over the run (20 001 ticks of 1000 runs in 8 slabs of
    2 501 in 128 MiB, not 7 of 2 796 and one of 429). Past ``budget / (n_signals · 8 ·
    MIN_SLAB_TICKS)`` runs the slab grows with them."""
    fit = min(MAX_SLAB_TICKS, max(MIN_SLAB_TICKS, budget // (n_signals * n_runs * 8)))
    slabs = -(-n_ticks // fit)
    return -(-n_ticks // slabs)


def _write_slab(stats_file, k: int, parts: list, progress: Progress | None, n_slabs: int):
    for times, dense in parts:
        stats_file.write(times, dense)
    if progress:
        progress(k + 1, n_slabs)


def statistics(values: np.ndarray) -> dict[str, np.ndarray]:
    """Per tick and signal, over the runs (the last axis of ``values``, (ticks, signals, runs)):
    the six ``STATS``, each equal to numpy's (:mod:`~.group_stats`)."""
    ticks, n_signals, n_runs = values.shape
    stats = group_statistics(values.reshape(-1, n_runs), [5, 50, 95])
    p05, p50, p95 = stats.pop("percentiles").reshape(3, ticks, n_signals)
    out = {name: array.reshape(ticks, n_signals) for name, array in stats.items()}
    return {**out, "p05": p05, "p50": p50, "p95": p95}


def slab_messages(array: np.ndarray, lo: int, hi: int, first: int, signals, tick_ns: int):
    """The ``/mc/<topic>`` messages of ticks ``first + lo … first + hi − 1``, from columns
    ``lo … hi − 1`` of a slab array (:func:`~.group_stats.scatter_runs`); in a
    worker thread."""
    n_signals, _, n_runs, _ = array.shape
    scratch = np.empty((GATHER_TICKS, n_signals, n_runs))
    stats = {name: np.empty((hi - lo, n_signals)) for name in STATS}
    for a in range(lo, hi, GATHER_TICKS):
        b = min(a + GATHER_TICKS, hi)
        gather_groups(array, a, b, scratch)
        for name, values in statistics(scratch[: b - a]).items():
            stats[name][a - lo : b - lo] = values
    return stats_messages(stats, first + lo, signals, tick_ns)


def stats_messages(stats: dict[str, np.ndarray], start: int, signals, tick_ns: int):
    """The ``/mc/<topic>`` messages of :func:`statistics` ``stats`` of the ticks from
    ``start`` on: ``(times, dense)`` for the writer's ``write_ticks``."""
    n = len(next(iter(stats.values())))
    times = [(start + tick) * tick_ns for tick in range(n)]
    dense = []
    for topic, entries in mc_fields(signals).items():
        table = np.empty((n, len(entries) + 1))
        table[:, 0] = [t / 1e9 for t in times]
        for j, (_, signal, stat) in enumerate(entries, start=1):
            table[:, j] = stats[stat][:, signals.index(signal)]
        pattern = template(["t"] + [name for name, _, _ in entries])
        dense.append((topic, encode_rows(pattern, table)))
    return times, dense


class StatisticsFile:
    """``<name>-mc.mcap``, written as ``.part`` slab by slab, renamed when the runs are whole."""

    def __init__(self, path: Path, experiment: Experiment, signals, tick_ns: int, command):
        self.path, self.tick_ns = path, tick_ns
        self.part = part_of(path)
        self._stream = open_exclusive(self.part, path)  # locked, errors said as a run's
        channels = _channels(signals, experiment.monte_carlo.runs)  # type: ignore[union-attr]  # a Monte Carlo's
        self._writer = writer = FastRunWriter(self._stream, channels, version("diffobs"))
        created = created_ns()
        loaded = experiment.base
        for name, text in loaded.sources or ((loaded.path.name, loaded.text),):
            writer.add_attachment(name, "application/yaml", text.encode(), created)
        record = spec_record(loaded, "monte-carlo")
        record["monte_carlo"] = experiment.monte_carlo.model_dump_json()  # type: ignore[union-attr]  # as above
        writer.add_metadata("diffobs.spec", record)
        writer.add_metadata("diffobs.provenance", provenance(command, created))
        self._ticks = 0

    def write(self, times: list[int], dense) -> None:
        self._writer.write_ticks(times, dense)
        self._ticks += len(times)

    def finish(self, rows: list[dict]) -> Path:
        writer = self._writer
        failed = [r for r in rows if row_failed(r)]
        summary: dict[str, Any] = {
            "status": "ok" if not failed else "failed",
            "kind": "monte-carlo",
            "runs": len(rows),
            "failed_runs": len(failed),
            "t_end": (self._ticks - 1) * self.tick_ns / 1e9,
            "metrics": {},
            "checks": [],
            "spread": metric_spread(rows),
        }
        writer.add_metadata("diffobs.summary", summary_record(summary))
        writer.add_metadata("diffobs.mc", mc_record(rows))
        writer.finish()
        self._stream.close()
        made_whole(self.part, self.path)
        return self.path

    def discard(self) -> None:
        """No statistics: the .part goes (its last bytes may not flush on a full disk)."""
        with contextlib.suppress(OSError):
            self._stream.close()
        self.part.unlink(missing_ok=True)


def mc_record(rows: list[dict]) -> dict[str, str]:
    """``diffobs.mc``: in run order, every run's drawn values and noise seed (``draws``) and
    its late RMS of each error signal (``late_rms``, ``{signal: [one value a run]}``, None for
    a run without it), which a report plots against the draws."""
    signals = dict.fromkeys(name for row in rows for name in row.get("metrics", {}))
    late = {
        name: [row.get("metrics", {}).get(name, {}).get("late_rms") for row in rows]
        for name in signals
    }
    return {"draws": json.dumps([r["overrides"] for r in rows]), "late_rms": json.dumps(late)}


def metric_spread(rows: list[dict]) -> dict[str, dict[str, dict[str, float]]]:
    """Over the runs, the mean, std, p05 and p95 of each signal's ``late_rms`` and ``peak``
    (the runs' own metrics, as the index lists them)."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    signals = dict.fromkeys(name for row in rows for name in row.get("metrics", {}))
    for name in signals:
        for metric in ("late_rms", "peak"):
            given = [row["metrics"][name][metric] for row in rows if name in row["metrics"]]
            values = np.array([v for v in given if v is not None], dtype=float)
            if len(values):
                p05, p95 = np.percentile(values, [5, 95])
                out.setdefault(name, {})[metric] = {
                    "mean": float(values.mean()), "std": float(values.std()),
                    "p05": float(p05), "p95": float(p95), "runs": len(values),
                }  # fmt: skip
    return out


def _channels(signals, n_runs: int) -> list[ChannelDef]:
    channels = []
    for topic, entries in mc_fields(signals).items():
        names = ["t"] + [name for name, _, _ in entries]
        schema: dict[str, Any] = {
            "title": "diffobs" + topic.replace("/", "."),
            "description": f"Monte Carlo statistics over {n_runs} runs, per log tick",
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
    return channels
