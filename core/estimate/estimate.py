"""``diffobs estimate``: the spec's observer over a recorded log, written as a run.

The recording gives the measured pose and the wheel torques (and perhaps a truth,
:mod:`.sources`); the spec gives the robot, the observer, its initial values, the RK4 step
and the log rate. The observer runs over the recording with both inputs held at their
latest sample (:mod:`diffobs.core.sim.offline`) and its rows are written in the run
contract, so ``report``, ``info``, ``checks`` and Foxglove read the output as any run
(docs/design.md §Estimate, docs/mcap.md).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..record.foxglove import INFO, WARNING
from ..runs.channels import estimate_layout
from ..runs.frame import run_file
from ..runs.metrics import RunningStats
from ..runs.output import RunOutput, spec_record
from ..runs.run import RunResult
from ..runs.tally import RunTally
from ..signals import ERROR_SIGNALS, n_columns
from ..sim.observers import observer_of
from ..sim.params import model_of
from ..sim.timing import timing
from ..spec.load import LoadedSpec
from ..spec.model import NoNoise
from .feeds import FLAGS
from .forward import NO_STEPS, forward_pass
from .inputs import Inputs, inputs_on_clock
from .noise import resolve_noise
from .recorded import Sources, read_recording
from .recording import Digest
from .sensors import pose_variances
from .series import Series
from .smooth import smoothing_pass

HOLD = (
    "zero-order hold: the pose and the torques are each held at their latest sample, as an "
    "observer running on the robot sees them; the other measurements correct at their own "
    "instants"
)


@dataclass(frozen=True)
class Plan:
    """An estimate ready to run: the inputs on its clock and what the output records."""

    loaded: LoadedSpec  # its spec with the recording's noise where it said auto
    inputs: Inputs
    estimate_entry: dict  # diffobs.spec's estimate: the recording, topics, time sources, hold
    warnings: list[str]
    notes: list[str]  # what the reader of the recording assumed
    digest: Digest  # the recording's SHA-256, hashed while the estimate gets ready


def plan_estimate(
    loaded: LoadedSpec, recording: str | Path, sources: Sources, tune_r: bool = False
) -> Plan:
    """Read from ``recording`` what the spec's observer uses and check it can drive it (bad
    input: exit 2), its noise resolved from the recording where the spec says auto;
    ``tune_r``: a pose R the recording does not give is left for diffobs tune to search
    (:mod:`.noise`)."""
    spec = loaded.spec
    used = observer_of(spec).used(spec)
    with read_recording(recording, sources, used, spec.observer.kind) as got:
        rec, pose, effort, measured, truth = got.rec, got.pose, got.effort, got.measured, got.truth
        variances = pose_variances(rec, got.topics["pose"]) if pose is not None else None
        spec, noise_sources = resolve_noise(
            spec, rec, got.topics.get("pose"), variances, measured, tune_r
        )
        digest = Digest(rec.bag.files)
    loaded = replace(loaded, spec=spec)
    inputs = inputs_on_clock(
        str(rec.path), spec, pose, effort, truth, timing(spec).tick_ns, measured
    )
    warnings = got.warnings()
    if inputs.covered is not None and not inputs.covered.all():
        warnings.append(
            f"{rec.path}: the truth {truth.topic} spans {inputs.covered.sum()} of the "  # type: ignore[union-attr]  # a truth
            f"{inputs.n_ticks} log ticks: /robot/state, /observer/error and the metrics "
            "cover those only"
        )

    def entry(series: Series | None, **more) -> dict | None:
        if series is None:
            return None
        return {"topic": series.topic, "time": series.time_source,
                "samples": len(series.t_ns), **more}  # fmt: skip

    record = {
        "recording": rec.path.name,
        "form": rec.bag.form,
        "files": [f.name for f in rec.bag.files],
        "sha256": None,  # the digest's, once it is done (run_estimate)
        "origin_ns": inputs.origin_ns,
        "pose": entry(pose),
        "torques": entry(effort, joints=list(sources.joints) if sources.joints else None),
        **{kind: entry(measured.get(kind)) for kind in ("wheel_speeds", "gyro", "twist")},
        "truth": entry(truth),
        "used": [k for k in FLAGS if k in used],
        "noise_from": noise_sources,
        "hold": HOLD,
        "unused": list(UNUSED),
    }
    return Plan(loaded, inputs, record, warnings, got.notes, digest)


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
    smooth: bool = False,
) -> RunResult:
    """Run the planned estimate into ``out`` (via ``out.part``, renamed when whole); with
    ``smooth``, a Kalman filter's smoothed estimate too (:mod:`.smooth`)."""
    if smooth and not observer_of(plan.loaded.spec).is_filter:
        raise ValueError(
            f"{plan.loaded.spec.observer.kind} is no Kalman filter: it has no smoother"
        )
    plan.estimate_entry["sha256"] = plan.digest.result()
    spec, inputs = plan.loaded.spec, plan.inputs
    whole_truth = inputs.truth is not None and bool(inputs.covered is None or inputs.covered.all())
    duration = (inputs.n_ticks - 1) * inputs.tick_ns / 1e9
    smoothed, unsmoothed = None, None
    if smooth:  # the smoother's pass first, so that the file's messages stay in time order
        truth = np.nan_to_num(inputs.truth) if whole_truth else None  # type: ignore[arg-type]
        smoothed, unsmoothed = smoothing_pass(plan, Path(out), truth, duration, should_stop,
                                              progress)  # fmt: skip
        progress = None if progress is None else _second_half(progress)
    layout = estimate_layout(
        spec, inputs.truth is not None, inputs.has_pose, inputs.has_torques,
        smoothed=smoothed is not None, smoothed_errors=whole_truth,
    )  # fmt: skip
    tally = RunTally(spec, layout=layout, label="estimate", missing=MISSING, duration=duration,
                     interval=inputs.pose_interval)  # fmt: skip
    with run_file(out) as stream:
        record = RunOutput(
            stream,
            plan.loaded,
            layout,
            tick_ns=inputs.tick_ns,
            n_ticks=inputs.n_ticks,
            spec_record=estimate_spec_record(plan, layout),
            opening=[(INFO, estimate_start_text(plan))] + [(WARNING, w) for w in plan.warnings],
            command=command,
            covered=inputs.covered,
            noun="estimate",
        )

        def on_block(first: int, rows: np.ndarray) -> None:
            also = smoothed.rows(first, len(rows)) if smoothed is not None else None
            record.block(first, rows, also)
            covered = None if inputs.covered is None else inputs.covered[first : first + len(rows)]
            tally.add(rows, covered)

        status, done = forward_pass(
            spec, inputs, on_block, should_stop=should_stop, progress=progress
        )
        t_reached = max(done - 1, 0) * inputs.tick_ns / 1e9
        results, summary = tally.summary(status, t_reached, done, duration)
        if smooth:
            summary["smoothed"] = smoothed.summary() if smoothed is not None else unsmoothed
        record.finish(results, summary)
    return RunResult(path=Path(out), status=status, t_reached=t_reached, summary=summary)


