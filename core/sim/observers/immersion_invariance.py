"""The paper's observer: the immersion-and-invariance observer of Proposition 1.

Eqs. (6)-(12) and (22), with φ(θ) = (cos θ, sin θ) and φ⊥(θ) = dφ/dθ = (−sin θ, cos θ)
(eq. 18's cancellation needs exactly dφ/dθ; the paper's "any orthogonal vector" is a slip,
docs/design.md §Slips):

    v̂ = v_I + a3·z_mᵀφ(θ̂),   ω̂ = ω_I + a1·θ_m                         (6), (11)
    θ̄ = θ̂ − θ_m,  r̄_v = r_v − 1,  k_a = λ5 + 1/2 + 2·a3·r̄_v·r_v        (12)
    θ̂̇ = ω̂ − k_a·θ̄                                                       (10)
    v̇_I = −a3·(φ⊥(θ̂)ᵀz_m)·θ̂̇ − a3·φ(θ̂)ᵀφ(θ_m)·v̂ + u1 − f̂_v(v̂)          (8)
    ω̇_I = −a1·ω̂ + u2 − f̂_ω(ω̂)                                           (9)
    ṙ_v = −(a3/4)·r̄_v + 2·a3·r_v·θ̄²                                       (22)

with the observer's friction belief f̂_v(v) = f̂v1·v + f̂v2·tanh(α̂1·v) (its Coulomb term
only when ``coulomb``), likewise f̂_ω. The observer sees z_m, θ_m, never z, θ: eq. (8)'s z
is z_m and its cross term uses φ(θ_m). ``dynamic_scaling: false`` holds r_v = 1.

States (v_I, ω_I, θ̂, r_v), from the spec's ``initial.v_I``, ``initial.omega_I``,
``initial.theta_hat`` and ``initial.r_v``. Logged beyond v̂, ω̂: θ̂, r_v, v_I, ω_I and the
errors θ̄ = θ̂ − θ, r̄_v, z_v = v̄/r_v and the Lyapunov function H_z of eq. (25) with the
plant's α1, α2.
"""

from __future__ import annotations

import math
from collections import namedtuple
from typing import Final, Literal

from pydantic import Field

from ...signals import ROW
from ...spec.fields import (
    Angle,
    FrictionBelief,
    InitialEstimate,
    ObserverSpec,
    belief_field,
    initial_estimate_field,
    num,
)
from ..numba_jit import jit
from .base import Knob, Observer

KIND: Final = "immersion-invariance"
VI, WI, THH, RV = range(4)  # the observer's state tuple


class ImmersionInvarianceSpec(ObserverSpec):
    """Proposition 1's observer, the paper's (the default when ``kind`` is not given)."""

    kind: Literal["immersion-invariance"] = Field(
        KIND, description="the paper's observer (Proposition 1)"
    )
    a1: float = num("a1, proportional gain of ω̂ = ω_I + a1·θ_m (eq. 11) [1/s]", gt=0)
    a3: float = num("a3, proportional gain of v̂ = v_I + a3·z_mᵀφ(θ̂) (eq. 11) [1/s]", gt=0)
    lambda5: float = num("λ5 of k_a (eq. 12), the paper's 'λ' [1/s]", gt=0)
    coulomb: bool = Field(True, description="false: drop the tanh terms from the observer only")
    dynamic_scaling: bool = Field(True, description="false: hold r_v = 1 (no eq. 22)")
    friction: FrictionBelief = belief_field()
    initial_estimate: InitialEstimate | None = initial_estimate_field()


ImmersionInvarianceParams = namedtuple(
    "ImmersionInvarianceParams",
    (
        "a1", "a3", "lambda5", "coulomb", "scaling",
        "ofv1", "ofv2", "ofw1", "ofw2",  # the friction belief (α̂ is the kernel's, for tanh)
        "alpha1", "alpha2",  # the plant's, for H_z (eq. 25)
    ),
)  # fmt: skip


def params(spec) -> ImmersionInvarianceParams:
    o, b, f = spec.observer, spec.observer_friction, spec.friction
    return ImmersionInvarianceParams(
        float(o.a1), float(o.a3), float(o.lambda5), bool(o.coulomb), bool(o.dynamic_scaling),
        float(b.fv1), float(b.fv2), float(b.fw1), float(b.fw2),
        float(f.alpha1), float(f.alpha2),
    )  # fmt: skip


def start(spec, first) -> tuple[float, ...]:
    """The spec's initial values; with ``dynamic_scaling: false`` r_v is 1 from the start.

    With ``observer.initial_estimate`` (v̂0, ω̂0), v_I and ω_I start where eq. (11) gives
    v̂(0) = v̂0 and ω̂(0) = ω̂0 at the first measurement (x_m, y_m, θ_m)(0):
    v_I(0) = v̂0 − a3·z_m(0)ᵀφ(θ̂(0)), ω_I(0) = ω̂0 − a1·θ_m(0); ``initial.v_I`` and
    ``initial.omega_I`` are then not used."""
    i, o = spec.initial, spec.observer
    r_v = i.r_v if o.dynamic_scaling else 1.0
    v_i, w_i, th_hat = float(i.v_I), float(i.omega_I), float(i.theta_hat)
    if o.initial_estimate is not None:
        x_m, y_m, th_m = (float(value) for value in first)
        v_i = o.initial_estimate.v - o.a3 * (x_m * math.cos(th_hat) + y_m * math.sin(th_hat))
        w_i = o.initial_estimate.omega - o.a1 * th_m
    return (v_i, w_i, th_hat, float(r_v))


