"""``diffobs --help`` against a bare interpreter start-up.

The reference is ``python -c pass`` with the interpreter that runs diffobs (its ``site``
and the installed packages' path hooks included); the two take turns within each round. A
command line built on click cannot start faster than ``import click``, which costs about
one more start-up, so :data:`LIMIT` leaves diffobs's own imports about one more: they stay
light when the commands import the heavy libraries (numba, matplotlib, scipy) only when
they run.
"""

from __future__ import annotations

from .measure import DIFFOBS, PYTHON, command, take_turns
from .targets import Side, Target

LIMIT = 3.0  # diffobs --help / python -c pass


def measure(quick: bool, rounds: int = 20) -> Target:
    """``diffobs --help`` / ``python -c pass``, best of ``rounds`` each (3 with ``quick``)."""
    best = take_turns(
        {"help": command([DIFFOBS, "--help"]), "bare": command([PYTHON, "-c", "pass"])},
        3 if quick else rounds,
    )
    return Target(
        "diffobs --help / python -c pass",
        LIMIT,
        Side("--help", best["help"] * 1e3, "ms"),
        Side("python -c pass", best["bare"] * 1e3, "ms"),
    )
