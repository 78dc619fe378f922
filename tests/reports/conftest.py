"""Runs shared by the report tests: short open- and closed-loop MCAPs written once."""

from __future__ import annotations

from pathlib import Path

import pytest
from diffobs.core import load_spec, run_spec

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"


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
