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

The hot loop is written for speed without changing the arithmetic beyond rounding (the
results moved by ≤ 6e-14 from the straightforward version's; the turned cos, sin and the
rational tanh moved them again by ≤ 1e-14 of max(1, |x|) over paper_open_loop and ≤ 7e-13
over paper_closed_loop, whose u1 amplifies rounding; tests/bench measures the speed):

- the parameters are read once per block into :class:`Model`, a named tuple of scalars;
- the state is a 9-tuple and every stage returns one, so nothing is allocated per step;
- numba inlines :func:`rhs` and :func:`rk4_step` into :func:`run_ticks` (``inline=
  "always"``: LLVM does not, and a call passes all of ``Model``); LLVM inlines the rest;
- a step computes cos, sin of θ and θ̂ once (:func:`trig`); its later RK4 stages turn them
  by the stage's increment (:func:`turned`), and θ_m = θ + n_θ's come by the angle sum from
  cos n_θ, sin n_θ, computed once per noise draw (turned from 1, 0: exact when n_θ = 0);
- each tanh is computed once per stage (the controller's friction compensation of
  output-feedback reuses the observer's tanh(α̂1·v̂), tanh(α̂2·ω̂)), by :func:`tanh`, a
  rational form below 0.625 rather than libm's tanh (12 % of a step);
- a tick's log row takes z_m, θ_m, v̂, ω̂ and u from the first RK4 stage of the step that
  follows it (:func:`stage`), rather than evaluating them again (the rows are bit for bit
  the same: 10 % of a step when every step is logged).
"""

from __future__ import annotations

import math
from collections import namedtuple

from .params import (  # packed (ruff I001 off for this file): the kernel uses them all
    A1, A3, ALPHA1, ALPHA2, COULOMB, CTRL_KIND, DV, DW, EXC_A, EXC_PHI, EXC_W,
    FINITE_DIFFERENCE, FRIC_COMP, FV1, FV2, FW1, FW2, HALF_AXLE, INERTIA, KC, KI, KX, LAMBDA5,
    MASS, N_STATE, OALPHA1, OALPHA2, OBS_KIND, OFV1, OFV2, OFW1, OFW2, OUTPUT_FEEDBACK,
    POSITION_FEEDBACK, PV, PW, SCALING, STATE_FEEDBACK, TH, THD, THH, VI, W_C, WHEEL_R, WI,
    XD, YD, V, W, X, Y,
)  # fmt: skip
from .signals import N_COLUMNS

_PLAIN = globals().get("_PLAIN", False)  # set by kernels.plain_kernel before this file runs

if _PLAIN:

    def jit(function):
        return function

    jit_inline = jit

else:
    from .kernels import numba_njit

    njit = numba_njit()

    # boundscheck off (numba's default, stated); the "numpy" error model drops the
    # zero-divisor checks, which no divisor here needs: steps_per_draw ≥ 1, the robot's R > 0
    # (spec), e^{2|x|} + 1 > 1, and r_v ≥ 1 in z_v = v̄/r_v (eq. 22 from r_v(0) > 1, or held).
    jit = njit(cache=True, error_model="numpy", boundscheck=False, nogil=True)
    jit_inline = njit(
        cache=True, error_model="numpy", boundscheck=False, nogil=True, inline="always"
    )

# tanh below TANH_RATIONAL_MAX: Cephes' rational form (:func:`tanh`), Q's leading coefficient 1.
TANH_RATIONAL_MAX = 0.625
TANH_P0, TANH_P1, TANH_P2 = (
    -9.64399179425052238628e-1,
    -9.92877231001918586564e1,
    -1.61468768441708447952e3,
)
TANH_Q0, TANH_Q1, TANH_Q2 = (
    1.12811678491632931402e2,
    2.23548839060100448583e3,
    4.84406305325125486048e3,
)

# A state entry beyond this (or NaN/inf) stops the run as diverged. 1e9 is far beyond any
# physical value of the paper's robot (metres, rad, m/s, rad/s) yet far below overflow.
DIVERGENCE_BOUND = 1e9

# The spec's numbers as the kernel reads them (params.py for their meaning); the switches
# are booleans. tanh_u: the controller's friction compensation needs tanh(α̂1·v̂), tanh(α̂2·ω̂)
# (output-feedback); tanh_rhs: a stage needs them (tanh_u, or the observer's Coulomb terms).
Model = namedtuple(
    "Model",
    (
        "mass", "inertia", "wheel_r", "half_axle",  # robot
        "fv1", "fv2", "alpha1", "fw1", "fw2", "alpha2",  # plant friction
        "a1", "a3", "lambda5", "coulomb", "scaling",  # observer
        "ofv1", "ofv2", "oalpha1", "ofw1", "ofw2", "oalpha2",  # observer's friction belief
        "ctrl_kind", "kx", "kc", "x_d", "y_d", "theta_d",  # controller
        "p_v", "d_v", "p_w", "d_w", "k_i", "exc_a", "exc_w", "exc_phi", "fric_comp",
        "fd", "w_c",  # finite-difference baseline
        "tanh_u", "tanh_rhs",
    ),
)  # fmt: skip


@jit
def model(p):
    """The :class:`Model` of the parameter vector ``p`` (``params.pack_params``)."""
    fd = p[OBS_KIND] == FINITE_DIFFERENCE
    coulomb = p[COULOMB] != 0.0
    fric_comp = p[FRIC_COMP] != 0.0
    tanh_u = fric_comp and p[CTRL_KIND] == OUTPUT_FEEDBACK
    tanh_rhs = tanh_u or (coulomb and not fd)
    return Model(
        p[MASS], p[INERTIA], p[WHEEL_R], p[HALF_AXLE],
        p[FV1], p[FV2], p[ALPHA1], p[FW1], p[FW2], p[ALPHA2],
        p[A1], p[A3], p[LAMBDA5], coulomb, p[SCALING] != 0.0,
        p[OFV1], p[OFV2], p[OALPHA1], p[OFW1], p[OFW2], p[OALPHA2],
        p[CTRL_KIND], p[KX], p[KC], p[XD], p[YD], p[THD],
        p[PV], p[DV], p[PW], p[DW], p[KI], p[EXC_A], p[EXC_W], p[EXC_PHI], fric_comp,
        fd, p[W_C],
        tanh_u, tanh_rhs,
    )  # fmt: skip


@jit
def tanh(x):
    """tanh x without a libm call below |x| = 0.625: there Cephes' rational form (S. L.
    Moshier's tanh.c, the constants TANH_P*, TANH_Q*), x + x·z·P(z)/Q(z) with z = x², P of
    degree 2 and Q of degree 3; from 0.625 glibc's own formula, 1 − 2/(exp(2|x|) + 1) with
    x's sign; from 22 on ±1 (1 − 2e⁻⁴⁴ rounds to 1; exp would overflow in plain Python).

    Against tanh correctly rounded (``decimal``) it errs by at most 1.3 ulp, glibc's tanh by
    2.0 on the same 9 000 arguments (tests/core/test_tanh.py). It is cheaper because it is
    short: 16 tanh a step were 40 % of a step through numba's wrapper of glibc's tanh and its
    expm1; the rational made a step 12 % faster (0.205 → 0.180 µs at every step logged).
    exp costs half of what expm1 does on larger arguments (3.6 against 8.1 ns here), and they
    are common: over paper_open_loop, α̂·v̂ and α̂·ω̂ lie above 1 93 % of the time with the
    noise, α·v and α·ω 37 % (α = 110-120). NaN fails both tests and stays NaN.
    """
    a = abs(x)
    if a < TANH_RATIONAL_MAX:
        z = x * x
        p = (TANH_P0 * z + TANH_P1) * z + TANH_P2
        q = ((z + TANH_Q0) * z + TANH_Q1) * z + TANH_Q2
        return x + x * z * p / q
    if a >= 22.0:
        return math.copysign(1.0, x)
    return math.copysign(1.0 - 2.0 / (math.exp(2.0 * a) + 1.0), x)


@jit
def trig(s, q):
    """cos θ, sin θ, cos θ̂, sin θ̂ of the state s; θ̂'s are 0 for finite-difference (the
    slot is q_θ)."""
    c_th, s_th = math.cos(s[TH]), math.sin(s[TH])
    if q.fd:
        return c_th, s_th, 0.0, 0.0
    return c_th, s_th, math.cos(s[THH]), math.sin(s[THH])


# Below this increment |d| [rad] the turned cos, sin come from the angle sum (turned).
TURN_MAX = 0.0625


@jit
def turned(c, s, angle, d):
    """cos, sin of ``angle`` = φ + d, given c, s = cos φ, sin φ: by the angle sum,
    c + (c·(cos d − 1) − s·sin d) and s + (s·(cos d − 1) + c·sin d), with sin d and
    cos d − 1 from their Taylor series to d⁹ and d⁸ (for |d| ≤ 1/16 the first term left out
    is below 2⁻⁶⁴ of the last kept), else ``math.cos``, ``math.sin`` of ``angle`` itself.

    ``angle`` is the rounded sum fl(φ + d); the angle sum gives the cos, sin of the exact one.
    The two differ by less than ulp(φ), so either is the RK4 stage's value to rounding."""
    if abs(d) > TURN_MAX:
        return math.cos(angle), math.sin(angle)
    d2 = d * d
    sin_d = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 / 362880.0)))
    cos_m1 = d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 / 40320.0)))
    return c + (c * cos_m1 - s * sin_d), s + (s * cos_m1 + c * sin_d)


