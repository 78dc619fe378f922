"""A trade-off study: each estimator over its own settings, from one start (docs/design.md
§Trade-off study).

An experiment file with a ``tradeoff`` block runs, for every estimator (an observer kind)
and every one of its settings (a patch of dotted keys), a noise-free twin and ``seeds``
noisy runs of the base spec, all from the same initial estimate error
(``tradeoff.start``): the settling time comes from the twin, the late RMS from the noisy
runs (core/runs/merit.py). This module plans those runs; core/runs/tradeoff.py runs them.

What every run of a setting shares, so that the comparison favours no one by its settings:

- ``observer.initial_estimate`` = (v(0) + start.v, ω(0) + start.omega): every estimator's
  v̂(0), ω̂(0) (the paper's observer's v_I, ω_I and the baseline's low-pass state are set
  to give it);
- a Kalman filter's prior told the truth: ``initial_std`` of v and ω = |start.v|,
  |start.omega|, of the pose the measurement's σ (its first pose is the first measurement);
- a filter's R and update rate given explicitly from the noisy run's noise (σ, shared or
  not; one update per noise draw), so the twin runs the same filter without the noise;
- the twin is the same spec with ``noise: {kind: none}``; noisy run i has the Monte
  Carlo's seed ``SeedSequence([seed, 2, i])`` (docs/design.md §Monte Carlo), so run i of
  every setting and every estimator sees the same noise;
- the base spec's checks are dropped (they are claims about other runs); the study's own
  ``checks`` judge its frontiers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from ..errors import SpecError
from .fields import Model
from .load import LoadedSpec, patched, switch_kind, validate
from .model import OBSERVERS


class Start(Model):
    """The initial estimate error every estimator starts from."""

    v: float = Field(description="v̂(0) − v(0) of every estimator [m/s]")
    omega: float = Field(description="ω̂(0) − ω(0) of every estimator [rad/s]")

    @model_validator(mode="after")
    def _nonzero(self) -> Start:
        if self.v == 0 or self.omega == 0:
            raise PydanticCustomError(
                "start_zero", "start.v and start.omega must be nonzero: a zero error never settles"
            )
        return self


class EstimatorSettings(Model):
    """One estimator's settings, each a patch of the base spec."""

    settings: list[dict[str, Any]] = Field(
        min_length=1, description="the estimator's settings, each a mapping dotted key → value"
    )
    marks: dict[str, dict[str, Any]] = Field(
        default_factory=dict,
        description="label → one of the settings, marked on the figure (the paper's gains, "
        "the shipped default)",
    )


class FrontierCheck(Model):
    """A claim on one estimator's frontier: the late RMS of its quietest setting whose
    noise-free twin settles within ``settles_within``."""

    name: str = Field(description="the claim, as `diffobs checks` prints it")
    estimator: str = Field(description="the observer kind whose frontier is judged")
    signal: Literal["v_bar", "omega_bar"] = Field("v_bar", description="the error judged")
    settles_within: float = Field(gt=0, description="the settling time t_s allowed [s]")
    late_rms_below: float | None = Field(
        None, gt=0, description="holds when that late RMS ≤ this [m/s or rad/s]"
    )
    late_rms_at_least: float | None = Field(
        None, gt=0, description="holds when that late RMS ≥ this [m/s or rad/s]"
    )

    @model_validator(mode="after")
    def _one(self) -> FrontierCheck:
        if (self.late_rms_below is None) == (self.late_rms_at_least is None):
            raise PydanticCustomError(
                "check_kind", "give exactly one of late_rms_below or late_rms_at_least"
            )
        return self


class RankCheck(Model):
    """A claim that the pose prediction error, which needs no truth, ranks one estimator's
    settings as their late RMS against the truth does: Spearman's ρ between the two over
    its settings (docs/design.md §Pose prediction)."""

    name: str = Field(description="the claim, as `diffobs checks` prints it")
    estimator: str = Field(description="the observer kind whose settings are ranked")
    signal: Literal["v_bar", "omega_bar"] = Field("v_bar", description="the error ranked by")
    spearman_at_least: float = Field(gt=-1, le=1, description="holds when ρ ≥ this [1]")


