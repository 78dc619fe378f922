"""What a run's truth-free diagnostics look at (docs/design.md §Pose prediction): the
horizons of the pose prediction, in pose intervals, and the one that ranks estimators."""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from .fields import Model

HORIZONS = (1, 10, 100)  # chosen: one pose interval, ten, a hundred


class Diagnostics(Model):
    horizons: tuple[int, ...] = Field(
        HORIZONS,
        strict=False,
        description="the pose prediction's horizons k, each k·Δ with Δ the pose interval",
    )
    rank_by: int | None = Field(
        None,
        description="the horizon that ranks estimators by their prediction error (one of "
        "horizons; default the longest)",
    )

    @field_validator("horizons")
    @classmethod
    def _positive(cls, horizons: tuple[int, ...]) -> tuple[int, ...]:
        if not horizons or any(k < 1 for k in horizons):
            raise ValueError("give one or more whole numbers of pose intervals, each ≥ 1")
        return tuple(sorted(set(horizons)))

    @model_validator(mode="after")
    def _rank_is_a_horizon(self) -> Diagnostics:
        if self.rank_by is not None and self.rank_by not in self.horizons:
            raise ValueError(
                f"rank_by {self.rank_by} is none of the horizons {list(self.horizons)}"
            )
        return self

    @property
    def ranking_horizon(self) -> int:
        return self.rank_by if self.rank_by is not None else max(self.horizons)
