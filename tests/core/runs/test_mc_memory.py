"""A Monte Carlo's peak memory does not grow with its runs past their own state: 1000 runs
peak within 40 MiB (40 KiB a run) of 250 (docs/performance.md §Monte Carlo).

Each run's spec, simulation and tally stay (about 20 KiB); its noise and rows do not (one
noise draw is held between blocks), and both slab arrays fit ``LOCAL_SLAB_BYTES`` for the
1000 runs as for the 250. Before, the slabs grew with the runs (128 MiB each) and every run
held its block of noise: 1000 runs peaked 80 MiB above 250
(426 and 506 MiB; now 279 and 293).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from child_usage import run_measured
from diffobs.core.runs.montecarlo import LOCAL_SLAB_BYTES, slab_length

OPEN_LOOP = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
DIFFOBS = str(Path(sys.executable).parent / "diffobs")


def _spec(folder: Path, runs: int) -> Path:
    path = folder / f"mc{runs}.yaml"
    path.write_text(
        f"extends: {OPEN_LOOP}\nname: mem-{runs}\nduration: 4\n"
        "integrator: {method: rk4, dt: 1.0e-3}\nchecks: []\n"
        f"monte_carlo: {{runs: {runs}, keep: 0, vary: {{observer.a1: {{uniform: [5, 9]}}}}}}\n",
        encoding="utf-8",
    )
    return path


def test_both_slabs_fit_the_budget_up_to_1365_runs():
    for runs in (250, 1000, 1365):
        assert 2 * 6 * 8 * runs * slab_length(4001, 6, runs, budget=LOCAL_SLAB_BYTES) <= (
            2 * LOCAL_SLAB_BYTES
        ), runs


@pytest.mark.slow
def test_peak_memory_of_4x_the_runs_grows_by_their_own_state_alone(tmp_path):
    peak = {}
    for runs in (250, 1000):
        out = tmp_path / "out"
        done = run_measured([DIFFOBS, "run", str(_spec(tmp_path, runs)), "-q", "--out-dir",
                             str(out)], timeout=600)  # fmt: skip
        assert done["code"] == 0, done["stderr"]
        assert (out / f"mem-{runs}" / f"mem-{runs}-mc.mcap").exists()
        peak[runs] = done["max_rss_kb"] / 1024
    assert peak[1000] - peak[250] <= 40, peak