class Tradeoff(Model):
    """Each estimator over its own settings, from one start (docs/design.md §Trade-off study)."""

    start: Start
    seeds: int = Field(
        ge=2, le=10_000, description="noisy runs of each setting (the Monte Carlo's seeds)"
    )
    late: tuple[float, float] = Field(
        (10.0, 20.0), strict=False, description="[t_a, t_b]: the late RMS's window [s]"
    )
    estimators: dict[str, EstimatorSettings] = Field(
        min_length=1, description="observer kind → its settings"
    )
    only: list[str] | None = Field(
        None, description="run these of the estimators only (a study that extends another)"
    )
    checks: list[FrontierCheck | RankCheck] = Field(
        default_factory=list,
        description="claims on the frontiers and on the rankings, judged when all have run",
    )

    @model_validator(mode="after")
    def _window(self) -> Tradeoff:
        if not 0 <= self.late[0] < self.late[1]:
            raise PydanticCustomError("late_window", "late needs 0 ≤ t_a < t_b")
        return self


# What a setting may not patch: the observer's kind is the estimator's, and its start is the
# study's own (the plant, the noise and the seed, outside observer., are refused too).
SHARED_KEYS = ("kind", "initial_estimate")


@dataclass(frozen=True)
class Setting:
    """One point of the study: an estimator at one setting, its twin and its noisy runs."""

    estimator: str  # the observer kind
    patch: tuple[tuple[str, Any], ...]  # the setting's (dotted key, value)s in file order
    marks: tuple[str, ...]  # the labels that mark it
    twin: LoadedSpec
    noisy: tuple[LoadedSpec, ...]

    @property
    def setting(self) -> str:
        """The setting as the ``--set`` options that make it (a mapping by its leaves)."""
        return " ".join(f"--set {key}={yaml_value(value)}" for key, value in _leaves(self.patch))


@dataclass(frozen=True)
class TradeoffPlan:
    name: str
    study: Tradeoff
    settings: tuple[Setting, ...]


