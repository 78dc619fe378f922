"""What an observer can be fed, and the Kalman filters' measurement models beyond the pose
(docs/design.md §Measurements of a filter).

The kinds of signal a recording may hold (:data:`KINDS`): the wheel ``torques`` (an input,
not a measurement), the ``pose`` (x_m, y_m, θ_m), the ``wheel_speeds`` (φ̇_R, φ̇_L [rad/s]),
the ``gyro``'s ω and the body ``twist`` (v, ω) of wheel odometry. An observer declares
which it needs and which it can use (:class:`~.base.Observer`); ``diffobs estimate`` reads
those and nothing more.

The filters' state is x̂ = (X̂, Ŷ, θ̂, v̂, ω̂). Each measurement beyond the pose is linear in
(v̂, ω̂), z = A·(v̂, ω̂) + noise, so H = [0₂ₓ₃ A] (one row for the gyro):

- wheel speeds: z = (φ̇_R, φ̇_L), A = (1/r)·[[1, b], [1, −b]] (r the wheel radius, b the
  half axle: the wheels roll without slipping), R = σ²·I₂;
- gyro: z = ω, A = [0 1], R = σ² (its constant bias is not modelled: a gyro's bias is
  removed before, or it passes into ω̂ in proportion to the gyro's weight);
- twist: z = (v, ω), A = I₂, R = diag(σ_v², σ_ω²).

A correction is the pose's (:func:`~.continuous_discrete.correct`) with this H and no angle
to wrap: S = H·P·Hᵀ + R, K = P·Hᵀ·S⁻¹, x̂ ← x̂ + K·(z − H·x̂), P in Joseph form, then
symmetrised; it fails if S is not positive definite or P not positive semi-definite. Each
kind corrects at its own instants; several at one instant correct one after another
(sequential updates, in the order wheel speeds, gyro, twist after the pose). The held NIS
is the pose's; every correction's normalised innovation, NIS and ln det S are the state's
tail (:data:`~.kalman_algebra.TAIL`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ...spec.fields import Model, num
from ..numba_jit import jit
from .kalman_algebra import (
    N_MEAN,
    TAIL_AT,
    innovation_tail,
    inverse_small,
    mul,
    pack,
    positive_semidefinite,
    unpack,
)

KINDS = ("torques", "pose", "wheel_speeds", "gyro", "twist")
# How a recording's sample of each measurement kind is handed to an observer's ``measure``.
EVENT_CODE = {"wheel_speeds": 1, "gyro": 2, "twist": 3}
WHEEL_SPEEDS, GYRO, TWIST = 1, 2, 3
# What a kind is in a sentence (refusals, `diffobs info`).
WHAT = {
    "torques": "the torques (a JointState's effort)",
    "pose": "the pose",
    "wheel_speeds": "the wheel speeds (a JointState's velocity or position)",
    "gyro": "the gyro (an Imu)",
    "twist": "the body twist (an Odometry's twist or a TwistStamped)",
}

Std = float | Literal["auto"]


class WheelSpeeds(Model):
    std: float = num("σ of each wheel's measured angular speed φ̇ [rad/s]", gt=0)


class Gyro(Model):
    std: Std = Field(
        "auto",
        description="σ of the gyro's ω [rad/s]; 'auto': the recording's (an Imu's "
        "angular_velocity_covariance)",
    )


class Twist(Model):
    v_std: Std = Field("auto", description="σ of the twist's v [m/s]; 'auto': the Odometry's")
    omega_std: Std = Field("auto", description="σ of the twist's ω [rad/s]; 'auto': the Odometry's")


class Measurements(Model):
    """Which measurements a filter corrects with (docs/design.md §Measurements of a filter)."""

    pose: bool = Field(True, description="correct with the pose (R: measurement_noise)")
    wheel_speeds: WheelSpeeds | None = Field(None, description="the wheels' φ̇_R, φ̇_L")
    gyro: Gyro | None = Field(
        None,
        description="the gyro's ω (its bias not modelled); auto: the recording's σ, or "
        "in a run spec.sensors.gyro's",
    )
    twist: Twist | None = Field(None, description="the body twist v, ω of wheel odometry")

    @model_validator(mode="after")
    def _observable(self) -> Measurements:
        if not (self.pose or self.wheel_speeds or self.twist):
            raise ValueError(
                "the filter needs one of pose, wheel_speeds or twist to see v (the gyro "
                "alone gives ω only)"
            )
        return self

    @property
    def kinds(self) -> frozenset[str]:
        return frozenset(k for k in ("pose", "wheel_speeds", "gyro", "twist") if getattr(self, k))


def measurement_params(spec) -> tuple[float, ...]:
    """The filter's parameters of its measurements: whether it corrects with the pose, then
    per kind an on-flag and R's entries. The gyro's ``auto`` is the simulated gyro's σ in a
    run; a recording's ``auto`` is resolved before (:mod:`diffobs.core.estimate.noise`)."""
    m, robot = spec.observer.measurements, spec.robot
    r, b = float(robot.wheel_radius), float(robot.half_axle)

    def var(value, simulated=None) -> float:
        if value == "auto" and simulated is not None:
            return float(simulated) ** 2
        if value == "auto":
            raise ValueError("an 'auto' standard deviation is resolved from a recording first")
        return float(value) ** 2

    sim_gyro = spec.sensors.gyro.std if spec.sensors.gyro else None

    wheel = (1.0, 1.0 / r, b / r, var(m.wheel_speeds.std)) if m.wheel_speeds else (0.0,) * 4
    gyro = (1.0, var(m.gyro.std, sim_gyro)) if m.gyro else (0.0, 0.0)
    twist = (1.0, var(m.twist.v_std), var(m.twist.omega_std)) if m.twist else (0.0,) * 3
    return (1.0 if m.pose else 0.0, *wheel, *gyro, *twist)


