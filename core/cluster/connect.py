"""Reaching a Dask scheduler: an address, a scheduler file, a local cluster, or Dask's own
``DASK_SCHEDULER_ADDRESS`` (read through ``dask.config``, as Dask's tools read it).

dask and distributed are an optional extra (``pip install 'diffobs[dask]'``): without them
the cluster options are refused in one line that says what to install.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass

from ..errors import DiffobsError

INSTALL = "pip install 'diffobs[dask]'"
_LOCAL = re.compile(r"^local(?::(\d+))?$")


class ClusterError(DiffobsError):
    """The cluster cannot be used: dask missing, the scheduler unreachable or gone, a worker
    that cannot write the output folder. Bad input (exit 2) unless raised mid-run (exit 1)."""

    def __init__(self, reason: str, exit_code: int = 2) -> None:
        super().__init__(reason)
        self.reason, self.exit_code = reason, exit_code

    def __reduce__(self):
        return type(self), (self.reason, self.exit_code)


@dataclass(frozen=True)
class ClusterTarget:
    """Where to run: ``address`` (tcp://…), ``file`` (a scheduler file) or ``local`` workers."""

    address: str | None = None
    file: str | None = None
    local: int | None = None

    @property
    def label(self) -> str:
        if self.local is not None:
            return f"local:{self.local}"
        return self.address or f"scheduler file {self.file}"


def cluster_target(scheduler: str | None, scheduler_file: str | None) -> ClusterTarget | None:
    """The cluster the options (or DASK_SCHEDULER_ADDRESS) name; None: run on this machine.
    A cluster needs dask.distributed: without it, one line says what to install."""
    target = _target(scheduler, scheduler_file)
    if target is not None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ClusterError(
                f"running on a Dask cluster needs dask.distributed: {INSTALL}"
            ) from None
    return target


def _target(scheduler: str | None, scheduler_file: str | None) -> ClusterTarget | None:
    if scheduler and scheduler_file:
        raise ClusterError("give --scheduler or --scheduler-file, not both")
    if scheduler_file:
        return ClusterTarget(file=scheduler_file)
    if scheduler is None:
        address = _configured_address()
        return ClusterTarget(address=address) if address else None
    match = _LOCAL.match(scheduler)
    if match:
        n = int(match.group(1)) if match.group(1) else None
        if n == 0:
            raise ClusterError("--scheduler local:N needs N ≥ 1 worker processes")
        return ClusterTarget(local=n if n is not None else _cores())
    if "://" not in scheduler and ":" not in scheduler:
        raise ClusterError(
            f"--scheduler {scheduler}: give tcp://HOST:PORT, local or local:N processes"
        )
    return ClusterTarget(address=scheduler)


def _cores() -> int:
    import os

    return os.cpu_count() or 1


def _configured_address() -> str | None:
    """Dask's ``scheduler-address`` setting (DASK_SCHEDULER_ADDRESS), if dask is installed."""
    try:
        import dask.config
    except ImportError:
        import os

        if os.environ.get("DASK_SCHEDULER_ADDRESS"):
            raise ClusterError(
                f"DASK_SCHEDULER_ADDRESS is set but dask is not installed: {INSTALL}"
            ) from None
        return None
    return dask.config.get("scheduler-address", None) or None


def connect(target: ClusterTarget):
    """A ``distributed.Client`` of ``target`` (and its LocalCluster, closed with it)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ClusterError(f"running on a Dask cluster needs dask.distributed: {INSTALL}") from None
    # The client's own logging would print a traceback when the scheduler goes away; the
    # command says what happened in one line instead (the workers keep their logs).
    for name in ["distributed", *logging.root.manager.loggerDict]:
        if name.startswith("distributed"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
    try:
        if target.local is not None:
            import dask.config

            # Dask's statistical profiler samples each task's thread every 10 ms, taking the
            # GIL from a run's Python between kernel calls; a local cluster runs without it.
            dask.config.set({"distributed.worker.profile.enabled": False})
            cluster = LocalCluster(
                n_workers=target.local,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=40,  # logging.ERROR: the command's own output stays readable
            )
            client = Client(cluster)
            client._diffobs_cluster = cluster  # type: ignore[attr-defined]  # closed with it (see close)
            return client
        if target.file:
            return Client(scheduler_file=target.file, timeout="20s")
        return Client(target.address, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClusterError(f"cannot reach the Dask scheduler {target.label}: {exc}") from None


def close(client) -> None:
    cluster = getattr(client, "_diffobs_cluster", None)
    try:
        client.close(timeout=10)
    except Exception:  # closing a client whose scheduler is gone
        pass
    if cluster is not None:
        try:
            cluster.close(timeout=10)
        except Exception:
            pass