def _leaves(items, prefix: str = ""):
    for key, value in items:
        if isinstance(value, dict):
            yield from _leaves(value.items(), f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


def yaml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def plan_tradeoff(raw: Any, data: dict, origins: dict, filename: str, loaded) -> TradeoffPlan:
    """Every setting of every estimator of ``raw`` (the file's ``tradeoff`` block) over the
    base spec ``data``, each run validated; ``loaded(spec, run_data)`` wraps a spec."""
    where = origins.get(("tradeoff",), filename)
    study = _model(raw, origins, filename)
    for kind in [*study.estimators, *(study.only or [])]:
        if kind not in OBSERVERS:
            raise SpecError(
                where, f"tradeoff.estimators.{kind}",
                f"no observer of that kind; expected one of {', '.join(sorted(OBSERVERS))}",
            )  # fmt: skip
    for check in study.checks:
        if check.estimator not in study.estimators:
            raise SpecError(where, "tradeoff.checks", f"{check.name!r}: estimator "
                            f"{check.estimator!r} is not one of the study's")  # fmt: skip
    base = {k: v for k, v in data.items() if k != "checks"}
    base["checks"] = []
    duration = float(base.get("duration", 0.0))
    if study.late[1] > duration:
        raise SpecError(
            origins.get(("tradeoff", "late"), where), "tradeoff.late",
            f"the late window must end within the run's duration ({duration:g} s)",
        )  # fmt: skip
    if (base.get("noise") or {}).get("kind") == "none":
        raise SpecError(where, "tradeoff", "the study needs a noisy base spec: set its noise")
    settings = []
    for kind, estimator in study.estimators.items():
        if study.only is not None and kind not in study.only:
            continue
        at = origins.get(("tradeoff", "estimators", kind), where)
        patches = [tuple(s.items()) for s in estimator.settings]
        for patch in patches:
            for key, _ in patch:
                if not key.startswith("observer.") or key.split(".")[1] in SHARED_KEYS:
                    raise SpecError(at, f"tradeoff.estimators.{kind}.settings", (
                        f"{key}: a setting tunes the estimator's own keys (observer.…), not "
                        f"what every estimator shares (the plant, the noise, the seed, "
                        f"observer.{', observer.'.join(SHARED_KEYS)})"
                    ))  # fmt: skip
        for label, mark in estimator.marks.items():
            if tuple(mark.items()) not in patches:
                raise SpecError(at, f"tradeoff.estimators.{kind}.marks.{label}",
                                "must equal one of the estimator's settings")  # fmt: skip
        for patch in patches:
            marks = tuple(k for k, m in estimator.marks.items() if tuple(m.items()) == patch)
            settings.append(_setting(kind, patch, marks, study, base, at, filename, loaded))
    return TradeoffPlan(str(data.get("name", "")), study, tuple(settings))


def _model(raw: Any, origins: dict, filename: str) -> Tradeoff:
    try:
        return Tradeoff.model_validate(raw)
    except ValidationError as exc:
        error = exc.errors(include_url=False)[0]
        loc = ("tradeoff", *error["loc"])
        where = next(
            (origins[loc[:n]] for n in range(len(loc), 0, -1) if loc[:n] in origins), filename
        )
        raise SpecError(where, ".".join(str(p) for p in loc), error["msg"]) from None


def _setting(kind, patch, marks, study, base, where, filename, loaded) -> Setting:
    run = "__".join([kind, *(f"{k}={yaml_value(v)}" for k, v in patch)])

    def checked(run_data: dict):
        try:
            return validate(run_data, {}, filename)
        except SpecError as exc:
            raise SpecError(where, exc.key, f"{exc.reason} (in setting {run})") from None

    data = dict(base)
    switch_kind(data, "observer.kind", kind)
    data = patched(data, "observer.kind", kind, where)
    for key, value in patch:
        data = patched(data, key, value, where)
    noisy_spec = checked(data)  # the setting as written, before the study's common start
    initial = noisy_spec.initial
    common: dict[str, Any] = {
        "observer.initial_estimate": {
            "v": float(initial.v) + study.start.v,
            "omega": float(initial.omega) + study.start.omega,
        }
    }
    fields = type(noisy_spec.observer).model_fields
    if "initial_std" in fields:  # a Kalman filter: its prior, its R and its updates
        noise = noisy_spec.noise
        sigma = [noise.sigma if t in noise.targets else 0.0 for t in ("x", "y", "theta")]
        shared = noise.shared
        common["observer.initial_std"] = {
            "x": sigma[0], "y": sigma[1], "theta": sigma[2],
            "v": abs(study.start.v), "omega": abs(study.start.omega),
        }  # fmt: skip
        if noisy_spec.observer.measurement_noise == "auto":  # R as the filter's auto takes it
            common["observer.measurement_noise"] = {
                "x": sigma[0], "y": sigma[1], "theta": sigma[2], "shared": shared,
            }  # fmt: skip
        common["observer.update_hz"] = float(noisy_spec.noise.rate_hz)
    for key, value in common.items():
        data = patched(data, key, value, where)
    twin_data = patched(data, "noise", {"kind": "none"}, where)
    twin = loaded(checked(twin_data), twin_data)
    spec = checked(data)  # the noisy runs differ by their seed alone: validated once
    noisy = []
    for i in range(study.seeds):
        seed = int(np.random.SeedSequence([base["seed"], 2, i]).generate_state(1)[0])
        noisy.append(
            loaded(spec.model_copy(update={"seed": seed}), patched(data, "seed", seed, where))
        )
    return Setting(kind, patch, marks, twin, tuple(noisy))
