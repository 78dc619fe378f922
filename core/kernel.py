"""The integration kernel: plant (eqs. 3–4), observer (Proposition 1, eqs. 6–12 and 22),
controllers (section IV-A, eqs. 29–30) and a fixed-step classic RK4.

One source, two builds: imported normally every function is compiled with
``numba.njit(cache=True)``; :func:`diffobs.core.kernels.plain_kernel` executes this same file
again with ``_PLAIN = True`` so the functions stay plain Python. Tests compare the two.

Measurements are continuous (DESIGN §2): z_m = z + n, θ_m = θ + n with the noise n held
constant over every step (steps land on the draw instants), so ż_m = ż within a step and
the noise-free run is exactly the paper's continuous-time system.

``observer.kind: finite-difference`` swaps the observer for the practitioner's baseline: each
measured signal m ∈ {x_m, y_m, θ_m} goes through a first-order low-pass, q̇ = ω_c·(m − q),
whose output ω_c·(m − q) is the derivative estimate ṁ̂; then v̂ = φ(θ_m)ᵀ(ẋ̂, ẏ̂) and
ω̂ = θ̇̂_m. Its filter states sit in the v_I, ω_I, θ̂ slots (q_x, q_y, q_θ) and r_v stays 1.
"""

from __future__ import annotations

import math

import numpy as np

from .params import (  # packed (ruff I001 off for this file): the kernel uses them all
    A1, A3, ALPHA1, ALPHA2, COULOMB, CTRL_KIND, DV, DW, EXC_A, EXC_PHI, EXC_W,
    FINITE_DIFFERENCE, FRIC_COMP, FV1, FV2, FW1, FW2, HALF_AXLE, INERTIA, KC, KI, KX, LAMBDA5,
    MASS, N_STATE, OALPHA1, OALPHA2, OBS_KIND, OFV1, OFV2, OFW1, OFW2, POSITION_FEEDBACK, PV,
    PW, RV, SCALING, STATE_FEEDBACK, TH, THD, THH, VI, W_C, WHEEL_R, WI, XD, YD, V, W, X, Y,
)  # fmt: skip
from .signals import N_COLUMNS

_PLAIN = globals().get("_PLAIN", False)  # set by kernels.plain_kernel before this file runs

if _PLAIN:

    def jit(function):
        return function

else:
    from numba import njit

    jit = njit(cache=True)

# A state entry beyond this (or NaN/inf) stops the run as diverged. 1e9 is far beyond any
# physical value of the paper's robot (metres, rad, m/s, rad/s) yet far below overflow.
DIVERGENCE_BOUND = 1e9


@jit
def measure(s, nz, p):
    """z_m, θ_m and the estimates v̂ = v_I + a3·z_mᵀφ(θ̂), ω̂ = ω_I + a1·θ_m (eqs. 6, 11).

    finite-difference: v̂ = φ(θ_m)ᵀ·ω_c·(z_m − q_z), ω̂ = ω_c·(θ_m − q_θ).
    """
    x_m = s[X] + nz[0]
    y_m = s[Y] + nz[1]
    th_m = s[TH] + nz[2]
    if p[OBS_KIND] == FINITE_DIFFERENCE:
        dx_m = p[W_C] * (x_m - s[VI])
        dy_m = p[W_C] * (y_m - s[WI])
        v_hat = math.cos(th_m) * dx_m + math.sin(th_m) * dy_m
        w_hat = p[W_C] * (th_m - s[THH])
        return x_m, y_m, th_m, v_hat, w_hat
    v_hat = s[VI] + p[A3] * (x_m * math.cos(s[THH]) + y_m * math.sin(s[THH]))
    w_hat = s[WI] + p[A1] * th_m
    return x_m, y_m, th_m, v_hat, w_hat


