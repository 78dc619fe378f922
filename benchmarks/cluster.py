"""The statistics-only Monte Carlo of :mod:`.monte_carlo` on a local Dask cluster of two
worker processes (``--scheduler local:2``) against the local threaded path on the same
cores, both whole ``diffobs run`` commands taking turns; the cluster's start-up is in its
time. The row's note carries the per-task overhead, measured on the same kind of cluster:
the mean time of a trivial task, submitted and gathered in bulk.
"""

from __future__ import annotations

import time
from pathlib import Path

from .measure import DIFFOBS, command, run, take_turns
from .monte_carlo import RUNS, write_spec
from .targets import Side, Target

LIMIT = 1.5  # the Monte Carlo on a 2-process local cluster / the local threaded path
WORKERS = 2
TRIVIAL_TASKS = 500


def task_overhead() -> float:
    """Seconds per trivial task on a local cluster of WORKERS processes."""
    from distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=WORKERS, threads_per_worker=1, processes=True, dashboard_address=None,
        silence_logs=40,
    ) as cluster, Client(cluster) as client:  # fmt: skip
        client.gather(client.map(abs, range(50), pure=False))  # connections up
        start = time.perf_counter()
        client.gather(client.map(abs, range(TRIVIAL_TASKS), pure=False))
        return (time.perf_counter() - start) / TRIVIAL_TASKS


def measure(tmp: Path, quick: bool, rounds: int = 3) -> Target:
    n = 50 if quick else RUNS
    spec = write_spec(tmp, n)
    local = [DIFFOBS, "run", str(spec), "-q", "--out-dir", str(tmp / "local")]
    cluster = [*local[:-1], str(tmp / "cluster"), "--scheduler", f"local:{WORKERS}"]
    run(local)  # numba's caches
    best = take_turns(
        {"cluster": command(cluster), "local": command(local)}, 1 if quick else rounds
    )
    overhead = task_overhead()
    return Target(
        f"Monte Carlo {n} runs on a {WORKERS}-process local Dask cluster / local threads",
        LIMIT,
        Side("--scheduler local:2", best["cluster"], "s"),
        Side("local threads", best["local"], "s"),
        f"per-task overhead {overhead * 1e3:.2f} ms (mean of {TRIVIAL_TASKS} trivial tasks);"
        " the cluster's start-up is in its time",
    )
