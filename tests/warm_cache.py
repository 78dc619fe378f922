"""Fill numba's on-disk cache with every shipped observer's compiled code, before a parallel
test session starts its workers (tests/conftest.py: ``pytest_configure``).

Without it, after a fresh clone or an edit of core/sim/, each worker that first meets an
observer compiles its kernel itself, and two workers may compile the same one at once. Here
each observer is compiled once, the observers shared out between ``--jobs`` processes; when
the cache is current this only loads it.

    python tests/warm_cache.py [--jobs N]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import warnings
from pathlib import Path

SPEC = Path(__file__).resolve().parents[1] / "experiments" / "paper_open_loop.yaml"
REQUIRED = {"finite-difference": ["observer.cutoff_hz=5"]}  # a kind's keys with no default


def warm(kinds: list[str]) -> None:
    """A run's, a Monte Carlo's and an estimate's compiled code for each observer of ``kinds``."""
    from diffobs.core import OBSERVERS, load_spec, warm_up, warm_up_estimate

    warnings.simplefilter("ignore", UserWarning)  # the initial keys a kind does not use
    for kind in kinds:
        overrides = [f"observer.kind={kind}", *REQUIRED.get(kind, ()), "checks=[]"]
        spec = load_spec(SPEC, overrides, recording=True).spec
        if OBSERVERS[kind].check_simulated(spec) is None:  # wheel odometry: recordings only
            warm_up(spec, monte_carlo=True)
        warm_up_estimate(spec)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--kinds", nargs="*", help="(in a job) the observers to compile")
    args = parser.parse_args()
    if args.kinds is not None:
        warm(args.kinds)
        return 0
    from diffobs.core.sim.observers import OBSERVERS

    kinds = sorted(OBSERVERS)
    jobs = [kinds[i :: max(args.jobs, 1)] for i in range(max(args.jobs, 1))]
    children = [
        subprocess.Popen([sys.executable, __file__, "--kinds", *share]) for share in jobs if share
    ]
    return max((child.wait() for child in children), default=0)


if __name__ == "__main__":
    sys.exit(main())
