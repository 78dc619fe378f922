"""``diffobs estimate``: the spec's observer over a recorded log, written as a run.

The recording gives the measured pose and the wheel torques (and perhaps a truth,
:mod:`.sources`); the spec gives the robot, the observer, its initial values, the RK4 step
and the log rate. The observer runs over the recording with both inputs held at their
latest sample (:mod:`diffobs.core.sim.offline`) and its rows are written in the run
contract, so ``report``, ``info``, ``checks`` and Foxglove read the output as any run
(docs/design.md §Estimate, docs/mcap.md).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DiffobsError
from ..runs.metrics import RunningStats
from ..runs.run import RunResult, open_exclusive, write_failed
from ..signals import COL, ERROR_SIGNALS, N_COLUMNS
from ..sim.params import THH, VI, WI, initial_state, model_of
from ..sim.timing import timing
from ..spec.load import LoadedSpec
from .inputs import Inputs, prepare
from .recording import open_recording
from .sources import default_topics, effort_series, pose_series, truth_series
from .writer import EstimateRecord, EstimateTally

BLOCK_TICKS = 1000  # at most this many rows per block
BLOCK_STEPS = 100_000  # nor about more RK4 steps than this: a stop request is seen between blocks
HOLD = (
    "zero-order hold: the pose and the torques are each held at their latest sample, as an "
    "observer running on the robot sees them"
)


@dataclass(frozen=True)
class Sources:
    """What to read from the recording; None means the default (:func:`default_topics`)."""

    pose: str | None = None
    effort: str | None = None
    truth: str | None = None  # "none": no truth even where the default has one
    joints: tuple[str, str] | None = None
    time: str = "header"  # header | log


@dataclass(frozen=True)
class Plan:
    """An estimate ready to run: the inputs on its clock and what the output records."""

    loaded: LoadedSpec
    inputs: Inputs
    record: dict  # the recording, topics, time sources and hold, for diffobs.spec
    warnings: list[str]


def plan_estimate(loaded: LoadedSpec, recording: str | Path, sources: Sources) -> Plan:
    """Read ``recording`` and check it can drive the spec's observer (bad input: exit 2)."""
    rec = open_recording(recording)
    pose_default, effort_default, truth_default = default_topics(
        rec, pose=sources.pose is None, effort=sources.effort is None
    )
    pose_name = sources.pose or pose_default
    effort_name = sources.effort or effort_default
    truth_name = truth_default if sources.truth is None else sources.truth
    if truth_name == "none":
        truth_name = None
    pose = pose_series(rec, pose_name, sources.time)
    effort = effort_series(rec, effort_name, sources.joints, sources.time)
    truth = truth_series(rec, truth_name, sources.time) if truth_name else None
    spec = loaded.spec
    inputs = prepare(str(rec.path), spec, pose, effort, truth, timing(spec).tick_ns)
    warnings = [f"{rec.path}: {gap}" for series in (pose, effort) for gap in series.gaps()]
    if rec.truncated:
        warnings.append(f"{rec.path}: {rec.truncated}")
    if inputs.covered is not None and not inputs.covered.all():
        warnings.append(
            f"{rec.path}: the truth {truth.topic} spans {inputs.covered.sum()} of the "
            f"{inputs.n_ticks} log ticks: /robot/state, /observer/error and the metrics "
            "cover those only"
        )
    record = {
        "recording": rec.path.name,
        "sha256": rec.sha256(),
        "origin_ns": inputs.origin_ns,
        "pose": {"topic": pose.topic, "time": pose.time_source, "samples": len(pose.t_ns)},
        "torques": {
            "topic": effort.topic,
            "time": effort.time_source,
            "samples": len(effort.t_ns),
            "joints": list(sources.joints) if sources.joints else None,
        },
        "truth": None
        if truth is None
        else {"topic": truth.topic, "time": truth.time_source, "samples": len(truth.t_ns)},
        "hold": HOLD,
        "unused": list(UNUSED),
    }
    return Plan(loaded, inputs, record, warnings)


# The spec keys an estimate does not use: the recording takes their place.
UNUSED = (
    "duration (the recording's span)",
    "seed",
    "noise (the recording's own)",
    "controller (the recording's torques)",
    "initial.x, initial.y, initial.theta, initial.v, initial.omega (the plant's)",
)


