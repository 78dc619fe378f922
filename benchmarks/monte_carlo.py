"""A statistics-only Monte Carlo against the C reference running the same trajectories on
every core.

The Monte Carlo is the paper's open loop (``experiments/paper_open_loop.yaml``, its noise at
1 kHz) for 20 s at dt = 1e-3, logged at 1 kHz, without checks, over :data:`RUNS` runs that
draw the observer gain a1 and each their own noise seed, keeping none (``keep: 0``): the
whole ``diffobs run`` of it, every run integrated and logged, the statistics per tick
computed and written. The C reference integrates and logs the same trajectories (the runs
``load_experiment`` plans, which the command runs: the same drawn gains and seeds, the same
noise rows) on ``os.cpu_count()`` threads, each run's rows going to its thread's reusable
buffer; the C call alone is timed. The two take turns within each round, after a short
Monte Carlo that loads or compiles the numba caches.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from diffobs.core import load_experiment, timing

from .c_reference import batch_of
from .kernel import noise_rows
from .measure import DIFFOBS, OPEN_LOOP, command, run, take_turns
from .targets import Side, Target

LIMIT = 1.0  # the whole Monte Carlo command / the C reference on all cores (issue 27)
RUNS = 1000
DURATION = 20.0  # s
WARM_UP_RUNS = 16
# Any drawn parameter serves: a1 spreads the observer's convergence, so the trajectories
# differ, and keeps every run stable (a1 > 0, Proposition 1).
VARY = "{observer.a1: {uniform: [5, 9]}}"


def write_spec(folder: Path, runs: int) -> Path:
    """The Monte Carlo's spec file of ``runs`` runs, in ``folder``."""
    path = folder / f"mc-{runs}.yaml"
    path.write_text(
        f"extends: {json.dumps(str(OPEN_LOOP))}\n"
        f"name: bench-mc-{runs}\n"
        f"duration: {DURATION}\n"
        "integrator: {method: rk4, dt: 1.0e-3}\n"
        "checks: []\n"
        f"monte_carlo: {{runs: {runs}, keep: 0, vary: {VARY}}}\n",
        encoding="utf-8",
    )
    return path


def check_index(folder: Path, planned) -> None:
    """The command ran ``planned`` (the same draws and seeds, in order), every run ``ok``."""
    rows = json.loads((folder / "index.json").read_text(encoding="utf-8"))["runs"]
    ran = [(row["variant"], row["overrides"]) for row in rows]
    if ran != [(p.variant, p.overrides) for p in planned]:
        raise RuntimeError(f"{folder / 'index.json'}: the command ran other runs than planned")
    failed = [row["variant"] for row in rows if row["status"] != "ok"]
    if failed:
        raise RuntimeError(f"the Monte Carlo's runs {failed[:3]}… did not end ok")


def measure(tmp: Path, quick: bool, rounds: int = 3) -> Target:
    """The Monte Carlo of RUNS runs (50 with ``quick``) / the C reference on every core."""
    n = 50 if quick else RUNS
    out = tmp / "mc"
    spec_path = write_spec(tmp, n)
    argv = [DIFFOBS, "run", str(spec_path), "-q", "--out-dir", str(out)]
    run([DIFFOBS, "run", str(write_spec(tmp, WARM_UP_RUNS)), "-q", "--out-dir", str(out)])

    planned = load_experiment(spec_path).runs
    specs = [p.loaded.spec for p in planned]
    grid = timing(specs[0])
    batch = batch_of(specs, None, [noise_rows(s) for s in specs], keep_rows=False)
    threads = os.cpu_count() or 1
    done = batch.run(threads).done
    if not (done == grid.n_ticks).all():
        raise RuntimeError("a trajectory of the C reference's Monte Carlo diverged")

    median = take_turns(
        {"diffobs": command(argv), "c": lambda: batch.time(threads, repeats=1)},
        1 if quick else rounds,
    )
    check_index(out / specs[0].name, planned)
    return Target(
        f"Monte Carlo {n} × {DURATION:g} s / C on {threads} threads",
        LIMIT,
        Side("diffobs run", median["diffobs"], "s"),
        Side("C", median["c"], "s"),
        f"dt {grid.dt:g}, logged and noise at 1 kHz ({grid.n_steps:,} steps a run), keep 0,"
        f" a1 drawn; the C's {n} trajectories are the command's, same draws and noise",
    )
