"""The robot: the differential-drive kinematics and dynamics with friction, eqs. (3)-(4), the
measurement of its pose, and the wheel torques τ = B⁻¹·M·u of eq. (2)."""

from __future__ import annotations

import math

from .numba_jit import jit
from .params import TH, X, Y


@jit
def measured_pose(s, n):
    """z_m = z + n_z, θ_m = θ + n_θ: the pose with the held noise row n added."""
    return s[X] + n[0], s[Y] + n[1], s[TH] + n[2]


@jit
def plant_rates(c_th, s_th, v, w, u1, u2, q):
    """ẋ, ẏ, θ̇, v̇, ω̇ of eqs. (3)-(4), with c_th, s_th = cos θ, sin θ:

    ẋ = cos θ·v,  ẏ = sin θ·v,  θ̇ = ω,
    v̇ = u1 − fv1·v − fv2·tanh(α1·v),  ω̇ = u2 − fω1·ω − fω2·tanh(α2·ω).
    """
    dv = u1 - q.fv1 * v - q.fv2 * math.tanh(q.alpha1 * v)
    dw = u2 - q.fw1 * w - q.fw2 * math.tanh(q.alpha2 * w)
    return c_th * v, s_th * v, w, dv, dw


@jit
def torques(u1, u2, q):
    """τ1 (right wheel), τ2 (left) = B⁻¹·M·u with M = diag(m, I) and
    B = (1/r)·[[1, 1], [2R, −2R]] (eq. 2)."""
    half_m_u1 = 0.5 * q.mass * u1
    i_u2 = q.inertia * u2 / (4.0 * q.half_axle)
    return q.wheel_r * (half_m_u1 + i_u2), q.wheel_r * (half_m_u1 - i_u2)
