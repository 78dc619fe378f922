"""An experiment of several runs on a Dask cluster: the same files, index and statistics as
on this machine (:mod:`diffobs.core.runs.batch`, :mod:`diffobs.core.runs.montecarlo`).

- The experiment's source (its spec file as read and patched, and the ``--set`` options) is
  scattered to every worker once; a task carries a range of run indices and plans those
  runs itself, so what a worker receives does not grow with the number of runs.
- Runs are grouped into about ``TASKS_PER_WORKER`` tasks a worker, so the scheduler's cost
  per task (a few ms) stays small beside the runs'.
- Workers write run files into ``OUT_DIR/<name>/``, which every worker must see (a shared
  filesystem): each worker reads a token the client wrote there and writes one back before
  any run starts (:func:`~.tasks.probe`).
- A worker lost mid-task: the scheduler runs the task again elsewhere (Dask's own
  rescheduling); the run files it rewrites are renamed whole, so nothing is duplicated.
- Ctrl-C or SIGTERM (``should_stop``) sets a ``distributed.Event``: running runs end
  ``interrupted``, runs not started are ``not-run``, and the index is written.
- The scheduler gone: a :class:`~.connect.ClusterError` (exit 1), once the finished runs'
  rows are in the index.
- A Monte Carlo: each group task simulates its runs whole and keeps their error signals on
  its worker; per range of ticks a task on each group's worker takes its slice, and one
  task computes the statistics over all N runs in plan order (bit for bit the local
  ones); the client writes them in tick order. The cluster holds N × ticks × signals
  doubles at most (the groups' values until their slices are taken).
"""

from __future__ import annotations

import json
import math
import secrets
import time
from collections.abc import Callable
from pathlib import Path

from ..errors import DiffobsError
from ..runs.batch import BatchResult, Report, index_row, not_run_row, write_index
from ..runs.channels import mc_signals
from ..runs.folder import experiment_folder
from ..runs.montecarlo import StatisticsFile, slab_length
from ..sim.timing import timing
from ..spec.experiment import Experiment
from . import tasks
from .connect import ClusterError, ClusterTarget, close, connect

TASKS_PER_WORKER = 4  # enough to balance uneven runs; few enough that overhead stays small
STATS_TICKS = 4096  # at most this many ticks per statistics task of a Monte Carlo
Progress = Callable[[int, int], None]


def run_on_cluster(
    experiment: Experiment,
    out_dir: Path,
    target: ClusterTarget,
    *,
    report: Report | None = None,
    progress: Progress | None = None,
    command: list[str] | None = None,
    should_stop: Callable[[], bool] = lambda: False,
    on_start: Callable[[], None] | None = None,
) -> BatchResult:
    """Run ``experiment`` on the cluster ``target`` into ``out_dir/<name>/``."""
    folder = Path(out_dir) / experiment.name
    with experiment_folder(folder):
        client = connect(target)
        try:
            _check_folder(client, folder)
            if on_start:
                on_start()
            job = _Job(client, experiment, folder, target, report, command, should_stop)
            if experiment.monte_carlo is not None:
                return job.monte_carlo(progress)
            return job.batch()
        finally:
            close(client)


def _workers(client) -> list[str]:
    try:
        client.wait_for_workers(1, timeout=60)
    except TimeoutError:
        raise ClusterError("the Dask scheduler has no worker (waited 60 s)") from None
    return sorted(client.scheduler_info(n_workers=-1)["workers"])


def _check_folder(client, folder: Path) -> None:
    """Refuse, in one line, a cluster one of whose workers cannot write ``folder``."""
    token = secrets.token_hex(8)
    mine = folder / f".diffobs-probe-{token}"
    mine.write_text(token)
    try:
        _workers(client)
        answers = client.run(tasks.probe, str(folder.resolve()), token)
        bad = {w: why for w, why in answers.items() if why}
        if bad:
            worker, why = sorted(bad.items())[0]
            raise ClusterError(
                f"worker {worker}: {why}; every worker must write the output folder "
                f"(a shared filesystem), or give --out-dir on one"
                + (f" ({len(bad)} workers cannot)" if len(bad) > 1 else "")
            )
    finally:
        for path in folder.glob(f".diffobs-probe-{token}*"):
            path.unlink(missing_ok=True)


