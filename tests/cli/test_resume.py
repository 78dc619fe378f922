"""``diffobs run SPEC --out-dir D --resume``: an experiment stopped by Ctrl-C, then resumed,
leaves the folder an uninterrupted run leaves, byte for byte; the stopped run's lines say
interrupted, never that checks failed."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from click.testing import CliRunner
from diffobs.cli.main import main

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
DIFFOBS = Path(sys.executable).parent / "diffobs"
SWEEP = """\
name: sweep
duration: 3
checks: [{name: small, signal: observer_error.v_bar, after: 1, max_abs: 10}]
sweep:
  noise.std: [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07]
"""


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_ctrl_c_then_resume_equals_an_uninterrupted_run(tmp_path):
    spec = tmp_path / "sweep.yaml"
    spec.write_text(f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n{SWEEP}", encoding="utf-8")
    out = tmp_path / "out"
    folder = out / "sweep"
    # one command line for every run (it is the files' provenance), one created time, and
    # no git commit (one made meanwhile in this checkout would change it)
    command = [str(DIFFOBS), "run", str(spec), "--out-dir", str(out), "--resume"]
    env = {**os.environ, "SOURCE_DATE_EPOCH": "1700000000", "GIT_DIR": str(tmp_path / "none")}

    first = subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)
    assert first.returncode == 0, first.stderr
    assert f"resume: {folder} has no readable index.json; nothing kept, running all 8 runs" in (
        first.stderr
    )
    assert first.stdout.startswith("8 runs: 8 ok, 0 failed ->"), first.stdout
    reference = _files(folder)
    shutil.rmtree(out)

    stopped = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env)  # fmt: skip
    deadline = time.monotonic() + 300
    while len(list(folder.glob("*.mcap"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    stopped.send_signal(signal.SIGINT)
    stdout, stderr = stopped.communicate(timeout=120)
    assert stopped.returncode == 130, stderr
    counts = re.match(r"8 runs: (\d+) ok, 0 failed(, (\d+) interrupted)?(, (\d+) not run)?", stdout)
    assert counts, stdout
    ok, interrupted = int(counts[1]), int(counts[3] or 0)
    assert 2 <= ok < 8, stdout
    assert "checks failed" not in stderr and "Error" not in stderr, stderr
    assert stderr.count("interrupted: ") == interrupted, stderr

    resumed = subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert f"resume: kept {ok} of 8 runs; running {8 - ok}" in resumed.stderr
    assert _files(folder) == reference


def test_resume_refuses_one_run_and_another_spec(tmp_path):
    one = CliRunner().invoke(
        main,
        [
            "run",
            str(EXPERIMENTS / "paper_open_loop.yaml"),
            "--resume",
            "--out-dir",
            str(tmp_path),
        ],  # fmt: skip
    )
    assert one.exit_code == 2
    assert "is one run: --resume continues an experiment's runs" in one.output
    tradeoff = CliRunner().invoke(
        main, ["run", str(EXPERIMENTS / "tradeoff.yaml"), "--resume", "--out-dir", str(tmp_path)]
    )
    assert tradeoff.exit_code == 2
    assert "is a trade-off study, written whole: --resume continues" in tradeoff.output
    cluster = CliRunner().invoke(
        main,
        [
            "run",
            str(EXPERIMENTS / "noise_sweep.yaml"),
            "--resume",
            "--scheduler",
            "local:1",
            "--out-dir",
            str(tmp_path),
        ],  # fmt: skip
    )
    assert cluster.exit_code == 2
    assert "--resume runs here only, not on the Dask cluster" in cluster.output
    assert not list(tmp_path.iterdir())  # refused before anything was written

    folder = tmp_path / "sweep"
    folder.mkdir()
    (folder / "index.json").write_text('{"spec": "sweep", "file": "other.yaml", "seed": 1, '
                                       '"runs": []}')  # fmt: skip
    spec = tmp_path / "sweep.yaml"
    spec.write_text(f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n{SWEEP}", encoding="utf-8")
    other = CliRunner().invoke(main, ["run", str(spec), "--resume", "--out-dir", str(tmp_path)])
    assert other.exit_code == 2, other.output
    assert "its runs were planned from other.yaml (seed 1), not sweep.yaml (seed 1)" in (
        other.output
    )
