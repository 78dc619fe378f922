"""The search of ``diffobs tune`` (docs/design.md §Tuning).

A Kalman filter's q_v, q_ω (and its pose R, σ_x = σ_y and σ_θ, where the spec leaves it
``auto`` and the recording gives none) maximise the innovation log-likelihood of the
forward pass over the log (the prediction-error method),

    ln L = Σₖ −½·(ỹₖᵀ·Sₖ⁻¹·ỹₖ + ln det Sₖ + dₖ·ln 2π),

(:mod:`diffobs.core.runs.innovations`); any other estimator's settings (the paper's gains
a1, a3, a cut-off) minimise the pose prediction error at the ranking horizon, x, y and θ
each relative to its error at the shortest horizon
(:func:`~..runs.prediction.prediction_score`). Both are scored over the log's second half
by default, as ``late_rms`` judges an estimate: the start is the initial estimate's
convergence, which P(0) and the initial error shape, not q. Every value is searched in
log space within its bounds (:class:`~diffobs.core.sim.observers.base.Knob`) by scipy from
several starts (the spec's value and three decades either side, clipped): L-BFGS-B for
the likelihood, which is smooth in the settings, Nelder–Mead for the prediction error,
which need not be.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize

from ..errors import InputFileError
from ..estimate.estimate import Plan
from ..estimate.forward import forward_pass
from ..estimate.noise import TUNED_R
from ..runs.innovations import InnovationTally
from ..runs.prediction import PosePrediction, prediction_score
from ..sim.observers import observer_of
from ..sim.observers.base import Knob
from ..sim.observers.continuous_discrete import pose_dof
from ..spec.model import Spec

R_KNOBS = (
    Knob(("observer.measurement_noise.x", "observer.measurement_noise.y"), 1e-5, 1.0),
    Knob(("observer.measurement_noise.theta",), 1e-5, 1.0),
)
LIKELIHOOD = "the innovation log-likelihood"
PENALTY = 1e300  # the score of settings whose pass diverges


@dataclass(frozen=True)
class Tuned:
    knob: Knob
    before: float
    after: float


@dataclass(frozen=True)
class Tuning:
    """What :func:`run_tune` found: each setting before and after, the objective it used and its
    value before and after, and the diagnostics of both passes."""

    spec: Spec  # the spec with the tuned values
    values: list[Tuned]
    objective: str
    score_before: float
    score_after: float
    before: dict  # diagnostics (innovation tests and pose prediction) at the spec's values
    after: dict
    evaluations: int
    starts: int
    since: float  # scored from this time on [s]


def knobs_of(plan: Plan) -> tuple[Knob, ...]:
    """What ``diffobs tune`` searches for the plan's observer, or refuse (exit 2)."""
    spec = plan.loaded.spec
    declared = observer_of(spec)
    knobs = declared.tunable
    if declared.is_filter and plan.estimate_entry["noise_from"].get("pose") == TUNED_R:
        knobs += R_KNOBS
    if not knobs:
        raise InputFileError(
            plan.loaded.path.name,
            f"the {spec.observer.kind} observer has nothing to tune (it has no gain, cut-off "
            "or noise); tune a Kalman filter, the paper's observer or finite differences",
        )
    return knobs


def _value(spec: Spec, key: str) -> float:
    node: Any = spec
    for part in key.split("."):
        node = getattr(node, part)
    return float(node)


def with_values(spec: Spec, values: dict[str, float]) -> Spec:
    """``spec`` with its dotted keys set (validated again, as for a recording)."""
    data = spec.model_dump(mode="json")
    for key, value in values.items():
        node = data
        *path, last = key.split(".")
        for part in path:
            node = node[part]
        node[last] = float(value)
    return Spec.model_validate(data, context={"recording": True})


def diagnostics_of(spec: Spec, plan: Plan, since: float = 0.0) -> dict | None:
    """The innovation tests and pose prediction of the forward pass of ``spec`` over the
    plan's inputs, from t = ``since`` [s] on; None if it diverged."""
    inputs = plan.inputs
    filtering = observer_of(spec).is_filter
    innovations = InnovationTally(since, pose_dof(spec)) if filtering else None
    tick = inputs.tick_ns / 1e9
    prediction = PosePrediction(spec, tick, inputs.pose_interval, inputs.n_ticks, since)

    def on_block(first: int, rows: np.ndarray) -> None:
        prediction.add(rows)
        if innovations is not None:
            innovations.add(rows)

    status, _ = forward_pass(spec, inputs, on_block)
    if status != "ok":
        return None
    return {**(innovations.result() if innovations else {}),
            "prediction_rms": prediction.result()}  # fmt: skip