class _Job:
    def __init__(self, client, experiment, folder, target, report, command, should_stop):
        from distributed import Event

        self.client, self.experiment, self.folder = client, experiment, folder
        self.report, self.command, self.should_stop = report, command, should_stop
        self.scheduler = client.scheduler.address if target.local is None else target.label
        self.stop_name = f"diffobs-stop-{secrets.token_hex(8)}"
        self.stop = Event(self.stop_name, client=client)
        self.shared = client.scatter(source(experiment), broadcast=True, hash=False)
        self.n_workers = len(_workers(client))
        self.runs = list(experiment.runs)
        self.workers: dict[int, str] = {}  # run index → the worker that ran it

    def chunks(self, n: int) -> list[range]:
        return chunks(n, self.n_workers)

    def cluster_record(self) -> dict:
        return {
            "scheduler": self.scheduler,
            "workers": {str(i): w for i, w in sorted(self.workers.items())},
        }

    def _check_plan(self, i: int, overrides: dict, variant: str | None = None) -> None:
        """Refuse a run a worker planned otherwise than this client (another diffobs)."""
        run = self.runs[i]
        if overrides != run.overrides or variant not in (None, run.variant):
            raise ClusterError(
                f"a worker planned run {i} ({run.stem}) otherwise than this client: is the "
                "same diffobs installed on every worker?",
                exit_code=1,
            )

    def _run_chunks(self, n: int, on_row: Callable[[int, dict], None]) -> None:
        """Runs 0 … n − 1 as chunk tasks, ``on_row(i, row)`` as they finish."""
        folder = str(self.folder.resolve())
        args = (folder, self.command, self.stop_name, self.scheduler)
        futures = [
            self.client.submit(tasks.run_chunk, self.shared, chunk, *args, pure=False)
            for chunk in self.chunks(n)
        ]

        def on_result(result: list) -> None:
            for i, row, worker in result:
                self._check_plan(i, row["overrides"], row["variant"])
                self.workers[i] = worker
                on_row(i, row)

        self._collect(futures, on_result)

    def _collect(self, futures, on_result) -> None:
        """Each future's result to ``on_result`` as it finishes; a stop request sets the
        Event and waits for the tasks to come back (runs not started return not-run)."""
        from distributed import as_completed

        pending = as_completed(futures, with_results=False)
        stopped = False
        try:
            while not pending.is_empty():
                if not stopped and self.should_stop():
                    self.stop.set()  # the tasks finish or skip their runs, and come back
                    stopped = True
                ready = pending.next_batch(block=False) if pending.count() else []
                if not ready:
                    time.sleep(0.05)
                    continue
                for future in ready:
                    on_result(future.result())
        except ClusterError:
            raise
        except Exception as exc:  # the scheduler or a worker went away
            for future in futures:
                future.cancel()
            raise _Lost(exc) from None

    def batch(self) -> BatchResult:
        rows: list[dict | None] = [None] * len(self.runs)
        done = 0

        def on_row(i: int, row: dict) -> None:
            nonlocal done
            rows[i] = row
            done += 1
            if self.report:
                self.report(done, len(rows), row)

        try:
            self._run_chunks(len(self.runs), on_row)
        except _Lost as lost:
            done += self._from_files(rows)
            self._finish(rows)
            raise lost.error(done, len(rows)) from None
        return BatchResult(self.folder, self._finish(rows))

    def _from_files(self, rows: list[dict | None]) -> int:
        """The rows of runs whose files were finished but whose task's answer was lost with
        the scheduler: read back from each whole file's summary. Returns how many."""
        from ..record.read import read_mcap

        found = 0
        for i, run in enumerate(self.runs):
            path = self.folder / f"{run.stem}.mcap"
            if rows[i] is not None or not path.is_file():
                continue
            try:
                contents, truncated = read_mcap(path)
                summary = json.loads(contents.metadata["diffobs.summary"]["json"])
            except (DiffobsError, KeyError, ValueError):
                continue
            if truncated is None:
                rows[i] = index_row(run, path.name, summary)
                found += 1
        return found

    def _finish(self, rows: list[dict | None]) -> list[dict]:
        full = [
            r if r is not None else not_run_row(run) for r, run in zip(rows, self.runs, strict=True)
        ]
        write_index(self.folder, self.experiment, full, self.cluster_record())
        return full

    def monte_carlo(self, progress: Progress | None) -> BatchResult:
        experiment = self.experiment
        signals = mc_signals(experiment.base.spec)
        grid = timing(experiment.base.spec)
        kept: dict[int, dict] = {}
        path = self.folder / f"{experiment.name}-mc.mcap"
        stats_file = StatisticsFile(path, experiment, signals, grid.tick_ns, self.command)
        chunks = self.chunks(len(self.runs))
        length = slab_length(grid.n_ticks, len(signals), len(self.runs))
        ranges = self.tick_ranges(grid.n_ticks)
        metas: dict[int, dict] = {}
        try:
            if experiment.monte_carlo.keep:
                keep = experiment.monte_carlo.keep
                self._run_chunks(keep, lambda i, row: kept.__setitem__(i, {**row, "kept": True}))
            submit = self.client.submit
            args = (signals, length, ranges, self.stop_name)
            groups = [submit(tasks.mc_group, self.shared, c, *args, pure=False) for c in chunks]
            # only the groups' summaries come to the client; their values stay on the workers
            meta = [submit(tasks.group_meta, g, pure=False) for g in groups]
            self._collect(meta, lambda result: metas.__setitem__(result["first"], result))
            for first, result in metas.items():
                for i, drawn in enumerate(result["overrides"], start=first):
                    self._check_plan(i, drawn)
            whole = not any(m["short"] for m in metas.values()) and not self.should_stop()
            if whole:
                whole = self._statistics(groups, ranges, signals, grid, stats_file, progress)
        except _Lost as lost:
            stats_file.discard()
            rows = self._mc_rows(chunks, metas, kept)
            write_index(self.folder, experiment, rows, self.cluster_record())
            done = sum(r["status"] not in ("not-run", "interrupted") for r in rows)
            raise lost.error(done, len(rows)) from None
        except BaseException:
            stats_file.discard()
            raise
        rows = self._mc_rows(chunks, metas, kept)
        ok = whole and all(r["status"] == "ok" for r in rows)
        statistics_path = stats_file.finish(rows) if ok else None
        if not ok:
            stats_file.discard()
        write_index(self.folder, experiment, rows, self.cluster_record(), statistics_path)
        if self.report:
            for done, row in enumerate(rows, start=1):
                self.report(done, len(rows), row)
        return BatchResult(self.folder, rows, statistics_path)

    def tick_ranges(self, n_ticks: int) -> list[tuple[int, int]]:
        """The ranges of ticks of a Monte Carlo's statistics tasks, about TASKS_PER_WORKER a
        worker and at most STATS_TICKS ticks each."""
        step = min(STATS_TICKS, math.ceil(n_ticks / (TASKS_PER_WORKER * self.n_workers)))
        return [(lo, min(lo + step, n_ticks)) for lo in range(0, n_ticks, step)]

    def _statistics(self, groups, ranges, signals, grid, stats_file, progress) -> bool:
        """The statistics file, range by range in tick order; False if stopped first."""
        submit = self.client.submit
        pending = []
        for r, (lo, hi) in enumerate(ranges):
            parts = [submit(tasks.ticks_of, g, r, pure=False) for g in groups]
            task = submit(tasks.mc_statistics, lo, hi, signals, grid.tick_ns, *parts, pure=False)
            pending.append(task)
        del groups[:]  # a group's values are released once its slices are taken
        try:
            for k, future in enumerate(pending):
                while not future.done():
                    if self.should_stop():
                        self.client.cancel(pending)
                        return False
                    time.sleep(0.05)
                times, dense = future.result()
                stats_file.write(times, dense)
                if progress:
                    progress(k + 1, len(pending))
        except Exception as exc:  # the scheduler or a worker went away
            raise _Lost(exc) from None
        return True

    def _mc_rows(self, chunks, metas: dict[int, dict], kept: dict[int, dict]) -> list[dict]:
        """Every run's index row, in plan order, from the groups that came back."""
        rows = []
        for chunk in chunks:
            meta = metas.get(chunk[0])
            for j, i in enumerate(chunk):
                run = self.runs[i]
                if meta is not None:
                    self.workers.setdefault(i, meta["worker"])
                if i in kept:
                    rows.append(kept[i])
                    continue
                summary = None if meta is None else meta["summaries"][j]
                row = not_run_row(run) if summary is None else index_row(run, "", summary)
                rows.append({**row, "kept": False})
        return rows


def source(experiment: Experiment) -> tuple:
    """What a worker plans the experiment's runs from (:func:`.tasks.planned`): its spec
    file as read and patched, and the ``--set`` options."""
    return experiment.document, experiment.base.overrides


def chunks(n: int, n_workers: int) -> list[range]:
    """Runs 0 … n − 1 in about TASKS_PER_WORKER ranges a worker, in order."""
    size = max(1, math.ceil(n / (TASKS_PER_WORKER * n_workers)))
    return [range(i, min(i + size, n)) for i in range(0, n, size)]


class _Lost(Exception):
    """The scheduler (or the connection to it) went away mid-experiment."""

    def __init__(self, cause: BaseException) -> None:
        super().__init__(str(cause))
        self.cause = cause

    def error(self, done: int, total: int) -> ClusterError:
        text = " ".join(str(self.cause).split())  # one line
        reason = f"{type(self.cause).__name__}: {text}".rstrip(": ")
        return ClusterError(
            f"lost the Dask cluster ({reason}); the {done} of {total} runs finished are kept, "
            "and the index lists the others as not-run",
            exit_code=1,
        )
