"""The kernel's time per RK4 step against the C reference's, recording at 1 kHz.

The run is the paper's open loop (section IV-A, ``experiments/paper_open_loop.yaml``: dt =
1e-4, every signal logged at 1 kHz, its Gaussian noise drawn at 1 kHz), whole. Both sides
integrate the same steps with the same noise rows and log the same rows:

- **diffobs**: one ``run_ticks`` call of ``diffobs.core.sim.kernel`` over the whole run into
  an output buffer made and written once beforehand; the parameters, the initial state and
  the noise rows are prepared outside the timing;
- **C**: ``c_reference.time_simulate`` on the same spec and noise rows, which times the C
  call alone; each turn takes the better of two calls, the first of which touches the
  call's fresh output buffer, so both sides write into memory already mapped.

Before the timing both runs are checked to log the same rows (to :data:`AGREEMENT` of each
column's size), and the kernel is compiled or loaded from numba's cache.
"""

from __future__ import annotations

import numpy as np
from diffobs.core import load_spec, timing
from diffobs.core.signals import N_COLUMNS
from diffobs.core.sim.kernel import run_ticks
from diffobs.core.sim.noise import NoiseSource
from diffobs.core.sim.observers import observer_of
from diffobs.core.sim.params import initial_state, model_of
from diffobs.core.sim.sensors import sensed_start, sensor_params

from .c_reference import N_COLUMNS as C_COLUMNS
from .c_reference import draws_needed, time_simulate
from .measure import OPEN_LOOP, take_turns, wall
from .targets import Side, Target

LIMIT = 1.2  # kernel time per step / the C reference's
# tests/benchmarks/test_c_reference.py bounds the two codes' difference by 1e-10 of a
# column's size; a bench that timed two different computations would be off by ≥ 1e-4.
AGREEMENT = 1e-9


def noise_rows(spec) -> np.ndarray:
    """Every noise row a run of ``spec`` reads, drawn by the project's own source."""
    return NoiseSource(spec.noise, spec.seed).window(0, draws_needed(timing(spec)) - 1)


def kernel_call(spec, noise: np.ndarray):
    """A call running the whole of ``spec`` through one ``run_ticks`` into one buffer, which
    it returns; everything else is prepared once, outside the call."""
    if spec.observer.kind != "immersion-invariance":
        raise ValueError("the kernel benchmark runs the paper's observer")
    g = timing(spec)
    q, p = model_of(spec), observer_of(spec).params(spec)
    out = np.zeros((g.n_ticks, N_COLUMNS))
    s0 = initial_state(spec, noise[0])
    sp, no_draws = sensor_params(spec), np.zeros(0)

    def call() -> np.ndarray:
        done, _ = run_ticks(
            s0, 0, g.n_ticks, g.steps_per_tick, g.n_steps, g.dt_ns, q, p, noise,
            g.steps_per_draw, 0, 1, sp, no_draws, 0, sensed_start(s0[2]), out,
        )  # fmt: skip
        if done != g.n_ticks:
            raise RuntimeError(f"the benchmark run diverged after {done} of {g.n_ticks} ticks")
        return out

    return call


def worst_difference(rows: np.ndarray, reference: np.ndarray) -> float:
    """max |rows − reference| over a column, over the column's size max(1, max |reference|),
    the largest over the columns; inf if the shapes differ."""
    if rows.shape != reference.shape:
        return float("inf")
    size = np.maximum(1.0, np.max(np.abs(reference), axis=0))
    return float(np.max(np.max(np.abs(rows - reference), axis=0) / size))


def measure(quick: bool, rounds: int = 7) -> Target:
    """Kernel / C time per RK4 step on the paper's open loop (2 s of it with ``quick``)."""
    spec = load_spec(OPEN_LOOP, ["duration=2"] if quick else []).spec
    noise = noise_rows(spec)
    call = kernel_call(spec, noise)
    rows = call()[:, :C_COLUMNS].copy()  # the warm-up: numba compiles or loads its cache
    _, c_rows = time_simulate(spec, noise, repeats=1)  # the C library builds or loads
    difference = worst_difference(c_rows, rows)
    if not difference <= AGREEMENT:
        raise RuntimeError(
            f"the kernel and the C reference log different rows ({difference:.2g} of a "
            f"column's size > {AGREEMENT:g}): the ratio would compare two computations"
        )
    median = take_turns(
        {"kernel": wall(call), "c": lambda: time_simulate(spec, noise, repeats=2)[0]},
        3 if quick else rounds,
    )
    steps = timing(spec).n_steps
    return Target(
        "kernel time per RK4 step / C, recording at 1 kHz",
        LIMIT,
        Side("kernel", median["kernel"] / steps * 1e6, "µs/step"),
        Side("C", median["c"] / steps * 1e6, "µs/step"),
        f"{spec.name}, {spec.duration:g} s at dt {spec.integrator.dt:g} ({steps:,} steps),"
        f" logged at {spec.log.rate_hz:g} Hz, one run_ticks call against the C call",
    )
