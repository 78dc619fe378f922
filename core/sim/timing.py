"""The run's time grid in whole nanoseconds: steps, log ticks and noise draws."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # light to import: diffobs.core imports this module eagerly
    from ..spec.model import Spec


@dataclass(frozen=True)
class Timing:
    dt_ns: int  # integration step
    steps_per_tick: int  # steps between log ticks
    steps_per_draw: int  # steps between noise draws
    n_steps: int  # steps in the whole run
    n_ticks: int  # log ticks, both ends included: duration·rate + 1

    @property
    def tick_ns(self) -> int:
        return self.dt_ns * self.steps_per_tick

    @property
    def dt(self) -> float:
        return self.dt_ns / 1e9


def timing(spec: Spec) -> Timing:
    """The grid of a spec that passed ``spec.load.check_timing`` (which makes these exact)."""
    dt = spec.integrator.dt
    steps_per_tick = round(1.0 / (dt * spec.log.rate_hz))
    n_steps = round(spec.duration / dt)
    if spec.noise.kind == "none":
        steps_per_draw = n_steps + 1  # one all-zero draw covers the run
    else:
        steps_per_draw = round(1.0 / (dt * spec.noise.rate_hz))
    return Timing(
        dt_ns=round(dt * 1e9),
        steps_per_tick=steps_per_tick,
        steps_per_draw=steps_per_draw,
        n_steps=n_steps,
        n_ticks=n_steps // steps_per_tick + 1,
    )
