"""The controllers: the position feedback of section IV-A, the regulators of eqs. (29)-(30) and
the open-loop excitation.

    position-feedback (IV-A): u1 = −kx·φ(θ_m)ᵀz_m,  u2 = −kc·θ_m
    output-feedback (eq. 30) with v̂, ω̂, state-feedback (eq. 29) with the true v, ω:
      u1 = −p_v·φ(θ_m)ᵀz̃ − d_v·v + [fv1·v + fv2·tanh(α1·v)]
      u2 = −p_ω·θ̃ − d_ω·ω + K_I·f(t)·φ⊥(θ_m)ᵀz̃ + [fω1·ω + fω2·tanh(α2·ω)]

with z̃ = z_m − z_d, θ̃ = θ_m − θ_d, f(t) = A·sin(ω_e·t + φ), and the bracketed friction
compensation (``friction_compensation``) taken from the observer's friction belief, with
both its terms whatever ``observer.coulomb`` says (docs/design.md §Decisions).

    excitation (open loop): u1 = Σ A1·sin(2π·k·f0·t + φ_k), k odd;
                            u2 = Σ A2·sin(2π·k·f0·t + φ_k), k ≡ 2 mod 4

evaluated at the time t of each RK4 stage from ``q.lines`` (:mod:`.multisine`).
"""

from __future__ import annotations

import math

from .numba_jit import jit
from .params import EXCITATION, POSITION_FEEDBACK, STATE_FEEDBACK, V, W


@jit
def hat_tanh(v_hat, w_hat, needed, q):
    """math.tanh(α̂1·v̂), math.tanh(α̂2·ω̂) if ``needed`` (``q.tanh_rhs``), else 0, 0: computed once a
    stage for the observer's Coulomb terms and output-feedback's compensation alike."""
    if needed:
        return math.tanh(q.oalpha1 * v_hat), math.tanh(q.oalpha2 * w_hat)
    return 0.0, 0.0


@jit
def multisine(t, lines, n_u1):
    """u1, u2 of the excitation at time t: the sums of a·sin(w·t + φ) over the rows (w, a, φ)
    of ``lines``, the first ``n_u1`` u1's, the others u2's."""
    u1 = 0.0
    u2 = 0.0
    for i in range(n_u1):
        u1 += lines[i, 1] * math.sin(lines[i, 0] * t + lines[i, 2])
    for i in range(n_u1, lines.shape[0]):
        u2 += lines[i, 1] * math.sin(lines[i, 0] * t + lines[i, 2])
    return u1, u2


@jit
def control(t, s, x_m, y_m, th_m, c_m, s_m, v_hat, w_hat, tv_hat, tw_hat, q):
    """u = (u1, u2) of the spec's controller; c_m, s_m = cos θ_m, sin θ_m and tv_hat, tw_hat
    = :func:`hat_tanh` (v̂, ω̂)."""
    if q.ctrl_kind == POSITION_FEEDBACK:
        return -q.kx * (c_m * x_m + s_m * y_m), -q.kc * th_m
    if q.ctrl_kind == EXCITATION:
        return multisine(t, q.lines, q.n_u1)
    if q.ctrl_kind == STATE_FEEDBACK:
        v_c = s[V]
        w_c = s[W]
    else:
        v_c = v_hat
        w_c = w_hat
    ex = x_m - q.x_d
    ey = y_m - q.y_d
    f_t = q.exc_a * math.sin(q.exc_w * t + q.exc_phi)
    u1 = -q.p_v * (c_m * ex + s_m * ey) - q.d_v * v_c
    u2 = -q.p_w * (th_m - q.theta_d) - q.d_w * w_c + q.k_i * f_t * (-s_m * ex + c_m * ey)
    if q.fric_comp:
        if q.ctrl_kind == STATE_FEEDBACK:
            tv_hat = math.tanh(q.oalpha1 * v_c)  # tanh of the true v, ω
            tw_hat = math.tanh(q.oalpha2 * w_c)
        u1 += q.ofv1 * v_c + q.ofv2 * tv_hat
        u2 += q.ofw1 * w_c + q.ofw2 * tw_hat
    return u1, u2
