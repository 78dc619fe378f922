"""Faults, with the real installed command in subprocesses: SIGINT, SIGTERM, kill -9, a
diverging run, two runs aimed at one file, and byte-identical determinism across processes."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from diffobs.reports import open_run
from mcap.reader import make_reader

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
OPEN_LOOP = EXPERIMENTS / "paper_open_loop.yaml"
DIFFOBS = Path(sys.executable).parent / "diffobs"
LONG = ["--set", "duration=300", "--set", "checks=[]"]  # ~20 s of work: plenty to interrupt


def _start(out: Path, *extra: str, env: dict | None = None) -> subprocess.Popen:
    return subprocess.Popen(
        [str(DIFFOBS), "run", str(OPEN_LOOP), *LONG, *extra, "-o", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def _start_spec(spec: Path, out_dir: Path) -> subprocess.Popen:
    """``diffobs run SPEC --out-dir OUT_DIR`` (an experiment), its output piped."""
    return subprocess.Popen(
        [str(DIFFOBS), "run", str(spec), "--out-dir", str(out_dir)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for_data(part: Path, proc: subprocess.Popen, size: int = 2_000_000) -> None:
    deadline = time.monotonic() + 60
    while not (part.exists() and part.stat().st_size > size):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the run never wrote its first chunks"
        time.sleep(0.05)


def _strict_json(data: bytes) -> dict:
    def refuse(constant: str):
        raise AssertionError(f"{constant} in a JSON message")

    return json.loads(data, parse_constant=refuse)


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_the_run_and_finishes_its_file(tmp_path, signum, code):
    out = tmp_path / "run.mcap"
    proc = _start(out)
    _wait_for_data(out.with_name("run.mcap.part"), proc)
    proc.send_signal(signum)
    # No wall-clock bound (a loaded machine may be slow): the stop is seen between blocks,
    # each bounded in steps (tests/core/sim/test_simulate.py); here it ends long before 300 s.
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr
    assert out.exists() and not out.with_name("run.mcap.part").exists()
    run = open_run(out)
    assert run.truncated is None and run.summary["status"] == "interrupted"
    assert 0 < run.summary["t_end"] < 300
    assert run.counts["/robot/state"] == round(run.summary["t_end"] * 1000) + 1
    with open(out, "rb") as stream:
        summary = make_reader(stream).get_summary()  # indexed: a whole MCAP
    assert summary is not None and summary.chunk_indexes
    (last_log,) = run.raw["/log"][-1:]
    assert _strict_json(last_log)["message"].startswith("run interrupted at t = ")


@pytest.mark.slow
def test_kill_9_leaves_a_part_that_info_report_and_recover_read(tmp_path):
    out = tmp_path / "run.mcap"
    part = out.with_name("run.mcap.part")
    proc = _start(out)
    _wait_for_data(part, proc, size=4_000_000)
    proc.kill()
    proc.wait(timeout=30)
    assert part.exists() and not out.exists()
    info = subprocess.run([str(DIFFOBS), "info", str(part)], capture_output=True, text=True)
    assert info.returncode == 0, info.stderr
    assert "truncated" in info.stdout and "last complete chunk" in info.stdout, info.stdout
    report = subprocess.run(
        [str(DIFFOBS), "report", str(part), "-o", str(tmp_path / "r.html")],
        capture_output=True,
        text=True,
    )
    assert report.returncode == 0, report.stderr
    assert "truncated" in (tmp_path / "r.html").read_text(encoding="utf-8")
    recovered = tmp_path / "recovered.mcap"
    done = subprocess.run(
        [str(DIFFOBS), "recover", str(part), "-o", str(recovered)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    partial, copy = open_run(part), open_run(recovered)
    assert copy.truncated is None and copy.summary["status"] == "truncated"
    assert copy.counts == partial.counts and copy.counts["/robot/state"] > 1000
    assert copy.raw["/observer/error"] == partial.raw["/observer/error"]


def test_a_diverging_run_stops_and_says_when(tmp_path):
    """kx = −50 turns the position feedback into positive feedback: x grows like e^(7t)."""
    out = tmp_path / "run.mcap"
    done = subprocess.run(
        [str(DIFFOBS), "run", str(OPEN_LOOP), "--set", "controller.kx=-50", "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 1, done.stderr
    assert "diverged at t = " in done.stderr and "Traceback" not in done.stderr
    run = open_run(out)
    assert run.summary["status"] == "diverged" and 0 < run.summary["t_end"] < 20
    for messages in run.raw.values():
        for data in messages:
            _strict_json(data)  # no NaN or Infinity anywhere
    errors = [m for m in map(_strict_json, run.raw["/log"]) if m["level"] == 4]
    assert errors and errors[-1]["message"].startswith("run diverged at t = ")


def test_a_second_run_on_the_same_file_is_refused(tmp_path):
    out = tmp_path / "run.mcap"
    first = _start(out)
    _wait_for_data(out.with_name("run.mcap.part"), first, size=100_000)
    second = subprocess.run(
        [str(DIFFOBS), "run", str(OPEN_LOOP), "--set", "duration=1", "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    first.send_signal(signal.SIGINT)
    first.communicate(timeout=30)
    assert second.returncode == 2, second.stderr
    assert "another diffobs run is writing this file" in second.stderr
    assert first.returncode == 130 and open_run(out).summary["status"] == "interrupted"


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _run_in(folder: Path, env: dict) -> None:
    """The same command line in another folder: ``diffobs run … -o run.mcap``."""
    folder.mkdir()
    command = [
        str(DIFFOBS),
        "run",
        str(OPEN_LOOP),
        "--set",
        "duration=2",
        "--set",
        "checks=[]",
        "-o",
        "run.mcap",
    ]
    subprocess.run(command, check=True, capture_output=True, env=env, cwd=folder)


def test_same_spec_and_seed_give_identical_bytes_across_processes(tmp_path):
    """The command line is in the provenance, so both processes run the same one, in two
    folders; SOURCE_DATE_EPOCH fixes the created time."""
    env = {**os.environ, "SOURCE_DATE_EPOCH": "1700000000"}
    for name in ("a", "b"):
        _run_in(tmp_path / name, env)
    assert _sha(tmp_path / "a" / "run.mcap") == _sha(tmp_path / "b" / "run.mcap")


def test_without_source_date_epoch_only_provenance_differs(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "SOURCE_DATE_EPOCH"}
    runs = []
    for name in ("a", "b"):
        _run_in(tmp_path / name, env)
        time.sleep(1.1)  # created times a second apart
        runs.append(open_run(tmp_path / name / "run.mcap"))
    a, b = runs
    assert a.raw == b.raw and a.summary == b.summary and a.spec_record == b.spec_record
    assert a.provenance["created"] != b.provenance["created"]
    assert {k for k in a.provenance if a.provenance[k] != b.provenance[k]} <= {
        "created",
        "created_ns",
    }


def test_sigint_stops_an_experiment_and_keeps_its_index(tmp_path):
    spec = tmp_path / "big.yaml"
    spec.write_text(
        f"extends: {EXPERIMENTS / 'ablations.yaml'}\nname: big\nduration: 300\nchecks: []\n",
        encoding="utf-8",
    )
    proc = _start_spec(spec, tmp_path)
    _wait_for_data(tmp_path / "big" / "base.mcap.part", proc)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    index = json.loads((tmp_path / "big" / "index.json").read_text())
    statuses = [r["status"] for r in index["runs"]]
    assert len(statuses) == 7 and set(statuses) <= {"interrupted", "not-run"}, statuses
    assert statuses[0] == "interrupted"
    # an interrupted run is said interrupted, never "checks failed"; the last line counts
    # the outcomes apart
    assert "checks failed" not in stderr and "interrupted: base.mcap at t = " in stderr, stderr
    interrupted, not_run = statuses.count("interrupted"), statuses.count("not-run")
    counts = f"7 runs: 0 failed, {interrupted} interrupted" + (
        f", {not_run} not run" if not_run else ""
    )
    assert stdout.strip().splitlines()[-1].startswith(f"{counts} -> "), stdout
    for row in index["runs"]:
        if row["file"]:
            assert open_run(tmp_path / "big" / row["file"]).truncated is None  # whole files
    assert not list((tmp_path / "big").glob("*.part"))


def test_sigint_stops_a_monte_carlo_without_statistics(tmp_path):
    """Stopped while it writes its kept runs, a Monte Carlo has no statistics over N runs:
    no -mc.mcap, no .part left, one line saying so, exit 130, and an index of every run:
    the kept ones interrupted with whole files, the others not run."""
    spec = tmp_path / "mc.yaml"
    spec.write_text(
        f"extends: {OPEN_LOOP}\nname: mc\nduration: 300\nchecks: []\n"
        "integrator: {method: rk4, dt: 1.0e-3}\n"
        "monte_carlo: {runs: 64, keep: 2, vary: {observer.a1: {uniform: [5, 9]}}}\n",
        encoding="utf-8",
    )
    proc = _start_spec(spec, tmp_path)
    _wait_for_data(tmp_path / "mc" / "mc-0000.mcap.part", proc)  # a kept run is under way
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    assert "no Monte Carlo statistics written" in stderr, stderr
    folder = tmp_path / "mc"
    assert not (folder / "mc-mc.mcap").exists() and not list(folder.glob("*.part"))
    runs = json.loads((folder / "index.json").read_text())["runs"]
    assert len(runs) == 64 and runs[0]["status"] == "interrupted"
    assert {r["status"] for r in runs} <= {"interrupted", "not-run"}
    assert all(r["status"] == "not-run" for r in runs[2:])
    for row in runs:
        if row["file"]:
            assert open_run(folder / row["file"]).truncated is None  # kept runs are whole


def test_sigint_stops_a_monte_carlo_between_its_slabs(tmp_path):
    """Stopped while its runs advance together (once statistics of the first slabs are
    written), a Monte Carlo discards them; every run is interrupted part-way, all within a
    slab (4096 ticks) of each other."""
    spec = tmp_path / "mc.yaml"
    spec.write_text(
        f"extends: {OPEN_LOOP}\nname: mc\nduration: 300\nchecks: []\n"
        "integrator: {method: rk4, dt: 1.0e-3}\n"
        "monte_carlo: {runs: 16, keep: 0, vary: {observer.a1: {uniform: [5, 9]}}}\n",
        encoding="utf-8",
    )
    proc = _start_spec(spec, tmp_path)
    _wait_for_data(tmp_path / "mc" / "mc-mc.mcap.part", proc, size=200_000)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    assert "interrupted: no Monte Carlo statistics written: 16 of 16 runs did not finish ok" in (
        stderr
    )
    assert "Error" not in stderr and "checks failed" not in stderr, stderr
    assert "interrupted: the run with" not in stderr  # 16 runs stopped: counted, not listed
    folder = tmp_path / "mc"
    assert not (folder / "mc-mc.mcap").exists() and not list(folder.glob("*.part"))
    runs = json.loads((folder / "index.json").read_text())["runs"]
    assert [r["status"] for r in runs] == ["interrupted"] * 16
    ends = [r["t_end"] for r in runs]
    assert 0 < min(ends) and max(ends) - min(ends) <= 4.096 and max(ends) < 300


def test_a_killed_experiment_leaves_the_index_of_the_runs_it_finished(tmp_path):
    """The index is rewritten as each run finishes, so kill -9 of the whole command (its
    process group) leaves a valid index.json: the short run ok, the long one pending."""
    spec = tmp_path / "two.yaml"
    spec.write_text(
        f"extends: {OPEN_LOOP}\nname: two\nchecks: []\nsweep: {{duration: [0.5, 300]}}\n",
        encoding="utf-8",
    )
    proc = subprocess.Popen(
        [str(DIFFOBS), "run", str(spec), "-q", "--out-dir", str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    index = tmp_path / "two" / "index.json"
    deadline = time.monotonic() + 120
    while not index.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert index.exists(), proc.stderr.read() if proc.poll() is not None else "no index yet"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    rows = json.loads(index.read_text())["runs"]
    assert [r["status"] for r in rows] == ["ok", "pending"]
    assert rows[0]["file"] and open_run(tmp_path / "two" / rows[0]["file"]).truncated is None
    assert (tmp_path / "two" / "index.csv").read_text().count("\n") == 3  # header + 2 rows


def test_a_second_experiment_in_the_same_folder_is_refused(tmp_path):
    """The same experiment started twice into one --out-dir: the second refuses at once in one
    line naming the folder and the first's process, exit 2; the first finishes whole."""
    spec = EXPERIMENTS / "noise_sweep.yaml"
    first = _start_spec(spec, tmp_path)
    lock = tmp_path / "noise-sweep" / ".diffobs.lock"
    deadline = time.monotonic() + 60
    while not (lock.exists() and lock.read_text().strip()):
        assert first.poll() is None, first.communicate()
        assert time.monotonic() < deadline, "the first experiment never took its folder"
        time.sleep(0.02)
    second = subprocess.run(
        [str(DIFFOBS), "run", str(spec), "--out-dir", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    out, err = first.communicate(timeout=300)
    assert second.returncode == 2, second.stderr
    lines = second.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), second.stderr
    assert str(tmp_path / "noise-sweep") in lines[0] and f"process {first.pid}" in lines[0]
    assert "Traceback" not in second.stderr and second.stdout == ""
    assert first.returncode == 0, err
    rows = json.loads((tmp_path / "noise-sweep" / "index.json").read_text())["runs"]
    assert len(rows) == 6 and all(row["status"] == "ok" for row in rows), rows


def test_an_error_in_a_worker_reaches_the_user_as_its_one_line(tmp_path):
    """A run that cannot write its file fails in a worker process; the parent reports it as
    the same one-line error a run in-process gives (the error pickles whole), exit 2."""
    from diffobs.core import load_experiment

    spec = EXPERIMENTS / "noise_sweep.yaml"
    stem = load_experiment(spec).runs[0].stem
    blocked = tmp_path / "noise-sweep" / f"{stem}.mcap.part"
    blocked.mkdir(parents=True)  # a folder where the run's .part file would go
    result = subprocess.run(
        [str(DIFFOBS), "run", str(spec), "--out-dir", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    expected = f"Error: {tmp_path / 'noise-sweep' / stem}.mcap: cannot write here: Is a directory"
    assert result.stderr.strip().splitlines()[-1] == expected, result.stderr


def test_recover_by_default_writes_beside_the_part_and_keeps_it(tmp_path, open_loop_mcap):
    """`diffobs recover RUN.mcap.part` writes RUN.mcap and leaves the .part as it was (the
    copy is written under a name of its own, never over its input)."""
    part = tmp_path / "run.mcap.part"
    whole = open_loop_mcap.read_bytes()
    part.write_bytes(whole[: len(whole) // 2])
    before = part.read_bytes()
    done = subprocess.run([str(DIFFOBS), "recover", str(part)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert part.read_bytes() == before
    copy = open_run(tmp_path / "run.mcap")
    assert copy.summary["status"] == "truncated" and copy.counts["/observer/error"] > 10
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap", "run.mcap.part"]
