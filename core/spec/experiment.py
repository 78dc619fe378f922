"""An experiment file: one base spec and, optionally, variants, a sweep or a Monte Carlo.

docs/design.md §Experiments: ``variants`` are patches over the base spec (which itself runs
as ``base``);
``sweep`` is a grid over dotted keys, crossed with the variants; ``monte_carlo`` draws N runs
of the base spec (it does not combine with variants or a sweep). Every planned run is a fully
validated :class:`~.model.Spec`; a bad patch or sweep value is reported at its own line.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Container, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from ..errors import SpecError
from .load import Document, LoadedSpec, deep_merge, patched, read_document, unused_notes, validate
from .model import Model
from .tradeoff import TradeoffPlan, plan_tradeoff

BASE = "base"
_NAME = re.compile(r"^[a-z0-9-]+$")


class Draw(Model):
    """One varied key of a Monte Carlo: exactly one distribution."""

    uniform: tuple[float, float] | None = Field(
        None, strict=False, description="[lo, hi]: uniform on the interval"
    )
    normal: tuple[float, float] | None = Field(
        None, strict=False, description="[mean, std]: normal distribution"
    )

    @model_validator(mode="after")
    def _one(self) -> Draw:
        if (self.uniform is None) == (self.normal is None):
            raise PydanticCustomError(
                "draw_kind", "give exactly one of uniform: [lo, hi] or normal: [mean, std]"
            )
        if self.uniform is not None and not self.uniform[0] < self.uniform[1]:
            raise PydanticCustomError("draw_kind", "uniform needs lo < hi")
        if self.normal is not None and not self.normal[1] >= 0:
            raise PydanticCustomError("draw_kind", "normal needs std ≥ 0")
        return self

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.uniform is not None:
            return rng.uniform(self.uniform[0], self.uniform[1], n)
        return rng.normal(self.normal[0], self.normal[1], n)  # type: ignore[index]  # one is given


class MonteCarlo(Model):
    runs: int = Field(ge=1, le=1_000_000, description="number of runs N")
    vary: dict[str, Draw] = Field(
        default_factory=dict,
        description="dotted key → distribution; each run also gets its own noise seed",
    )
    keep: int = Field(0, ge=0, description="the first K runs are also written as full MCAPs")

    @model_validator(mode="after")
    def _keep(self) -> MonteCarlo:
        if self.keep > self.runs:
            raise PydanticCustomError("keep_range", "keep must be at most runs")
        return self


@dataclass(frozen=True)
class PlannedRun:
    """One run of an experiment: its variant, sweep point or Monte Carlo draw, and its spec."""

    variant: str
    loaded: LoadedSpec
    point: tuple[tuple[str, Any], ...] = ()  # the sweep's (key, value) of this run
    draws: dict[str, float] = field(default_factory=dict)  # Monte Carlo values, seed included
    index: int = 0

    @property
    def stem(self) -> str:
        """``<variant>[__key=value…]``: the run's file name without ``.mcap``."""
        parts = [self.variant] + [f"{k}={format_value(v)}" for k, v in self.point]
        return "__".join(parts)

    @property
    def overrides(self) -> dict[str, Any]:
        return {**dict(self.point), **self.draws}


@dataclass(frozen=True)
class Experiment:
    base: LoadedSpec
    variants: dict[str, dict] = field(default_factory=dict)
    sweep: dict[str, list] = field(default_factory=dict)
    monte_carlo: MonteCarlo | None = None
    runs: tuple[PlannedRun, ...] = ()
    # the file read and patched, which plans the same runs again (:func:`plan_experiment`)
    document: Document | None = field(default=None, repr=False, compare=False)
    tradeoff: TradeoffPlan | None = None  # a trade-off study (its runs are its settings')

    @property
    def name(self) -> str:
        return self.base.spec.name

    @property
    def is_single(self) -> bool:
        """One run with no variants, sweep or Monte Carlo: ``diffobs run -o`` may name its file."""
        return (
            not self.variants
            and not self.sweep
            and self.monte_carlo is None
            and self.tradeoff is None
        )


