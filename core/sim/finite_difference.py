"""The practitioner's baseline: velocities from low-pass-filtered derivatives of the pose.

Each measured signal m ∈ {x_m, y_m, θ_m} goes through a first-order low-pass
q̇ = ω_c·(m − q), whose output ω_c·(m − q) is the derivative estimate ṁ̂ (ω_c = 2π·cutoff_hz);
then v̂ = φ(θ_m)ᵀ(ẋ̂, ẏ̂) and ω̂ = θ̇̂_m. The filter states q_x, q_y, q_θ sit in the v_I, ω_I,
θ̂ slots, and r_v stays 1; they start at the first measurement, so ṁ̂(0) = 0.
"""

from __future__ import annotations

from ._jit import jit
from .params import THH, VI, WI


@jit
def estimate(s, x_m, y_m, th_m, c_m, s_m, q):
    """v̂ = φ(θ_m)ᵀ·ω_c·(z_m − q_z), ω̂ = ω_c·(θ_m − q_θ)."""
    dx_m = q.w_c * (x_m - s[VI])
    dy_m = q.w_c * (y_m - s[WI])
    return c_m * dx_m + s_m * dy_m, q.w_c * (th_m - s[THH])


@jit
def rates(s, x_m, y_m, th_m, q):
    """q̇ = ω_c·(m − q) for q_x, q_y, q_θ; 0 for the held r_v = 1."""
    return q.w_c * (x_m - s[VI]), q.w_c * (y_m - s[WI]), q.w_c * (th_m - s[THH]), 0.0
