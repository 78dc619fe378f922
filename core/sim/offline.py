"""The observer alone, over recorded samples: the spec's observer driven by a logged pose and
logged inputs instead of the simulated plant (``diffobs estimate``, docs/design.md §Estimate).

Each input is held at its latest sample (zero-order hold): the pose z_m, θ_m and the input
u = M⁻¹·B·τ change only at their own sample instants, as they do for an observer running on
the robot. Between the output's log ticks the observer's states are integrated with the
spec's RK4 step, each step ending early at any sample instant that falls inside it, so that
every step sees constant inputs and keeps RK4's fourth order against the exact solution of
the held-input system (tests/core/estimate/test_irregular.py). A filter corrects its state at every
pose sample after the first (which it starts from).

The recording's other measurements (wheel speeds, gyro, twist: :mod:`.observers.measurements`)
are events: each sample is handed to the observer's ``measure`` at its instant, a step
ending there as at a pose sample; those at or before t = 0 (the latest of each kind) at the
start, before the first row. At one instant the pose comes first, then the events in
their order.

Times are whole nanoseconds from the estimate's origin. The state is the observer's own
tuple; the RK4 tableau (:mod:`.rk4`) and the observer's functions are the simulation's own.
"""

from __future__ import annotations

import math

import numpy as np

from ..signals import ROW
from . import controller, rk4
from .kernel import DIVERGENCE_BOUND
from .numba_jit import jit, jit_inline
from .observers import calls as observer
from .observers.kalman_algebra import mul
from .smoothing import store_step


@jit_inline
def held_rhs(o, m, u1, u2, q, p):
    """ȯ for a held measurement m and input u; also (aux, v̂, ω̂) there."""
    aux = observer.prepare(p, o)
    v_hat, w_hat = observer.estimate(p, o, aux, m)
    tv_hat, tw_hat = controller.hat_tanh(v_hat, w_hat, q.tanh_rhs, q)
    rates = observer.rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2)
    return rates, (aux, v_hat, w_hat)


@jit_inline
def held_step(o, h, m, u1, u2, q, p):
    """One RK4 step of length h [s] with the inputs held."""
    k1 = held_rhs(o, m, u1, u2, q, p)[0]
    k2 = held_rhs(rk4.axpy(o, 0.5 * h, k1), m, u1, u2, q, p)[0]
    k3 = held_rhs(rk4.axpy(o, 0.5 * h, k2), m, u1, u2, q, p)[0]
    k4 = held_rhs(rk4.axpy(o, h, k3), m, u1, u2, q, p)[0]
    return rk4.combine(o, h, k1, k2, k3, k4)


@jit
def _advance(times, i, t):
    """The index of the latest sample at or before t, from index i on."""
    while i + 1 < len(times) and times[i + 1] <= t:
        i += 1
    return i


@jit
def _measured(pose, i):
    """m = (x_m, y_m, θ_m, cos θ_m, sin θ_m) of pose sample i."""
    th_m = pose[i, 2]
    return pose[i, 0], pose[i, 1], th_m, math.cos(th_m), math.sin(th_m)


@jit
def _events(p, state, ev_t, ev_kind, ev_z, ie, now):
    """The state after every event from index ie whose instant is at or before ``now``; the
    next event's index, and whether every correction succeeded."""
    while ie < len(ev_t) and ev_t[ie] <= now:
        state, ok = observer.measure(p, state, ev_kind[ie], (ev_z[ie, 0], ev_z[ie, 1]))
        ie += 1
        if not ok:
            return state, ie, False
    return state, ie, True


