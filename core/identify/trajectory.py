"""The model identified, integrated with its sensitivities: the pose the parameters predict
from the recorded torques, and its derivatives with respect to every parameter.

The model is eqs. (3)-(4) with u = M⁻¹·B·τ (eq. 2) written in the torques' sum and
difference, U1 = τ1 + τ2 and U2 = τ1 − τ2:

    ẋ = cos θ·v,  ẏ = sin θ·v,  θ̇ = ω,
    v̇ = k1·U1 − fv1·v − fv2·tanh(α1·v),   k1 = 1/(m·r),
    ω̇ = k2·U2 − fω1·ω − fω2·tanh(α2·ω),   k2 = 2R/(I·r).

The parameter vector (:data:`NAMES`) holds k1, fv1, fv2, ln α1, k2, fω1, fω2, ln α2 and the
initial state x0, y0, θ0, v0, ω0; α enters by its logarithm, so it stays positive and its
profile is searched in equal ratios. The sensitivities S = ∂s/∂p obey Ṡ = A·S + ∂f/∂p with
A = ∂f/∂s, S(0) = [0 | I] (the initial state's columns), and are integrated with the state
by the same classic RK4 step, so the Jacobian is that of the discrete trajectory itself.

The torques are linear between their samples: ``u`` holds U1, U2 at the grid's points and
at its midpoints, where RK4's middle stages read them.
"""

from __future__ import annotations

import math

import numpy as np

from ..sim.numba_jit import jit

NAMES = (
    "k1", "fv1", "fv2", "ln_alpha1", "k2", "fw1", "fw2", "ln_alpha2",
    "x0", "y0", "theta0", "v0", "omega0",
)  # fmt: skip
N_PARAMS = len(NAMES)
N_STATE = 5


@jit
def _rates(y, u1, u2, p, dy):
    """dy = (ṡ, Ṡ) at y = (s, S) for the torques U1 = u1, U2 = u2 and parameters p."""
    k1, fv1, fv2, a1 = p[0], p[1], p[2], math.exp(p[3])
    k2, fw1, fw2, a2 = p[4], p[5], p[6], math.exp(p[7])
    th, v, w = y[2], y[3], y[4]
    c, s = math.cos(th), math.sin(th)
    t1, t2 = math.tanh(a1 * v), math.tanh(a2 * w)
    d1, d2 = 1.0 - t1 * t1, 1.0 - t2 * t2  # sech²
    dy[0] = c * v
    dy[1] = s * v
    dy[2] = w
    dy[3] = k1 * u1 - fv1 * v - fv2 * t1
    dy[4] = k2 * u2 - fw1 * w - fw2 * t2
    g1 = fv1 + fv2 * a1 * d1  # −∂v̇/∂v
    g2 = fw1 + fw2 * a2 * d2
    n = 13
    for j in range(n):
        s_th, s_v, s_w = y[5 + 2 * n + j], y[5 + 3 * n + j], y[5 + 4 * n + j]
        dy[5 + j] = -v * s * s_th + c * s_v
        dy[5 + n + j] = v * c * s_th + s * s_v
        dy[5 + 2 * n + j] = s_w
        dy[5 + 3 * n + j] = -g1 * s_v
        dy[5 + 4 * n + j] = -g2 * s_w
    row_v, row_w = 5 + 3 * n, 5 + 4 * n
    dy[row_v + 0] += u1
    dy[row_v + 1] -= v
    dy[row_v + 2] -= t1
    dy[row_v + 3] -= fv2 * a1 * v * d1  # ∂/∂ln α1 = α1·∂/∂α1
    dy[row_w + 4] += u2
    dy[row_w + 5] -= w
    dy[row_w + 6] -= t2
    dy[row_w + 7] -= fw2 * a2 * w * d2


