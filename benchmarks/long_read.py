"""The peak memory of reading a long run back: ``diffobs info`` and ``diffobs report`` of the
paper's closed loop for 600 s against the same for 60 s (logged at 1 kHz, no checks).

``info`` reads the counts from the file's summary and statistics and keeps no message, so
its peak is the same at any length. ``report`` keeps each signal as float columns (8 bytes
a value), parsed a chunk at a time, and no message's bytes, so its peak grows by the
columns alone. Each command's peak is its own process's (``measure.peak_rss_mb``), the
smaller side of each ratio being the short run's.
"""

from __future__ import annotations

from pathlib import Path

from .measure import CLOSED_LOOP, DIFFOBS, diffobs_run, peak_rss_mb, run, take_turns
from .targets import Side, Target

INFO_LIMIT = 1.2  # peak RSS of info of the long run / of the short run
REPORT_LIMIT = 2.0  # the same for report
DURATIONS = (600.0, 60.0)  # s: the long run and the short


def _runs(tmp: Path, quick: bool) -> dict[str, tuple[float, Path]]:
    """The long and the short run written once (60 s and 6 s with ``quick``)."""
    out = {}
    for name, seconds in zip(("long", "short"), DURATIONS, strict=True):
        seconds = seconds / 10 if quick else seconds
        path = tmp / f"closed-{seconds:g}.mcap"
        run(diffobs_run(CLOSED_LOOP, path, [f"duration={seconds:g}", "checks=[]"]))
        out[name] = seconds, path
    return out


def _peaks(tmp: Path, quick: bool, argv, rounds: int) -> tuple[dict, dict[str, float]]:
    runs = _runs(tmp, quick)
    timers = {name: (lambda p=path: peak_rss_mb(argv(p))) for name, (_, path) in runs.items()}
    return runs, take_turns(timers, 1 if quick else rounds)


def _target(name: str, limit: float, runs: dict, rss: dict[str, float], note: str) -> Target:
    long, short = runs["long"][0], runs["short"][0]
    return Target(
        f"peak RSS of {name} of a {long:g} s closed-loop run / a {short:g} s run",
        limit,
        Side(f"{long:g} s", rss["long"], "MiB"),
        Side(f"{short:g} s", rss["short"], "MiB"),
        note,
    )


def info(tmp: Path, quick: bool, rounds: int = 3) -> Target:
    """Peak RSS of ``diffobs info`` of the long run / of the short run."""
    runs, rss = _peaks(tmp, quick, lambda path: [DIFFOBS, "info", str(path)], rounds)
    note = "logged at 1 kHz, no checks; median of rounds"
    return _target("diffobs info", INFO_LIMIT, runs, rss, note)


def report(tmp: Path, quick: bool, rounds: int = 3) -> Target:
    """Peak RSS of ``diffobs report`` of the long run / of the short run."""

    def argv(path: Path) -> list[str]:
        return [DIFFOBS, "report", str(path), "-o", str(path.with_suffix(".html"))]

    runs, rss = _peaks(tmp, quick, argv, rounds)
    note = "logged at 1 kHz, no checks; the page with its figures; median of rounds"
    return _target("diffobs report", REPORT_LIMIT, runs, rss, note)