@jit
def trig_after(cs, s, d_th, d_hh, q):
    """:func:`trig` of the RK4 stage state s = s₀ + (…, d_th on θ, …, d_hh on θ̂, …) from
    ``cs`` = trig(s₀), by :func:`turned`: a step calls libm's cos and sin of each angle
    once rather than at each of its four stages."""
    c_th, s_th = turned(cs[0], cs[1], s[TH], d_th)
    if q.fd:
        return c_th, s_th, 0.0, 0.0
    c_h, s_h = turned(cs[2], cs[3], s[THH], d_hh)
    return c_th, s_th, c_h, s_h


@jit
def measure(s, n, c_h, s_h, c_m, s_m, q):
    """z_m, θ_m and the estimates v̂ = v_I + a3·z_mᵀφ(θ̂), ω̂ = ω_I + a1·θ_m (eqs. 6, 11).

    finite-difference: v̂ = φ(θ_m)ᵀ·ω_c·(z_m − q_z), ω̂ = ω_c·(θ_m − q_θ).
    """
    x_m = s[X] + n[0]
    y_m = s[Y] + n[1]
    th_m = s[TH] + n[2]
    if q.fd:
        dx_m = q.w_c * (x_m - s[VI])
        dy_m = q.w_c * (y_m - s[WI])
        v_hat = c_m * dx_m + s_m * dy_m
        w_hat = q.w_c * (th_m - s[THH])
        return x_m, y_m, th_m, v_hat, w_hat
    v_hat = s[VI] + q.a3 * (x_m * c_h + y_m * s_h)
    w_hat = s[WI] + q.a1 * th_m
    return x_m, y_m, th_m, v_hat, w_hat


