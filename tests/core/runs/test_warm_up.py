"""Whether a warm-up will compile is told by numba's cache before anything compiles, so a
command says it once, in advance, and never when its code is cached."""

from __future__ import annotations

from pathlib import Path

from diffobs.core import load_spec, warm_up_all, warm_ups
from diffobs.core.runs.warm_up import (
    FILTER_S,
    OBSERVER_S,
    STATISTICS_S,
    distinct_specs,
    loads_cached,
)
from numba import njit

OPEN_LOOP = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"


def test_a_function_not_in_the_cache_is_told_apart_and_not_compiled():
    @njit(cache=False)  # defined here: no cache holds it
    def double(x):
        return 2 * x

    assert not loads_cached(lambda: double(1.5))
    assert double.signatures == []  # the probe stopped numba before it compiled
    assert loads_cached(lambda: None)  # a work that calls nothing compiled runs as it is

    heard, ran = [], []
    works = [
        ("the doubling", 1.0, lambda: ran.append(double(2.0))),
        ("nothing", 2.0, lambda: ran.append("python")),
    ]
    warm_up_all(works, heard.append)
    assert heard == [[works[0]]]  # once, naming only what compiles
    assert ran == ["python", 4.0]  # the cached work first, then the one that compiles
    warm_up_all(works, heard.append)
    assert heard == [[works[0]]]  # compiled in this process now: nothing to say


def test_one_warm_up_a_shape_of_spec():
    base = load_spec(OPEN_LOOP)
    noisier = load_spec(OPEN_LOOP, ["noise.std=0.05"])
    ekf = load_spec(OPEN_LOOP, ["observer.kind=ekf"])
    specs = [base.spec, noisier.spec, ekf.spec]
    assert distinct_specs(specs) == [base.spec, ekf.spec]
    whats = [(what, about) for what, about, _ in warm_ups(specs, monte_carlo=True)]
    assert whats == [
        ("the immersion-invariance observer's simulation", OBSERVER_S),
        ("the ekf observer's simulation", FILTER_S),
        ("the Monte Carlo statistics", STATISTICS_S),
    ]


def _loaded() -> set[tuple[str, str, int]]:
    """Every compiled function of this process and how many specialisations it holds."""
    import gc

    from numba.core.dispatcher import Dispatcher

    return {
        (d.py_func.__module__, d.py_func.__qualname__, len(d.overloads))
        for d in gc.get_objects()
        if issubclass(type(d), Dispatcher)  # (type: a dead weak proxy has no isinstance)
    }


def test_after_the_warm_up_a_run_loads_nothing_more(tmp_path):
    """What a run calls is all loaded (or compiled) by its warm-up, so the notice covers
    every compile and a forked worker finds the code in memory."""
    from diffobs.core import run_spec

    loaded = load_spec(OPEN_LOOP, ["duration=1"])
    warm_up_all(warm_ups([loaded.spec]))
    before = _loaded()
    run_spec(loaded, tmp_path / "run.mcap")
    assert _loaded() - before == set()


def test_after_the_warm_up_a_smoothed_estimate_loads_nothing_more(tmp_path):
    """An estimate with --smooth: its warm-up (``smooth=True``) also loads the backward pass,
    so nothing is compiled after the notice."""
    from functools import partial

    from diffobs.core import Sources, plan_estimate, run_estimate, run_spec, warm_up_estimate

    run_spec(load_spec(OPEN_LOOP, ["duration=1"]), tmp_path / "log.mcap")
    loaded = load_spec(OPEN_LOOP, ["observer.kind=ekf"])
    plan = plan_estimate(loaded, tmp_path / "log.mcap", Sources())
    warm_up_all(warm_ups([plan.loaded.spec], estimate=partial(warm_up_estimate, smooth=True)))
    before = _loaded()
    run_estimate(plan, tmp_path / "estimate.mcap", smooth=True)
    assert _loaded() - before == set()
