"""The observer alone, over recorded samples: Proposition 1 (or the finite-difference
baseline) driven by a logged pose and logged inputs instead of the simulated plant
(``diffobs estimate``, docs/design.md §Estimate).

Each input is held at its latest sample (zero-order hold): the pose z_m, θ_m and the input
u = M⁻¹·B·τ change only at their own sample instants, as they do for an observer running on
the robot. Between the output's log ticks the observer states are integrated with the spec's
RK4 step, each step ending early at any sample instant that falls inside it, so that every
step sees constant inputs and keeps RK4's fourth order against the exact solution of the
held-input system (tests/core/sim/test_offline.py).

Times are whole nanoseconds from the estimate's origin. The state keeps the simulation's
nine slots (:mod:`.params`); the plant's five stay 0, so the RK4 tableau (:mod:`.rk4`) and
the observer's equations (:mod:`.observer`) are the simulation's own.
"""

from __future__ import annotations

import math

from ..signals import ROW
from . import controller, observer, rk4
from ._jit import jit, jit_inline
from .kernel import DIVERGENCE_BOUND
from .params import N_STATE, RV, THH, VI, WI


@jit_inline
def held_rhs(s, x_m, y_m, th_m, c_m, s_m, u1, u2, q):
    """ṡ of the observer's states for held measurements and input; also v̂, ω̂ there."""
    if q.fd:
        c_h, s_h = 0.0, 0.0
    else:
        c_h, s_h = math.cos(s[THH]), math.sin(s[THH])
    v_hat, w_hat = observer.estimate(s, x_m, y_m, th_m, c_h, s_h, c_m, s_m, q)
    tv_hat, tw_hat = controller.hat_tanh(v_hat, w_hat, q.tanh_rhs, q)
    dv_i, dw_i, dth_h, dr_v = observer.rates(
        s, x_m, y_m, th_m, c_h, s_h, c_m, s_m, v_hat, w_hat, tv_hat, tw_hat, u1, u2, q
    )
    return (0.0, 0.0, 0.0, 0.0, 0.0, dv_i, dw_i, dth_h, dr_v), (v_hat, w_hat)


@jit_inline
def held_step(s, h, x_m, y_m, th_m, c_m, s_m, u1, u2, q):
    """One RK4 step of length h [s] with the inputs held."""
    k1 = held_rhs(s, x_m, y_m, th_m, c_m, s_m, u1, u2, q)[0]
    k2 = held_rhs(rk4.axpy(s, 0.5 * h, k1), x_m, y_m, th_m, c_m, s_m, u1, u2, q)[0]
    k3 = held_rhs(rk4.axpy(s, 0.5 * h, k2), x_m, y_m, th_m, c_m, s_m, u1, u2, q)[0]
    k4 = held_rhs(rk4.axpy(s, h, k3), x_m, y_m, th_m, c_m, s_m, u1, u2, q)[0]
    return rk4.combine(s, h, k1, k2, k3, k4)


@jit
def _advance(times, i, t):
    """The index of the latest sample at or before t, from index i on."""
    while i + 1 < len(times) and times[i + 1] <= t:
        i += 1
    return i


@jit
def observe_ticks(
    s, k0, n_ticks, last_tick, tick_ns, dt_ns, pose_t, pose, input_t, inputs, q, at, out
):
    """Log rows ``out[0:n_ticks]`` of ticks ``k0 …`` (tick k at k·tick_ns), integrating the
    observer from each tick to the next; no integration past tick ``last_tick``.

    ``pose`` rows are (x_m, y_m, θ_m) at ``pose_t``, ``inputs`` rows (u1, u2, τ1, τ2) at
    ``input_t`` (int64 ns, strictly increasing, the first at or before tick 0); ``q`` is the
    spec's :class:`~.params.Model`. ``at`` holds
    the index of the current pose and input samples and is updated, like ``s``, for the
    next block. A row fills t, the measurement, the estimate and the inputs; the truth and
    error columns are left as they are. Returns the rows written: fewer than ``n_ticks``
    means the observer diverged (a state non-finite or beyond the simulation's bound).
    """
    state = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8])
    ip, iu = at[0], at[1]
    done = 0
    for i in range(n_ticks):
        k = k0 + i
        t = k * tick_ns
        ip, iu = _advance(pose_t, ip, t), _advance(input_t, iu, t)
        x_m, y_m, th_m = pose[ip, 0], pose[ip, 1], pose[ip, 2]
        u1, u2 = inputs[iu, 0], inputs[iu, 1]
        c_m, s_m = math.cos(th_m), math.sin(th_m)
        v_hat, w_hat = held_rhs(state, x_m, y_m, th_m, c_m, s_m, u1, u2, q)[1]
        row = out[i]
        row[ROW.t] = t / 1e9
        row[ROW.x_m], row[ROW.y_m], row[ROW.theta_m] = x_m, y_m, th_m
        row[ROW.v_hat], row[ROW.omega_hat] = v_hat, w_hat
        row[ROW.theta_hat], row[ROW.r_v] = state[THH], state[RV]
        row[ROW.v_I], row[ROW.omega_I] = state[VI], state[WI]
        row[ROW.u1], row[ROW.u2] = u1, u2
        row[ROW.tau1], row[ROW.tau2] = inputs[iu, 2], inputs[iu, 3]
        if not _finite(state, v_hat, w_hat):
            break
        done = i + 1
        if k >= last_tick:
            break
        now, end = t, t + tick_ns
        while now < end:
            stop = min(end, (now // dt_ns + 1) * dt_ns)
            if ip + 1 < len(pose_t):
                stop = min(stop, pose_t[ip + 1])
            if iu + 1 < len(input_t):
                stop = min(stop, input_t[iu + 1])
            state = held_step(state, (stop - now) / 1e9, x_m, y_m, th_m, c_m, s_m, u1, u2, q)
            now = stop
            if ip + 1 < len(pose_t) and pose_t[ip + 1] <= now:
                ip += 1
                x_m, y_m, th_m = pose[ip, 0], pose[ip, 1], pose[ip, 2]
                c_m, s_m = math.cos(th_m), math.sin(th_m)
            if iu + 1 < len(input_t) and input_t[iu + 1] <= now:
                iu += 1
                u1, u2 = inputs[iu, 0], inputs[iu, 1]
    for j in range(N_STATE):
        s[j] = state[j]
    at[0], at[1] = ip, iu
    return done


@jit
def _finite(state, v_hat, w_hat):
    """Every state within ±DIVERGENCE_BOUND and the estimate finite."""
    for j in range(N_STATE):
        if not abs(state[j]) <= DIVERGENCE_BOUND:  # also catches NaN
            return False
    return abs(v_hat) <= DIVERGENCE_BOUND and abs(w_hat) <= DIVERGENCE_BOUND
