"""Progress off a terminal is a line a tenth; a line said while a bar is shown goes above it."""

from __future__ import annotations

from diffobs.cli.commands._progress import ProgressBar, SparseLines, say


def test_sparse_lines_at_each_tenth_only(capsys):
    lines = SparseLines(True, "sweep", "runs")
    for done in range(1, 27):
        lines.update(done, 26)
    shown = capsys.readouterr().err.splitlines()
    assert shown == [f"sweep: {d}/26 runs" for d in (3, 6, 8, 11, 13, 16, 19, 21, 24, 26)]
    quiet = SparseLines(False, "sweep", "runs")
    quiet.update(26, 26)
    assert capsys.readouterr().err == ""


def test_a_line_said_under_a_bar_clears_its_line_first(capsys):
    say("before")
    with ProgressBar(True, "sweep") as update:
        update(1, 4)
        capsys.readouterr()
        say("resume: kept 1 of 4 runs; running 3")
        assert capsys.readouterr().err.startswith("\r\033[Kresume: kept 1 of 4 runs")
    say("after")
    assert capsys.readouterr().err.endswith("after\n")
