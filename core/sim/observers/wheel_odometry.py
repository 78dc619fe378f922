"""Wheel odometry: the velocity every ROS differential-drive controller publishes, from the
wheel encoders alone (no torques, no pose), as ``diff_drive_controller`` computes it.

At each sample of the wheel speeds φ̇_R, φ̇_L [rad/s] (a JointState's velocity, or its
positions differenced at their own stamps, :mod:`diffobs.core.estimate.sources`), with the
spec's wheel radius r and half axle b,

    v̂ = r·(φ̇_R + φ̇_L)/2,   ω̂ = r·(φ̇_R − φ̇_L)/(2b),

held until the next sample (docs/design.md §Wheel odometry). The pose is dead-reckoned from
them, X̂̇ = cos θ̂·v̂, Ŷ̇ = sin θ̂·v̂, θ̂̇ = ω̂, from the first measured pose (the origin
where the recording has none). A simulated run gives it its wheel encoders
(the spec's ``sensors: {wheel_encoders: …}``).
"""

from __future__ import annotations

from collections import namedtuple
from typing import Literal

from pydantic import Field

from ...signals import ROW
from ...spec.fields import InitialEstimate, ObserverSpec
from ..numba_jit import jit
from .base import Observer
from .continuous_discrete import estimate, prepare  # cos θ̂, sin θ̂; v̂, ω̂ = o[3], o[4]
from .measurements import WHEEL_SPEEDS

KIND = "wheel-odometry"


class WheelOdometrySpec(ObserverSpec):
    """Wheel odometry: v̂, ω̂ from the wheel speeds and the spec's r and b."""

    kind: Literal["wheel-odometry"] = Field(
        description="v̂, ω̂ from the wheel speeds, as ROS's diff_drive_controller (no torques)"
    )
    initial_estimate: InitialEstimate = Field(
        InitialEstimate(v=0.0, omega=0.0), description="v̂, ω̂ before the first wheel-speed sample"
    )


WheelOdometryParams = namedtuple("WheelOdometryParams", ("r_half", "r_over_2b"))


def params(spec) -> WheelOdometryParams:
    r, b = float(spec.robot.wheel_radius), float(spec.robot.half_axle)
    return WheelOdometryParams(0.5 * r, 0.5 * r / b)


def start(spec, first) -> tuple[float, ...]:
    e = spec.observer.initial_estimate
    return (*(float(value) for value in first), float(e.v), float(e.omega))


@jit
def rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2):
    """The dead-reckoned pose; v̂, ω̂ held between samples."""
    c, s = aux
    return (c * o[3], s * o[3], o[4], 0.0, 0.0)


@jit
def measure(p, o, kind, z):
    """v̂, ω̂ of a wheel-speed sample z = (φ̇_R, φ̇_L); other kinds are not used."""
    if kind != WHEEL_SPEEDS:
        return o, True
    v = p.r_half * (z[0] + z[1])
    w = p.r_over_2b * (z[0] - z[1])
    return (o[0], o[1], o[2], v, w), True


@jit
def log(p, o, aux, m, v_hat, w_hat, truth, row):
    """The dead-reckoned pose x̂, ŷ, θ̂ and θ̄ = θ̂ − θ; the 3D view draws it."""
    row[ROW.x_hat] = o[0]
    row[ROW.y_hat] = o[1]
    row[ROW.theta_hat] = o[2]
    row[ROW.theta_bar] = o[2] - truth[2]
    row[ROW.x_est] = o[0]
    row[ROW.y_est] = o[1]
    row[ROW.theta_est] = o[2]


def check_simulated(spec) -> tuple[str, str] | None:
    if spec.sensors.wheel_encoders is not None:
        return None
    return (
        "observer.kind",
        "wheel-odometry reads the wheel speeds: give the run sensors.wheel_encoders, or "
        "estimate over a recording that has them (diffobs estimate --wheel-speeds)",
    )


OBSERVER = Observer(
    kind=KIND,
    colour="#CC79A7",  # Okabe-Ito
    label="wheel odometry",
    spec=WheelOdometrySpec,
    summary="wheel odometry: v̂, ω̂ from the wheel speeds (ROS's diff_drive_controller)",
    states=("x_hat", "y_hat", "theta_hat", "v_hat", "omega_hat"),
    fields=frozenset({"x_hat", "y_hat", "theta_hat", "theta_bar"}),
    params_type=WheelOdometryParams,
    params=params,
    start=start,
    prepare=prepare,
    estimate=estimate,
    rates=rates,
    log=log,
    measure=measure,
    check_simulated=check_simulated,
    needs=frozenset({"wheel_speeds"}),
    can_use=frozenset({"wheel_speeds"}),
)
