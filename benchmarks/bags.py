"""``diffobs estimate`` over a robot's bag with a camera, against the same bag without it.

The bags (benchmarks/robot_bag.py) hold 60 s of the paper's open loop as /odom, /tf,
/joint_states and /scan; one also a 640×480 rgb8 camera at 15 Hz (about 0.8 GB), every
topic interleaved in rosbag2's chunks. The estimate reads the pose, torques and truth and
nothing of the camera: in time (uncompressed chunks, the needed messages read at their
indexed offsets) and in peak memory it should cost about what the bag without the camera
costs. Each side is a whole command; the two take turns within each round, judged on the
median of the rounds.
"""

from __future__ import annotations

from pathlib import Path

from diffobs.reports.read.runfile import open_run

from . import robot_bag
from .measure import DIFFOBS, OPEN_LOOP, command, peak_rss_mb, run, take_turns
from .targets import Side, Target

TIME_LIMIT = 1.5  # the estimate over the camera bag / over the bag without it
MEMORY_LIMIT = 1.1  # (peak RSS with the camera − MEMORY_SLACK) / peak RSS without it
MEMORY_SLACK = 50.0  # MiB
DURATION = 60.0  # s


def _bags(tmp: Path, quick: bool) -> dict[str, Path]:
    duration = 5.0 if quick else DURATION
    log = tmp / "bag-source.mcap"
    sets = [f"duration={duration}", "checks=[]", "log.rate_hz=1000"]
    run(
        [
            DIFFOBS,
            "run",
            str(OPEN_LOOP),
            "-q",
            "-o",
            str(log),
            *sum((["--set", s] for s in sets), []),
        ]
    )
    source = open_run(log)
    state, control = source.signals("/robot/state"), source.signals("/control")
    return {
        name: robot_bag.write(tmp / name, state, control, camera=name == "camera")
        for name in ("camera", "no-camera")
    }


def _argv(bag: Path, out: Path) -> list[str]:
    return [DIFFOBS, "estimate", str(bag), "--spec", str(OPEN_LOOP), *robot_bag.ESTIMATE_ARGS,
            "--set", "checks=[]", "-q", "-o", str(out)]  # fmt: skip


def measure(tmp: Path, quick: bool, rounds: int = 5) -> list[Target]:
    bags = _bags(tmp, quick)
    argv = {name: _argv(bag, tmp / f"{name}-estimate.mcap") for name, bag in bags.items()}
    run(argv["no-camera"])  # numba's cache of the offline observer
    n = 1 if quick else rounds
    seconds = take_turns({name: command(a) for name, a in argv.items()}, n)
    memory = take_turns({name: (lambda a=a: peak_rss_mb(a)) for name, a in argv.items()}, n)
    sizes = {name: robot_bag.size_mb(bag) for name, bag in bags.items()}
    note = (f"bags of {sizes['camera']:.0f} MB and {sizes['no-camera']:.0f} MB, uncompressed "
            "chunks; median of rounds")  # fmt: skip
    return [
        Target(
            "estimate over a bag with a camera / without",
            TIME_LIMIT,
            Side("with the camera", seconds["camera"], "s"),
            Side("without", seconds["no-camera"], "s"),
            note,
        ),
        Target(
            f"peak RSS with a camera − {MEMORY_SLACK:g} MiB / without",
            MEMORY_LIMIT,
            Side("with the camera", memory["camera"] - MEMORY_SLACK, "MiB"),
            Side("without", memory["no-camera"], "MiB"),
            note,
        ),
    ]
