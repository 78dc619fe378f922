"""Load the compiled code of a run before the work starts, and tell in advance whether numba
will load it from its cache or compile it."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from functools import partial

import numpy as np
from numba.core import event

from ..signals import ERROR_SIGNALS, n_columns
from ..sim.observers import observer_of
from ..sim.simulate import Simulation
from ..spec.model import Spec
from . import group_stats
from .metrics import RunningStats
from .prediction import pose_interval
from .tally import RunTally


def warm_up(spec: Spec, monte_carlo: bool = False) -> None:
    """Load, or after an install compile, the compiled functions a run of ``spec`` calls
    (and, for a Monte Carlo, its statistics passes), by a run of ``spec`` of one tick.

    numba compiles on a function's first call and caches the result on disk; calling them
    here, once, lets a pool forked or threads started afterwards share the loaded code, and
    lets the command line say that it is compiling while it does.
    """
    spec = spec.model_copy(update={"duration": 0.0})
    stats = RunningStats(ERROR_SIGNALS)
    for _, rows in Simulation(spec):
        stats.add(rows)
    _tally(spec)
    if monte_carlo:
        group_stats.load_compiled()


class _WouldCompile(Exception):
    """numba missed its cache and is about to compile."""


class _Refuse(event.Listener):
    """A numba event listener that stops a compilation before it starts."""

    def on_start(self, event) -> None:
        raise _WouldCompile

    def on_end(self, event) -> None:
        pass


def loads_cached(work: Callable[[], None]) -> bool:
    """Run ``work`` (a warm-up) if numba can load all it calls from its on-disk cache: True
    once it ran; False, having compiled nothing, when a function it calls is not in the
    cache (numba's ``numba:compile`` event, which fires only when the cache misses)."""
    try:
        with event.install_listener("numba:compile", _Refuse()):
            work()
    except _WouldCompile:
        return False
    return True


Work = tuple[str, float, Callable[[], None]]  # what it loads, its compile's rough time [s], it


def warm_up_all(works: Sequence[Work], on_compile: Callable[[list[Work]], None] | None = None):
    """Run each ``(what, about_s, work)`` warm-up: those numba loads from its cache first,
    then, once ``on_compile`` heard all that will compile (one call, only if there is one),
    those that compile. They are told apart before any compiling starts, so a command of
    several observers says so once."""
    compiling = [work for work in works if not loads_cached(work[2])]
    if compiling and on_compile is not None:
        on_compile(compiling)
    for _, _, work in compiling:
        work()


def distinct_specs(specs: Iterable[Spec]) -> list[Spec]:
    """One spec of each shape in ``specs``, in order: specs that differ in a number only call
    the same compiled code, so one warm-up serves them; a kind, a switch or a list of
    another length may call other code."""
    out: dict[str, Spec] = {}
    for spec in specs:
        document = spec.model_dump(mode="json", exclude={"name", "description", "checks"})
        out.setdefault(repr(_shape(document)), spec)
    return list(out.values())


def _shape(value):
    """``value`` with each number replaced by its type (bools and strings kept)."""
    if isinstance(value, dict):
        return {key: _shape(v) for key, v in value.items()}
    if isinstance(value, list):
        return [_shape(v) for v in value]
    if isinstance(value, bool) or not isinstance(value, int | float):
        return value
    return type(value).__name__


# A compile's rough time, of one core: a filter's kernel (its covariance algebra written out)
# takes about four times the paper's observer's; the statistics pass and the tally are small.
FILTER_S, OBSERVER_S, STATISTICS_S = 40.0, 15.0, 10.0


def warm_ups(
    specs: Iterable[Spec], monte_carlo: bool = False, estimate: Callable[[Spec], None] | None = None
) -> list[Work]:
    """The warm-ups of the runs of ``specs`` — one a shape (:func:`distinct_specs`) — and a
    Monte Carlo's statistics, for :func:`warm_up_all`; with ``estimate``
    (``diffobs.core.warm_up_estimate``, which the runs do not import) those of their
    estimates instead."""
    works: list[Work] = []
    for spec in distinct_specs(specs):
        kind = spec.observer.kind
        about = FILTER_S if observer_of(spec).is_filter else OBSERVER_S
        if estimate is not None:
            work = lambda s=spec: _estimate(s, estimate)  # noqa: E731
            works.append((f"the {kind} observer's estimate", about, work))
        else:
            works.append((f"the {kind} observer's simulation", about, partial(warm_up, spec)))
    if monte_carlo:
        works.append(("the Monte Carlo statistics", STATISTICS_S, group_stats.load_compiled))
    return works


def _estimate(spec: Spec, warm_up_estimate: Callable[[Spec], None]) -> None:
    """An estimate's compiled code: the observer on its samples, and the tally of its rows."""
    warm_up_estimate(spec)
    _tally(spec)


def _tally(spec: Spec) -> None:
    """A run's tally (:class:`~.tally.RunTally`) of rows enough for a pose prediction over
    its longest horizon, so its compiled sums load too."""
    longest = max(spec.diagnostics.horizons, default=1) * pose_interval(spec)
    tally = RunTally(spec.model_copy(update={"duration": 0.0}))
    tally.add(np.zeros((round(longest * spec.log.rate_hz) + 2, n_columns())))
    tally.diagnostics()
