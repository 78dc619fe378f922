"""Runs the report tests share, each written once: Monte Carlo statistics files (open and
closed loop), and twenty short runs to compare (four observers and ablations, each at five
noise levels), from which comparisons of 2, 7 and 20 runs are drawn."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from diffobs.core import load_experiment, run_experiment, run_monte_carlo

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"


def _monte_carlo(tmp_path_factory, base: str, name: str, runs: int) -> Path:
    folder = tmp_path_factory.mktemp("mc")
    spec = folder / f"{name}.yaml"
    spec.write_text(
        f"extends: {EXPERIMENTS / base}\n"
        f"name: {name}\n"
        "duration: 2\n"
        "integrator: {method: rk4, dt: 1.0e-3}\n"
        "checks: []\n"
        f"monte_carlo: {{runs: {runs}, vary: {{observer.a1: {{uniform: [5, 9]}}}}, keep: 0}}\n",
        encoding="utf-8",
    )
    run_monte_carlo(load_experiment(spec), folder, workers=1)
    return folder / name / f"{name}-mc.mcap"


@pytest.fixture(scope="session")
def open_mc(tmp_path_factory) -> Path:
    return _monte_carlo(tmp_path_factory, "paper_open_loop.yaml", "mc-open", 6)


@pytest.fixture(scope="session")
def closed_mc(tmp_path_factory) -> Path:
    return _monte_carlo(tmp_path_factory, "paper_closed_loop.yaml", "mc-closed", 4)


TWENTY = """\
extends: {base}
name: twenty
duration: 2
integrator: {{method: rk4, dt: 1.0e-3}}
checks: []
variants:
  finite-difference: {{observer: {{kind: finite-difference, cutoff_hz: 20}}}}
  no-coulomb: {{observer: {{coulomb: false}}}}
  ekf: {{observer: {{kind: ekf, measurement_noise: {{x: 0.01, y: 0.01, theta: 0.01}}}}}}
sweep:
  noise.std: [0.0, 0.005, 0.01, 0.02, 0.05]
"""
# The comparisons the tests draw: two runs (the observer and its baseline), seven (a page of
# ablations, one without noise), and all twenty.
PICKS = {
    2: ["base__noise.std=0.01", "finite-difference__noise.std=0.01"],
    7: [
        "base__noise.std=0.01",
        "finite-difference__noise.std=0.01",
        "no-coulomb__noise.std=0.01",
        "ekf__noise.std=0.01",
        "base__noise.std=0.0",
        "base__noise.std=0.02",
        "base__noise.std=0.05",
    ],
}


@pytest.fixture(scope="session")
def twenty_runs(tmp_path_factory) -> list[Path]:
    """The twenty runs' files, in plan order."""
    folder = tmp_path_factory.mktemp("twenty")
    spec = folder / "twenty.yaml"
    spec.write_text(TWENTY.format(base=EXPERIMENTS / "paper_open_loop.yaml"), encoding="utf-8")
    result = run_experiment(load_experiment(spec), folder, workers=2)
    rows = json.loads((result.folder / "index.json").read_text())["runs"]
    assert len(rows) == 20 and all(r["status"] == "ok" for r in rows), rows
    return [result.folder / r["file"] for r in rows]


@pytest.fixture(scope="session")
def comparisons(twenty_runs) -> dict[int, list[Path]]:
    """The runs of each comparison, by their number: 2, 7 and 20."""
    by_stem = {p.stem: p for p in twenty_runs}
    return {n: [by_stem[stem] for stem in stems] for n, stems in PICKS.items()} | {20: twenty_runs}
