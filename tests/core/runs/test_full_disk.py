"""A full disk (any write error) while a run or an experiment writes: one clear error naming
the file and how much was written, exit 1; no ``.part`` left; an experiment marks the run
that hit it ``failed``, the runs not started ``not-run``, keeps the finished ones and writes
its index. The disk is a file object that raises ENOSPC after a number of bytes."""

from __future__ import annotations

import errno
import json

import pytest
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.core import load_experiment, load_spec, run_experiment, run_spec
from diffobs.core.errors import WriteError
from diffobs.core.runs import frame as frame_module


class _Full:
    """A binary file that takes ``room`` bytes in all, then raises ENOSPC (shared budget)."""

    def __init__(self, stream, budget: list[int]) -> None:
        self._stream, self._budget = stream, budget

    def write(self, data) -> int:
        if len(data) > self._budget[0]:
            raise OSError(errno.ENOSPC, "No space left on device")
        self._budget[0] -= len(data)
        return self._stream.write(data)

    def __getattr__(self, name):
        return getattr(self._stream, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self._stream.close()


@pytest.fixture
def disk(monkeypatch):
    """Room for ``disk[0]`` bytes of runs' files; the test sets it."""
    budget = [10**12]
    original = frame_module.open_exclusive
    monkeypatch.setattr(frame_module, "open_exclusive", lambda *a: _Full(original(*a), budget))
    return budget


def test_a_run_on_a_full_disk_fails_in_one_line(tmp_path, disk, paper_open_loop_path):
    disk[0] = 300_000
    out = tmp_path / "ol.mcap"
    with pytest.raises(WriteError) as caught:
        run_spec(load_spec(paper_open_loop_path, ["duration=5"]), out)
    assert caught.value.exit_code == 1
    assert str(caught.value).startswith(f"{out}: cannot write (No space left on device) after ")
    assert "bytes; the partial file was removed" in str(caught.value)
    assert list(tmp_path.iterdir()) == []


def test_the_command_line_says_it_and_exits_1(tmp_path, disk, paper_open_loop_path):
    disk[0] = 300_000
    result = CliRunner().invoke(
        main,
        ["run", str(paper_open_loop_path), "--set", "duration=5", "-o", str(tmp_path / "a.mcap")],
    )
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {tmp_path / 'a.mcap'}: cannot write")
    assert "Traceback" not in result.output


def test_an_experiment_keeps_what_it_finished(tmp_path, disk, paper_open_loop_path):
    """Six runs in turn (one worker); the disk fills during the third: two kept, one failed,
    three not run, and the index (written to a folder with room) says so."""
    spec = tmp_path / "sweep.yaml"
    spec.write_text(
        f"extends: {paper_open_loop_path}\nname: sweep\nduration: 2\nchecks: []\n"
        "sweep: {noise.std: [0.0, 0.01, 0.02, 0.03, 0.04, 0.05]}\n",
        encoding="utf-8",
    )
    experiment = load_experiment(spec)
    one = run_spec(experiment.runs[0].loaded, tmp_path / "size.mcap").path.stat().st_size
    (tmp_path / "size.mcap").unlink()
    disk[0] = int(2.5 * one)
    result = run_experiment(experiment, tmp_path / "out", workers=1)
    statuses = [row["status"] for row in result.rows]
    assert statuses == ["ok", "ok", "failed", "not-run", "not-run", "not-run"], statuses
    assert "No space left on device" in result.rows[2]["error"]
    folder = tmp_path / "out" / "sweep"
    index = json.loads((folder / "index.json").read_text())
    assert [row["status"] for row in index["runs"]] == statuses
    files = sorted(p.name for p in folder.iterdir() if p.suffix in (".mcap", ".part"))
    assert files == sorted(row["file"] for row in result.rows[:2])
    assert result.exit_code == 1


def test_a_monte_carlo_on_a_full_disk_fails_in_one_line(
    tmp_path, monkeypatch, paper_open_loop_path
):
    """The statistics file hits the full disk: one WriteError naming it, exit 1, no .part."""
    from diffobs.core import run_monte_carlo
    from diffobs.core.runs import montecarlo

    spec = tmp_path / "mc.yaml"
    spec.write_text(
        f"extends: {paper_open_loop_path}\nname: mc\nduration: 2\nchecks: []\n"
        "monte_carlo: {runs: 8, keep: 0, vary: {initial.theta: {uniform: [0.3, 0.7]}}}\n",
        encoding="utf-8",
    )
    budget = [50_000]
    real = montecarlo.open_exclusive  # the run files' frame opens the statistics file
    monkeypatch.setattr(montecarlo, "open_exclusive", lambda *a: _Full(real(*a), budget))
    with pytest.raises(WriteError) as caught:
        run_monte_carlo(load_experiment(spec), tmp_path / "out")
    assert str(caught.value).startswith(f"{tmp_path / 'out' / 'mc' / 'mc-mc.mcap'}: cannot write")
    assert caught.value.exit_code == 1
    assert not list((tmp_path / "out").rglob("*.part"))


@pytest.mark.parametrize("code", [errno.EROFS, errno.EACCES, errno.EDQUOT])
def test_a_read_only_folder_fails_in_one_line(tmp_path, monkeypatch, paper_open_loop_path, code):
    """The file system refuses the file itself (a read-only folder, no permission, a quota):
    one line, exit 1, nothing written. (As root a chmod does not stop a write, so the
    refusal is made by the open call.)"""
    import os

    real_open = os.open

    def refusing(path, *args, **kwargs):
        if str(path).endswith(".part"):
            raise OSError(code, os.strerror(code), str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(frame_module.os, "open", refusing)
    out = tmp_path / "ro" / "a.mcap"
    result = CliRunner().invoke(main, ["run", str(paper_open_loop_path), "-o", str(out)])
    assert result.exit_code == 1, result.output
    assert result.stderr.strip() == (
        f"Error: {out}: cannot write ({os.strerror(code)}) before its first byte; "
        "nothing was written"
    )
    assert not list(tmp_path.rglob("*.mcap*"))