def format_value(value: Any) -> str:
    """How a sweep value appears in a file name: ``0.01``, ``true``, ``gaussian``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return re.sub(r"[^A-Za-z0-9._-]+", "-", str(value))


def load_experiment(path: str | Path, overrides: Sequence[str] = ()) -> Experiment:
    """Read an experiment file and plan every run it describes (each one validated)."""
    return plan_experiment(read_document(path, overrides), overrides)


def plan_experiment(
    document: Document, overrides: Sequence[str] = (), only: Container[int] | None = None
) -> Experiment:
    """The experiment ``document`` describes (the file as :func:`~.load.read_document` read
    and patched it with ``overrides``): every run planned, or only the runs whose index is in
    ``only`` (``Experiment.runs`` then holds those, in plan order, each with its index in the
    whole plan). The same document plans the same runs, with the same draws and seeds,
    wherever it is planned: a cluster's worker plans its own runs from it."""
    data = dict(document.data)  # the document stays whole, to be planned from again
    origins, filename = document.origins, str(document.path)
    plan = {
        key: data.pop(key)
        for key in ("variants", "sweep", "monte_carlo", "tradeoff")
        if key in data
    }
    base_spec = validate(data, origins, filename)

    def loaded(spec, run_data: dict) -> LoadedSpec:
        notes = unused_notes(spec, run_data)
        sources = tuple(document.sources)
        return LoadedSpec(spec, document.path, document.text, tuple(overrides), sources, notes)

    variants = _variants(plan.get("variants"), origins, filename)
    sweep = _sweep(plan.get("sweep"), origins, filename)
    monte_carlo = _monte_carlo(plan.get("monte_carlo"), origins, filename)
    if monte_carlo is not None and (variants or sweep):
        raise SpecError(
            origins.get(("monte_carlo",), filename),
            "monte_carlo",
            "cannot be combined with variants or a sweep; give it a spec file of its own",
        )
    if "tradeoff" in plan:
        if variants or sweep or monte_carlo is not None:
            raise SpecError(
                origins.get(("tradeoff",), filename),
                "tradeoff",
                "cannot be combined with variants, a sweep or a Monte Carlo; give it a spec "
                "file of its own",
            )
        study = plan_tradeoff(plan["tradeoff"], data, origins, filename, loaded)
        return Experiment(loaded(base_spec, data), document=document, tradeoff=study)
    runs: list[PlannedRun] = []
    if monte_carlo is not None:
        runs = _monte_carlo_runs(monte_carlo, data, origins, filename, loaded, only)
    else:
        indices = itertools.count()  # every run's index in the whole plan
        for variant, patch in [(BASE, {}), *variants.items()]:
            variant_data = deep_merge(data, patch)
            variant_origins = {**origins, **_prefixed(origins, ("variants", variant))}
            keys = list(sweep)
            for values in itertools.product(*(sweep[k] for k in keys)):  # () when no sweep
                index = next(indices)
                if only is not None and index not in only:
                    continue
                run_data = variant_data
                run_origins = dict(variant_origins)
                for key, value in zip(keys, values, strict=True):
                    where = origins.get(("sweep", key), filename)
                    run_data = patched(run_data, key, value, where)
                    run_origins[tuple(key.split("."))] = where
                point = tuple(zip(keys, values, strict=True))
                spec = _validate_as(run_data, run_origins, filename, variant, point)
                run = PlannedRun(variant, loaded(spec, run_data), point, index=index)
                runs.append(run)
    base = loaded(base_spec, data)
    return Experiment(base, variants, sweep, monte_carlo, tuple(runs), document)


def _prefixed(origins: dict[tuple, str], prefix: tuple) -> dict[tuple, str]:
    """The origins under ``prefix`` (a variant's patch), re-rooted at the spec's top."""
    n = len(prefix)
    return {k[n:]: v for k, v in origins.items() if k[:n] == prefix and len(k) > n}


