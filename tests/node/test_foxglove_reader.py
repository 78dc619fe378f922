"""Foxglove's own reader on our files: tests/node/validate_mcap.mjs (Node, @mcap/core's
McapIndexedReader with @mcap/support decompression and @mcap/nodejs file reading) reads every
message of both paper scenarios, validates each foxglove.* message against @foxglove/schemas
with ajv, each custom channel against its embedded schema, and that log_time never decreases.

.ci/run installs the packages (`npm ci` from the committed package-lock.json)."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from diffobs.core import load_spec, run_spec

HERE = Path(__file__).resolve().parent
EXPERIMENTS = HERE.parents[1] / "experiments"
NODE = shutil.which("node")
READY = NODE is not None and (HERE / "node_modules" / "@mcap" / "core").is_dir()
if not READY:
    if os.environ.get("CI"):
        raise RuntimeError("CI must run the Node reader test: .ci/run runs `npm ci` in tests/node")
    pytestmark = pytest.mark.skip(
        reason="!!! Node packages NOT INSTALLED: the Foxglove-reader test did not run "
        "(cd tests/node && npm ci)"
    )


def _validate(*files: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [NODE, str(HERE / "validate_mcap.mjs"), *map(str, files)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=HERE,
    )


def _paper_runs(tmp_path: Path, overrides: list[str]) -> list[Path]:
    out = []
    for name in ("paper_open_loop.yaml", "paper_closed_loop.yaml"):
        loaded = load_spec(EXPERIMENTS / name, overrides)
        out.append(run_spec(loaded, tmp_path / f"{loaded.spec.name}.mcap").path)
    return out


def test_short_paper_runs_pass_the_foxglove_reader(tmp_path):
    result = _validate(*_paper_runs(tmp_path, ["duration=2"]))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 passed, 0 failed" in result.stdout
    for topic in ("/tf", "/scene", "/path/true", "/path/estimated", "/log", "/observer/error"):
        assert topic in result.stdout


@pytest.mark.slow
def test_full_paper_runs_pass_the_foxglove_reader(tmp_path):
    result = _validate(*_paper_runs(tmp_path, []))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 passed, 0 failed" in result.stdout


def test_a_smoothed_estimate_passes_the_foxglove_reader(tmp_path):
    """An estimate with --smooth: /observer/smoothed among the others, in log-time order."""
    from diffobs.core import Sources, plan_estimate, run_estimate

    sets = ["duration=2", "observer={kind: kinematic-ekf}", "checks=[]"]
    loaded = load_spec(EXPERIMENTS / "paper_open_loop.yaml", sets)
    log = run_spec(loaded, tmp_path / "log.mcap").path
    plan = plan_estimate(load_spec(EXPERIMENTS / "paper_open_loop.yaml", sets, recording=True),
                         log, Sources())  # fmt: skip
    out = run_estimate(plan, tmp_path / "smoothed.mcap", smooth=True).path
    result = _validate(out)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 passed, 0 failed" in result.stdout and "/observer/smoothed" in result.stdout


def test_the_reader_rejects_a_broken_file(tmp_path):
    (good,) = _paper_runs(tmp_path, ["duration=1"])[:1]
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    result = _validate(broken)
    assert result.returncode == 1 and "0 passed, 1 failed" in result.stdout, result.stdout
