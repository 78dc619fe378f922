"""A worker plans its own runs from the experiment's source, as the client planned them, and
what a worker receives does not grow with the number of runs (no cluster needed: the objects
Dask would ship, pickled as Dask pickles them)."""

from __future__ import annotations

from pathlib import Path

import pytest
from diffobs.core import load_experiment
from diffobs.core.cluster import tasks
from diffobs.core.cluster.on_cluster import TASKS_PER_WORKER, chunks, source
from diffobs.core.spec.experiment import plan_experiment
from diffobs.core.spec.load import read_document
from distributed.protocol.pickle import dumps, loads

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"
MC = """\
name: mc
duration: 2
integrator: {{method: rk4, dt: 1.0e-3}}
checks: []
monte_carlo:
  runs: {runs}
  keep: 2
  vary:
    observer.a1: {{uniform: [5, 9]}}
    initial.theta_hat: {{normal: [0.6, 0.1]}}
"""
SWEEP = """\
name: grid
duration: 2
checks: []
variants:
  no-coulomb: {{observer: {{coulomb: false}}}}
sweep:
  observer.a1: {a1}
  noise.std: {std}
"""
WORKERS = 2


def _mc(folder: Path, runs: int) -> Path:
    (folder / f"{runs:06d}").mkdir()  # names of one length: the source holds its lines' names
    path = folder / f"{runs:06d}" / "mc.yaml"
    path.write_text(f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n" + MC.format(runs=runs))
    return path


def _sweep(folder: Path, n_a1: int, n_std: int) -> Path:
    """A grid of 2 variants × n_a1 × n_std runs."""
    a1 = [5 + k / n_a1 for k in range(n_a1)]
    std = [k / (1000 * n_std) for k in range(n_std)]
    (folder / f"{n_a1:03d}-{n_std:03d}").mkdir()
    path = folder / f"{n_a1:03d}-{n_std:03d}" / "grid.yaml"
    text = SWEEP.format(a1=a1, std=std)
    path.write_text(f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n" + text)
    return path


@pytest.mark.parametrize("kind", ["monte-carlo", "sweep"])
def test_a_worker_plans_the_clients_runs(tmp_path, kind):
    path = _mc(tmp_path, 40) if kind == "monte-carlo" else _sweep(tmp_path, 4, 5)
    experiment = load_experiment(path, ["seed=7"])
    shipped = loads(dumps(source(experiment)))  # what a worker unpickles
    parts = chunks(len(experiment.runs), WORKERS)
    assert [len(p) for p in parts] == [5] * 8  # 40 runs: 4 tasks a worker
    for part in parts:
        runs = tasks.planned(shipped, part)
        assert runs == list(experiment.runs[part.start : part.stop])
        assert [r.index for r in runs] == list(part)
    if kind == "monte-carlo":  # every run draws its own values: a shifted plan would differ
        assert len({r.draws["seed"] for r in experiment.runs}) == 40
        assert len({r.draws["observer.a1"] for r in experiment.runs}) == 40
    else:
        assert (
            experiment.runs[27].stem == "no-coulomb__observer.a1=5.25__noise.std=0.0004"
        )  # 20 + 1·5 + 2


def _shipped_to_a_worker(path: Path) -> tuple[int, int, int]:
    """Bytes one worker of WORKERS receives for the experiment at ``path``: its source once
    (the scattered future) and the largest task's range of run indices, each pickled as Dask
    pickles them; and the number of runs. The runs are not planned here (10^5 would take a
    minute); the source is the one the planned experiment gives."""
    experiment = plan_experiment(read_document(path), (), only=range(0))
    assert not experiment.runs
    n = _count(experiment)
    largest = max(len(dumps(part)) for part in chunks(n, WORKERS))
    return len(dumps(source(experiment))), largest, n


def _count(experiment) -> int:
    if experiment.monte_carlo is not None:
        return experiment.monte_carlo.runs
    n = len(experiment.variants) + 1
    for values in experiment.sweep.values():
        n *= len(values)
    return n


@pytest.mark.parametrize("kind", ["monte-carlo", "sweep"])
def test_the_bytes_a_worker_receives_do_not_grow_with_the_runs(tmp_path, kind):
    if kind == "monte-carlo":
        small, large = _mc(tmp_path, 100), _mc(tmp_path, 100_000)
    else:
        small, large = _sweep(tmp_path, 5, 10), _sweep(tmp_path, 100, 500)
    source_small, task_small, n_small = _shipped_to_a_worker(small)
    source_large, task_large, n_large = _shipped_to_a_worker(large)
    assert (n_small, n_large) == (100, 100_000)
    if kind == "monte-carlo":
        # "runs: 100" and "runs: 100000", in the text and in the read mapping: 6 bytes
        assert 0 <= source_large - source_small <= 16, (source_small, source_large)
    else:
        # a grid's source holds its listed values (each with its text and its line), not its
        # runs: 590 more values for 999 times the runs
        assert 0 < source_large - source_small < 128 * 590, (source_small, source_large)
    assert task_large - task_small <= 8, (task_small, task_large)  # a range's bounds
    # a worker receives its source once and TASKS_PER_WORKER ranges: a few kB in all
    # (the planned experiment, as shipped before, was 835 bytes a Monte Carlo run)
    per_worker = source_large + TASKS_PER_WORKER * task_large
    assert per_worker < (12_000 if kind == "monte-carlo" else 80_000), per_worker