@jit
def hat_tanh(v_hat, w_hat, needed, q):
    """tanh(α̂1·v̂), tanh(α̂2·ω̂) if ``needed`` (``q.tanh_rhs`` or ``q.tanh_u``), else 0."""
    if needed:
        return tanh(q.oalpha1 * v_hat), tanh(q.oalpha2 * w_hat)
    return 0.0, 0.0


@jit
def control(t, s, x_m, y_m, th_m, c_m, s_m, v_hat, w_hat, tv_hat, tw_hat, q):
    """u = (u1, u2) of the spec's controller; c_m, s_m = cos θ_m, sin θ_m and tv_hat, tw_hat
    = tanh(α̂1·v̂), tanh(α̂2·ω̂) (:func:`hat_tanh`).

    position-feedback (IV-A): u1 = −kx·φ(θ_m)ᵀz_m, u2 = −kc·θ_m.
    output-feedback (eq. 30) with v̂, ω̂; state-feedback (eq. 29) with the true v, ω:
      u1 = −p_v·φ(θ_m)ᵀz̃ − d_v·v + [fv1·v + fv2·tanh(α1·v)]
      u2 = −p_ω·θ̃ − d_ω·ω + K_I·f(t)·φ⊥(θ_m)ᵀz̃ + [fω1·ω + fω2·tanh(α2·ω)]
    with z̃ = z_m − z_d, θ̃ = θ_m − θ_d, f(t) = A·sin(ω_e·t + φ) and the bracketed friction
    compensation taken from the observer's friction belief.
    """
    if q.ctrl_kind == POSITION_FEEDBACK:
        return -q.kx * (c_m * x_m + s_m * y_m), -q.kc * th_m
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
            tv_hat = tanh(q.oalpha1 * v_c)  # here tanh of the true v, ω
            tw_hat = tanh(q.oalpha2 * w_c)
        u1 += q.ofv1 * v_c + q.ofv2 * tv_hat
        u2 += q.ofw1 * w_c + q.ofw2 * tw_hat
    return u1, u2


@jit_inline
def stage(t, s, n, c_n, s_n, q):
    """:func:`stage_at` with the cos, sin of θ and θ̂ computed here."""
    return stage_at(t, s, trig(s, q), n, c_n, s_n, q)