def _validate_as(data: dict, origins: dict, filename: str, variant: str, point: tuple):
    try:
        return validate(data, origins, filename)
    except SpecError as exc:
        run = "__".join([variant] + [f"{k}={format_value(v)}" for k, v in point])
        raise SpecError(exc.where, exc.key, f"{exc.reason} (in run {run})") from None


def _variants(raw: Any, origins: dict, filename: str) -> dict[str, dict]:
    if raw is None:
        return {}
    where = origins.get(("variants",), filename)
    if not isinstance(raw, dict) or not raw:
        raise SpecError(where, "variants", "expected a mapping of variant name → patch mapping")
    for name, patch in raw.items():
        at = origins.get(("variants", name), where)
        if not isinstance(name, str) or not _NAME.match(name) or name == BASE:
            raise SpecError(
                at,
                f"variants.{name}",
                "a variant name is [a-z0-9-]+ and not 'base' (the base spec's own name)",
            )
        if not isinstance(patch, dict):
            raise SpecError(at, f"variants.{name}", "expected a mapping of keys to patch")
        for key in ("variants", "sweep", "monte_carlo", "tradeoff", "extends", "name"):
            if key in patch:
                raise SpecError(
                    origins.get(("variants", name, key), at),
                    f"variants.{name}.{key}",
                    "a variant patches the run, not the experiment",
                )
    return raw


def _sweep(raw: Any, origins: dict, filename: str) -> dict[str, list]:
    if raw is None:
        return {}
    where = origins.get(("sweep",), filename)
    if not isinstance(raw, dict) or not raw:
        raise SpecError(where, "sweep", "expected a mapping of dotted key → list of values")
    for key, values in raw.items():
        at = origins.get(("sweep", key), where)
        if (
            not isinstance(key, str)
            or not key
            or key.startswith(("name", "seed"))
            and key in ("name",)
        ):
            raise SpecError(at, f"sweep.{key}", "expected a dotted key such as noise.std")
        if not isinstance(values, list) or not values:
            raise SpecError(
                at, f"sweep.{key}", "expected a non-empty list of values, e.g. [0, 0.01]"
            )
        if len({format_value(v) for v in values}) != len(values):
            raise SpecError(at, f"sweep.{key}", "values must be distinct")
    return raw


def _monte_carlo(raw: Any, origins: dict, filename: str) -> MonteCarlo | None:
    if raw is None:
        return None
    try:
        return MonteCarlo.model_validate(raw)
    except ValidationError as exc:
        error = exc.errors(include_url=False)[0]
        loc = ("monte_carlo", *error["loc"])
        key = ".".join(str(p) for p in loc)
        where = next(
            (origins[loc[:n]] for n in range(len(loc), 0, -1) if loc[:n] in origins), filename
        )
        raise SpecError(where, key, error["msg"]) from None


def _monte_carlo_runs(
    mc: MonteCarlo, data: dict, origins: dict, filename: str, loaded, only
) -> list[PlannedRun]:
    """N runs: draws from ``SeedSequence([seed, 1])``; run i's noise seed from ``[seed, 2, i]``.
    Every run's values are drawn (in one call a key); only the runs in ``only`` are planned."""
    seed = data["seed"]
    rng = np.random.default_rng(np.random.SeedSequence([seed, 1]))
    columns = {key: draw.sample(rng, mc.runs) for key, draw in mc.vary.items()}
    runs = []
    for i in range(mc.runs):
        if only is not None and i not in only:
            continue
        draws = {key: float(values[i]) for key, values in columns.items()}
        draws["seed"] = int(np.random.SeedSequence([seed, 2, i]).generate_state(1)[0])
        run_data = data
        run_origins = dict(origins)
        for key, value in draws.items():
            where = origins.get(("monte_carlo", "vary", key), filename)
            run_data = patched(run_data, key, value, where)
            run_origins[tuple(key.split("."))] = where
        spec = _validate_as(run_data, run_origins, filename, f"mc-{i:04d}", ())
        runs.append(PlannedRun(f"mc-{i:04d}", loaded(spec, run_data), (), draws, index=i))
    return runs