def _second_half(progress: Callable[[int, int], None]) -> Callable[[int, int], None]:
    """Progress of the writing pass after the smoother's: the second half of the bar."""
    return lambda done, total: progress(total + done, 2 * total)


# Why an estimate has no /robot/state, /observer/error (without a truth) or /regulation/error.
MISSING = "an estimate has no simulated plant, and needs a truth for the errors"


def estimate_start_text(plan: Plan) -> str:
    r, spec = plan.estimate_entry, plan.loaded.spec
    return (
        f"estimate started: {spec.name}, observer {spec.observer.kind}, over "
        f"{r['recording']} ({read_topics(r)}), {plan.inputs.n_ticks} log ticks; inputs held "
        "at their latest sample"
    )


def read_topics(record: dict) -> str:
    """``pose /odom, gyro /imu/data, no truth``: what an estimate read, from its record."""
    kinds = ("pose", "torques", "wheel_speeds", "gyro", "twist", "truth")
    read = [f"{k.replace('_', ' ')} {record[k]['topic']}" for k in kinds if record.get(k)]
    return ", ".join(read + ([] if record.get("truth") else ["no truth"]))


def estimate_spec_record(plan: Plan, layout) -> dict[str, str]:
    """``diffobs.spec`` of an estimate: the spec as used (its duration the estimate's span,
    no noise of its own), and under ``estimate`` the recording and how it was read."""
    inputs, spec = plan.inputs, plan.loaded.spec
    duration = (inputs.n_ticks - 1) * inputs.tick_ns / 1e9
    used = spec.model_copy(update={"duration": duration, "noise": NoNoise(kind="none")})
    record = spec_record(plan.loaded, "estimate", used)
    estimate = {**plan.estimate_entry, "channels": layout.topics}
    record["estimate"] = json.dumps(estimate, sort_keys=True)
    return record


def warm_up_estimate(spec, smooth: bool = False) -> None:
    """Load, or after an install compile, the compiled code an estimate calls, on two
    samples (see :func:`diffobs.core.runs.warm_up.warm_up`); with ``smooth``, the
    smoother's backward pass too (on one step)."""
    from ..sim.offline import observe_ticks

    if smooth:
        from ..sim.observers.kalman_algebra import unpack
        from ..sim.smoothing import N_STATE, STEP, rts_steps

        n = N_STATE - 15  # the mean's size
        unpack(np.zeros(N_STATE))  # the last step's x̂, P, read from Python
        rts_steps(
            np.zeros((1, STEP)), np.zeros(n), np.eye(n), np.zeros(STEP), np.zeros((1, n + 2)), 1
        )

    times, rows = np.array([0, 1], dtype=np.int64), np.zeros((1, n_columns()))
    observe_ticks(
        tuple(observer_of(spec).start(spec, (0.0, 0.0, 0.0))), 0, 1, 0, 1, 1, times,
        np.zeros((2, 3)), times, np.zeros((2, 4)), np.zeros(0, np.int64),
        np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros((0, 5)), model_of(spec),
        observer_of(spec).params(spec), np.zeros(4, dtype=np.int64), rows, NO_STEPS,
    )  # fmt: skip
    RunningStats(ERROR_SIGNALS).add(rows)
