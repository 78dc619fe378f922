"""What a Dask worker runs for an experiment: a chunk of its runs, a Monte Carlo group's
signals, the statistics of a range of ticks, the check that it can write the output folder.

Every task gets the experiment as its source, one shared future (shipped to each worker
once, by ``Client.scatter(broadcast=True)``): the spec file as read and patched, and its
``--set`` options, a few kB whatever the number of runs. A task plans its own runs from it
(:func:`planned`), given their indices as one ``range``. A stop request is a
``distributed.Event``: a task runs no new run once it is set, and a running run ends
``interrupted`` between its blocks, as on a local pool.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..runs.batch import not_run_row, run_planned
from ..runs.montecarlo import statistics, stats_messages
from ..runs.tally import RunTally
from ..signals import COL, n_columns
from ..sim.simulate import Simulation
from ..spec.experiment import PlannedRun, plan_experiment

STOP_POLL_S = 0.5  # a worker asks the scheduler about the stop Event at most this often


def _here() -> str:
    from distributed import get_worker

    return get_worker().address


def stop_flag(name: str):
    """A cheap ``should_stop`` for the stop Event ``name``: polled at most every STOP_POLL_S."""
    from distributed import Event

    event = Event(name)
    last, state = [-float("inf")], [False]

    def should_stop() -> bool:
        now = time.monotonic()
        if not state[0] and now - last[0] >= STOP_POLL_S:
            last[0] = now
            state[0] = event.is_set()
        return state[0]

    return should_stop


def planned(source: tuple, indices: range) -> list[PlannedRun]:
    """The runs ``indices`` of the experiment whose ``source`` is ``(document, overrides)``
    (:func:`~diffobs.core.spec.experiment.plan_experiment`): those the client planned, the
    same draws and seeds."""
    document, overrides = source
    return list(plan_experiment(document, overrides, indices).runs)


def run_chunk(source, indices: range, folder: str, command, stop: str, scheduler: str) -> list:
    """Runs ``indices`` of the experiment ``source`` into ``folder``: ``(index, row,
    worker)`` each."""
    worker = _here()
    should_stop = stop_flag(stop)
    where = {"scheduler": scheduler, "worker": worker}
    out = []
    for i, run in zip(indices, planned(source, indices), strict=True):
        if should_stop():
            out.append((i, not_run_row(run), worker))
            continue
        out.append((i, run_planned(run, folder, command, should_stop, where), worker))
    return out


def mc_group(source, indices: range, signals, length: int, ranges, stop: str) -> dict:
    """Runs ``indices`` of a Monte Carlo, whole: their draws (``overrides``, for the client
    to check against its plan), their summaries (None: never started) and their ``signals``
    at every tick, one array per range ``(lo, hi)`` of ``ranges``, (ticks, signals, runs) in
    plan order, as the statistics take them; ``short`` if one ended early (diverged or
    stopped), so there are no statistics over N runs. Blocks of ``length`` ticks, the local
    slabs', feed each run's tally: its metrics add up in the same order, so its index row is
    the local one bit for bit."""
    worker = _here()
    should_stop = stop_flag(stop)
    columns = np.array([COL[s] for s in signals], dtype=np.int64)
    parts = [np.empty((hi - lo, len(signals), len(indices))) for lo, hi in ranges]
    buffer = np.zeros((length, n_columns()))  # every run's blocks, in turn: no fresh pages a run
    runs = planned(source, indices)
    summaries: list[dict | None] = []
    short = False
    for k, run in enumerate(runs):
        if should_stop():
            summaries.append(None)
            short = True
            continue
        sim = Simulation(
            run.loaded.spec, block_ticks=length, should_stop=should_stop, buffer=buffer
        )
        tally = RunTally(run.loaded.spec, run.variant)
        for first, rows in sim:
            tally.add(rows)
            _scatter(rows[:, columns], first, k, ranges, parts)
        short = short or sim.ticks_done < sim.grid.n_ticks
        started = sim.ticks_done > 0 or sim.status != "interrupted"
        summaries.append(tally.of_simulation(sim)[1] if started else None)
    return {
        "first": indices[0],
        "overrides": [run.overrides for run in runs],
        "summaries": summaries,
        "parts": parts,
        "short": short,
        "worker": worker,
    }


def _scatter(block: np.ndarray, first: int, k: int, ranges, parts: list[np.ndarray]) -> None:
    """A run's ``block`` of ticks ``first …`` into its column ``k`` of the ranges' arrays."""
    end = first + len(block)
    for (lo, hi), part in zip(ranges, parts, strict=True):
        a, b = max(lo, first), min(hi, end)
        if a < b:
            part[a - lo : b - lo, :, k] = block[a - first : b - first]


def group_meta(group: dict) -> dict:
    """A group's result without its values: what the client needs for the index."""
    return {k: v for k, v in group.items() if k != "parts"}


def ticks_of(group: dict, r: int) -> np.ndarray:
    """A group's values of its ``r``-th range of ticks, (ticks, signals, runs), on the worker
    that holds the group (no copy: the group array is released with the group)."""
    return group["parts"][r]


def mc_statistics(lo: int, hi: int, signals, tick_ns: int, *parts: np.ndarray):
    """The ``/mc/<topic>`` messages of ticks lo … hi − 1 from every group's values of them,
    concatenated in plan order: the local Monte Carlo's statistics, bit for bit."""
    values = np.concatenate(parts, axis=2)
    return stats_messages(statistics(values), lo, signals, tick_ns)


def probe(folder: str, token: str, dask_worker=None) -> str:
    """On a worker (``Client.run``, which passes ``dask_worker``): read the client's token in
    ``folder`` and write one back; what went wrong, or ''."""
    here = Path(folder)
    try:
        seen = (here / f".diffobs-probe-{token}").read_text()
    except OSError as exc:
        return f"cannot read {folder} ({exc.strerror or exc}): not the folder the client sees"
    if seen != token:
        return f"{folder} holds another client's file: not the folder the client sees"
    name = dask_worker.address.replace("/", "_").replace(":", "_")
    try:
        (here / f".diffobs-probe-{token}-{name}").write_text(token)
    except OSError as exc:
        return f"cannot write {folder} ({exc.strerror or exc})"
    return ""
