"""A real Dask cluster on 127.0.0.1 for the cluster tests: ``dask scheduler`` and two
``dask worker`` processes (one thread each), started by the tests, no mocks."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent
DASK = BIN / "dask"


class Cluster:
    def __init__(self, folder: Path, workers: int = 2) -> None:
        self.file = folder / "scheduler.json"
        env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
        self.scheduler = subprocess.Popen(
            [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(self.file)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
        )  # fmt: skip
        deadline = time.monotonic() + 60
        while not self.file.exists():
            assert time.monotonic() < deadline, "the scheduler never wrote its file"
            time.sleep(0.1)
        self.address = json.loads(self.file.read_text())["address"]
        self.workers = [self.start_worker() for _ in range(workers)]
        self.wait_for(workers)

    def start_worker(self) -> subprocess.Popen:
        return subprocess.Popen(
            [str(DASK), "worker", "--scheduler-file", str(self.file), "--nworkers", "1",
             "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip

    def wait_for(self, n: int) -> None:
        from distributed import Client

        with Client(scheduler_file=str(self.file), timeout="30s") as client:
            client.wait_for_workers(n, timeout=60)

    def worker_pids(self) -> list[int]:
        """The processes that run tasks (``dask worker`` forks a nanny's child)."""
        from distributed import Client

        with Client(scheduler_file=str(self.file), timeout="30s") as client:
            return sorted(client.run(os.getpid).values())

    def close(self) -> None:
        for proc in [*self.workers, self.scheduler]:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in [*self.workers, self.scheduler]:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("dask"))
    yield c
    c.close()


@pytest.fixture
def own_cluster(tmp_path_factory):
    """A cluster of its own, for a test that kills part of it."""
    c = Cluster(tmp_path_factory.mktemp("dask-own"))
    yield c
    c.close()
