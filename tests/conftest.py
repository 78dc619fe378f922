"""Shared fixtures: where the shipped specs are; tests/ on the path for reference.py."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
EXPERIMENTS = TESTS.parent / "experiments"
sys.path.insert(0, str(TESTS))  # tests/reference.py, the independent solve_ivp solution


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
