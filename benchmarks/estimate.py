"""``diffobs estimate`` over a run's log against ``diffobs run`` of the same duration and step.

The log is the paper's open loop for 60 s at dt = 1e-4, logged at 1 kHz (no checks); the
estimate reads it (its /robot/measurement, /control and truth /robot/state), integrates the
observer with the same step and writes its own run file. Both are whole commands, taking
turns within each round, judged on the median of the rounds.
"""

from __future__ import annotations

from pathlib import Path

from .measure import OPEN_LOOP, command, diffobs_run, run, take_turns
from .targets import Side, Target

LIMIT = 1.5  # the estimate / the run
DURATION = 60.0  # s


def measure(tmp: Path, quick: bool, rounds: int = 5) -> Target:
    duration = 5.0 if quick else DURATION
    log = tmp / "log.mcap"
    run_argv = diffobs_run(OPEN_LOOP, log, [f"duration={duration}", "checks=[]"])
    run(run_argv)  # the recording, and numba's cache
    estimate_argv = [
        *run_argv[: run_argv.index("run")], "estimate", str(log), "--spec", str(OPEN_LOOP),
        "--set", f"duration={duration}", "--set", "checks=[]", "-q", "-o", str(tmp / "est.mcap"),
    ]  # fmt: skip
    run(estimate_argv)  # numba's cache of the offline observer
    median = take_turns(
        {"estimate": command(estimate_argv), "run": command(run_argv)}, 1 if quick else rounds
    )
    return Target(
        f"diffobs estimate of a {duration:g} s log at 1 kHz / diffobs run of it",
        LIMIT,
        Side("diffobs estimate", median["estimate"], "s"),
        Side("diffobs run", median["run"], "s"),
        "same spec, duration and step (dt = 1e-4); the estimate reads the run's own file; "
        "median of rounds",
    )