MEASUREMENT_FIELDS = (
    "use_pose", "wheel_on", "inv_r", "b_over_r", "wheel_var", "gyro_on", "gyro_var",
    "twist_on", "twist_var_v", "twist_var_w",
)  # fmt: skip


@jit
def correct_linear(o, code, h, z, r):
    """The state corrected by z = H·x̂ + noise with R = r (the module's docstring), a
    measurement of ``code``, and whether it succeeded; the held NIS (the pose's) is kept."""
    x, cov = unpack(o)
    ph = mul(cov, h.T)
    s = mul(h, ph) + r
    s_inv, ok = inverse_small(s)
    if not ok:
        return o, False
    innovation = z - mul(h, x.reshape(N_MEAN, 1))[:, 0]
    gain = mul(ph, s_inv)
    x = x + mul(gain, innovation.reshape(-1, 1))[:, 0]
    a = np.eye(N_MEAN) - mul(gain, h)
    cov = mul(mul(a, cov), a.T) + mul(mul(gain, r), gain.T)
    if not positive_semidefinite(0.5 * (cov + cov.T)):
        return o, False
    nis = mul(innovation.reshape(1, -1), mul(s_inv, innovation.reshape(-1, 1)))[0, 0]
    return pack(x, cov, innovation_tail(o, code, innovation, s, nis, o[TAIL_AT])), True


@jit
def measure(p, o, kind, z):
    """A filter's correction by one sample z of a measurement ``kind`` (:data:`EVENT_CODE`),
    and whether it succeeded; the state unchanged where the filter does not use the kind."""
    h, values, r, used = velocity_model(p, kind, z)
    if not used:
        return o, True
    return correct_linear(o, kind, h, values, r)


@jit
def velocity_model(p, kind, z):
    """H, z and R of a measurement of ``kind`` (its values z = (z0, z1)), and whether the
    filter uses that kind (its parameters' on-flags)."""
    if kind == WHEEL_SPEEDS and p.wheel_on > 0.5:
        h = np.zeros((2, 5))
        h[0, 3], h[0, 4] = p.inv_r, p.b_over_r
        h[1, 3], h[1, 4] = p.inv_r, -p.b_over_r
        r = np.eye(2) * p.wheel_var
        return h, np.array([z[0], z[1]]), r, True
    if kind == GYRO and p.gyro_on > 0.5:
        h = np.zeros((1, 5))
        h[0, 4] = 1.0
        return h, np.array([z[0]]), np.eye(1) * p.gyro_var, True
    if kind == TWIST and p.twist_on > 0.5:
        h = np.zeros((2, 5))
        h[0, 3], h[1, 4] = 1.0, 1.0
        r = np.zeros((2, 2))
        r[0, 0], r[1, 1] = p.twist_var_v, p.twist_var_w
        return h, np.array([z[0], z[1]]), r, True
    return np.zeros((1, 5)), np.zeros(1), np.eye(1), False
