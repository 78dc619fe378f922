"""core/sim/simulate.py: a run advances in blocks of bounded work, so a stop request is seen
soon whatever the log rate, and the blocks' rows are those of one run."""

from __future__ import annotations

import numpy as np
from diffobs.core import load_spec, simulate_arrays
from diffobs.core.sim.simulate import BLOCK_STEPS, BLOCK_TICKS, Simulation


def test_a_block_is_bounded_in_steps_as_well_as_rows(paper_open_loop_path):
    """At 1 Hz a tick is 10 000 steps of 1e-4 s: a block holds 10 ticks, not 1000 s."""
    spec = load_spec(paper_open_loop_path, ["duration=100", "log.rate_hz=1", "checks=[]"]).spec
    calls = []
    sim = Simulation(spec, should_stop=lambda: bool(calls.append(1)) or len(calls) > 1)
    blocks = [len(rows) for _, rows in sim]
    assert sim.status == "interrupted" and blocks == [BLOCK_STEPS // 10_000]
    assert sim.ticks_done * sim.grid.steps_per_tick <= BLOCK_STEPS
    fast = Simulation(load_spec(paper_open_loop_path, ["duration=3"]).spec)
    assert [len(rows) for _, rows in fast][:2] == [BLOCK_TICKS, BLOCK_TICKS]


def test_blocks_of_any_size_give_the_rows_of_one_run(paper_open_loop_path):
    spec = load_spec(paper_open_loop_path, ["duration=2"]).spec
    whole = simulate_arrays(spec)
    for block_ticks in (1, 7, 500, 5000):
        rows = np.concatenate([r.copy() for _, r in Simulation(spec, block_ticks=block_ticks)])
        np.testing.assert_array_equal(rows, whole)
