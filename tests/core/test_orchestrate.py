"""One orchestrator of experiments (docs/design.md §Layout, orchestrate.py): a sweep runs
as processes, a Monte Carlo as threads with its statistics file, each through
``run_experiment``; what cannot run so is refused in one line before anything is written;
the CLI calls no other runner."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from diffobs.core import DiffobsError, cluster_target, load_experiment, run_experiment

REPO = Path(__file__).resolve().parents[2]
OPEN_LOOP = REPO / "experiments" / "paper_open_loop.yaml"
BASE = f"extends: {OPEN_LOOP}\nduration: 0.2\nchecks: []\n"


def _experiment(tmp_path: Path, text: str):
    path = tmp_path / "exp.yaml"
    path.write_text(BASE + text, encoding="utf-8")
    return load_experiment(path)


def test_a_sweep_runs_as_files_and_a_monte_carlo_as_statistics(tmp_path):
    sweep = _experiment(tmp_path, "name: sw\nsweep: {observer.a1: [5, 9]}\n")
    result = run_experiment(sweep, tmp_path / "out", workers=1)
    assert [r["file"] for r in result.rows] == [
        "base__observer.a1=5.mcap",
        "base__observer.a1=9.mcap",
    ]
    assert result.statistics is None
    mc = _experiment(
        tmp_path,
        "name: mc\nmonte_carlo: {runs: 3, keep: 1, vary: {observer.a1: {uniform: [5, 9]}}}\n",
    )
    result = run_experiment(mc, tmp_path / "out", workers=1)
    assert result.statistics == tmp_path / "out" / "mc" / "mc-mc.mcap"
    assert [r["kept"] for r in result.rows] == [True, False, False]
    assert all(r["status"] == "ok" for r in result.rows)


def test_resume_on_a_cluster_is_refused_before_anything_is_written(tmp_path):
    sweep = _experiment(tmp_path, "name: sw\nsweep: {observer.a1: [5, 9]}\n")
    target = cluster_target("tcp://127.0.0.1:1", None)
    with pytest.raises(DiffobsError, match="--resume runs here only, not on the Dask cluster"):
        run_experiment(sweep, tmp_path / "out", target=target, resume=True)
    assert not (tmp_path / "out").exists()


def test_the_cli_calls_the_one_orchestrator():
    """No command chooses between the runners itself."""
    runners = {"run_batch", "run_monte_carlo", "run_on_cluster"}
    used = set()
    for path in (REPO / "cli").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text("utf-8"))):
            if isinstance(node, ast.ImportFrom):
                used |= {a.name for a in node.names} & runners
    assert not used, used
