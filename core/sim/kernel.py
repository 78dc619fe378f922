"""The integration kernel: the right-hand side of the plant and the observer, RK4 steps, a
filter's corrections at the measurement instants, and log rows.

The state is one tuple: the plant's x, y, θ, v, ω, then the observer's own states
(``core/sim/observers/``). A stage evaluates, from the state s and the held noise row n: the
measurement (:mod:`.plant`), the observer's v̂, ω̂, the control u (:mod:`.controller`),
then the plant's rates (eqs. 3-4) and the observer's. Measurements are continuous
(docs/design.md §Measurements): z_m = z + n, θ_m = θ + n with n held over every step (steps
land on the draw instants), so ż_m = ż within a step and the noise-free run is exactly the
paper's continuous-time system. A filter (docs/design.md §Observers) corrects its state at
every measurement instant, before the step that starts there and before that instant's row.

The observer's functions are resolved when the kernel is compiled, by the class of its
parameters ``p`` (:mod:`.observers.calls`): numba builds one kernel per observer. What a
step shares between its evaluations, without changing the arithmetic beyond rounding:

- the state is a tuple and every stage returns one, so nothing is allocated per step;
- cos, sin of θ and what the observer shares (cos θ̂, sin θ̂) are computed once a stage
  (:func:`trig`), and cos θ_m, sin θ_m from them by the angle sum with cos n_θ, sin n_θ,
  computed once per noise draw (exact when n_θ = 0);
- each tanh(α̂·v̂), tanh(α̂·ω̂) is computed once a stage, for the observer's model and
  output-feedback's compensation (:func:`~.controller.hat_tanh`);
- a tick's log row takes z_m, θ_m, v̂, ω̂ and u from the first RK4 stage of the step that
  follows it (``seen`` of :func:`stage_at`), rather than evaluating them again.
"""

from __future__ import annotations

import math

from ..signals import ROW
from . import controller, plant, rk4
from .numba_jit import jit, jit_inline
from .observers import calls as observer
from .params import N_PLANT, TH
from .sensors import ARC, GYRO_OMEGA, PHI_DOT_L, PHI_DOT_R, PHI_L, PHI_R, arc_step, sense

# A state entry beyond this (or NaN/inf) stops the run as diverged. 1e9 is far beyond any
# physical value of the paper's robot (metres, rad, m/s, rad/s) yet far below overflow.
DIVERGENCE_BOUND = 1e9


@jit
def trig(s, p):
    """cos θ, sin θ of the state s, and what the observer's functions share (``prepare``)."""
    return (math.cos(s[TH]), math.sin(s[TH])), observer.prepare(p, s[N_PLANT:])


@jit_inline
def measurement(s, n, c_th, s_th, c_n, s_n):
    """m = (x_m, y_m, θ_m, cos θ_m, sin θ_m) for the held noise row n, cos θ_m and sin θ_m by
    the angle sum with c_n, s_n = cos n_θ, sin n_θ (exact when n_θ = 0)."""
    x_m, y_m, th_m = plant.measured_pose(s, n)
    return x_m, y_m, th_m, c_th * c_n - s_th * s_n, s_th * c_n + c_th * s_n


@jit_inline
def stage_at(t, s, cs, n, c_n, s_n, q, p):
    """ṡ, as a tuple, and what a log row takes from the same evaluation, ``seen`` =
    (m, v̂, ω̂, u1, u2) with m the measurement (:func:`measurement`).

    cs = :func:`trig` (s). u is the same whether or not tanh(α̂·v̂) was needed: the
    controller reads it only for output-feedback's friction compensation, and then
    ``tanh_rhs`` holds.
    """
    v, w = s[3], s[4]
    (c_th, s_th), aux = cs
    o = s[N_PLANT:]
    m = measurement(s, n, c_th, s_th, c_n, s_n)
    x_m, y_m, th_m, c_m, s_m = m
    v_hat, w_hat = observer.estimate(p, o, aux, m)
    tv_hat, tw_hat = controller.hat_tanh(v_hat, w_hat, q.tanh_rhs, q)
    u1, u2 = controller.control(t, s, x_m, y_m, th_m, c_m, s_m, v_hat, w_hat, tv_hat, tw_hat, q)
    d_plant = plant.plant_rates(c_th, s_th, v, w, u1, u2, q)
    d_observer = observer.rates(p, o, aux, m, v_hat, w_hat, tv_hat, tw_hat, u1, u2)
    return d_plant + d_observer, (m, v_hat, w_hat, u1, u2)


