"""Run the C reference: one trajectory (:func:`simulate`), many on several threads
(:func:`simulate_many`, :class:`Batch`), and wall-clock timings of the C calls alone.

Noise is never drawn here: every run takes its held noise rows from the caller, an array of
shape ``(n_draws, 3)`` (n_x, n_y, n_θ), step k holding row ``k // steps_per_draw``;
:func:`draws_needed` says how many rows a run reads.
"""

from __future__ import annotations

import ctypes
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from diffobs.core import Spec, Timing, timing

from .build import N_COLUMNS, N_STATE, Job, Params, library
from .params import initial_of, params_of

BLOCK_TICKS = 1000  # rows of a thread's reusable buffer when runs keep no rows


def draws_needed(grid: Timing) -> int:
    """Noise rows a run on ``grid`` reads: draws 0 … n_steps // steps_per_draw."""
    return grid.n_steps // grid.steps_per_draw + 1


def _noise_array(noise: np.ndarray, grid: Timing) -> np.ndarray:
    rows = np.ascontiguousarray(noise, dtype=np.float64)
    if rows.ndim != 2 or rows.shape[1] != 3:
        raise ValueError(f"noise rows must have shape (n_draws, 3), got {rows.shape}")
    if len(rows) < draws_needed(grid):
        raise ValueError(f"the run reads {draws_needed(grid)} noise rows, given {len(rows)}")
    return rows


def _state_array(state: np.ndarray | Sequence[float]) -> np.ndarray:
    s = np.array(state, dtype=np.float64)  # a copy: the C code writes the state reached
    if s.shape != (N_STATE,):
        raise ValueError(f"a state has {N_STATE} entries, got shape {s.shape}")
    return s


def simulate(
    spec: Spec, noise_rows: np.ndarray, initial: np.ndarray | Sequence[float] | None = None
) -> np.ndarray:
    """The whole run of ``spec`` with these noise rows, as an ``(n_ticks, 31)`` array of log
    rows in ``diffobs.core.COLUMNS`` order; fewer rows if the state diverged.

    ``initial`` defaults to :func:`~.params.initial_of` (spec, noise row 0)."""
    grid = timing(spec)
    noise = _noise_array(noise_rows, grid)
    state = _state_array(initial_of(spec, noise[0]) if initial is None else initial)
    out = np.empty((grid.n_ticks, N_COLUMNS))
    done = _run_ticks(params_of(spec), state, grid, noise, out)
    return out if done == grid.n_ticks else out[:done].copy()


def _run_ticks(
    params: Params, state: np.ndarray, grid: Timing, noise: np.ndarray, out: np.ndarray
) -> int:
    return library().dobs_run_ticks(
        ctypes.byref(params), state, 0, grid.n_ticks, grid.steps_per_tick, grid.n_steps,
        grid.dt_ns, noise, grid.steps_per_draw, 0, out,
    )  # fmt: skip


def time_simulate(spec: Spec, noise_rows: np.ndarray, repeats: int = 5) -> tuple[float, np.ndarray]:
    """The best of ``repeats`` wall-clock times [s] of the C call that runs ``spec`` whole
    (no Python around it, output buffer made beforehand), and that run's rows."""
    grid = timing(spec)
    noise = _noise_array(noise_rows, grid)
    params = params_of(spec)
    initial = _state_array(initial_of(spec, noise[0]))
    out = np.empty((grid.n_ticks, N_COLUMNS))
    best = float("inf")
    done = 0
    for _ in range(max(repeats, 1)):
        state = initial.copy()
        start = time.perf_counter()
        done = _run_ticks(params, state, grid, noise, out)
        best = min(best, time.perf_counter() - start)
    return best, out[:done]


@dataclass
class ManyResult:
    """What :meth:`Batch.run` leaves: rows recorded per run (``done``; fewer than the run's
    ticks: it diverged), the states reached, and each run's rows if the batch keeps them
    (views of the batch's buffers, which its next run overwrites)."""

    done: np.ndarray
    states: np.ndarray
    rows: list[np.ndarray] | None


