"""A Monte Carlo's runs advanced together, one slab of log ticks at a time, on threads.

W threads share the work of a slab, each taking the next group of eight runs while there is
one. For slab k (ticks a … b − 1) a thread advances each run of its group by one block (its
:class:`Simulation` has ``block_ticks`` = the slab length, so block k is slab k), feeds the
rows to the run's :class:`RunTally`, then copies the group's error signals together into a
slab array (signals, ticks / 8, runs, 8: the layout of
:func:`~.group_stats.scatter_runs`). Then it waits at a barrier until every run
is through the slab, and takes pieces of the slab's ticks to ``on_slab``, which computes
their statistics (a tick's N values are all in the array by then). Two arrays alternate: a
thread may start slab k + 1 while another still reads slab k, and none can write slab k + 2
before every thread has passed the barrier of k + 1, that is finished reading slab k. The
main thread only collects the pieces and hands them on in tick order.

Threads, not processes: the kernel and the statistics pass are compiled with ``nogil``, so
the threads run in parallel for all but the few microseconds of Python per run and slab, and
the runs' states, tallies and arrays need no copying or shared memory. The memory is two
slab arrays, whatever the duration.

A run that diverges leaves the rest of its row unwritten: from then on there are no
statistics (``broken``), but the other runs go on, so every run gets its status. When
``stop`` is set the threads leave at the next run; the runs not finished end
``interrupted``.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Sequence

import numpy as np

from ..signals import COL, n_columns
from ..sim.simulate import Simulation
from ..spec.experiment import PlannedRun
from .group_stats import scatter_runs
from .tally import RunTally

GROUP = 8  # runs advanced, then copied into the slab, together
PIECE_TICKS = 128  # ticks per statistics task: small, so the threads end a slab together
OnSlab = Callable[[np.ndarray, int, int, int], object]  # (array, lo, hi, first tick) → result


class _Stopped(Exception):
    pass


class SlabRunner:
    """The runs, their simulations and tallies, and the two slab arrays of W threads."""

    def __init__(
        self,
        runs: Sequence[PlannedRun],
        signals: Sequence[str],
        n_ticks: int,
        length: int,
        threads: int,
        stop: threading.Event,
    ) -> None:
        self.runs, self.threads, self.stop = list(runs), threads, stop
        self.columns = np.array([COL[s] for s in signals], dtype=np.int64)
        self.slabs = [(a, min(a + length, n_ticks)) for a in range(0, n_ticks, length)]
        n = len(self.runs)
        self.sims = [
            Simulation(run.loaded.spec, block_ticks=length, should_stop=stop.is_set)
            for run in self.runs
        ]
        self.tallies = [RunTally(run.loaded.spec, run.variant) for run in self.runs]
        self._blocks = [iter(sim) for sim in self.sims]
        # The work of a slab, taken by whichever thread is free (next() on a shared
        # iterator is atomic): groups of GROUP runs, then pieces of ticks.
        self._groups = [iter(range(0, n, GROUP)) for _ in self.slabs]
        pieces = [range(0, b - a, PIECE_TICKS) for a, b in self.slabs]
        self._pieces = [iter(p) for p in pieces]
        self._n_pieces = [len(p) for p in pieces]
        # A thread advances a group each run into rows of its own, then copies the group
        # into the slab together (group_stats.scatter_runs).
        self._rows = [np.zeros((GROUP, length, n_columns())) for _ in range(threads)]
        blocks = -(-length // 8)  # the layout of group_stats.scatter_runs
        self._arrays = [np.empty((len(signals), blocks, n, 8)) for _ in range(2)]
        # The first touch of the second array (page faults, pages zeroed) on a thread of its
        # own, while this one loads the kernel and the others write slab 0 into the first
        # (numpy's fill releases the GIL); slab 1 waits for it.
        self._second_ready = threading.Event()
        self._touch = threading.Thread(target=self._touch_second, daemon=True)
        self._touch.start()
        self._barrier = threading.Barrier(threads)
        self._results: queue.Queue = queue.Queue()
        self.broken = False  # a run ended early: no statistics over N runs
        self.error: BaseException | None = None

    def run(
        self,
        before: Callable[[], None],
        on_slab: OnSlab,
        collect: Callable[[int, list], None],
        should_stop: Callable[[], bool],
    ) -> None:
        """Each thread first calls ``before()`` (the kept runs' files), then goes through
        the slabs; ``collect(k, results)`` gets slab k's ``on_slab`` results in tick order,
        in this thread, in slab order. Returns when every thread is done; re-raises a
        thread's error."""
        threads = [
            threading.Thread(target=self._work, args=(w, before, on_slab), daemon=True)
            for w in range(self.threads)
        ]
        for thread in threads:
            thread.start()
        try:
            self._collect(collect, should_stop)
        except BaseException:  # an error here (or a KeyboardInterrupt): stop the threads
            self.stop.set()
            self._barrier.abort()
            raise
        finally:
            for thread in threads:
                thread.join()
            self._touch.join()
        if self.error is not None:
            raise self.error
        for sim, blocks in zip(self.sims, self._blocks, strict=True):
            if sim.status == "running":  # ok if through all slabs, else interrupted
                next(blocks, None)

    def _touch_second(self) -> None:
        self._arrays[1].fill(0.0)
        self._second_ready.set()

    def _collect(self, collect, should_stop) -> None:
        """Until every thread is done: hand on each slab's results once all are in."""
        pieces = self._n_pieces
        ready: dict[int, dict[int, object]] = {}
        alive, k_next = self.threads, 0
        while alive:
            try:
                k, lo, result = self._results.get(timeout=0.1)
            except queue.Empty:
                pass
            else:
                if k is None:
                    alive -= 1
                else:
                    ready.setdefault(k, {})[lo] = result
                    while k_next < len(pieces) and len(ready.get(k_next, ())) == pieces[k_next]:
                        parts = ready.pop(k_next)
                        collect(k_next, [parts[lo] for lo in sorted(parts)])
                        k_next += 1
            if should_stop() and not self.stop.is_set():
                self.stop.set()
                self._barrier.abort()

    def _work(self, w: int, before: Callable[[], None], on_slab: OnSlab) -> None:
        n = len(self.runs)
        try:
            before()
            for k, (a, b) in enumerate(self.slabs):
                array = self._arrays[k % 2]
                if k == 1:
                    self._second_ready.wait()
                for first in self._groups[k]:
                    if self.stop.is_set():
                        raise _Stopped
                    self._advance(range(first, min(first + GROUP, n)), w, array, b - a)
                self._barrier.wait()
                if not self.broken:
                    for lo in self._pieces[k]:
                        hi = min(lo + PIECE_TICKS, b - a)
                        self._results.put((k, lo, on_slab(array, lo, hi, a)))
        except (_Stopped, threading.BrokenBarrierError):
            self._barrier.abort()
        except BaseException as exc:  # handed to the main thread, re-raised
            self.error = exc
            self.stop.set()
            self._barrier.abort()
        finally:
            self._results.put((None, w, None))

    def _advance(self, group: range, w: int, array: np.ndarray, expected: int) -> None:
        """The runs of ``group`` through one more slab, in thread w: their tallies, and
        their error signals into ``array``."""
        rows = self._rows[w]
        counts = np.zeros(len(group), dtype=np.int64)
        for k, i in enumerate(group):
            self.sims[i].buffer = rows[k]
            block = next(self._blocks[i], None)
            if block is not None:
                self.tallies[i].add(block[1])
                counts[k] = len(block[1])
            if counts[k] < expected:
                self.broken = True  # diverged (or stopped): its row ends short
        scatter_runs(rows, counts, self.columns, array, group.start)

    def summary(self, i: int) -> dict | None:
        """Run i's summary, or None if it never started."""
        sim = self.sims[i]
        if sim.status == "pending" or sim.status == "interrupted" and not sim.ticks_done:
            return None
        return self.tallies[i].of_simulation(sim)[1]