@jit
def control(t, s, x_m, y_m, th_m, v_hat, w_hat, p):
    """u = (u1, u2) of the spec's controller.

    position-feedback (IV-A): u1 = −kx·φ(θ_m)ᵀz_m, u2 = −kc·θ_m.
    output-feedback (eq. 30) with v̂, ω̂; state-feedback (eq. 29) with the true v, ω:
      u1 = −p_v·φ(θ_m)ᵀz̃ − d_v·v + [fv1·v + fv2·tanh(α1·v)]
      u2 = −p_ω·θ̃ − d_ω·ω + K_I·f(t)·φ⊥(θ_m)ᵀz̃ + [fω1·ω + fω2·tanh(α2·ω)]
    with z̃ = z_m − z_d, θ̃ = θ_m − θ_d, f(t) = A·sin(ω_e·t + φ) and the bracketed friction
    compensation taken from the observer's friction belief.
    """
    c_m = math.cos(th_m)
    s_m = math.sin(th_m)
    if p[CTRL_KIND] == POSITION_FEEDBACK:
        return -p[KX] * (c_m * x_m + s_m * y_m), -p[KC] * th_m
    if p[CTRL_KIND] == STATE_FEEDBACK:
        v_c = s[V]
        w_c = s[W]
    else:
        v_c = v_hat
        w_c = w_hat
    ex = x_m - p[XD]
    ey = y_m - p[YD]
    f_t = p[EXC_A] * math.sin(p[EXC_W] * t + p[EXC_PHI])
    u1 = -p[PV] * (c_m * ex + s_m * ey) - p[DV] * v_c
    u2 = -p[PW] * (th_m - p[THD]) - p[DW] * w_c + p[KI] * f_t * (-s_m * ex + c_m * ey)
    if p[FRIC_COMP] != 0.0:
        u1 += p[OFV1] * v_c + p[OFV2] * math.tanh(p[OALPHA1] * v_c)
        u2 += p[OFW1] * w_c + p[OFW2] * math.tanh(p[OALPHA2] * w_c)
    return u1, u2


@jit
def rhs(t, s, nz, p, ds):
    """ds = ṡ for the nine states x, y, θ, v, ω, v_I, ω_I, θ̂, r_v (q_x, q_y, q_θ, 1 for
    finite-difference)."""
    x_m, y_m, th_m, v_hat, w_hat = measure(s, nz, p)
    u1, u2 = control(t, s, x_m, y_m, th_m, v_hat, w_hat, p)
    v = s[V]
    w = s[W]
    # Plant, eqs. (3)-(4).
    ds[X] = math.cos(s[TH]) * v
    ds[Y] = math.sin(s[TH]) * v
    ds[TH] = w
    ds[V] = u1 - p[FV1] * v - p[FV2] * math.tanh(p[ALPHA1] * v)
    ds[W] = u2 - p[FW1] * w - p[FW2] * math.tanh(p[ALPHA2] * w)
    if p[OBS_KIND] == FINITE_DIFFERENCE:
        # The low-pass of each measured signal, q̇ = ω_c·(m − q); r_v is held at 1.
        ds[VI] = p[W_C] * (x_m - s[VI])
        ds[WI] = p[W_C] * (y_m - s[WI])
        ds[THH] = p[W_C] * (th_m - s[THH])
        ds[RV] = 0.0
        return
    # Observer, eqs. (8)-(10), (12), (22), fed only z_m, θ_m. φ⊥ is exactly dφ/dθ (eq. 18
    # needs it; the paper's "any orthogonal vector" is a slip).
    c_h = math.cos(s[THH])
    s_h = math.sin(s[THH])
    th_bar = s[THH] - th_m
    r_v = s[RV]
    r_bar = r_v - 1.0
    k_a = p[LAMBDA5] + 0.5 + 2.0 * p[A3] * r_bar * r_v
    th_hat_dot = w_hat - k_a * th_bar
    f_v = p[OFV1] * v_hat
    f_w = p[OFW1] * w_hat
    if p[COULOMB] != 0.0:
        f_v += p[OFV2] * math.tanh(p[OALPHA1] * v_hat)
        f_w += p[OFW2] * math.tanh(p[OALPHA2] * w_hat)
    phi_dot_phi_m = c_h * math.cos(th_m) + s_h * math.sin(th_m)
    ds[VI] = -p[A3] * (-s_h * x_m + c_h * y_m) * th_hat_dot - p[A3] * phi_dot_phi_m * v_hat
    ds[VI] += u1 - f_v
    ds[WI] = -p[A1] * w_hat + u2 - f_w
    ds[THH] = th_hat_dot
    if p[SCALING] != 0.0:
        ds[RV] = -(p[A3] / 4.0) * r_bar + 2.0 * p[A3] * r_v * th_bar * th_bar
    else:
        ds[RV] = 0.0


