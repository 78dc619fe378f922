"""The practitioner's baseline: velocities from low-pass-filtered derivatives of the pose.

Each measured signal m ∈ {x_m, y_m, θ_m} goes through a first-order low-pass
q̇ = ω_c·(m − q), whose output ω_c·(m − q) is the derivative estimate ṁ̂ (ω_c = 2π·cutoff_hz);
then v̂ = φ(θ_m)ᵀ(ẋ̂, ẏ̂) and ω̂ = θ̇̂_m. States (q_x, q_y, q_θ), from the first measurement,
so that ṁ̂(0) = 0 (or, with ``initial_estimate``, so that v̂(0), ω̂(0) start there). It
has no θ̂, r_v or integral states: it logs v̂, ω̂ and their errors only, and the 3D view
draws its estimated pose as (x_m, y_m, q_θ).
"""

from __future__ import annotations

import math
from collections import namedtuple
from typing import Literal

from pydantic import Field

from ...signals import ROW
from ...spec.fields import InitialEstimate, ObserverSpec, initial_estimate_field
from ..numba_jit import jit
from .base import Knob, Observer

KIND = "finite-difference"
QX, QY, QTH = range(3)


class FiniteDifferenceSpec(ObserverSpec):
    """The baseline that differentiates the noisy z_m, θ_m through a first-order low-pass."""

    kind: Literal["finite-difference"] = Field(
        description="the baseline: low-pass-filtered derivatives of the measured pose"
    )
    cutoff_hz: float = Field(gt=0, description="low-pass cut-off of the derivative [Hz]")
    initial_estimate: InitialEstimate | None = initial_estimate_field()


# ω_c = 2π·cutoff_hz [rad/s]
FiniteDifferenceParams = namedtuple("FiniteDifferenceParams", ("w_c",))


def params(spec) -> FiniteDifferenceParams:
    return FiniteDifferenceParams(float(2.0 * math.pi * spec.observer.cutoff_hz))


def start(spec, first) -> tuple[float, ...]:
    """q(0) = (x_m(0), y_m(0), θ_m(0)): the derivative estimate starts at 0.

    With ``observer.initial_estimate`` (v̂0, ω̂0) the derivative estimate starts at the
    pose rates of that motion, ṁ̂(0) = (v̂0·cos θ_m, v̂0·sin θ_m, ω̂0), so v̂(0) = v̂0 and
    ω̂(0) = ω̂0: q(0) = m(0) − ṁ̂(0)/ω_c."""
    x_m, y_m, th_m = (float(value) for value in first)
    e = spec.observer.initial_estimate
    if e is None:
        return x_m, y_m, th_m
    w_c = params(spec).w_c
    return (
        x_m - e.v * math.cos(th_m) / w_c,
        y_m - e.v * math.sin(th_m) / w_c,
        th_m - e.omega / w_c,
    )


@jit
def prepare(p, o):
    return ()


@jit
def estimate(p, o, aux, m):
    """v̂ = φ(θ_m)ᵀ·ω_c·(z_m − q_z), ω̂ = ω_c·(θ_m − q_θ)."""
    x_m, y_m, th_m, c_m, s_m = m
    dx_m = p.w_c * (x_m - o[QX])
    dy_m = p.w_c * (y_m - o[QY])
    return c_m * dx_m + s_m * dy_m, p.w_c * (th_m - o[QTH])


@jit
def rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2):
    """q̇ = ω_c·(m − q) for q_x, q_y, q_θ."""
    return p.w_c * (m[0] - o[QX]), p.w_c * (m[1] - o[QY]), p.w_c * (m[2] - o[QTH])


@jit
def log(p, o, aux, m, v_hat, w_hat, truth, row):
    """Nothing beyond v̂, ω̂; the 3D view's heading is the filtered θ_m."""
    row[ROW.theta_est] = o[QTH]


OBSERVER = Observer(
    tunable=(Knob(("observer.cutoff_hz",), 0.05, 100.0),),
    kind=KIND,
    colour="#7F7F7F",  # Okabe-Ito
    label="finite differences",
    spec=FiniteDifferenceSpec,
    summary="finite differences of the measured pose through a first-order low-pass",
    states=("q_x", "q_y", "q_theta"),
    fields=frozenset(),
    params_type=FiniteDifferenceParams,
    params=params,
    start=start,
    prepare=prepare,
    estimate=estimate,
    rates=rates,
    log=log,
)