def score(diagnostics: dict | None, by_likelihood: bool) -> float:
    """What the search minimises: −ln L, or the pose prediction score
    (:func:`~..runs.prediction.prediction_score`)."""
    if diagnostics is None:
        return PENALTY
    if by_likelihood:
        value = diagnostics.get("log_likelihood")
        return -value if value is not None and math.isfinite(value) else PENALTY
    error = prediction_score(diagnostics["prediction_rms"])
    return error if error is not None else PENALTY


def run_tune(
    plan: Plan,
    since: float | None = None,
    progress: Callable[[int, float], None] | None = None,
    by: str | None = None,
) -> Tuning:
    """Search the plan's observer's settings (module docstring), scored from t = ``since``
    [s] on (default: the log's second half, as ``late_rms``); ``by`` "likelihood" or
    "prediction" (default: the likelihood for a filter, else the prediction error; only a
    filter has a likelihood); ``progress(evaluations, best score)`` after each pass."""
    spec = plan.loaded.spec
    knobs = knobs_of(plan)
    span = (plan.inputs.n_ticks - 1) * plan.inputs.tick_ns / 1e9
    since = span / 2 if since is None else since
    if not 0.0 <= since < span:
        raise InputFileError(
            str(plan.estimate_entry["recording"]),
            f"--from {since:g} s is outside the log's span [0, {span:g}) s",
        )
    if by not in (None, "likelihood", "prediction"):
        raise ValueError(f"by: 'likelihood' or 'prediction', not {by!r}")
    if by == "likelihood" and not observer_of(spec).is_filter:
        raise InputFileError(
            plan.loaded.path.name,
            f"the {spec.observer.kind} observer is no Kalman filter: it has no innovation "
            "likelihood; tune it by the pose prediction error (--by prediction)",
        )
    by_likelihood = observer_of(spec).is_filter if by is None else by == "likelihood"
    low = np.log10([k.low for k in knobs])
    high = np.log10([k.high for k in knobs])
    start = np.clip(np.log10([_value(spec, k.keys[0]) for k in knobs]), low, high)
    count: list[int] = [0]
    best: list[Any] = [PENALTY, start]  # the lowest score, and its x

    def spec_at(x: np.ndarray) -> Spec:
        values = {key: 10.0**xi for knob, xi in zip(knobs, x, strict=True) for key in knob.keys}
        return with_values(spec, values)

    def objective(x: np.ndarray) -> float:
        x = np.clip(x, low, high)
        value = score(diagnostics_of(spec_at(x), plan, since), by_likelihood)
        count[0] += 1
        if value < best[0]:
            best[0], best[1] = value, x.copy()
        if progress:
            progress(count[0], best[0])
        return value

    before = diagnostics_of(spec, plan, since)
    score_before = score(before, by_likelihood)
    starts = [start, np.clip(start - 3.0, low, high), np.clip(start + 3.0, low, high)]
    bounds = list(zip(low, high, strict=True))
    for x0 in starts:
        if by_likelihood:
            minimize(objective, x0, method="L-BFGS-B", bounds=bounds,
                     options={"maxiter": 40, "eps": 1e-6})  # fmt: skip
        else:
            minimize(objective, x0, method="Nelder-Mead", bounds=bounds,
                     options={"maxfev": 40 * len(knobs), "xatol": 1e-3, "fatol": 1e-9})  # fmt: skip
    if best[0] >= score_before:  # nothing better than the spec's own values
        best[1] = start
    tuned = spec_at(best[1])
    after = diagnostics_of(tuned, plan, since)
    return Tuning(
        spec=tuned,
        values=[Tuned(k, _value(spec, k.keys[0]), _value(tuned, k.keys[0])) for k in knobs],
        objective=LIKELIHOOD if by_likelihood else pose_objective(spec),
        score_before=score_before,
        score_after=score(after, by_likelihood),
        before=before or {},
        after=after or {},
        evaluations=count[0],
        starts=len(starts),
        since=since,
    )


def pose_objective(spec: Spec) -> str:
    k = spec.diagnostics.ranking_horizon
    return f"the pose prediction error at {k}·Δ (relative to the shortest horizon's)"