@jit_inline
def stage_at(t, s, cs, n, c_n, s_n, q):
    """ṡ for the nine states x, y, θ, v, ω, v_I, ω_I, θ̂, r_v (q_x, q_y, q_θ, 1 for
    finite-difference), as a tuple; cs = :func:`trig` (s), n is the held noise row, c_n, s_n
    = cos n_θ, sin n_θ; θ_m's cos, sin by the angle sum from θ's and the held noise's (exact
    when n_θ = 0).

    Also returns what a log row takes from the same evaluation, ``seen`` = (x_m, y_m, θ_m,
    v̂, ω̂, u1, u2), so a tick's row and the first RK4 stage of its step share one evaluation.
    (u is the same whether or not tanh(α̂·v̂) was needed here: the controller reads it only
    for output-feedback friction compensation, and then ``tanh_rhs`` holds.)"""
    _, _, _, v, w, v_i, w_i, th_h, r_v = s
    c_th, s_th, c_h, s_h = cs
    c_m = c_th * c_n - s_th * s_n
    s_m = s_th * c_n + c_th * s_n
    x_m, y_m, th_m, v_hat, w_hat = measure(s, n, c_h, s_h, c_m, s_m, q)
    tv_hat, tw_hat = hat_tanh(v_hat, w_hat, q.tanh_rhs, q)
    u1, u2 = control(t, s, x_m, y_m, th_m, c_m, s_m, v_hat, w_hat, tv_hat, tw_hat, q)
    # Plant, eqs. (3)-(4).
    dx = c_th * v
    dy = s_th * v
    dv = u1 - q.fv1 * v - q.fv2 * tanh(q.alpha1 * v)
    dw = u2 - q.fw1 * w - q.fw2 * tanh(q.alpha2 * w)
    if q.fd:
        # The low-pass of each measured signal, q̇ = ω_c·(m − q); r_v is held at 1.
        return (
            dx, dy, w, dv, dw,
            q.w_c * (x_m - v_i), q.w_c * (y_m - w_i), q.w_c * (th_m - th_h), 0.0,
        ), (x_m, y_m, th_m, v_hat, w_hat, u1, u2)  # fmt: skip
    # Observer, eqs. (8)-(10), (12), (22), fed only z_m, θ_m. φ⊥ is exactly dφ/dθ (eq. 18
    # needs it; the paper's "any orthogonal vector" is a slip).
    th_bar = th_h - th_m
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
    derivative = (dx, dy, w, dv, dw, dv_i, dw_i, th_hat_dot, dr_v)
    return derivative, (x_m, y_m, th_m, v_hat, w_hat, u1, u2)


@jit_inline
def rhs(t, s, n, c_n, s_n, q):
    """ṡ alone (see :func:`stage`)."""
    return stage(t, s, n, c_n, s_n, q)[0]


@jit
def outputs(t, s, n, c_n, s_n, q, out, i):
    """Fill log row ``out[i]`` (``signals.COLUMNS`` order) from the state at time t."""
    write_row(t, s, n, stage(t, s, n, c_n, s_n, q)[1], q, out, i)


@jit
def write_row(t, s, n, seen, q, out, i):
    """Log row ``out[i]`` from the state at time t and ``seen`` of :func:`stage` there.

    For finite-difference the observer-only columns hold what their slots hold (theta_hat
    is q_θ, v_I and omega_I are q_x, q_y, r_v is 1) and the errors built on them follow.
    """
    x, y, th, v, w, v_i, w_i, th_h, r_v = s
    x_m, y_m, th_m, v_hat, w_hat, u1, u2 = seen
    v_bar = v_hat - v
    w_bar = w_hat - w
    th_bar = th_h - th
    r_bar = r_v - 1.0
    z_v = v_bar / r_v
    # τ = B⁻¹·M·u with B = (1/r)[[1, 1], [2R, −2R]] (eq. 2).
    half_m_u1 = 0.5 * q.mass * u1
    i_u2 = q.inertia * u2 / (4.0 * q.half_axle)
    out[i, 0] = t
    out[i, 1] = x
    out[i, 2] = y
    out[i, 3] = th
    out[i, 4] = v
    out[i, 5] = w
    out[i, 6] = x_m
    out[i, 7] = y_m
    out[i, 8] = th_m
    out[i, 9] = n[0]
    out[i, 10] = n[1]
    out[i, 11] = n[2]
    out[i, 12] = v_hat
    out[i, 13] = w_hat
    out[i, 14] = th_h
    out[i, 15] = r_v
    out[i, 16] = v_i
    out[i, 17] = w_i
    out[i, 18] = v_bar
    out[i, 19] = w_bar
    out[i, 20] = th_bar
    out[i, 21] = r_bar
    out[i, 22] = z_v
    # Eq. (25), with the plant's α1, α2.
    out[i, 23] = 0.5 * (q.alpha2 * w_bar**2 + q.alpha1 * z_v**2 + th_bar**2 + r_bar**2)
    out[i, 24] = u1
    out[i, 25] = u2
    out[i, 26] = q.wheel_r * (half_m_u1 + i_u2)
    out[i, 27] = q.wheel_r * (half_m_u1 - i_u2)
    out[i, 28] = x - q.x_d
    out[i, 29] = y - q.y_d
    out[i, 30] = th - q.theta_d


