"""The kinematic extended Kalman filter: robot_localization's EKF (the ROS default) for a
planar differential-drive robot, whose velocity is a random walk: no mass, friction or
torque.

Continuous-discrete (:mod:`.continuous_discrete`, docs/design.md §Kalman filters):

    X̂̇ = cos θ̂·v̂,  Ŷ̇ = sin θ̂·v̂,  θ̂̇ = ω̂,  v̂̇ = 0,  ω̂̇ = 0,

Ṗ = F·P + P·Fᵀ + Q_c with Q_c = diag(0, 0, 0, q_v, q_ω), which alone lets the velocities
change; the pose (and on a recording the wheel speeds, gyro and twist it is given)
corrects them at every measurement instant. The input u is not used: no torques.
"""

from __future__ import annotations

from collections import namedtuple
from typing import Literal

from pydantic import Field

from ..numba_jit import jit
from ..smoothing import transition_step
from .base import FILTER_VIEWS
from .continuous_discrete import (
    NOISE_FIELDS,
    FilterSpec,
    ProcessNoise,
    covariance_rate,
    filter_observer,
    noise_params,
    process_noise_field,
)
from .kalman_algebra import ZERO_TAIL

KIND = "kinematic-ekf"
# Chosen (docs/design.md §Kalman filters): as the EKF's; experiments/estimators.yaml sweeps
# it from 1e-4 to 100, trading the noise it passes for the lag it keeps under acceleration.
PROCESS_NOISE = ProcessNoise(v=0.01, omega=0.01)


class KinematicEkfSpec(FilterSpec):
    """The constant-velocity EKF (robot_localization's model for a planar robot)."""

    kind: Literal["kinematic-ekf"] = Field(
        description="an EKF whose velocities are a random walk (no model, no torques)"
    )
    process_noise: ProcessNoise = process_noise_field(PROCESS_NOISE)


# mypy reads a namedtuple's fields only from a literal, not from NOISE_FIELDS
KinematicEkfParams = namedtuple("KinematicEkfParams", NOISE_FIELDS)  # type: ignore[misc]


def params(spec) -> KinematicEkfParams:
    return KinematicEkfParams(*noise_params(spec))


@jit
def rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2):
    """ẋ̂ = (cos θ̂·v̂, sin θ̂·v̂, ω̂, 0, 0) and Ṗ."""
    c, s = aux
    v, w = o[3], o[4]
    d_cov = covariance_rate(o, aux, 0.0, 0.0, p.q_v, p.q_w)
    return (c * v, s * v, w, 0.0, 0.0) + d_cov + ZERO_TAIL


@jit
def transition(p, o, h):
    """Φ over h from o: exp(F·h) to fourth order with this filter's friction entries."""
    e, g = slopes(p, o)
    return transition_step(o, e, g, h)


@jit
def slopes(p, o):
    """No friction: F's friction entries are 0."""
    return 0.0, 0.0


OBSERVER = filter_observer(
    kind=KIND,
    colour="#009E73",  # Okabe-Ito
    label="kinematic EKF",
    spec=KinematicEkfSpec,
    summary="the kinematic (constant-velocity) EKF, robot_localization's model",
    figures=FILTER_VIEWS,  # v̂, ω̂ ± 2σ, NIS and NEES (docs/design.md §Reports)
    plots=FILTER_VIEWS,
    params_type=KinematicEkfParams,
    params=params,
    rates=rates,
    transition=transition,
    needs=frozenset(),
)
