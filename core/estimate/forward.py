"""The observer's forward pass over an estimate's inputs (:mod:`diffobs.core.sim.offline`),
block by block: what ``diffobs estimate`` writes and ``diffobs tune`` scores."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..signals import n_columns
from ..sim.observers import observer_of
from ..sim.params import model_of
from ..sim.simulate import BLOCK_STEPS, BLOCK_TICKS
from ..sim.smoothing import STEP
from ..sim.timing import timing
from .inputs import Inputs

NO_STEPS = np.zeros((0, STEP))  # no smoother's steps


def forward_pass(
    spec,
    inputs: Inputs,
    on_block: Callable[[int, np.ndarray], None],
    *,
    smoother=None,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[str, int]:
    """Run ``spec``'s observer over ``inputs``, handing each block of rows to
    ``on_block(first tick, rows)`` (and its steps to ``smoother``); returns the status (ok,
    interrupted, diverged) and the ticks done."""
    from ..sim.offline import observe_ticks  # numba: loaded when an estimate runs

    q, p = model_of(spec), observer_of(spec).params(spec)
    g = timing(spec)
    state = initial_from_log(spec, inputs)
    truth = np.zeros((0, 5)) if inputs.truth is None else np.nan_to_num(inputs.truth)
    at = np.zeros(4, dtype=np.int64)
    per_block = max(1, min(BLOCK_TICKS, BLOCK_STEPS * g.dt_ns // inputs.tick_ns))
    buffer = np.zeros((min(per_block, inputs.n_ticks), n_columns()))
    status, done = "ok", 0
    while done < inputs.n_ticks:
        if should_stop and should_stop():
            return "interrupted", done
        n = min(len(buffer), inputs.n_ticks - done)
        steps = smoother.buffer(inputs, done, n) if smoother else NO_STEPS
        at[3] = 0
        got, state = observe_ticks(
            state, done, n, inputs.n_ticks - 1, inputs.tick_ns, g.dt_ns, inputs.pose_t,
            inputs.pose, inputs.input_t, inputs.inputs, inputs.events_t, inputs.events_kind,
            inputs.events_z, truth, q, p, at, buffer, steps,
        )  # fmt: skip
        if smoother:
            smoother.add(steps[: at[3]])
        on_block(done, buffer[:got])
        done += got
        if progress:
            progress(done, inputs.n_ticks)
        if got < n:
            return "diverged", done
    return status, done


def initial_from_log(spec, inputs: Inputs) -> tuple[float, ...]:
    """The observer's initial state, from the spec and the first measurement: the pose
    sample held at t = 0, as a run's observer starts from z_m(0), θ_m(0)."""
    first = int(np.searchsorted(inputs.pose_t, 0, side="right")) - 1
    pose = tuple(float(v) for v in inputs.pose[first])
    return tuple(observer_of(spec).start(spec, pose))  # type: ignore[arg-type]  # x, y, θ
