"""The first run after an install says once, before it compiles, what it compiles; the
numba cache then serves every later process, which says nothing (a fresh NUMBA_CACHE_DIR
stands for a fresh install). numba's cache decides, not a clock: a loaded machine does not
make a cached run say it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
DIFFOBS = Path(sys.executable).parent / "diffobs"
NOTICE = "diffobs: compiling "
OPEN_LOOP_NOTICE = "compiling the immersion-invariance observer's simulation (about 15 s;"
MC_NOTICE = (
    "compiling the immersion-invariance observer's simulation and the Monte Carlo statistics "
    "(about 25 s;"
)


@pytest.mark.slow
def test_compiles_once_then_reuses_the_cache(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    command = [
        str(DIFFOBS),
        "run",
        str(EXPERIMENTS / "paper_open_loop.yaml"),
        "--set",
        "duration=0.1",
        "--set",
        "checks=[]",
        "-o",
        str(tmp_path / "run.mcap"),
    ]
    first = _notice_once_then_not(command, env)
    assert OPEN_LOOP_NOTICE in first
    assert any((tmp_path / "numba").rglob("*")), "numba cached nothing"


@pytest.mark.slow
def test_a_first_monte_carlo_says_it_compiles_too(tmp_path):
    """A Monte Carlo also compiles its statistics pass (core/runs/group_stats.py) on first use."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    spec = tmp_path / "mc.yaml"
    spec.write_text(
        f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\nname: mc\nduration: 0.1\n"
        "checks: []\nmonte_carlo: {runs: 3, keep: 0, vary: {observer.a1: {uniform: [5, 9]}}}\n",
        encoding="utf-8",
    )
    command = [str(DIFFOBS), "run", str(spec), "--out-dir", str(tmp_path / "out")]
    first = _notice_once_then_not(command, env)
    assert MC_NOTICE in first
    assert (tmp_path / "out" / "mc" / "mc-mc.mcap").is_file()


def _notice_once_then_not(command: list[str], env: dict) -> str:
    """Run ``command`` twice with one cache: the first says it compiles (its stderr is
    returned), the second not."""
    first = subprocess.run(command, capture_output=True, text=True, env=env, timeout=300)
    second = subprocess.run(command, capture_output=True, text=True, env=env, timeout=300)
    assert first.returncode == second.returncode == 0, first.stderr + second.stderr
    assert first.stderr.count(NOTICE) == 1, first.stderr
    assert NOTICE not in second.stderr, second.stderr
    return first.stderr


def test_the_notice_names_each_thing_once_with_its_rough_time():
    from diffobs.cli.commands._compile import notice
    from diffobs.core.runs.warm_up import FILTER_S, OBSERVER_S

    ekf = ("the ekf observer's simulation", FILTER_S, None)
    odometry = ("the wheel-odometry observer's simulation", OBSERVER_S, None)
    assert notice([ekf, odometry, ekf]) == (
        "diffobs: compiling the ekf observer's simulation and the wheel-odometry observer's "
        f"simulation (about {FILTER_S + OBSERVER_S:.0f} s; once after an install or an "
        "update, later runs reuse it)"
    )
