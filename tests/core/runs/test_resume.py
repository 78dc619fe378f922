"""``resume``: an experiment stopped part-way and resumed equals an uninterrupted one, byte
for byte; what is kept is exactly the whole runs the experiment plans again."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from diffobs.core import InputFileError, load_experiment, run_experiment, run_monte_carlo

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"
OPEN_LOOP = EXPERIMENTS / "paper_open_loop.yaml"
COMMAND = ["diffobs", "run", "grid.yaml"]  # the provenance's command, the same in every run

GRID = """\
name: grid
duration: 0.5
checks: [{name: small, signal: observer_error.v_bar, after: 0.2, max_abs: 10}]
variants:
  no-coulomb: {observer: {coulomb: false}}
sweep:
  noise.std: [0.0, 0.02, 0.05]
"""
MC = """\
name: mc
duration: 0.3
checks: []
monte_carlo: {runs: 4, keep: 2, vary: {observer.a1: {uniform: [5, 9]}}}
"""


@pytest.fixture(autouse=True)
def _fixed_provenance(monkeypatch):
    """The files' created time and the source's commit (which a commit made meanwhile in
    this checkout would change): what two identical runs could write otherwise."""
    from diffobs.core.record import provenance

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    monkeypatch.setattr(provenance, "git_commit", lambda: "unknown")


def _spec(tmp_path: Path, text: str, name: str = "grid.yaml") -> Path:
    path = tmp_path / name
    path.write_text(f"extends: {OPEN_LOOP}\n" + text, encoding="utf-8")
    return path


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _stopping_after(n: int):
    """A (report, should_stop) pair that asks to stop once ``n`` runs have finished."""
    seen: list[dict] = []
    return (lambda done, total, row: seen.append(row)), (lambda: len(seen) >= n)


def test_a_stopped_experiment_resumed_equals_an_uninterrupted_one(tmp_path):
    experiment = load_experiment(_spec(tmp_path, GRID))
    reference = run_experiment(experiment, tmp_path / "ref", workers=1, command=COMMAND)
    assert reference.exit_code == 0 and len(reference.rows) == 6

    report, should_stop = _stopping_after(2)
    out = tmp_path / "out"
    stopped = run_experiment(experiment, out, workers=1, command=COMMAND, report=report,
                             should_stop=should_stop)  # fmt: skip
    assert [r["status"] for r in stopped.rows] == ["ok", "ok"] + ["not-run"] * 4
    folder = out / "grid"
    first = folder / stopped.rows[0]["file"]
    kept_stat = first.stat()

    notes: list[str] = []
    heard: list[tuple[int, str]] = []

    def hear(done: int, total: int, row: dict) -> None:
        heard.append((done, row["file"]))

    resumed = run_experiment(experiment, out, workers=2, command=COMMAND, resume=True,
                             note=notes.append, report=hear)  # fmt: skip
    assert notes == ["resume: kept 2 of 6 runs; running 4"]
    kept = [row["file"] for row in stopped.rows[:2]]
    assert heard[:2] == [(1, kept[0]), (2, kept[1])] and len(heard) == 6  # the kept ones first
    assert resumed.rows == reference.rows
    assert _files(folder) == _files(tmp_path / "ref" / "grid")
    assert first.stat().st_mtime_ns == kept_stat.st_mtime_ns  # kept, not written again


def test_a_truncated_or_replanned_run_runs_again(tmp_path):
    experiment = load_experiment(_spec(tmp_path, GRID))
    run_experiment(experiment, tmp_path / "ref", workers=2, command=COMMAND)
    out = tmp_path / "out"
    done = run_experiment(experiment, out, workers=2, command=COMMAND)
    folder = out / "grid"
    cut = folder / done.rows[1]["file"]
    cut.write_bytes(cut.read_bytes()[:-100])  # a file cut short: its footer is gone
    index = json.loads((folder / "index.json").read_text())
    index["runs"][2]["overrides"]["noise.std"] = 0.03  # a row of another draw
    index["runs"][3]["status"] = "interrupted"
    (folder / "index.json").write_text(json.dumps(index))

    notes: list[str] = []
    run_experiment(experiment, out, workers=2, command=COMMAND, resume=True, note=notes.append)
    assert notes == [
        "resume: kept 3 of 6 runs; running 3 (for 2 of them the file is not whole or was "
        "planned otherwise)"
    ]
    assert _files(folder) == _files(tmp_path / "ref" / "grid")


def test_resume_without_an_index_runs_all_and_another_spec_is_refused(tmp_path):
    experiment = load_experiment(_spec(tmp_path, GRID))
    notes: list[str] = []
    out = tmp_path / "out"
    result = run_experiment(experiment, out, workers=2, command=COMMAND, resume=True,
                            note=notes.append)  # fmt: skip
    assert notes == [f"resume: {out / 'grid'} has no readable index.json; nothing kept, "
                     "running all 6 runs"]  # fmt: skip
    assert result.exit_code == 0

    other = load_experiment(_spec(tmp_path, GRID, "other.yaml"))
    with pytest.raises(InputFileError, match=r"planned from grid.yaml \(seed 1\), not other.yaml"):
        run_experiment(other, out, workers=2, command=COMMAND, resume=True)


def test_a_monte_carlo_is_kept_whole_or_run_again(tmp_path):
    experiment = load_experiment(_spec(tmp_path, MC, "mc.yaml"))
    run_monte_carlo(experiment, tmp_path / "ref", workers=2, command=COMMAND)
    out = tmp_path / "out"
    run_monte_carlo(experiment, out, workers=2, command=COMMAND)
    folder = out / "mc"
    statistics = (folder / "mc-mc.mcap").stat().st_mtime_ns

    notes: list[str] = []
    run_monte_carlo(experiment, out, workers=2, command=COMMAND, resume=True, note=notes.append)
    assert notes == ["resume: kept all 4 runs and the statistics; nothing to run"]
    assert (folder / "mc-mc.mcap").stat().st_mtime_ns == statistics

    (folder / "mc-mc.mcap").unlink()  # as a stop before the statistics were whole leaves it
    run_monte_carlo(experiment, out, workers=2, command=COMMAND, resume=True, note=notes.append)
    assert notes[1] == "resume: kept 2 of the 2 runs written whole; all 4 runs run again for " \
                       "the statistics"  # fmt: skip
    assert _files(folder) == _files(tmp_path / "ref" / "mc")
