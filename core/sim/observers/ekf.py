"""An extended Kalman filter on the paper's own model: what a control engineer with eqs.
(3)-(4) writes by hand, with the torques as input and the pose as measurement.

Continuous-discrete (:mod:`.continuous_discrete`, docs/design.md §Kalman filters): the mean
follows eqs. (3)-(4) with the observer's friction belief (``friction``: ``plant`` or its own
values, as the paper's observer's, so the friction ablations apply to both),

    X̂̇ = cos θ̂·v̂,  Ŷ̇ = sin θ̂·v̂,  θ̂̇ = ω̂,
    v̂̇ = u1 − f̂v1·v̂ − f̂v2·tanh(α̂1·v̂),  ω̂̇ = u2 − f̂ω1·ω̂ − f̂ω2·tanh(α̂2·ω̂),

with u from the torques as for the plant, and F's friction entries
−f̂v1 − f̂v2·α̂1·sech²(α̂1·v̂), −f̂ω1 − f̂ω2·α̂2·sech²(α̂2·ω̂). The covariance follows
Ṗ = F·P + P·Fᵀ + Q_c, Q_c = diag(0, 0, 0, q_v, q_ω); the pose (and on a recording the
wheel speeds, gyro and twist it is given) corrects both at every measurement instant.
"""

from __future__ import annotations

import math
from collections import namedtuple
from typing import Literal

from pydantic import Field

from ...spec.fields import FrictionBelief, belief_field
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

KIND = "ekf"
# Chosen (docs/design.md §Kalman filters): the model is exact up to what the friction
# belief gets wrong, so the random input on the accelerations is small.
PROCESS_NOISE = ProcessNoise(v=0.01, omega=0.01)


class EkfSpec(FilterSpec):
    """The extended Kalman filter on the paper's model (eqs. 3-4) and its friction belief."""

    kind: Literal["ekf"] = Field(description="an EKF on eqs. (3)-(4), the torques as input")
    friction: FrictionBelief = belief_field()
    process_noise: ProcessNoise = process_noise_field(PROCESS_NOISE)


# mypy reads a namedtuple's fields only from a literal, not from *NOISE_FIELDS
EkfParams = namedtuple(  # type: ignore[misc]
    "EkfParams", ("fv1", "fv2", "alpha1", "fw1", "fw2", "alpha2", *NOISE_FIELDS)
)  # the friction belief, then Q_c and the measurements' R


def params(spec) -> EkfParams:
    b = spec.observer_friction
    friction = (b.fv1, b.fv2, b.alpha1, b.fw1, b.fw2, b.alpha2)
    return EkfParams(*map(float, friction), *noise_params(spec))


@jit
def rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2):
    """ẋ̂ = f(x̂, u) and Ṗ; tv_hat, tw_hat = tanh(α̂1·v̂), tanh(α̂2·ω̂), whose derivative
    α̂·(1 − tanh²) gives F's friction entries."""
    c, s = aux
    v, w = o[3], o[4]
    dv = u1 - p.fv1 * v - p.fv2 * tv_hat
    dw = u2 - p.fw1 * w - p.fw2 * tw_hat
    e, g = friction_slopes(p, tv_hat, tw_hat)
    d_cov = covariance_rate(o, aux, e, g, p.q_v, p.q_w)
    return (c * v, s * v, w, dv, dw) + d_cov + ZERO_TAIL


@jit
def friction_slopes(p, tv_hat, tw_hat):
    """−f̂_v′(v̂), −f̂_ω′(ω̂) from tanh(α̂1·v̂), tanh(α̂2·ω̂): F's friction entries."""
    e = -p.fv1 - p.fv2 * p.alpha1 * (1.0 - tv_hat * tv_hat)
    g = -p.fw1 - p.fw2 * p.alpha2 * (1.0 - tw_hat * tw_hat)
    return e, g


@jit
def transition(p, o, h):
    """Φ over h from o: exp(F·h) to fourth order with this filter's friction entries."""
    e, g = slopes(p, o)
    return transition_step(o, e, g, h)


@jit
def slopes(p, o):
    """F's friction entries at the state o (:func:`friction_slopes`)."""
    return friction_slopes(p, math.tanh(p.alpha1 * o[3]), math.tanh(p.alpha2 * o[4]))


OBSERVER = filter_observer(
    kind=KIND,
    colour="#D55E00",  # Okabe-Ito
    label="EKF on the model",
    spec=EkfSpec,
    summary="an extended Kalman filter on the paper's model, torques in, pose measured",
    figures=FILTER_VIEWS,  # v̂, ω̂ ± 2σ, NIS and NEES (docs/design.md §Reports)
    plots=FILTER_VIEWS,
    params_type=EkfParams,
    params=params,
    rates=rates,
    uses_hat_tanh=lambda spec: True,
    transition=transition,
    needs=frozenset({"torques"}),
)
