"""Shared fixtures: where the shipped specs are, short open- and closed-loop runs written once
(the report and fit tests read them); tests/ on the path for reference.py and plain_build.py."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from diffobs.core import load_spec, run_spec

TESTS = Path(__file__).resolve().parent
EXPERIMENTS = TESTS.parent / "experiments"
sys.path.insert(0, str(TESTS))  # reference.py (the independent solution), plain_build.py


def pytest_configure(config) -> None:
    """In a parallel session's controller (pytest-xdist's ``-n``), before its workers start:
    every shipped observer compiled once into numba's cache (tests/warm_cache.py), so that
    no two workers compile the same kernel."""
    workers = getattr(config.option, "numprocesses", None)
    if workers and not hasattr(config, "workerinput"):
        jobs = str(min(int(workers), 4)) if str(workers).isdigit() else "2"
        subprocess.run([sys.executable, str(TESTS / "warm_cache.py"), "--jobs", jobs], check=True)


@pytest.fixture
def experiments() -> Path:
    return EXPERIMENTS


@pytest.fixture
def paper_open_loop_path() -> Path:
    """The shipped spec of the paper's section IV-A."""
    return EXPERIMENTS / "paper_open_loop.yaml"


@pytest.fixture
def paper_closed_loop_path() -> Path:
    """The shipped spec of the paper's section IV-B."""
    return EXPERIMENTS / "paper_closed_loop.yaml"


def _run(tmp_path_factory, spec: str, name: str, overrides: list[str]) -> Path:
    out = tmp_path_factory.mktemp("runs") / f"{name}.mcap"
    run_spec(load_spec(EXPERIMENTS / spec, overrides), out)
    return out


@pytest.fixture(scope="session")
def open_loop_mcap(tmp_path_factory) -> Path:
    return _run(tmp_path_factory, "paper_open_loop.yaml", "open", ["duration=6"])


@pytest.fixture(scope="session")
def clean_open_loop_mcap(tmp_path_factory) -> Path:
    return _run(tmp_path_factory, "paper_open_loop.yaml", "clean", ["duration=6", "noise.std=0"])


@pytest.fixture(scope="session")
def closed_loop_mcap(tmp_path_factory) -> Path:
    return _run(tmp_path_factory, "paper_closed_loop.yaml", "closed", ["duration=8"])


@pytest.fixture(scope="session")
def fd_open_loop_mcap(tmp_path_factory) -> Path:
    """Section IV-A with the finite-difference baseline (no θ̂, r_v: fewer fields)."""
    overrides = ["duration=4", "observer.kind=finite-difference", "observer.cutoff_hz=20"]
    return _run(tmp_path_factory, "paper_open_loop.yaml", "fd", [*overrides, "checks=[]"])
