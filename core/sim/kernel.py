"""The integration kernel: the right-hand side of the nine states, RK4 steps, and log rows.

A stage evaluates, from the state s and the held noise row n: the measurement
(:mod:`.plant`), the observer's v̂, ω̂ (:mod:`.observer`), the control u
(:mod:`.controller`), then the plant's rates (eqs. 3-4) and the observer's. Measurements are
continuous (docs/design.md §Measurements): z_m = z + n, θ_m = θ + n with n held over every
step (steps land on the draw instants), so ż_m = ż within a step and the noise-free run is
exactly the paper's continuous-time system.

What a step shares between its evaluations, without changing the arithmetic beyond rounding:

- the state is a 9-tuple and every stage returns one, so nothing is allocated per step;
- cos, sin of θ and θ̂ are computed once a stage (:func:`trig`), and cos θ_m, sin θ_m from
  them by the angle sum with cos n_θ, sin n_θ, computed once per noise draw (exact when
  n_θ = 0);
- each tanh(α̂·v̂), tanh(α̂·ω̂) is computed once a stage, for the observer's Coulomb terms and
  output-feedback's compensation (:func:`~.controller.hat_tanh`);
- a tick's log row takes z_m, θ_m, v̂, ω̂ and u from the first RK4 stage of the step that
  follows it (``seen`` of :func:`stage_at`), rather than evaluating them again.
"""

from __future__ import annotations

import math

from ..signals import N_COLUMNS, ROW
from . import controller, observer, plant, rk4
from ._jit import jit, jit_inline
from .params import N_STATE, TH, THH

# A state entry beyond this (or NaN/inf) stops the run as diverged. 1e9 is far beyond any
# physical value of the paper's robot (metres, rad, m/s, rad/s) yet far below overflow.
DIVERGENCE_BOUND = 1e9


@jit
def trig(s, q):
    """cos θ, sin θ, cos θ̂, sin θ̂ of the state s; θ̂'s are 0 for finite-difference (the
    slot holds q_θ)."""
    c_th, s_th = math.cos(s[TH]), math.sin(s[TH])
    if q.fd:
        return c_th, s_th, 0.0, 0.0
    return c_th, s_th, math.cos(s[THH]), math.sin(s[THH])


@jit_inline
def stage_at(t, s, cs, n, c_n, s_n, q):
    """ṡ for the nine states, as a tuple, and what a log row takes from the same evaluation,
    ``seen`` = (x_m, y_m, θ_m, v̂, ω̂, u1, u2).

    cs = :func:`trig` (s); n is the held noise row and c_n, s_n = cos n_θ, sin n_θ, so
    cos θ_m, sin θ_m come by the angle sum (exact when n_θ = 0). u is the same whether or
    not tanh(α̂·v̂) was needed: the controller reads it only for output-feedback's friction
    compensation, and then ``tanh_rhs`` holds.
    """
    v, w = s[3], s[4]
    c_th, s_th, c_h, s_h = cs
    c_m = c_th * c_n - s_th * s_n
    s_m = s_th * c_n + c_th * s_n
    x_m, y_m, th_m = plant.measure(s, n)
    v_hat, w_hat = observer.estimate(s, x_m, y_m, th_m, c_h, s_h, c_m, s_m, q)
    tv_hat, tw_hat = controller.hat_tanh(v_hat, w_hat, q.tanh_rhs, q)
    u1, u2 = controller.control(t, s, x_m, y_m, th_m, c_m, s_m, v_hat, w_hat, tv_hat, tw_hat, q)
    dx, dy, dth, dv, dw = plant.plant_rates(c_th, s_th, v, w, u1, u2, q)
    dv_i, dw_i, dth_h, dr_v = observer.rates(
        s, x_m, y_m, th_m, c_h, s_h, c_m, s_m, v_hat, w_hat, tv_hat, tw_hat, u1, u2, q
    )
    derivative = (dx, dy, dth, dv, dw, dv_i, dw_i, dth_h, dr_v)
    return derivative, (x_m, y_m, th_m, v_hat, w_hat, u1, u2)


@jit_inline
def stage(t, s, n, c_n, s_n, q):
    """:func:`stage_at` with the cos, sin of θ and θ̂ computed here."""
    return stage_at(t, s, trig(s, q), n, c_n, s_n, q)


@jit_inline
def rhs(t, s, n, c_n, s_n, q):
    """ṡ alone (see :func:`stage_at`)."""
    return stage(t, s, n, c_n, s_n, q)[0]


@jit_inline
def rhs_at(t, s, cs, n, c_n, s_n, q):
    """ṡ alone, with cs = :func:`trig` (s) given."""
    return stage_at(t, s, cs, n, c_n, s_n, q)[0]


@jit_inline
def rk4_step(t, dt, s, n, c_n, s_n, q):
    """One classic RK4 step of length dt from time t, the noise held; returns s(t + dt)."""
    cs = trig(s, q)
    return rk4_from(t, dt, s, rhs_at(t, s, cs, n, c_n, s_n, q), n, c_n, s_n, q)


@jit_inline
def rk4_from(t, dt, s, k1, n, c_n, s_n, q):
    """The RK4 step of :func:`rk4_step` with its first stage k1 = ṡ(t, s) given (a log tick
    shares it with its row)."""
    h = 0.5 * dt
    k2 = rhs(t + h, rk4.axpy(s, h, k1), n, c_n, s_n, q)
    k3 = rhs(t + h, rk4.axpy(s, h, k2), n, c_n, s_n, q)
    k4 = rhs(t + dt, rk4.axpy(s, dt, k3), n, c_n, s_n, q)
    return rk4.combine(s, dt, k1, k2, k3, k4)


