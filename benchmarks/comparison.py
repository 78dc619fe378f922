"""A comparison page of many runs against one of two: ``diffobs report`` of the estimator
study's runs (27, ``experiments/estimators.yaml``, no checks) against the
report of its first two, in time and in peak memory.

A page holds each run's traces thinned to the columns drawn and the channels its tables
read, not the run's channels (:mod:`diffobs.reports.compare.page_runs`), so a run more costs the
page its figures' lines and its rows, not its file. The two commands take turns within
each round.
"""

from __future__ import annotations

from pathlib import Path

from .measure import DIFFOBS, EXPERIMENTS, command, peak_rss_mb, run, take_turns
from .targets import Side, Target

TIME_LIMIT = 3.0  # the 26-run page / the 2-run page
MEMORY_LIMIT = 1.5
DURATION = 20.0  # s of each run (the study's own)


def _runs(tmp: Path, duration: float) -> list[Path]:
    """The study's runs, written under ``tmp/runs`` (its folder ``estimators``), in file
    order."""
    folder = tmp / "runs"
    argv = [DIFFOBS, "run", str(EXPERIMENTS / "estimators.yaml"), "-q", "--out-dir", str(folder)]
    run(argv + ["--set", f"duration={duration:g}", "--set", "checks=[]"])
    found = sorted(folder.rglob("*.mcap"))
    if len(found) < 3:
        raise RuntimeError(f"estimators.yaml wrote {len(found)} runs under {folder}")
    return found


def measure(tmp: Path, quick: bool, rounds: int = 3) -> list[Target]:
    """Time and peak RSS of the report of every run / of two (2 s runs with ``quick``)."""
    duration = 2.0 if quick else DURATION
    runs = _runs(tmp, duration)
    pages = {
        "all": [DIFFOBS, "report", *map(str, runs), "-o", str(tmp / "all.html")],
        "two": [DIFFOBS, "report", *map(str, runs[:2]), "-o", str(tmp / "two.html")],
    }
    turns = 1 if quick else rounds
    seconds = take_turns({k: command(argv) for k, argv in pages.items()}, turns)
    peaks = take_turns({k: (lambda a=argv: peak_rss_mb(a)) for k, argv in pages.items()}, turns)
    n = len(runs)
    note = f"estimators.yaml, {n} runs of {duration:g} s, no checks; the page of its first two"
    return [
        Target(
            f"report of {n} runs / of 2",
            TIME_LIMIT,
            Side(f"{n} runs", seconds["all"], "s"),
            Side("2 runs", seconds["two"], "s"),
            note,
        ),
        Target(
            f"peak RSS of a report of {n} runs / of 2",
            MEMORY_LIMIT,
            Side(f"{n} runs", peaks["all"], "MiB"),
            Side("2 runs", peaks["two"], "MiB"),
            note,
        ),
    ]
