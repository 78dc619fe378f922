"""The statistics-only Monte Carlo of :mod:`.monte_carlo` on a local Dask cluster of two
worker processes (``--scheduler local:2``) against the local threaded path on the same
cores, both whole ``diffobs run`` commands taking turns; the cluster's start-up is in its
time. The row's note carries, beside the ratio, the LocalCluster's own start-up (the command's
``connect`` to a local cluster of WORKERS processes until they are up, then its close, taking
its turn with the two commands; the median of the rounds) and the per-task overhead, measured on the
same kind of cluster: the mean time of a trivial task, submitted and gathered in bulk.
"""

from __future__ import annotations

import time
from pathlib import Path

from .measure import DIFFOBS, command, run, take_turns, wall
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


def start_up() -> None:
    """A local cluster of WORKERS processes started as the command starts it, every worker
    up, then closed."""
    from diffobs.core.cluster.connect import ClusterTarget, close, connect

    client = connect(ClusterTarget(local=WORKERS))
    try:
        client.wait_for_workers(WORKERS, timeout=60)
    finally:
        close(client)


def measure(tmp: Path, quick: bool, rounds: int = 3) -> Target:
    n = 50 if quick else RUNS
    spec = write_spec(tmp, n)
    local = [DIFFOBS, "run", str(spec), "-q", "--out-dir", str(tmp / "local")]
    cluster = [*local[:-1], str(tmp / "cluster"), "--scheduler", f"local:{WORKERS}"]
    run(local)  # numba's caches
    median = take_turns(
        {"cluster": command(cluster), "local": command(local), "start-up": wall(start_up)},
        1 if quick else rounds,
    )
    overhead = task_overhead()
    return Target(
        f"Monte Carlo {n} runs on a {WORKERS}-process local Dask cluster / local threads",
        LIMIT,
        Side("--scheduler local:2", median["cluster"], "s"),
        Side("local threads", median["local"], "s"),
        f"the LocalCluster's start-up {median['start-up']:.2f} s (in the cluster's time);"
        f" per-task overhead {overhead * 1e3:.2f} ms (mean of {TRIVIAL_TASKS} trivial tasks)",
    )
