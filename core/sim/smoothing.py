"""The fixed-interval Rauch–Tung–Striebel smoother of a Kalman filter's estimate over a
recording (docs/design.md §Smoother; Särkkä, *Bayesian Filtering and Smoothing*, §9.2).

The forward pass (:func:`~.offline.observe_ticks`) stores one *step* at every log tick
and at every correction instant between them: its time, the prediction x̂⁻ₖ, P⁻ₖ (before
that instant's corrections), the filtered x̂⁺ₖ, P⁺ₖ (after them; the same at a tick with
none) and the transition Jacobian Φₖ of the mean from the previous step to this one. Φ is
the product over the RK4 steps of exp(F·h) to fourth order, F = ∂f/∂x̂ at each step's start
(:func:`transition_step`; the filter's F of :mod:`.observers.continuous_discrete`). The
backward pass (:func:`rts_steps`), from the last step's x̂ˢ = x̂⁺, Pˢ = P⁺:

    Cₖ = P⁺ₖ·Φₖ₊₁ᵀ·(P⁻ₖ₊₁)⁺
    x̂ˢₖ = x̂⁺ₖ + Cₖ·(x̂ˢₖ₊₁ − x̂⁻ₖ₊₁)
    Pˢₖ = P⁺ₖ + Cₖ·(Pˢₖ₊₁ − P⁻ₖ₊₁)·Cₖᵀ

with (·)⁺ the pseudo-inverse (the inverse where P⁻ is regular; the paper's one noise on
x, y and θ leaves it singular in the directions the pose measures exactly).
"""

from __future__ import annotations

import math

import numpy as np

from .numba_jit import jit
from .observers.kalman_algebra import N_MEAN, mul, unpack

N_STATE = N_MEAN + 15  # x̂ and P's upper triangle, as in the filter's state tuple
# A step's row: t [ns], 1 at a log tick, then the prediction, the filtered state, Φ.
T, TICK, PRIOR, POSTERIOR, PHI = 0, 1, 2, 2 + N_STATE, 2 + 2 * N_STATE
STEP = PHI + N_MEAN * N_MEAN


@jit
def transition_step(o, e, g, h):
    """exp(F·h) to fourth order for the filter's F at its state o, with e, g = F's
    friction entries (−f̂_v′(v̂), −f̂_ω′(ω̂))."""
    c, s, v = math.cos(o[2]), math.sin(o[2]), o[3]
    f = np.zeros((N_MEAN, N_MEAN))
    f[0, 2], f[0, 3] = -s * v * h, c * h
    f[1, 2], f[1, 3] = c * v * h, s * h
    f[2, 4] = h
    f[3, 3], f[4, 4] = e * h, g * h
    out = np.eye(N_MEAN)
    term = np.eye(N_MEAN)
    for n in range(1, 5):
        term = mul(term, f) / n
        out += term
    return out


@jit
def store_step(cap, j, t_ns, tick, prior, posterior, phi):
    """Step j of the forward pass into ``cap``'s row j (the module's layout)."""
    row = cap[j]
    row[T], row[TICK] = t_ns, 1.0 if tick else 0.0
    for i in range(N_STATE):
        row[PRIOR + i] = prior[i]
        row[POSTERIOR + i] = posterior[i]
    for a in range(N_MEAN):
        for b in range(N_MEAN):
            row[PHI + N_MEAN * a + b] = phi[a, b]


@jit
def _mean_and_cov(row, at):
    o = np.empty(N_STATE)
    for i in range(N_STATE):
        o[i] = row[at + i]
    return unpack(o)


@jit
def rts_steps(steps, x_next, p_next, next_row, out, k):
    """The backward pass over ``steps`` (rows of the forward pass, in time order), from the
    smoothed x̂ˢ, Pˢ of the step after them (``x_next``, ``p_next``) and that step's row
    ``next_row``. Each log tick's smoothed (x̂ˢ, σ_v, σ_ω) goes into ``out[k − 1]``,
    ``out[k − 2]``, … (ticks in reverse). Returns x̂ˢ, Pˢ of the first step, and the next k."""
    xs, ps, nxt = x_next, p_next, next_row
    for j in range(len(steps) - 1, -1, -1):
        row = steps[j]
        x_post, p_post = _mean_and_cov(row, POSTERIOR)
        x_prior, p_prior = _mean_and_cov(nxt, PRIOR)
        phi = np.empty((N_MEAN, N_MEAN))
        for a in range(N_MEAN):
            for b in range(N_MEAN):
                phi[a, b] = nxt[PHI + N_MEAN * a + b]
        gain = mul(mul(p_post, phi.T), np.linalg.pinv(p_prior, rcond=1e-12))
        xs = x_post + mul(gain, (xs - x_prior).reshape(N_MEAN, 1))[:, 0]
        ps = p_post + mul(mul(gain, ps - p_prior), gain.T)
        ps = 0.5 * (ps + ps.T)
        if row[TICK] > 0.5:
            k -= 1
            for i in range(N_MEAN):
                out[k, i] = xs[i]
            out[k, N_MEAN] = np.sqrt(max(ps[3, 3], 0.0))
            out[k, N_MEAN + 1] = np.sqrt(max(ps[4, 4], 0.0))
        nxt = row
    return xs, ps, k