@jit
def _integrate(p, u, h, n_steps, with_sensitivities, at, frac, states, sens):
    """RK4 over n_steps steps of h from s(0) = p[8:13]. At each sample i, at time
    (at[i] + frac[i])·h (``at`` increasing), states[i] = (x, y, θ, v, ω) and, if
    ``with_sensitivities``, sens[i] = their first three rows of S, interpolated linearly
    between the steps around it: nothing grid-sized is kept. False if the state went
    non-finite (the parameters are then far from any that fit)."""
    width = 5 * 14 if with_sensitivities else 5
    y = np.zeros(5 * 14)
    for i in range(5):
        y[i] = p[8 + i]
        y[5 + 13 * i + 8 + i] = 1.0
    nxt = y.copy()
    k1 = np.zeros(5 * 14)
    k2 = np.zeros(5 * 14)
    k3 = np.zeros(5 * 14)
    k4 = np.zeros(5 * 14)
    tmp = np.zeros(5 * 14)
    half = 0.5 * h
    sixth = h / 6.0
    sample = 0
    m = len(at)
    for k in range(n_steps + 1):
        if not (abs(y[3]) < 1e9 and abs(y[4]) < 1e9):
            return False
        if k < n_steps:  # y(k + 1) into nxt
            ua1, ua2 = u[2 * k, 0], u[2 * k, 1]
            um1, um2 = u[2 * k + 1, 0], u[2 * k + 1, 1]
            ub1, ub2 = u[2 * k + 2, 0], u[2 * k + 2, 1]
            _stage(y, ua1, ua2, p, k1, width)
            for i in range(width):
                tmp[i] = y[i] + half * k1[i]
            _stage(tmp, um1, um2, p, k2, width)
            for i in range(width):
                tmp[i] = y[i] + half * k2[i]
            _stage(tmp, um1, um2, p, k3, width)
            for i in range(width):
                tmp[i] = y[i] + h * k3[i]
            _stage(tmp, ub1, ub2, p, k4, width)
            for i in range(width):
                nxt[i] = y[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        while sample < m and at[sample] == k:
            w = frac[sample]
            for i in range(5):
                states[sample, i] = y[i] + w * (nxt[i] - y[i]) if w != 0.0 else y[i]
            if with_sensitivities:
                for r in range(3):
                    for j in range(13):
                        c = 5 + 13 * r + j
                        sens[sample, r, j] = y[c] + w * (nxt[c] - y[c]) if w != 0.0 else y[c]
            sample += 1
        y, nxt = nxt, y
    return True


@jit
def _stage(y, u1, u2, p, dy, width):
    if width > 5:
        _rates(y, u1, u2, p, dy)
        return
    th, v, w = y[2], y[3], y[4]
    dy[0] = math.cos(th) * v
    dy[1] = math.sin(th) * v
    dy[2] = w
    dy[3] = p[0] * u1 - p[1] * v - p[2] * math.tanh(math.exp(p[3]) * v)
    dy[4] = p[4] * u2 - p[5] * w - p[6] * math.tanh(math.exp(p[7]) * w)


def warm_up_identify() -> None:
    """Load, or after an install compile, the compiled model with its sensitivities, on one
    step (see :func:`diffobs.core.runs.warm_up.warm_up`)."""
    simulate(np.zeros(N_PARAMS), np.zeros((3, 2)), 1e-3)


def simulate(
    p: np.ndarray,
    u: np.ndarray,
    h: float,
    sensitivities: bool = True,
    at: np.ndarray | None = None,
    frac: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray | None] | None:
    """The state x, y, θ, v, ω at the samples (at[i] + frac[i])·h, every grid point if not
    given, and, if asked, the pose's sensitivities there (m, 3, 13); None if the trajectory
    diverged. ``u`` is (2n + 1, 2): U1, U2 at t = 0, h/2, h, …"""
    n = (len(u) - 1) // 2
    if at is None:
        at, frac = np.arange(n + 1), np.zeros(n + 1)
    m = len(at)
    states = np.empty((m, 5))
    sens = np.empty((m, 3, N_PARAMS) if sensitivities else (1, 3, N_PARAMS))
    p = np.ascontiguousarray(p, dtype=float)
    ok = _integrate(p, u, float(h), n, sensitivities, at, frac, states, sens)
    if not ok:
        return None
    return states, (sens if sensitivities else None)