@jit
def outputs(t, s, nz, p, row):
    """Fill one log row (``signals.COLUMNS`` order) from the state at time t.

    For finite-difference the observer-only columns hold what their slots hold (theta_hat
    is q_θ, v_I and omega_I are q_x, q_y, r_v is 1) and the errors built on them follow.
    """
    x_m, y_m, th_m, v_hat, w_hat = measure(s, nz, p)
    u1, u2 = control(t, s, x_m, y_m, th_m, v_hat, w_hat, p)
    v_bar = v_hat - s[V]
    w_bar = w_hat - s[W]
    th_bar = s[THH] - s[TH]
    r_bar = s[RV] - 1.0
    z_v = v_bar / s[RV]
    # τ = B⁻¹·M·u with B = (1/r)[[1, 1], [2R, −2R]] (eq. 2).
    half_m_u1 = 0.5 * p[MASS] * u1
    i_u2 = p[INERTIA] * u2 / (4.0 * p[HALF_AXLE])
    row[0] = t
    row[1] = s[X]
    row[2] = s[Y]
    row[3] = s[TH]
    row[4] = s[V]
    row[5] = s[W]
    row[6] = x_m
    row[7] = y_m
    row[8] = th_m
    row[9] = nz[0]
    row[10] = nz[1]
    row[11] = nz[2]
    row[12] = v_hat
    row[13] = w_hat
    row[14] = s[THH]
    row[15] = s[RV]
    row[16] = s[VI]
    row[17] = s[WI]
    row[18] = v_bar
    row[19] = w_bar
    row[20] = th_bar
    row[21] = r_bar
    row[22] = z_v
    # Eq. (25), with the plant's α1, α2.
    row[23] = 0.5 * (p[ALPHA2] * w_bar**2 + p[ALPHA1] * z_v**2 + th_bar**2 + r_bar**2)
    row[24] = u1
    row[25] = u2
    row[26] = p[WHEEL_R] * (half_m_u1 + i_u2)
    row[27] = p[WHEEL_R] * (half_m_u1 - i_u2)
    row[28] = s[X] - p[XD]
    row[29] = s[Y] - p[YD]
    row[30] = s[TH] - p[THD]


@jit
def rk4_step(t, dt, s, nz, p, k1, k2, k3, k4, tmp):
    """One classic RK4 step of length dt from time t, in place; the noise is held."""
    rhs(t, s, nz, p, k1)
    for i in range(N_STATE):
        tmp[i] = s[i] + 0.5 * dt * k1[i]
    rhs(t + 0.5 * dt, tmp, nz, p, k2)
    for i in range(N_STATE):
        tmp[i] = s[i] + 0.5 * dt * k2[i]
    rhs(t + 0.5 * dt, tmp, nz, p, k3)
    for i in range(N_STATE):
        tmp[i] = s[i] + dt * k3[i]
    rhs(t + dt, tmp, nz, p, k4)
    for i in range(N_STATE):
        s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@jit
def _healthy(s, row):
    for i in range(N_STATE):
        if not abs(s[i]) <= DIVERGENCE_BOUND:  # also catches NaN
            return False
    for i in range(N_COLUMNS):
        if not math.isfinite(row[i]):
            return False
    return True


@jit
def run_ticks(s, k0, n_ticks, steps_per_tick, last_step, dt_ns, p, noise, steps_per_draw, j0, out):
    """Record ``n_ticks`` log rows into ``out``, integrating ``steps_per_tick`` steps after each.

    ``k0`` is the global step index of the first tick and ``last_step`` the run's final step
    (no integration past it). Time is kept as whole nanoseconds, t_k = k·dt_ns / 1e9, so the
    logged ``t`` is the correctly rounded decimal time (0.0003, not 0.00030000000000000003).
    Step k holds noise row ``noise[k // steps_per_draw - j0]``.
    Returns the number of rows recorded; fewer than ``n_ticks`` means the state diverged
    (non-finite or beyond ``DIVERGENCE_BOUND``) and ``s`` holds the offending state.
    """
    k1 = np.empty(N_STATE)
    k2 = np.empty(N_STATE)
    k3 = np.empty(N_STATE)
    k4 = np.empty(N_STATE)
    tmp = np.empty(N_STATE)
    dt = dt_ns / 1e9
    for i in range(n_ticks):
        k = k0 + i * steps_per_tick
        outputs(k * dt_ns / 1e9, s, noise[k // steps_per_draw - j0], p, out[i])
        if not _healthy(s, out[i]):
            return i
        if k >= last_step:
            return i + 1
        for m in range(steps_per_tick):
            step = k + m
            nz = noise[step // steps_per_draw - j0]
            rk4_step(step * dt_ns / 1e9, dt, s, nz, p, k1, k2, k3, k4, tmp)
    return n_ticks
