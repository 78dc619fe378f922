"""``diffobs --help`` against the start-up of a bare click program.

The reference is ``python -c "import click"`` with the interpreter that runs diffobs (its
``site`` and the installed packages' path hooks included): a command line built on click
cannot start faster. The two take turns within each round. :data:`LIMIT` leaves diffobs's
own imports as much again: they stay light when the commands import the heavy libraries
(numba, pydantic, matplotlib) only when they run.
"""

from __future__ import annotations

from .measure import DIFFOBS, PYTHON, command, take_turns
from .targets import Side, Target

LIMIT = 2.0  # diffobs --help / python -c "import click"


def measure(quick: bool, rounds: int = 20) -> Target:
    """``diffobs --help`` / ``python -c "import click"``, median of ``rounds`` each (3 with
    ``quick``)."""
    median = take_turns(
        {"help": command([DIFFOBS, "--help"]), "bare": command([PYTHON, "-c", "import click"])},
        3 if quick else rounds,
    )
    return Target(
        "diffobs --help / import click",
        LIMIT,
        Side("--help", median["help"] * 1e3, "ms"),
        Side("import click", median["bare"] * 1e3, "ms"),
    )