@dataclass
class Batch:
    """N independent trajectories prepared for ``dobs_run_many``: each its own parameters,
    initial state, noise rows and grid. ``keep_rows``: each run logs into its own
    ``(n_ticks, 31)`` array; otherwise into its thread's buffer of ``block_ticks`` rows,
    overwritten block after block (the reference then does a Monte Carlo's integration and
    logging, not its statistics)."""

    params: Sequence[Params]
    initial: np.ndarray
    noises: Sequence[np.ndarray]
    grids: Sequence[Timing]
    keep_rows: bool = True
    block_ticks: int = BLOCK_TICKS
    _jobs: ctypes.Array = field(init=False, repr=False)
    _states: np.ndarray = field(init=False, repr=False)
    _outs: list[np.ndarray] | None = field(init=False, repr=False)
    _params: ctypes.Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n = len(self.params)
        if not (len(self.noises) == len(self.grids) == n):
            raise ValueError("one parameter set, noise array and grid per run")
        self.initial = np.array(self.initial, dtype=np.float64).reshape(n, N_STATE)
        self.noises = [_noise_array(x, g) for x, g in zip(self.noises, self.grids, strict=True)]
        self._params = (Params * n)(*self.params)
        self._states = self.initial.copy()
        self._outs = (
            [np.empty((g.n_ticks, N_COLUMNS)) for g in self.grids] if self.keep_rows else None
        )
        self._jobs = (Job * n)()
        doubles = ctypes.POINTER(ctypes.c_double)
        for i, (job, grid) in enumerate(zip(self._jobs, self.grids, strict=True)):
            job.params = ctypes.pointer(self._params[i])
            job.state = self._states[i].ctypes.data_as(doubles)
            job.noise = self.noises[i].ctypes.data_as(doubles)
            job.steps_per_draw = grid.steps_per_draw
            job.n_ticks = grid.n_ticks
            job.steps_per_tick = grid.steps_per_tick
            job.last_step = grid.n_steps
            job.dt_ns = grid.dt_ns
            if self._outs is not None:
                job.out = self._outs[i].ctypes.data_as(doubles)

    def __len__(self) -> int:
        return len(self.params)

    def run(self, threads: int) -> ManyResult:
        """Run every trajectory from its initial state on ``threads`` threads."""
        self._call(threads)
        return self._result()

    def time(self, threads: int, repeats: int = 3) -> float:
        """The best of ``repeats`` wall-clock times [s] of the C call running the whole batch
        on ``threads`` threads (initial states restored before each, outside the timing)."""
        best = float("inf")
        for _ in range(max(repeats, 1)):
            best = min(best, self._call(threads))
        return best

    def result(self) -> ManyResult:
        """What the last :meth:`run` or :meth:`time` left."""
        return self._result()

    def _call(self, threads: int) -> float:
        self._states[:] = self.initial
        start = time.perf_counter()
        status = library().dobs_run_many(self._jobs, len(self), threads, self.block_ticks)
        elapsed = time.perf_counter() - start
        if status != 0:
            raise RuntimeError("dobs_run_many could not start a thread or allocate its buffer")
        return elapsed

    def _result(self) -> ManyResult:
        done = np.array([job.done for job in self._jobs], dtype=np.int64)
        rows = None
        if self._outs is not None:
            rows = [out[:d] for out, d in zip(self._outs, done, strict=True)]
        return ManyResult(done=done, states=self._states.copy(), rows=rows)


def batch_of(
    runs: Sequence[Spec | Params],
    initial_states: np.ndarray | Sequence[Sequence[float]] | None,
    noises: Sequence[np.ndarray],
    grid: Timing | None = None,
    keep_rows: bool = True,
    block_ticks: int = BLOCK_TICKS,
) -> Batch:
    """A :class:`Batch` of ``runs``: specs (their own grids, parameters and, when
    ``initial_states`` is None, :func:`~.params.initial_of` (spec, noise row 0)) or
    :class:`~.build.Params` (then ``grid`` and ``initial_states`` are required, one grid for
    all). ``noises[i]`` are run i's noise rows; the same array may serve several runs."""
    params: list[Params] = []
    grids: list[Timing] = []
    initial: list[np.ndarray] = []
    for run, noise in zip(runs, noises, strict=True):
        if isinstance(run, Params):
            if grid is None or initial_states is None:
                raise ValueError("runs given as Params need grid= and initial_states")
            params.append(run)
            grids.append(grid)
        else:
            params.append(params_of(run))
            grids.append(timing(run))
            if initial_states is None:
                initial.append(initial_of(run, np.asarray(noise)[0]))
    states = np.asarray(initial if initial_states is None else initial_states, dtype=np.float64)
    return Batch(params, states, noises, grids, keep_rows=keep_rows, block_ticks=block_ticks)


def simulate_many(
    runs: Sequence[Spec | Params],
    initial_states: np.ndarray | Sequence[Sequence[float]] | None,
    noises: Sequence[np.ndarray],
    threads: int,
    grid: Timing | None = None,
    keep_rows: bool = True,
    block_ticks: int = BLOCK_TICKS,
) -> ManyResult:
    """Run N independent trajectories on ``threads`` threads (:func:`batch_of` for the
    arguments); with ``keep_rows`` each run's rows are returned, else only how far each got
    and the states reached."""
    batch = batch_of(runs, initial_states, noises, grid, keep_rows, block_ticks)
    return batch.run(threads)