@jit_inline
def rhs(t, s, n, c_n, s_n, q, p):
    """ṡ alone (see :func:`stage_at`)."""
    return stage_at(t, s, trig(s, p), n, c_n, s_n, q, p)[0]


@jit_inline
def rk4_step(t, dt, s, n, c_n, s_n, q, p):
    """One classic RK4 step of length dt from time t, the noise held; returns s(t + dt) and
    the arc length's increment (:func:`~.sensors.arc_step`)."""
    k1 = stage_at(t, s, trig(s, p), n, c_n, s_n, q, p)[0]
    return rk4_from(t, dt, s, k1, n, c_n, s_n, q, p)


@jit_inline
def rk4_from(t, dt, s, k1, n, c_n, s_n, q, p):
    """The RK4 step of :func:`rk4_step` with its first stage k1 = ṡ(t, s) given (a log tick
    shares it with its row)."""
    h = 0.5 * dt
    k2 = rhs(t + h, rk4.axpy(s, h, k1), n, c_n, s_n, q, p)
    k3 = rhs(t + h, rk4.axpy(s, h, k2), n, c_n, s_n, q, p)
    k4 = rhs(t + dt, rk4.axpy(s, dt, k3), n, c_n, s_n, q, p)
    return rk4.combine(s, dt, k1, k2, k3, k4), arc_step(dt, s[3], k1, k2, k3)


@jit_inline
def corrected(s, n, c_n, s_n, p):
    """A filter's state corrected by the measurement of s with the noise row n (the plant's
    states as they are), and whether the correction succeeded."""
    c_th, s_th = math.cos(s[TH]), math.sin(s[TH])
    o, ok = observer.update(p, s[N_PLANT:], measurement(s, n, c_th, s_th, c_n, s_n))
    return s[:N_PLANT] + o, ok


@jit
def write_row(t, s, cs, n, seen, q, p, out, i):
    """Log row ``out[i]`` (the columns of ``signals.COLUMNS``, by name) from the state at time
    t and ``seen`` of :func:`stage_at` there: the plant, the measurement, the estimate and
    its errors against the true state, the control; then the observer's own fields
    (``log``), which also sets the estimated pose the 3D view draws. The columns of fields
    the observer does not fill are left as they were; the writer leaves those fields out.
    """
    x, y, th, v, w = s[0], s[1], s[2], s[3], s[4]
    m, v_hat, w_hat, u1, u2 = seen
    x_m, y_m, th_m = m[0], m[1], m[2]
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
    row[ROW.v_bar] = v_hat - v
    row[ROW.omega_bar] = w_hat - w
    row[ROW.u1] = u1
    row[ROW.u2] = u2
    row[ROW.tau1] = tau1
    row[ROW.tau2] = tau2
    row[ROW.x_err] = x - q.x_d
    row[ROW.y_err] = y - q.y_d
    row[ROW.theta_err] = th - q.theta_d
    row[ROW.x_est] = x_m
    row[ROW.y_est] = y_m
    row[ROW.theta_est] = th_m
    observer.log(p, s[N_PLANT:], cs[1], m, v_hat, w_hat, (x, y, th, v, w), row)


@jit
def healthy(s, row):
    """Every state entry within ±DIVERGENCE_BOUND and every entry of the log row finite.

    The row is tested all at once: Σ 0·row[j] is 0 if all are finite and NaN if one is not
    (0·±inf = NaN), and the sum has no branch to stop LLVM from vectorising it. Columns an
    observer does not fill hold what the buffer held, which is finite (the buffer's rows
    are written whole before they are read)."""
    for value in s:
        if not abs(value) <= DIVERGENCE_BOUND:  # also catches NaN
            return False
    zero = 0.0
    for j in range(len(row)):
        zero += 0.0 * row[j]
    return zero == 0.0


