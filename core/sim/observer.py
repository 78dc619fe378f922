"""The velocity observers: the immersion-and-invariance observer of Proposition 1, and the
choice between it and the finite-difference baseline (:mod:`.finite_difference`).

Both see only the measurements z_m, θ_m and the input u. Their states sit in the slots
v_I, ω_I, θ̂, r_v of the state vector (:mod:`.params`). A third observer is a module like
:mod:`.finite_difference`, a branch in :func:`estimate` and :func:`rates`, its kind and
gains in the spec (``spec/model.py``) and in :class:`~.params.Model`, and the fields it
cannot fill in ``signals.ABSENT_FIELDS``.

Proposition 1, eqs. (6)-(12) and (22), with φ(θ) = (cos θ, sin θ) and φ⊥(θ) = dφ/dθ =
(−sin θ, cos θ) (eq. 18's cancellation needs exactly dφ/dθ; the paper's "any orthogonal
vector" is a slip, docs/design.md §Slips):

    v̂ = v_I + a3·z_mᵀφ(θ̂),   ω̂ = ω_I + a1·θ_m                         (6), (11)
    θ̄ = θ̂ − θ_m,  r̄_v = r_v − 1,  k_a = λ5 + 1/2 + 2·a3·r̄_v·r_v
    θ̂̇ = ω̂ − k_a·θ̄                                                       (12)
    v̇_I = −a3·(φ⊥(θ̂)ᵀz_m)·θ̂̇ − a3·φ(θ̂)ᵀφ(θ_m)·v̂ + u1 − f̂_v(v̂)          (8)
    ω̇_I = −a1·ω̂ + u2 − f̂_ω(ω̂)                                          (10)
    ṙ_v = −(a3/4)·r̄_v + 2·a3·r_v·θ̄²                                       (22)

with the observer's friction belief f̂_v(v) = f̂v1·v + f̂v2·tanh(α̂1·v) (its Coulomb term
only when ``coulomb``), likewise f̂_ω. Eq. (8)'s cross term uses φ(θ_m), since the observer
cannot know θ. ``dynamic_scaling: false`` holds r_v = 1.
"""

from __future__ import annotations

from . import finite_difference
from ._jit import jit
from .params import RV, THH, VI, WI


@jit
def estimate(s, x_m, y_m, th_m, c_h, s_h, c_m, s_m, q):
    """v̂, ω̂ of the spec's observer; c_h, s_h = cos θ̂, sin θ̂ and c_m, s_m = cos θ_m, sin θ_m."""
    if q.fd:
        return finite_difference.estimate(s, x_m, y_m, th_m, c_m, s_m, q)
    return s[VI] + q.a3 * (x_m * c_h + y_m * s_h), s[WI] + q.a1 * th_m


@jit
def rates(s, x_m, y_m, th_m, c_h, s_h, c_m, s_m, v_hat, w_hat, tv_hat, tw_hat, u1, u2, q):
    """The rates of the observer's four states (v_I, ω_I, θ̂, r_v slots); tv_hat, tw_hat =
    tanh(α̂1·v̂), tanh(α̂2·ω̂) when the Coulomb term is on."""
    if q.fd:
        return finite_difference.rates(s, x_m, y_m, th_m, q)
    r_v = s[RV]
    th_bar = s[THH] - th_m
    r_bar = r_v - 1.0
    k_a = q.lambda5 + 0.5 + 2.0 * q.a3 * r_bar * r_v
    th_hat_dot = w_hat - k_a * th_bar
    f_v = q.ofv1 * v_hat
    f_w = q.ofw1 * w_hat
    if q.coulomb:
        f_v += q.ofv2 * tv_hat
        f_w += q.ofw2 * tw_hat
    phi_dot_phi_m = c_h * c_m + s_h * s_m
    dv_i = -q.a3 * (-s_h * x_m + c_h * y_m) * th_hat_dot - q.a3 * phi_dot_phi_m * v_hat
    dv_i += u1 - f_v
    dw_i = -q.a1 * w_hat + u2 - f_w
    if q.scaling:
        dr_v = -(q.a3 / 4.0) * r_bar + 2.0 * q.a3 * r_v * th_bar * th_bar
    else:
        dr_v = 0.0
    return dv_i, dw_i, th_hat_dot, dr_v
