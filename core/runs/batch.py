"""Run every planned run of an experiment in parallel and write its index.

Runs go to ``OUT_DIR/<spec name>/<stem>.mcap`` across a process pool (one worker per core);
results are collected by plan order, so the index and the exit code do not depend on which
run finishes first. ``index.json`` and ``index.csv`` hold one row per run: its overrides,
status, metrics and checks.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
import multiprocessing
import os
import signal
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import orjson

from ..errors import WriteError
from ..spec.experiment import Experiment, PlannedRun
from .folder import experiment_folder
from .frame import write_whole
from .resume import resumable
from .run import run_spec
from .warm_up import warm_up_all, warm_ups

Report = Callable[[int, int, dict], None]  # (runs done, runs in all, the finished run's row)
INDEX_PERIOD_S = 1.0  # the index is rewritten at most this often while runs finish


@dataclass(frozen=True)
class BatchResult:
    folder: Path
    rows: list[dict]
    statistics: Path | None = None  # a Monte Carlo's <name>-mc.mcap, when it was written

    @property
    def interrupted(self) -> bool:
        return any(r["status"] in ("interrupted", "not-run") for r in self.rows)

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.rows if row_failed(r)]

    @property
    def exit_code(self) -> int:
        return 1 if self.failed else 0


def workers_for(n_runs: int) -> int:
    return max(1, min(n_runs, os.cpu_count() or 1))


def run_batch(
    experiment: Experiment,
    out_dir: Path,
    *,
    workers: int | None = None,
    report: Report | None = None,
    command: list[str] | None = None,
    should_stop: Callable[[], bool] = lambda: False,
    on_start: Callable[[], None] | None = None,
    resume: bool = False,
    note: Callable[[str], None] | None = None,
) -> BatchResult:
    """Simulate every run of ``experiment`` into ``out_dir/<name>/`` and write the index.

    When ``should_stop()`` turns true (Ctrl-C, SIGTERM), the running runs finish their files
    as ``interrupted``, the runs not started are listed as ``not-run``, and the index is
    still written. The index is also rewritten (atomically, at most once a second) as runs
    finish, the others listed as ``pending``: a command killed outright leaves the rows it
    finished. Another process writing the same folder makes this one refuse before it
    writes anything (:func:`~.folder.experiment_folder`); ``on_start()`` is called once the
    folder is ours. With ``resume``, the runs of the folder's index that are planned again
    and whole are kept as they are (:func:`~.resume.resumable`, whose line goes to
    ``note``) and only the others run; ``report`` hears the kept ones first.
    """
    folder = Path(out_dir) / experiment.name
    with experiment_folder(folder):
        kept = resumable(folder, experiment).said(note) if resume else {}
        if on_start:
            on_start()
        return _run_locked(experiment, folder, workers, report, command, should_stop, kept)


def _run_locked(
    experiment: Experiment,
    folder: Path,
    workers: int | None,
    report: Report | None,
    command: list[str] | None,
    should_stop: Callable[[], bool],
    kept: dict[int, dict],
) -> BatchResult:
    """:func:`run_batch` in its locked folder, the ``kept`` rows (by plan index) as
    they are."""
    planned = list(experiment.runs)
    rows: list[dict | None] = [kept.get(i) for i in range(len(planned))]
    todo = [i for i in range(len(planned)) if i not in kept]
    workers = workers or workers_for(len(todo))
    done = len(kept)
    if report:  # the kept runs first, as if they had just finished
        for k, i in enumerate(sorted(kept), start=1):
            report(k, len(planned), kept[i])
    written = -math.inf  # when the index was last rewritten (time.monotonic)

    full = False  # a run could not write its file: start no more

    def finished(i: int, row: dict) -> None:
        nonlocal done, written, full
        rows[i] = row
        done += 1
        full = full or row["status"] == "failed"
        if report:
            report(done, len(planned), row)
        # so a killed command leaves the rows it finished; at most once a second, so a
        # sweep of many short runs does not rewrite a growing index after every one
        if done < len(planned) and time.monotonic() - written >= INDEX_PERIOD_S:
            with contextlib.suppress(OSError):  # a full disk: the final index will say so
                write_index(folder, experiment, _filled(rows, planned, "pending"))
            written = time.monotonic()

    args = [(planned[i], str(folder), command) for i in todo]
    # every observer's code once here, not in every worker
    warm_up_all(warm_ups(planned[i].loaded.spec for i in todo))

    def landed(k: int, row: dict) -> None:
        finished(todo[k], row)

    map_in_pool(run_planned, args, landed, workers, lambda: full or should_stop())
    filled = _filled(rows, planned, "not-run")
    try:
        write_index(folder, experiment, filled)
    except OSError as exc:
        n_kept = sum(row["status"] not in ("failed", "not-run") for row in filled)
        raise WriteError(
            str(folder / "index.json"),
            f"cannot write the index ({exc.strerror or exc}); the {n_kept} runs finished are "
            "kept in their files",
        ) from None
    return BatchResult(folder, filled)


def _filled(rows: list[dict | None], planned: list[PlannedRun], status: str) -> list[dict]:
    """``rows`` with a row of ``status`` (``pending``: still to finish; ``not-run``) for each
    planned run that has none."""
    return [
        row if row is not None else not_run_row(run, status)
        for row, run in zip(rows, planned, strict=True)
    ]


def not_run_row(run: PlannedRun, status: str = "not-run") -> dict:
    """The index row of a run with no result (yet)."""
    return {
        "file": "",
        "variant": run.variant,
        "overrides": run.overrides,
        "status": status,
        "t_end": 0.0,
        "checks_passed": 0,
        "checks_total": 0,
        "checks": [],
        "metrics": {},
    }


def map_in_pool(
    function: Callable,
    args: Sequence[tuple],
    on_result: Callable[[int, Any], None],
    workers: int,
    should_stop: Callable[[], bool],
) -> None:
    """``on_result(i, function(*args[i]))`` for every task, over ``workers`` processes.

    Once ``should_stop()`` is true the tasks not started are cancelled and the running ones
    see :func:`worker_stop` turn true (they finish their files as interrupted).
    """
    global _INLINE_STOP
    if workers == 1:
        _INLINE_STOP = should_stop
        try:
            for i, a in enumerate(args):
                if should_stop():
                    break
                on_result(i, function(*a))
        finally:
            _INLINE_STOP = None
        return
    context = multiprocessing.get_context("fork")
    stop = context.Event()
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_init_worker, initargs=(stop,)
    ) as pool:
        futures = {pool.submit(function, *a): i for i, a in enumerate(args)}
        pending = set(futures)
        while pending:
            ready, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
            for future in ready:
                if not future.cancelled():
                    on_result(futures[future], future.result())
            if should_stop() and not stop.is_set():
                stop.set()
                for future in pending:
                    future.cancel()


_WORKER_STOP = None  # the parent's stop Event, in a worker process
# the caller's should_stop, when tasks run in this process
_INLINE_STOP: Callable[[], bool] | None = None


def _init_worker(stop) -> None:
    """In each worker: the parent decides about Ctrl-C; the worker watches its Event."""
    global _WORKER_STOP
    _WORKER_STOP = stop
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def worker_stop() -> Callable[[], bool] | None:
    """In a worker process: whether the parent asked the runs to stop."""
    return _WORKER_STOP.is_set if _WORKER_STOP is not None else _INLINE_STOP


def run_planned(
    run: PlannedRun,
    folder: str,
    command: list[str] | None,
    should_stop: Callable[[], bool] | None = None,
    where: dict[str, str] | None = None,
) -> dict:
    """One run (in a worker, or inline); returns its index row (plain data, crosses processes).

    A run that cannot write its file (a full disk) has the row of a ``failed`` run, with the
    error's one line under ``error``. ``should_stop`` defaults to the pool's
    (:func:`worker_stop`); ``where`` goes into the file's provenance."""
    should_stop = should_stop or worker_stop()
    try:
        result = run_spec(
            run.loaded,
            Path(folder) / f"{run.stem}.mcap",
            variant=run.variant,
            command=command,
            should_stop=should_stop,
            where=where,
        )
    except WriteError as exc:
        return {**not_run_row(run, "failed"), "error": str(exc)}
    return index_row(run, result.path.name, result.summary)


