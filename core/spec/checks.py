"""A spec's checks (docs/design.md §Checks): claims judged on each run while it streams, each
naming a signal as ``topic_without_leading_slash.field`` and exactly one kind of bound."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, Field, PrivateAttr, field_validator, model_validator
from pydantic_core import PydanticCustomError

from ..signals import CHANNELS
from .fields import Model

# observer_error -> /observer/error: how a check names a channel (docs/design.md §Checks).
SIGNAL_TOPICS = {topic.strip("/").replace("/", "_"): topic for topic in CHANNELS}
CHECK_KINDS = (
    "max_abs", "max_abs_at_least", "rate_at_least", "bounded", "final_below",
    "rms_below", "rms_at_least", "mean_below", "mean_at_least",
)  # fmt: skip


class Check(Model):
    """A claim judged on a run while it streams (docs/design.md §Checks); exactly one kind key.

    max_abs: max |s| over [after, before] ≤ value; max_abs_at_least: that max ≥ value (an
    effect must be visible); rate_at_least: the fitted exponential decay rate of |s| over
    [after, before] ≥ value [1/s]; bounded: max |s| over the whole run ≤ value;
    final_below: |s(T)| ≤ value; rms_below, rms_at_least: the RMS of s over [after, before]
    ≤ or ≥ value; mean_below, mean_at_least: the mean of s over [after, before] ≤ or ≥
    value (a filter's NEES against its χ² band).
    """

    signal: str = Field(
        pattern=r"^[a-z_]+\.[A-Za-z_0-9]+$",
        description="topic without its leading slash, '/' as '_', then the field: "
        "observer_error.v_bar, regulation_error.x_err, robot_state.v",
    )
    name: str | None = Field(None, description="how reports name the check (default: generated)")
    after: float = Field(0.0, ge=0, description="window start [s]")
    before: float | None = Field(None, gt=0, description="window end [s] (default: the run's end)")
    max_abs: float | None = Field(None, ge=0, description="bound on max |s| in the window")
    max_abs_at_least: float | None = Field(
        None, ge=0, description="max |s| in the window must reach this"
    )
    rate_at_least: float | None = Field(
        None, description="least decay rate of |s| in the window [1/s]"
    )
    bounded: float | None = Field(None, ge=0, description="bound on max |s| over the whole run")
    final_below: float | None = Field(None, ge=0, description="bound on |s| at the end")
    rms_below: float | None = Field(None, ge=0, description="bound on the RMS of s in the window")
    rms_at_least: float | None = Field(
        None, ge=0, description="the RMS of s in the window must reach this"
    )
    mean_below: float | None = Field(None, description="bound on the mean of s in the window")
    mean_at_least: float | None = Field(
        None, description="the mean of s in the window must reach this"
    )
    variants: tuple[str, ...] | None = Field(
        None, strict=False, description="only for these variants (default: every run)"
    )
    per: str | None = Field(
        None,
        pattern=r"^[a-z_]+(\.[A-Za-z_0-9]+)+$",
        description="a dotted key of the spec (noise.std): the bound is the value times that "
        "key's value in each run, plus `plus` (a claim over a sweep of that key)",
    )
    plus: float | None = Field(
        None, ge=0, description="added to a bound that scales with `per` (default 0)"
    )
    _bound_from: str | None = PrivateAttr(None)  # set by for_run: how the bound was computed

    @field_validator("signal")
    @classmethod
    def _known_signal(cls, signal: str) -> str:
        channel, field = signal.split(".", 1)
        topic = SIGNAL_TOPICS.get(channel)
        if topic is None:
            raise ValueError(f"no channel {channel!r}; accepted: {', '.join(SIGNAL_TOPICS)}")
        fields = [f for f, _ in CHANNELS[topic] if f != "t"]
        if field not in fields:
            raise ValueError(f"{topic} has no field {field!r}; accepted: {', '.join(fields)}")
        return signal

    @property
    def topic(self) -> str:
        return SIGNAL_TOPICS[self.signal.split(".", 1)[0]]

    @property
    def field(self) -> str:
        return self.signal.split(".", 1)[1]

    @model_validator(mode="after")
    def _one_kind(self) -> Check:
        given = [k for k in CHECK_KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            raise PydanticCustomError(
                "check_kind",
                "a check needs exactly one of {kinds}, got {given}",
                {"kinds": ", ".join(CHECK_KINDS), "given": ", ".join(given) or "none"},
            )
        if self.before is not None and self.before <= self.after:
            raise PydanticCustomError("check_window", "before must be later than after")
        if self.plus is not None and self.per is None:
            raise PydanticCustomError("check_plus", "plus adds to a bound scaled by per: give per")
        return self

    def for_run(self, spec: BaseModel) -> Check:
        """This check as judged on the run of ``spec``: a bound that scales with ``per`` becomes
        value × spec[per] + plus, and the label and the result's detail say how."""
        if self.per is None:
            return self
        scale = spec_number(spec, self.per)
        plus = self.plus or 0.0
        bound = self.threshold * scale + plus  # type: ignore[operator]  # per names a number
        how = f"{self.threshold:g} × {self.per} ({scale:g})" + (f" + {plus:g}" if plus else "")
        judged = self.model_copy(update={self.kind: bound, "name": self.label})
        judged._bound_from = how
        return judged

    @property
    def bound_from(self) -> str | None:
        """How a bound scaled by ``per`` was computed, on the check :meth:`for_run` made."""
        return self._bound_from

    @property
    def kind(self) -> str:
        return next(k for k in CHECK_KINDS if getattr(self, k) is not None)

    @property
    def threshold(self) -> float:
        return getattr(self, self.kind)

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        window = f" over [{self.after:g}, {'T' if self.before is None else f'{self.before:g}'}] s"
        bound = f"{self.threshold:g}"
        if self.per is not None:
            bound += f" × {self.per}" + (f" + {self.plus:g}" if self.plus else "")
        return f"{self.signal} {self.kind} {bound}" + (
            window if self.kind not in ("bounded", "final_below") else ""
        )


def spec_number(spec: BaseModel, dotted: str) -> float | None:
    """The number at the dotted key ``dotted`` of ``spec`` (``noise.std``); None if the key
    does not exist or does not hold a number."""
    value: Any = spec
    for part in dotted.split("."):
        value = getattr(value, part, None) if isinstance(value, BaseModel) else None
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value)
