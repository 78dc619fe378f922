"""``diffobs identify`` of a 60 s excitation log at 1 kHz against ``diffobs run`` of it.

The log is the shipped identify_excitation.yaml (60 s, dt = 1e-4, 1 kHz, independent pose
noise); identify reads it, fits it by equation then output error (the simulations on the
compiled trajectory), profiles both α and writes FIT.yaml. Both are whole commands, taking
turns within each round, judged on the median of the rounds.
"""

from __future__ import annotations

from pathlib import Path

from .measure import EXPERIMENTS, command, diffobs_run, run, take_turns
from .targets import Side, Target

LIMIT = 20.0  # identify / the run
SPEC = EXPERIMENTS / "identify_excitation.yaml"


def measure(tmp: Path, quick: bool, rounds: int = 3) -> Target:
    duration = 10.0 if quick else 60.0
    log = tmp / "log.mcap"
    run_argv = diffobs_run(SPEC, log, [f"duration={duration}"])
    run(run_argv)  # the recording, and numba's cache
    identify_argv = [
        *run_argv[: run_argv.index("run")], "identify", str(log), "--spec", str(SPEC),
        "-q", "-o", str(tmp / "fit.yaml"),
    ]  # fmt: skip
    run(identify_argv)  # numba's cache of the trajectory
    median = take_turns(
        {"identify": command(identify_argv), "run": command(run_argv)}, 1 if quick else rounds
    )
    return Target(
        f"diffobs identify of a {duration:g} s log at 1 kHz / diffobs run of it",
        LIMIT,
        Side("diffobs identify", median["identify"], "s"),
        Side("diffobs run", median["run"], "s"),
        "identify_excitation.yaml (dt = 1e-4); equation error, output error, both α "
        "profiles, FIT.yaml; median of rounds",
    )