@jit
def write_row(t, s, n, seen, q, out, i):
    """Log row ``out[i]`` (the columns of ``signals.COLUMNS``, by name) from the state at time
    t and ``seen`` of :func:`stage_at` there.

    The errors are against the true state; H_z is eq. (25) with the plant's α1, α2. For
    finite-difference the observer-only columns hold what their slots hold (theta_hat is
    q_θ, v_I and omega_I are q_x, q_y, r_v is 1) and the errors built on them follow; the
    writer leaves those fields out (``signals.absent_fields``).
    """
    x, y, th, v, w, v_i, w_i, th_h, r_v = s
    x_m, y_m, th_m, v_hat, w_hat, u1, u2 = seen
    v_bar = v_hat - v
    w_bar = w_hat - w
    th_bar = th_h - th
    r_bar = r_v - 1.0
    z_v = v_bar / r_v
    tau1, tau2 = plant.torques(u1, u2, q)
    row = out[i]
    row[ROW.t] = t
    row[ROW.x] = x
    row[ROW.y] = y
    row[ROW.theta] = th
    row[ROW.v] = v
    row[ROW.omega] = w
    row[ROW.x_m] = x_m
    row[ROW.y_m] = y_m
    row[ROW.theta_m] = th_m
    row[ROW.noise_x] = n[0]
    row[ROW.noise_y] = n[1]
    row[ROW.noise_theta] = n[2]
    row[ROW.v_hat] = v_hat
    row[ROW.omega_hat] = w_hat
    row[ROW.theta_hat] = th_h
    row[ROW.r_v] = r_v
    row[ROW.v_I] = v_i
    row[ROW.omega_I] = w_i
    row[ROW.v_bar] = v_bar
    row[ROW.omega_bar] = w_bar
    row[ROW.theta_bar] = th_bar
    row[ROW.r_v_bar] = r_bar
    row[ROW.z_v] = z_v
    row[ROW.H_z] = 0.5 * (q.alpha2 * w_bar**2 + q.alpha1 * z_v**2 + th_bar**2 + r_bar**2)
    row[ROW.u1] = u1
    row[ROW.u2] = u2
    row[ROW.tau1] = tau1
    row[ROW.tau2] = tau2
    row[ROW.x_err] = x - q.x_d
    row[ROW.y_err] = y - q.y_d
    row[ROW.theta_err] = th - q.theta_d


@jit
def _healthy(s, out, i):
    """Every state entry within ±DIVERGENCE_BOUND and every output of row i finite.

    The outputs are tested all at once: Σ 0·out[i, j] is 0 if all are finite and NaN if one
    is not (0·±inf = NaN), and the sum has no branch to stop LLVM from vectorising it."""
    for j in range(N_STATE):
        if not abs(s[j]) <= DIVERGENCE_BOUND:  # also catches NaN
            return False
    zero = 0.0
    for j in range(N_COLUMNS):
        zero += 0.0 * out[i, j]
    return zero == 0.0


@jit
def _store(s, state):
    """Write the 9-tuple ``state`` back into the array ``s``."""
    for j in range(N_STATE):
        s[j] = state[j]


@jit
def run_ticks(s, k0, n_ticks, steps_per_tick, last_step, dt_ns, q, noise, steps_per_draw, j0, out):
    """Record ``n_ticks`` log rows into ``out``, integrating ``steps_per_tick`` steps after each.

    ``q`` is the run's :class:`~.params.Model`. ``k0`` is the global step index of the first
    tick and ``last_step`` the run's final step (no integration past it). Time is kept as
    whole nanoseconds, t_k = k·dt_ns / 1e9, so the logged ``t`` is the correctly rounded
    decimal time (0.0003, not 0.00030000000000000003). Step k holds noise row
    ``noise[k // steps_per_draw - j0]``.

    Returns the number of rows recorded; fewer than ``n_ticks`` means the state diverged
    (non-finite or beyond ``DIVERGENCE_BOUND``). ``s`` holds the state reached in every case.
    """
    dt = dt_ns / 1e9
    state = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8])
    for i in range(n_ticks):
        k = k0 + i * steps_per_tick
        j = k // steps_per_draw - j0
        n = (noise[j, 0], noise[j, 1], noise[j, 2])
        c_n, s_n = math.cos(n[2]), math.sin(n[2])
        t_k = k * dt_ns / 1e9
        cs = trig(state, q)
        k1, seen = stage_at(t_k, state, cs, n, c_n, s_n, q)  # the row and the first RK4 stage
        write_row(t_k, state, n, seen, q, out, i)
        if not _healthy(state, out, i):
            _store(s, state)
            return i
        if k >= last_step:
            _store(s, state)
            return i + 1
        state = rk4_from(t_k, dt, state, k1, n, c_n, s_n, q)  # step k: draw j holds
        for step in range(k + 1, k + steps_per_tick):
            j_step = step // steps_per_draw - j0
            if j_step != j:  # a new noise draw
                j = j_step
                n = (noise[j, 0], noise[j, 1], noise[j, 2])
                c_n, s_n = math.cos(n[2]), math.sin(n[2])
            state = rk4_step(step * dt_ns / 1e9, dt, state, n, c_n, s_n, q)
    _store(s, state)
    return n_ticks
