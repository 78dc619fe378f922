"""The marginal cost of a long run against the C reference's time for the same steps.

The long run is the paper's open loop (``experiments/paper_open_loop.yaml``, dt = 1e-4, its
noise drawn at 1 kHz) logged at 1 Hz and without its checks (they need samples after 10 s,
which the short run has not). Its marginal cost is the median of ``diffobs run`` of 201 s
less the median of ``diffobs run`` of 1 s: what 2 M more steps cost the whole command, its
start-up, imports and files cancelling out. The C reference runs the same spec for 200 s
(the same 2 M steps, its rows logged at 1 Hz) with the project's noise rows; the C call
alone is timed. The three take turns within each round.
"""

from __future__ import annotations

from pathlib import Path

from diffobs.core import load_spec, timing

from .c_reference import time_simulate
from .kernel import noise_rows
from .measure import OPEN_LOOP, command, diffobs_run, take_turns
from .targets import Side, Target

LIMIT = 1.3  # marginal seconds of the long run / the C reference's seconds for its steps
LONG, SHORT = 201.0, 1.0  # s: the marginal run is LONG − SHORT = 200 s, 2 M steps at 1e-4
SETS = ("log.rate_hz=1", "checks=[]")


def measure(tmp: Path, quick: bool, rounds: int = 5) -> Target:
    """(run of LONG s − run of SHORT s) / C run of LONG − SHORT s (21 − 1 s with ``quick``)."""
    long = 21.0 if quick else LONG
    marginal = long - SHORT
    spec = load_spec(OPEN_LOOP, [f"duration={marginal:g}", *SETS]).spec
    noise = noise_rows(spec)
    runs = {
        name: diffobs_run(OPEN_LOOP, tmp / f"{name}.mcap", [f"duration={seconds:g}", *SETS])
        for name, seconds in (("long", long), ("short", SHORT))
    }
    time_simulate(spec, noise, repeats=1)  # warm-ups: the C library builds or loads,
    command(runs["short"])()  # numba loads its cache or compiles
    median = take_turns(
        {
            "long": command(runs["long"]),
            "short": command(runs["short"]),
            "c": lambda: time_simulate(spec, noise, repeats=1)[0],
        },
        2 if quick else rounds,
    )
    steps = timing(spec).n_steps
    return Target(
        f"long run: marginal {marginal:g} s / C for its {steps / 1e6:g} M steps",
        LIMIT,
        Side(f"{long:g} s − {SHORT:g} s run", median["long"] - median["short"], "s"),
        Side("C", median["c"], "s"),
        f"diffobs run {long:g} s took {median['long']:.3g} s and {SHORT:g} s"
        f" {median['short']:.3g} s (dt {spec.integrator.dt:g}, logged at 1 Hz,"
        f" noise at {spec.noise.rate_hz:g} Hz, no checks)",
    )
