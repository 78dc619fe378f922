"""Load the compiled code of a run before the work starts."""

from __future__ import annotations

from ..signals import ERROR_SIGNALS
from ..sim.simulate import Simulation
from ..spec.model import Spec
from . import group_stats
from .metrics import RunningStats


def warm_up(spec: Spec, monte_carlo: bool = False) -> None:
    """Load, or after an install compile, the compiled functions a run of ``spec`` calls
    (and, for a Monte Carlo, its statistics passes), by a run of ``spec`` of one tick.

    numba compiles on a function's first call and caches the result on disk; calling them
    here, once, lets a pool forked or threads started afterwards share the loaded code, and
    lets the command line say that it is compiling while it does.
    """
    stats = RunningStats(ERROR_SIGNALS)
    for _, rows in Simulation(spec.model_copy(update={"duration": 0.0})):
        stats.add(rows)
    if monte_carlo:
        group_stats.load_compiled()
