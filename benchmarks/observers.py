"""``diffobs run`` of the paper's open loop with the EKF on its model against the same run
with the paper's observer: the whole command (simulating, checking and writing every
channel), taking turns within each round. The EKF integrates 28 states (its mean, the upper
triangle of P, its NIS and its latest innovation) to the paper's observer's 4, corrects them
at every noise draw, writes five more fields and tallies its innovation tests."""

from __future__ import annotations

from pathlib import Path

from .measure import OPEN_LOOP, command, diffobs_run, run, take_turns
from .targets import Side, Target

LIMIT = 2.0  # the EKF's run / the paper's observer's


def measure(tmp: Path, quick: bool, rounds: int = 3) -> Target:
    sets = ["duration=2"] if quick else []
    paper = diffobs_run(OPEN_LOOP, tmp / "ii.mcap", [*sets, "checks=[]"])
    ekf = diffobs_run(OPEN_LOOP, tmp / "ekf.mcap", [*sets, "checks=[]", "observer={kind: ekf}"])
    for argv in (paper, ekf):
        run(argv)  # numba's caches
    median = take_turns({"ekf": command(ekf), "paper": command(paper)}, 1 if quick else rounds)
    return Target(
        "diffobs run with the EKF / with the paper's observer",
        LIMIT,
        Side("EKF", median["ekf"], "s"),
        Side("I&I", median["paper"], "s"),
        "paper_open_loop.yaml (20 s at dt = 1e-4, its noise, logged at 1 kHz), no checks",
    )