def row_failed(row: dict) -> bool:
    """Whether an index row is a run that did not end ``ok`` or failed one of its checks."""
    return row["status"] != "ok" or row["checks_passed"] < row["checks_total"]


OUTCOMES = ("ok", "failed", "interrupted", "not run")


def row_outcome(row: dict) -> str:
    """How a run of the index ended, one of :data:`OUTCOMES`: ``ok`` (every check passed),
    ``interrupted``, ``not run`` (never started), else ``failed`` (diverged, not written,
    or a check failed)."""
    if row["status"] == "interrupted":
        return "interrupted"
    if row["status"] == "not-run":
        return "not run"
    return "failed" if row_failed(row) else "ok"


def outcome_counts(rows) -> str:
    """``26 runs: 14 ok, 4 interrupted, 8 not run``: the outcomes that occur, in order."""
    counts = {outcome: 0 for outcome in OUTCOMES}
    for row in rows:
        counts[row_outcome(row)] += 1
    shown = [f"{n} {outcome}" for outcome, n in counts.items() if n or outcome == "failed"]
    return f"{len(rows)} runs: " + ", ".join(shown)


def index_row(run: PlannedRun, file: str, summary: dict) -> dict:
    """A run's row of the index: ``checks_passed`` of its ``checks_total`` checks passed."""
    checks = summary.get("checks", [])
    return {
        "file": file,
        "variant": run.variant,
        "overrides": run.overrides,
        "status": summary["status"],
        "t_end": summary["t_end"],
        "checks_passed": sum(bool(c["passed"]) for c in checks),
        "checks_total": len(checks),
        "checks": checks,
        "metrics": summary.get("metrics", {}),
    }


