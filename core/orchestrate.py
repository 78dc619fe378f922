"""The one way an experiment of several runs is run: where its runs go is chosen here.

- variants or a sweep, on this machine: a process a core (:func:`~.runs.batch.run_batch`);
- a Monte Carlo, on this machine: its runs advanced together on a thread a core
  (:func:`~.runs.montecarlo.run_monte_carlo`);
- either, on a Dask cluster (``target``): :func:`~.cluster.on_cluster.run_on_cluster`, which
  writes the files, index and statistics the local run writes.

Each writes ``out_dir/<name>/`` with its ``index.json`` and returns a :class:`BatchResult`;
what they take in common is taken here, once. A trade-off study (``tradeoff:``) is not an
experiment of runs but a study of settings (:func:`~.runs.tradeoff.run_tradeoff`), and one
run is ``run_spec``'s.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .cluster.connect import ClusterTarget
from .cluster.on_cluster import run_on_cluster
from .errors import DiffobsError
from .runs.batch import BatchResult, Report, run_batch
from .runs.montecarlo import Progress, run_monte_carlo
from .spec.experiment import Experiment


def run_experiment(
    experiment: Experiment,
    out_dir: Path,
    *,
    target: ClusterTarget | None = None,
    workers: int | None = None,
    report: Report | None = None,
    progress: Progress | None = None,
    command: list[str] | None = None,
    should_stop: Callable[[], bool] = lambda: False,
    on_start: Callable[[], None] | None = None,
    resume: bool = False,
    note: Callable[[str], None] | None = None,
) -> BatchResult:
    """Run every run of ``experiment`` into ``out_dir/<name>/`` and write its index.

    ``target`` a Dask cluster (:func:`~.cluster.connect.cluster_target`), None for this
    machine, whose ``workers`` (processes for variants and sweeps, threads for a Monte
    Carlo; one a core by default) do the work. ``report(done, total, row)`` hears each run's
    index row as it ends (a Monte Carlo's at the end); ``progress(done, total)`` a Monte
    Carlo's slabs of ticks. When ``should_stop()`` turns true the runs end ``interrupted``
    or ``not-run`` and the index is still written. ``on_start()`` is called once the output
    folder is this command's. ``resume`` keeps the runs of the folder's index that are
    planned again and whole (its line to ``note``); on this machine only.
    """
    if experiment.tradeoff is not None:
        raise DiffobsError(f"{experiment.name} is a trade-off study: run_tradeoff runs it")
    if target is not None:
        if resume:
            raise DiffobsError(
                f"--resume runs here only, not on the Dask cluster {target.label}: drop "
                "--scheduler/--scheduler-file (or unset DASK_SCHEDULER_ADDRESS)"
            )
        return run_on_cluster(
            experiment, out_dir, target, report=report, progress=progress, command=command,
            should_stop=should_stop, on_start=on_start,
        )  # fmt: skip
    if experiment.monte_carlo is not None:
        return run_monte_carlo(
            experiment, out_dir, workers=workers, report=report, progress=progress,
            command=command, should_stop=should_stop, on_start=on_start, resume=resume,
            note=note,
        )  # fmt: skip
    return run_batch(
        experiment, out_dir, workers=workers, report=report, command=command,
        should_stop=should_stop, on_start=on_start, resume=resume, note=note,
    )  # fmt: skip