@jit
def observe_ticks(
    o, k0, n_ticks, last_tick, tick_ns, dt_ns, pose_t, pose, input_t, inputs, ev_t, ev_kind,
    ev_z, truth, q, p, at, out, steps,
):  # fmt: skip
    """Log rows ``out[0:n_ticks]`` of ticks ``k0 …`` (tick k at k·tick_ns), integrating the
        observer's state tuple ``o`` from each tick to the next; no integration past tick
        ``last_tick``. Returns (rows written, the state reached).

        ``pose`` rows are (x_m, y_m, θ_m) at ``pose_t``, ``inputs`` rows (u1, u2, τ1, τ2) at
        ``input_t`` (int64 ns, strictly increasing, the first at or before tick 0); the events
    ``ev_z`` rows (z0, z1) of measurement code ``ev_kind`` at ``ev_t`` (int64 ns, in time
    order); ``q`` is the
        spec's :class:`~.params.Model` and ``p`` the observer's parameters. ``truth`` holds
        (x, y, θ, v, ω) per tick of the whole estimate, or no rows: then the measured pose and
        v = ω = 0 stand in for it (the errors are not published). ``at`` holds the index of the
        current pose and input samples and of the next event, and is updated for the next
        block; ``at[3]`` counts the smoother's steps stored into ``steps`` (rows of
        :mod:`.smoothing`'s layout: one at every tick after ``k0`` and at every correction
        instant; none when ``steps`` has no rows). Fewer rows than
        ``n_ticks`` means the observer diverged (a state non-finite or beyond the simulation's
        bound, or a filter's correction failed).
    """
    state = o
    ip, iu, ie = at[0], at[1], at[2]
    done = 0
    filtering = observer.is_filter(p)
    smoothing = filtering and len(steps) > 0
    phi = np.eye(5)
    for i in range(n_ticks):
        k = k0 + i
        t = k * tick_ns
        ip, iu = _advance(pose_t, ip, t), _advance(input_t, iu, t)
        state, ie, ok = _events(p, state, ev_t, ev_kind, ev_z, ie, t)
        if not ok:
            break
        if smoothing and k == 0:
            here = observer.filter_state(p, state)
            store_step(steps, at[3], t, True, here, here, phi)
            at[3] += 1
        m = _measured(pose, ip)
        u1, u2 = inputs[iu, 0], inputs[iu, 1]
        aux, v_hat, w_hat = held_rhs(state, m, u1, u2, q, p)[1]
        if len(truth):
            true = (truth[k, 0], truth[k, 1], truth[k, 2], truth[k, 3], truth[k, 4])
        else:
            true = (m[0], m[1], m[2], 0.0, 0.0)
        row = out[i]
        row[ROW.t] = t / 1e9
        row[ROW.x], row[ROW.y], row[ROW.theta] = true[0], true[1], true[2]
        row[ROW.v], row[ROW.omega] = true[3], true[4]
        row[ROW.x_m], row[ROW.y_m], row[ROW.theta_m] = m[0], m[1], m[2]
        row[ROW.v_hat], row[ROW.omega_hat] = v_hat, w_hat
        row[ROW.v_bar], row[ROW.omega_bar] = v_hat - true[3], w_hat - true[4]
        row[ROW.u1], row[ROW.u2] = u1, u2
        row[ROW.tau1], row[ROW.tau2] = inputs[iu, 2], inputs[iu, 3]
        row[ROW.x_est], row[ROW.y_est], row[ROW.theta_est] = m[0], m[1], m[2]
        observer.log(p, state, aux, m, v_hat, w_hat, true, row)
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
            if ie < len(ev_t):
                stop = min(stop, ev_t[ie])
            h = (stop - now) / 1e9
            if smoothing:
                phi = mul(observer.transition(p, state, h), phi)
            state = held_step(state, h, m, u1, u2, q, p)
            now = stop
            prior, corrected = state, False
            if ip + 1 < len(pose_t) and pose_t[ip + 1] <= now:
                ip += 1
                m = _measured(pose, ip)
                if filtering:
                    state, ok = observer.update(p, state, m)
                    corrected = True
                    if not ok:
                        at[0], at[1], at[2] = ip, iu, ie
                        return done, state
            seen = ie
            state, ie, ok = _events(p, state, ev_t, ev_kind, ev_z, ie, now)
            if not ok:
                at[0], at[1], at[2] = ip, iu, ie
                return done, state
            if smoothing and (corrected or ie > seen or now == end):
                before, after = observer.filter_state(p, prior), observer.filter_state(p, state)
                store_step(steps, at[3], now, now == end, before, after, phi)
                at[3] += 1
                phi = np.eye(5)
            if iu + 1 < len(input_t) and input_t[iu + 1] <= now:
                iu += 1
                u1, u2 = inputs[iu, 0], inputs[iu, 1]
    at[0], at[1], at[2] = ip, iu, ie
    return done, state


@jit
def _finite(state, v_hat, w_hat):
    """Every state within ±DIVERGENCE_BOUND and the estimate finite."""
    for value in state:
        if not abs(value) <= DIVERGENCE_BOUND:  # also catches NaN
            return False
    return abs(v_hat) <= DIVERGENCE_BOUND and abs(w_hat) <= DIVERGENCE_BOUND