def write_index(
    folder: Path,
    experiment: Experiment,
    rows: Sequence[dict],
    cluster: dict | None = None,
    statistics: Path | None = None,
) -> None:
    """``index.json`` (everything) and ``index.csv`` (one flat row per run), each atomically;
    ``cluster`` (the scheduler, and the worker of each run) and ``statistics`` (a Monte
    Carlo's statistics file, if it was written) go into index.json only."""
    document = {
        "spec": experiment.name,
        "file": experiment.base.path.name,
        "seed": experiment.base.spec.seed,
        "runs": list(rows),
        **({"statistics": statistics.name} if statistics is not None else {}),
        **({"cluster": cluster} if cluster is not None else {}),
    }
    # orjson writes the values json.dumps would (floats as their shortest round-trip
    # decimal), in C. A row holds no NaN or inf (a run's metrics are over finite rows),
    # which orjson would write as null.
    text = orjson.dumps(document, option=orjson.OPT_INDENT_2).decode()
    write_whole(folder / "index.json", text + "\n")
    write_whole(folder / "index.csv", index_csv(rows))


METRICS = ("final", "peak", "rms", "late_rms")  # index.csv's columns of each signal


def index_csv(rows: Sequence[dict]) -> str:
    keys = list(dict.fromkeys(k for row in rows for k in row["overrides"]))
    signals = list(dict.fromkeys(s for row in rows for s in row["metrics"]))
    header = ["file", "variant", *keys, "status", "t_end"]
    header += [f"{s}_{m}" for s in signals for m in METRICS]
    header += ["checks_passed", "checks_total", "checks_failed"]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        metrics = row["metrics"]
        failed = [c["name"] for c in row["checks"] if not c["passed"]]
        writer.writerow(
            [
                row["file"],
                row["variant"],
                *(row["overrides"].get(k, "") for k in keys),
                row["status"],
                repr(row["t_end"]),
                *(
                    repr(metrics[s][m]) if metrics.get(s, {}).get(m) is not None else ""
                    for s in signals
                    for m in METRICS
                ),
                row["checks_passed"],
                row["checks_total"],
                "; ".join(failed),
            ]
        )
    return buffer.getvalue()
