"""Faults of a cluster experiment, with the real command in a subprocess against a real
scheduler and workers: a worker killed mid-run, Ctrl-C, the scheduler gone, a worker that
cannot see the output folder, dask not installed."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # a cluster each, runs of seconds: run by .ci/run (make test-all)

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"
DIFFOBS = Path(sys.executable).parent / "diffobs"
SWEEP = """\
name: big
duration: 4
checks: []
sweep:
  observer.a1: [5, 6, 7, 8, 9, 10, 11, 12]
"""


def _spec(folder: Path) -> Path:
    path = folder / "big.yaml"
    path.write_text(f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n" + SWEEP)
    return path


def _start(spec: Path, out: Path, *where: str) -> subprocess.Popen:
    return subprocess.Popen(
        [str(DIFFOBS), "run", str(spec), "--out-dir", str(out), *where],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def _wait_for_files(folder: Path, n: int, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + 120
    while len(list(folder.glob("*.mcap*"))) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no run started"
        time.sleep(0.05)


def _rows(folder: Path) -> list[dict]:
    return json.loads((folder / "index.json").read_text())["runs"]


def test_a_worker_killed_mid_run_loses_and_duplicates_nothing(tmp_path, own_cluster):
    proc = _start(_spec(tmp_path), tmp_path / "out", "--scheduler-file", str(own_cluster.file))
    folder = tmp_path / "out" / "big"
    _wait_for_files(folder, 1, proc)
    os.kill(own_cluster.worker_pids()[0], signal.SIGKILL)  # a task's process, mid-run
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    rows = _rows(folder)
    assert [r["status"] for r in rows] == ["ok"] * 8
    assert [r["file"] for r in rows] == [f"base__observer.a1={a}.mcap" for a in range(5, 13)]
    assert sorted(p.name for p in folder.glob("*.mcap")) == sorted(r["file"] for r in rows)
    assert not list(folder.glob("*.part"))


def test_ctrl_c_cancels_and_writes_the_index(tmp_path, cluster):
    proc = _start(_spec(tmp_path), tmp_path / "out", "--scheduler-file", str(cluster.file))
    folder = tmp_path / "out" / "big"
    _wait_for_files(folder, 1, proc)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    statuses = [r["status"] for r in _rows(folder)]
    assert "not-run" in statuses and set(statuses) <= {"ok", "interrupted", "not-run"}
    assert not list(folder.glob("*.part"))
    for row in _rows(folder):  # every file the index names is whole, and no other is there
        assert (row["file"] == "") == (row["status"] == "not-run")
    named = {r["file"] for r in _rows(folder) if r["file"]}
    assert {p.name for p in folder.glob("*.mcap")} == named


def test_the_scheduler_gone_keeps_the_finished_runs(tmp_path, own_cluster):
    proc = _start(_spec(tmp_path), tmp_path / "out", "--scheduler-file", str(own_cluster.file))
    folder = tmp_path / "out" / "big"
    _wait_for_files(folder, 1, proc)
    own_cluster.scheduler.kill()
    _, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 1, stderr
    assert "Traceback" not in stderr
    assert "lost the Dask cluster" in stderr.strip().splitlines()[-1]
    rows = _rows(folder)
    assert len(rows) == 8 and "not-run" in {r["status"] for r in rows}
    for row in rows:
        if row["status"] == "ok":
            assert (folder / row["file"]).is_file()


def test_a_worker_that_cannot_see_the_folder_is_refused(tmp_path, own_cluster):
    """A third worker in a mount namespace of its own, where the output folder's parent is an
    empty tmpfs: the folder it is given is not the client's."""
    if shutil.which("unshare") is None or os.geteuid() != 0:
        pytest.skip("!!! needs root and unshare to give a worker a filesystem of its own")
    out = tmp_path / "out"
    out.mkdir()
    inner = (
        f"mount -t tmpfs tmpfs {out} && exec {Path(sys.executable).parent / 'dask'} worker "
        f"--scheduler-file {own_cluster.file} --nworkers 1 --nthreads 1 --no-dashboard "
        "--host 127.0.0.1"
    )
    hidden = subprocess.Popen(
        ["unshare", "--mount", "--propagation", "private", "sh", "-c", inner],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    own_cluster.workers.append(hidden)
    own_cluster.wait_for(3)
    result = subprocess.run(
        [str(DIFFOBS), "run", str(_spec(tmp_path)), "--out-dir", str(out),
         "--scheduler-file", str(own_cluster.file)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert result.returncode == 2, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    assert line.startswith("Error: worker tcp://127.0.0.1:") and "shared filesystem" in line
    assert not list((out / "big").glob("*.mcap")) and not list((out / "big").glob(".diffobs-p*"))


def test_without_dask_the_options_say_what_to_install(tmp_path):
    blocked = (
        "import sys; sys.modules['distributed'] = None; sys.modules['dask'] = None; "
        "sys.argv[0] = 'diffobs'; from diffobs.cli.main import main; main()"
    )
    result = subprocess.run(
        [sys.executable, "-c", blocked, "run", str(_spec(tmp_path)), "--scheduler", "local:2",
         "--out-dir", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip() == (
        "Error: running on a Dask cluster needs dask.distributed: pip install 'diffobs[dask]'"
    )