@jit
def _axpy(s, h, k):
    """s + h·k for 9-tuples."""
    return (
        s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2],
        s[3] + h * k[3], s[4] + h * k[4], s[5] + h * k[5],
        s[6] + h * k[6], s[7] + h * k[7], s[8] + h * k[8],
    )  # fmt: skip


@jit_inline
def rhs_at(t, s, cs, n, c_n, s_n, q):
    """ṡ alone, with cs = :func:`trig` (s) given (see :func:`stage_at`)."""
    return stage_at(t, s, cs, n, c_n, s_n, q)[0]


@jit_inline
def rk4_step(t, dt, s, n, c_n, s_n, q):
    """One classic RK4 step of length dt from time t; the noise is held. Returns s(t + dt)."""
    cs = trig(s, q)
    return rk4_from(t, dt, s, rhs_at(t, s, cs, n, c_n, s_n, q), cs, n, c_n, s_n, q)


@jit_inline
def rk4_from(t, dt, s, k1, cs, n, c_n, s_n, q):
    """The RK4 step of :func:`rk4_step` with its first stage k1 = ṡ(t, s) and cs = trig(s)
    given. The later stages' cos, sin of θ and θ̂ are turned from cs (:func:`trig_after`)."""
    h = 0.5 * dt
    s2 = _axpy(s, h, k1)
    k2 = rhs_at(t + h, s2, trig_after(cs, s2, h * k1[TH], h * k1[THH], q), n, c_n, s_n, q)
    s3 = _axpy(s, h, k2)
    k3 = rhs_at(t + h, s3, trig_after(cs, s3, h * k2[TH], h * k2[THH], q), n, c_n, s_n, q)
    s4 = _axpy(s, dt, k3)
    k4 = rhs_at(t + dt, s4, trig_after(cs, s4, dt * k3[TH], dt * k3[THH], q), n, c_n, s_n, q)
    sixth = dt / 6.0
    return (
        s[0] + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        s[1] + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        s[2] + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        s[3] + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
        s[4] + sixth * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
        s[5] + sixth * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]),
        s[6] + sixth * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6]),
        s[7] + sixth * (k1[7] + 2.0 * k2[7] + 2.0 * k3[7] + k4[7]),
        s[8] + sixth * (k1[8] + 2.0 * k2[8] + 2.0 * k3[8] + k4[8]),
    )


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
def run_ticks(s, k0, n_ticks, steps_per_tick, last_step, dt_ns, p, noise, steps_per_draw, j0, out):
    """Record ``n_ticks`` log rows into ``out``, integrating ``steps_per_tick`` steps after each.

    ``k0`` is the global step index of the first tick and ``last_step`` the run's final step
    (no integration past it). Time is kept as whole nanoseconds, t_k = k·dt_ns / 1e9, so the
    logged ``t`` is the correctly rounded decimal time (0.0003, not 0.00030000000000000003).
    Step k holds noise row ``noise[k // steps_per_draw - j0]``.
    Returns the number of rows recorded; fewer than ``n_ticks`` means the state diverged
    (non-finite or beyond ``DIVERGENCE_BOUND``) and ``s`` holds the offending state. ``s``
    holds the state reached in every case.
    """
    q = model(p)
    dt = dt_ns / 1e9
    state = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8])
    for i in range(n_ticks):
        k = k0 + i * steps_per_tick
        j = k // steps_per_draw - j0
        n = (noise[j, 0], noise[j, 1], noise[j, 2])
        c_n, s_n = turned(1.0, 0.0, n[2], n[2])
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
        state = rk4_from(t_k, dt, state, k1, cs, n, c_n, s_n, q)  # step k: draw j holds
        for step in range(k + 1, k + steps_per_tick):
            j_step = step // steps_per_draw - j0
            if j_step != j:  # a new noise draw
                j = j_step
                n = (noise[j, 0], noise[j, 1], noise[j, 2])
                c_n, s_n = turned(1.0, 0.0, n[2], n[2])
            state = rk4_step(step * dt_ns / 1e9, dt, state, n, c_n, s_n, q)
    _store(s, state)
    return n_ticks