@jit
def prepare(p, o):
    """cos θ̂, sin θ̂."""
    return math.cos(o[THH]), math.sin(o[THH])


@jit
def estimate(p, o, aux, m):
    """v̂ = v_I + a3·z_mᵀφ(θ̂), ω̂ = ω_I + a1·θ_m (eqs. 6, 11)."""
    x_m, y_m, th_m = m[0], m[1], m[2]
    c_h, s_h = aux
    return o[VI] + p.a3 * (x_m * c_h + y_m * s_h), o[WI] + p.a1 * th_m


@jit
def rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2):
    """v̇_I, ω̇_I, θ̂̇, ṙ_v of eqs. (8), (9), (10), (22); tv_hat, tw_hat = tanh(α̂1·v̂),
    tanh(α̂2·ω̂) when the Coulomb term is on."""
    x_m, y_m, th_m, c_m, s_m = m
    c_h, s_h = aux
    r_v = o[RV]
    th_bar = o[THH] - th_m
    r_bar = r_v - 1.0
    k_a = p.lambda5 + 0.5 + 2.0 * p.a3 * r_bar * r_v
    th_hat_dot = w_hat - k_a * th_bar
    f_v = p.ofv1 * v_hat
    f_w = p.ofw1 * w_hat
    if p.coulomb:
        f_v += p.ofv2 * tv_hat
        f_w += p.ofw2 * tw_hat
    phi_dot_phi_m = c_h * c_m + s_h * s_m
    dv_i = -p.a3 * (-s_h * x_m + c_h * y_m) * th_hat_dot - p.a3 * phi_dot_phi_m * v_hat
    dv_i += u1 - f_v
    dw_i = -p.a1 * w_hat + u2 - f_w
    if p.scaling:
        dr_v = -(p.a3 / 4.0) * r_bar + 2.0 * p.a3 * r_v * th_bar * th_bar
    else:
        dr_v = 0.0
    return dv_i, dw_i, th_hat_dot, dr_v


@jit
def log(p, o, aux, m, v_hat, w_hat, truth, row):
    """θ̂, r_v, v_I, ω_I, the errors against the truth and H_z (eq. 25); the 3D view's
    estimated pose is (x_m, y_m, θ̂)."""
    v_i, w_i, th_h, r_v = o
    v_bar = v_hat - truth[3]
    w_bar = w_hat - truth[4]
    th_bar = th_h - truth[2]
    r_bar = r_v - 1.0
    z_v = v_bar / r_v
    row[ROW.theta_hat] = th_h
    row[ROW.r_v] = r_v
    row[ROW.v_I] = v_i
    row[ROW.omega_I] = w_i
    row[ROW.theta_bar] = th_bar
    row[ROW.r_v_bar] = r_bar
    row[ROW.z_v] = z_v
    row[ROW.H_z] = 0.5 * (p.alpha2 * w_bar**2 + p.alpha1 * z_v**2 + th_bar**2 + r_bar**2)
    row[ROW.theta_est] = th_h


OBSERVER = Observer(
    tunable=(Knob(("observer.a1",), 0.05, 200.0), Knob(("observer.a3",), 0.05, 200.0)),
    kind=KIND,
    colour="#0072B2",  # Okabe-Ito
    label="the paper's I&I observer",
    paper=True,  # eq. (13)'s fitted bound, H_z and the paper's slips are its own
    spec=ImmersionInvarianceSpec,
    summary="the paper's immersion-and-invariance observer (Proposition 1)",
    states=("v_I", "omega_I", "theta_hat", "r_v"),
    initial={
        "v_I": (float, num("v_I(0), the I&I observer's integral state [m/s]")),
        "omega_I": (float, num("ω_I(0), the I&I observer's integral state [rad/s]")),
        "theta_hat": (Angle, num("θ̂(0), the I&I observer's heading [rad]")),
        "r_v": (float, num("r_v(0), dynamic scaling; eq. 22 needs r_v(0) > 1 [1]", gt=1)),
    },
    fields=frozenset({"theta_hat", "r_v", "v_I", "omega_I", "theta_bar", "r_v_bar", "z_v", "H_z"}),
    params_type=ImmersionInvarianceParams,
    params=params,
    start=start,
    prepare=prepare,
    estimate=estimate,
    rates=rates,
    log=log,
    uses_hat_tanh=lambda spec: bool(spec.observer.coulomb),
    heading_near=lambda spec: float(spec.initial.theta_hat),
    needs=frozenset({"torques", "pose"}),
)