def run_estimate(
    plan: Plan,
    out: Path,
    *,
    progress: Callable[[int, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    command: list[str] | None = None,
) -> RunResult:
    """Run the planned estimate into ``out`` (via ``out.part``, renamed when whole)."""
    from ..sim.offline import observe_ticks  # numba: loaded when an estimate runs

    out = Path(out)
    part = out.with_name(out.name + ".part")
    stream = open_exclusive(part, out)
    spec, inputs = plan.loaded.spec, plan.inputs
    q = model_of(spec)
    g = timing(spec)
    state = _initial(spec, inputs)
    at = np.zeros(2, dtype=np.int64)
    status, done = "ok", 0
    tally = EstimateTally(spec, inputs.truth is not None)
    per_block = max(1, min(BLOCK_TICKS, BLOCK_STEPS * g.dt_ns // inputs.tick_ns))
    buffer = np.zeros((min(per_block, inputs.n_ticks), N_COLUMNS))
    try:
        with stream:
            record = EstimateRecord(stream, plan, command)
            for warning in plan.warnings:
                record.warn(warning)
            while done < inputs.n_ticks:
                if should_stop and should_stop():
                    status = "interrupted"
                    break
                n = min(len(buffer), inputs.n_ticks - done)
                got = observe_ticks(
                    state, done, n, inputs.n_ticks - 1, inputs.tick_ns, g.dt_ns,
                    inputs.pose_t, inputs.pose, inputs.input_t, inputs.inputs, q, at, buffer,
                )  # fmt: skip
                rows = _with_truth(buffer[:got], inputs, done, q)
                record.block(done, rows)
                tally.add(
                    rows, None if inputs.covered is None else inputs.covered[done : done + got]
                )
                done += got
                if progress:
                    progress(done, inputs.n_ticks)
                if got < n:
                    status = "diverged"
                    break
            t_reached = max(done - 1, 0) * inputs.tick_ns / 1e9
            duration = (inputs.n_ticks - 1) * inputs.tick_ns / 1e9
            results, summary = tally.summary(status, t_reached, done, duration)
            record.finish(results, summary, done)
            stream.flush()
            os.replace(part, out)
    except OSError as exc:
        if isinstance(exc, DiffobsError):
            raise
        raise write_failed(part, out, exc) from None
    return RunResult(path=out, status=status, t_reached=t_reached, summary=summary)


def warm_up_estimate(spec) -> None:
    """Load, or after an install compile, the compiled code an estimate calls, on two
    samples (see :func:`diffobs.core.runs.warm_up.warm_up`)."""
    from ..sim.offline import observe_ticks

    times, rows = np.array([0, 1], dtype=np.int64), np.zeros((1, N_COLUMNS))
    observe_ticks(
        _initial(spec, None), 0, 1, 0, 1, 1, times, np.zeros((2, 3)), times,
        np.zeros((2, 4)), model_of(spec), np.zeros(2, dtype=np.int64), rows,
    )  # fmt: skip
    RunningStats(ERROR_SIGNALS).add(rows)


def _initial(spec, inputs: Inputs | None) -> np.ndarray:
    """The observer's initial state: the spec's; the finite-difference filter starts at the
    first measurement (as in a run), so its derivative estimate starts at 0."""
    state = initial_state(spec)
    state[:5] = 0.0  # the plant's slots: no plant here
    if spec.observer.kind == "finite-difference" and inputs is not None:
        first = int(np.searchsorted(inputs.pose_t, 0, side="right")) - 1
        state[[VI, WI, THH]] = inputs.pose[first]
    return state


def _with_truth(rows: np.ndarray, inputs: Inputs, first: int, q) -> np.ndarray:
    """``rows`` with the truth and the errors against it, or the measured pose in the truth's
    place (for /tf and the paths) when there is none."""
    c = COL
    if inputs.truth is None:
        rows[:, [c["x"], c["y"], c["theta"]]] = rows[:, [c["x_m"], c["y_m"], c["theta_m"]]]
        rows[:, [c["v"], c["omega"]]] = 0.0
        return rows
    truth = inputs.truth[first : first + len(rows)]
    rows[:, [c["x"], c["y"], c["theta"], c["v"], c["omega"]]] = np.nan_to_num(truth)
    v_bar = rows[:, c["v_hat"]] - rows[:, c["v"]]
    w_bar = rows[:, c["omega_hat"]] - rows[:, c["omega"]]
    th_bar = rows[:, c["theta_hat"]] - rows[:, c["theta"]]
    r_bar = rows[:, c["r_v"]] - 1.0
    z_v = v_bar / rows[:, c["r_v"]]
    rows[:, c["v_bar"]], rows[:, c["omega_bar"]], rows[:, c["theta_bar"]] = v_bar, w_bar, th_bar
    rows[:, c["r_v_bar"]], rows[:, c["z_v"]] = r_bar, z_v
    rows[:, c["H_z"]] = 0.5 * (q.alpha2 * w_bar**2 + q.alpha1 * z_v**2 + th_bar**2 + r_bar**2)
    return rows
