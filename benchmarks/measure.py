"""How the bench times things: the sides of a ratio take turns within each round, the
median of the rounds; commands run as subprocesses of the installed ``diffobs``; peak memory is a
child's maximum resident set size."""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = ROOT / "experiments"
OPEN_LOOP = EXPERIMENTS / "paper_open_loop.yaml"
CLOSED_LOOP = EXPERIMENTS / "paper_closed_loop.yaml"
PYTHON = sys.executable
DIFFOBS = str(Path(PYTHON).parent / "diffobs")

Timer = Callable[[], float]
"""A measurement: does the work once and returns what it cost (seconds, or mebibytes of
peak memory), smaller being better."""


def take_turns(timers: Mapping[str, Timer], rounds: int) -> dict[str, float]:
    """The median value of each timer over ``rounds`` rounds, every timer running once per
    round in turn: the two sides of a ratio are then measured seconds apart, so a machine
    whose speed wanders between phases moves both alike, and the median is what a user
    typically sees, neither the luckiest round nor the busiest."""
    seen: dict[str, list[float]] = {name: [] for name in timers}
    for _ in range(max(rounds, 1)):
        for name, timer in timers.items():
            seen[name].append(timer())
    return {name: statistics.median(values) for name, values in seen.items()}


def wall(call: Callable[[], object]) -> Timer:
    """A timer of the wall-clock time of ``call()``."""

    def timer() -> float:
        start = time.perf_counter()
        call()
        return time.perf_counter() - start

    return timer


def run(argv: Sequence[str], **kwargs) -> subprocess.CompletedProcess:
    """``argv`` run to its end, its output captured; :class:`CommandFailed` on a non-zero
    exit."""
    done = subprocess.run(list(argv), capture_output=True, text=True, **kwargs)
    if done.returncode != 0:
        raise CommandFailed(argv, done.returncode, done.stderr or done.stdout)
    return done


def command(argv: Sequence[str], **kwargs) -> Timer:
    """A timer of the wall-clock time of the subprocess ``argv`` (as :func:`run` runs it)."""
    return wall(lambda: run(argv, **kwargs))


class CommandFailed(RuntimeError):
    """A benchmarked command exited with a non-zero code; the message names the command (its
    paths by their last part) and holds the last line of its output."""

    def __init__(self, argv: Sequence[str], code: int, output: str) -> None:
        last = output.strip().splitlines()[-1] if output.strip() else "no output"
        words = [Path(a).name if "/" in str(a) else str(a) for a in argv]
        super().__init__(f"`{' '.join(words)}` exited {code}: {last}")


def diffobs_run(spec: Path | str, out: Path, sets: Sequence[str] = ()) -> list[str]:
    """The argv of a quiet ``diffobs run spec -o out`` with each of ``sets`` as a ``--set``."""
    argv = [DIFFOBS, "run", str(spec), "-q", "-o", str(out)]
    for patch in sets:
        argv += ["--set", patch]
    return argv


# Runs argv[1:] and prints its exit code and the peak RSS of its largest child [KiB].
_RSS_PROBE = (
    "import resource, subprocess, sys\n"
    "code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode\n"
    "print(code, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
)


def peak_rss_mb(argv: Sequence[str]) -> float:
    """The peak resident set size [MiB] of the subprocess ``argv``.

    Linux counts in a process's peak the memory of the process it was exec'd from, so
    ``argv`` is started by a small probe interpreter rather than by the bench, whose own
    memory would otherwise be the floor of every peak.
    """
    done = run([PYTHON, "-c", _RSS_PROBE, *argv])
    code, kib = map(int, done.stdout.split())
    if code != 0:
        raise CommandFailed(argv, code, done.stderr)
    return kib / 1024