@jit
def write_sensed(sensed, row):
    """The sensors' latest readings into the log row (their channels are written at their
    samples only)."""
    row[ROW.phi_r], row[ROW.phi_l] = sensed[PHI_R], sensed[PHI_L]
    row[ROW.phi_dot_r], row[ROW.phi_dot_l] = sensed[PHI_DOT_R], sensed[PHI_DOT_L]
    row[ROW.gyro_omega] = sensed[GYRO_OMEGA]


@jit
def run_ticks(
    s, k0, n_ticks, steps_per_tick, last_step, dt_ns, q, p, noise, steps_per_draw, j0,
    steps_per_update, sp, gyro, g0, sensed, out,
):  # fmt: skip
    """Record ``n_ticks`` log rows into ``out``, integrating ``steps_per_tick`` steps after
    each; returns (rows recorded, the state reached).

    ``s`` is the state tuple, ``q`` the run's :class:`~.params.Model` and ``p`` the
    observer's parameters. ``k0`` is the global step index of the first tick and
    ``last_step`` the run's final step (no integration past it). Time is kept as whole
    nanoseconds, t_k = k·dt_ns / 1e9, so the logged ``t`` is the correctly rounded decimal
    time (0.0003, not 0.00030000000000000003). Step k holds noise row
    ``noise[k // steps_per_draw - j0]``; a filter corrects at every step k ≥ 1 that is a
    multiple of ``steps_per_update``, before it. The sensors ``sp``
    (:class:`~.sensors.SensorParams`) sample at their steps, after that correction, with the
    gyro's noise ``gyro[j − g0]`` for its sample j; ``sensed`` keeps their running values
    (the arc length among them) from block to block.

    Fewer rows than ``n_ticks`` means the state diverged (non-finite, beyond
    ``DIVERGENCE_BOUND``, or a filter's correction failed).
    """
    dt = dt_ns / 1e9
    state = s
    arc = sensed[ARC]
    filtering = observer.is_filter(p)
    sensing = sp.wheel_steps > 0 or sp.gyro_steps > 0
    for i in range(n_ticks):
        k = k0 + i * steps_per_tick
        j = k // steps_per_draw - j0
        n = (noise[j, 0], noise[j, 1], noise[j, 2])
        c_n, s_n = math.cos(n[2]), math.sin(n[2])
        t_k = k * dt_ns / 1e9
        if filtering and k > 0 and k % steps_per_update == 0:
            state, ok = corrected(state, n, c_n, s_n, p)
            if not ok:
                return _stop(i, state, arc, sensed)
        if sensing:
            state, ok = sense(k, state, arc, sensed, sp, gyro, g0, p)
            if not ok:
                return _stop(i, state, arc, sensed)
        cs = trig(state, p)
        k1, seen = stage_at(t_k, state, cs, n, c_n, s_n, q, p)  # the row and the first stage
        write_row(t_k, state, cs, n, seen, q, p, out, i)
        write_sensed(sensed, out[i])
        if not healthy(state, out[i]):
            return _stop(i, state, arc, sensed)
        if k >= last_step:
            return _stop(i + 1, state, arc, sensed)
        state, d_arc = rk4_from(t_k, dt, state, k1, n, c_n, s_n, q, p)  # step k: draw j holds
        arc += d_arc
        for step in range(k + 1, k + steps_per_tick):
            j_step = step // steps_per_draw - j0
            if j_step != j:  # a new noise draw
                j = j_step
                n = (noise[j, 0], noise[j, 1], noise[j, 2])
                c_n, s_n = math.cos(n[2]), math.sin(n[2])
            if filtering and step % steps_per_update == 0:
                state, ok = corrected(state, n, c_n, s_n, p)
                if not ok:
                    return _stop(i + 1, state, arc, sensed)
            if sensing:
                state, ok = sense(step, state, arc, sensed, sp, gyro, g0, p)
                if not ok:
                    return _stop(i + 1, state, arc, sensed)
            state, d_arc = rk4_step(step * dt_ns / 1e9, dt, state, n, c_n, s_n, q, p)
            arc += d_arc
    return _stop(n_ticks, state, arc, sensed)


@jit
def _stop(done, state, arc, sensed):
    """(rows recorded, the state reached), the arc length kept for the next block."""
    sensed[ARC] = arc
    return done, state
