"""Drive the kernel through a run in blocks of log ticks, so memory does not grow with duration."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np

from ..signals import n_columns
from ..spec.model import Spec
from . import kernel as compiled
from .noise import NoiseSource
from .observers import observer_of
from .params import initial_state, model_of
from .sensors import GyroNoise, sensed_start, sensor_params
from .timing import Timing, timing

BLOCK_TICKS = 1000  # at most this many rows per block
BLOCK_STEPS = 100_000  # nor more RK4 steps than this: a stop request is seen between blocks
NO_DRAWS = np.zeros(0)


@dataclass
class Simulation:
    """Iterate to get ``(first_tick, rows)`` blocks; afterwards ``status`` says how it ended.

    ``rows`` is a view of a buffer reused by the next block: consume it before advancing.
    ``buffer`` (``(block_ticks, n_columns())`` of finite values, zeros made at the first block
    if not given: the columns the observer does not fill keep what it holds) may be changed
    between blocks: runs that advance in turn (a Monte Carlo's) then share a few.
    ``kernel`` is the module whose ``run_ticks`` integrates (the compiled
    :mod:`diffobs.core.sim.kernel` unless given: the tests pass a plain-Python build).
    ``status`` is ``ok``, ``diverged`` (a state went non-finite or past the kernel's bound)
    or ``interrupted`` (``should_stop`` returned true between blocks).
    """

    spec: Spec
    kernel: ModuleType | None = None
    block_ticks: int | None = None
    should_stop: Callable[[], bool] = lambda: False
    buffer: np.ndarray | None = None
    status: str = "pending"
    ticks_done: int = 0
    state: tuple[float, ...] | None = field(init=False, default=None)
    sensed: np.ndarray | None = field(init=False, default=None)  # the sensors' running values
    grid: Timing = field(init=False)

    def __post_init__(self) -> None:
        self.grid = timing(self.spec)
        if self.block_ticks is None:  # BLOCK_TICKS rows, fewer if a tick is many steps
            per_tick = self.grid.steps_per_tick
            self.block_ticks = max(1, min(BLOCK_TICKS, BLOCK_STEPS // per_tick))

    @property
    def t_reached(self) -> float:
        """Simulation time of the last logged tick [s]."""
        return max(self.ticks_done - 1, 0) * self.grid.tick_ns / 1e9

    def __iter__(self) -> Iterator[tuple[int, np.ndarray]]:
        assert self.block_ticks is not None  # __post_init__ sets it
        run_ticks = (self.kernel or compiled).run_ticks
        g = self.grid
        # The grid as plain ints, read once: the loop below runs once per block.
        n_ticks, n_steps, dt_ns = g.n_ticks, g.n_steps, g.dt_ns
        steps_per_tick, steps_per_draw = g.steps_per_tick, g.steps_per_draw
        q = model_of(self.spec)
        p = observer_of(self.spec).params(self.spec)
        steps_per_update = update_steps(self.spec, g)
        noise = NoiseSource(self.spec.noise, self.spec.seed)
        sp, gyro = sensor_params(self.spec), GyroNoise(self.spec)
        if self.buffer is None:
            self.buffer = np.zeros((self.block_ticks, n_columns()))
        self.status = "running"
        while self.ticks_done < n_ticks:
            if self.should_stop():
                self.status = "interrupted"
                return
            n = min(self.block_ticks, n_ticks - self.ticks_done)
            k0 = self.ticks_done * steps_per_tick
            k_end = min(k0 + n * steps_per_tick, n_steps)
            j0 = k0 // steps_per_draw
            draws = noise.window(j0, k_end // steps_per_draw)
            if self.state is None:  # the observer starts from the first measurement
                self.state = initial_state(self.spec, draws[0])
                self.sensed = sensed_start(self.state[2])
            g0 = -(-k0 // sp.gyro_steps) if sp.gyro_steps else 0  # the block's gyro samples
            g_draws = gyro.window(g0, k_end // sp.gyro_steps) if sp.gyro_steps else NO_DRAWS
            buffer = self.buffer  # read per block: the caller may have swapped it
            done, self.state = run_ticks(
                self.state, k0, n, steps_per_tick, n_steps, dt_ns, q, p, draws,
                steps_per_draw, j0, steps_per_update, sp, g_draws, g0, self.sensed, buffer,
            )  # fmt: skip
            del draws  # the block's draws go while the rows are out: only one is held
            noise.release(k_end // steps_per_draw)  # the draw the next block starts at
            first = self.ticks_done
            self.ticks_done += done
            if done:
                yield first, buffer[:done]
            if done < n:
                self.status = "diverged"
                return
        self.status = "ok"


def update_steps(spec: Spec, grid: Timing) -> int:
    """Steps between a filter's corrections: every noise draw, or ``update_hz`` of the
    observer's spec when the run has no noise (``spec.load.check_timing`` makes it whole);
    1 (unused) for an observer that does not correct."""
    observer = observer_of(spec)
    if not observer.is_filter:
        return 1
    if spec.noise.kind != "none":
        return grid.steps_per_draw
    return round(1.0 / (grid.dt * observer.update_hz(spec)))  # type: ignore[misc]  # a filter's


def simulate_arrays(spec: Spec, kernel: ModuleType | None = None) -> np.ndarray:
    """The whole run as one (n_ticks, n_columns()) array; for tests and short runs.

    A diverged run gives the rows it logged."""
    sim = Simulation(spec, kernel=kernel)
    rows = np.zeros((sim.grid.n_ticks, n_columns()))
    for first, block in sim:  # one copy per block, into place
        rows[first : first + len(block)] = block
    return rows if sim.ticks_done == len(rows) else rows[: sim.ticks_done].copy()
