"""A toy observer defined in the tests alone, to show that one registration adds an observer
to every command (docs/design.md §Observers): a second-order tracking filter of each measured
signal m ∈ {x_m, y_m, θ_m},

    ξ̇ = η + 2ζω_n·(m − ξ),   η̇ = ω_n²·(m − ξ),

whose η estimates ṁ; then v̂ = φ(θ_m)ᵀ(η_x, η_y) and ω̂ = η_θ. ξ, η start at the first
measurement and 0. Unlike the shipped baseline (a first-order low-pass of each derivative)
it tracks a ramp without lag. It fills one optional field, ``theta_hat`` = ξ_θ.
"""

from __future__ import annotations

import math
from collections import namedtuple
from typing import Literal

from diffobs.core.signals import ROW
from diffobs.core.sim.numba_jit import jit
from diffobs.core.sim.observers.base import Observer
from diffobs.core.spec.fields import ObserverSpec
from pydantic import Field

KIND = "toy-tracker"
ZETA = 1.0  # critically damped


class ToyTrackerSpec(ObserverSpec):
    """A second-order tracking filter of the measured pose (tests/toy_observer.py)."""

    kind: Literal["toy-tracker"]
    bandwidth_hz: float = Field(gt=0, description="ω_n / 2π [Hz]")


ToyTrackerParams = namedtuple("ToyTrackerParams", ("w_n",))


def params(spec) -> ToyTrackerParams:
    return ToyTrackerParams(2.0 * math.pi * spec.observer.bandwidth_hz)


def start(spec, first) -> tuple[float, ...]:
    return (*(float(v) for v in first), 0.0, 0.0, 0.0)


@jit
def prepare(p, o):
    return ()


@jit
def estimate(p, o, aux, m):
    return m[3] * o[3] + m[4] * o[4], o[5]


@jit
def rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2):
    g1, g2 = 2.0 * ZETA * p.w_n, p.w_n * p.w_n
    ex, ey, eth = m[0] - o[0], m[1] - o[1], m[2] - o[2]
    return o[3] + g1 * ex, o[4] + g1 * ey, o[5] + g1 * eth, g2 * ex, g2 * ey, g2 * eth


@jit
def log(p, o, aux, m, v_hat, w_hat, truth, row):
    row[ROW.theta_hat] = o[2]


OBSERVER = Observer(
    kind=KIND,
    spec=ToyTrackerSpec,
    summary="a toy second-order tracking filter (tests)",
    states=("xi_x", "xi_y", "xi_theta", "eta_x", "eta_y", "eta_theta"),
    fields=frozenset({"theta_hat"}),
    params_type=ToyTrackerParams,
    params=params,
    start=start,
    prepare=prepare,
    estimate=estimate,
    rates=rates,
    log=log,
)
