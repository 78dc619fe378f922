"""The identification's trajectory: its sensitivities are the derivatives of the discrete
trajectory (against central differences) and its RK4 converges at order 4 (against DOP853)."""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.core.identify.trajectory import N_PARAMS, simulate
from scipy.integrate import solve_ivp

P = np.array(
    [1.97, 0.15, 0.14, np.log(120), 1.12, 0.13, 0.15, np.log(110), 0.1, 0.3, 0.5, 0.05, -0.1]
)


def _torques(n: int, h: float) -> np.ndarray:
    t = np.arange(2 * n + 1) * (h / 2)
    return np.column_stack([0.1 * np.sin(1.3 * t) + 0.05 * np.sin(4.1 * t), 0.2 * np.cos(0.7 * t)])


def test_sensitivities_are_the_trajectorys_derivatives():
    h, n = 1e-3, 5000
    u = _torques(n, h)
    _, sens = simulate(P, u, h)
    for j in range(N_PARAMS):
        e = 1e-6 * max(1.0, abs(P[j]))
        plus, minus = P.copy(), P.copy()
        plus[j] += e
        minus[j] -= e
        fd = (simulate(plus, u, h, False)[0][:, :3] - simulate(minus, u, h, False)[0][:, :3]) / (
            2 * e
        )
        # central differences: truncation O(e²) and rounding O(1e-16/e), both below 1e-7 here
        assert np.abs(fd - sens[:, :, j]).max() <= 1e-6 * np.abs(fd).max() + 1e-12, j


def _reference(h_in: float, n_in: int) -> np.ndarray:
    """The state at n_in·h_in under torques linear between samples every h_in, by DOP853
    at rtol 1e-13 over each interval (a kink inside a step would cost it its order)."""
    u_in = _torques(n_in, h_in)[::2]
    s = P[8:].copy()
    for i in range(n_in):

        def f(t, y, i=i):
            a = t / h_in - i
            u1, u2 = (1 - a) * u_in[i] + a * u_in[i + 1]
            v, w = y[3], y[4]
            return [np.cos(y[2]) * v, np.sin(y[2]) * v, w,
                    P[0] * u1 - P[1] * v - P[2] * np.tanh(np.exp(P[3]) * v),
                    P[4] * u2 - P[5] * w - P[6] * np.tanh(np.exp(P[7]) * w)]  # fmt: skip

        span = (i * h_in, (i + 1) * h_in)
        s = solve_ivp(f, span, s, rtol=1e-13, atol=1e-14, method="DOP853").y[:, -1]
    return s


@pytest.mark.parametrize("h", [0.02])
def test_rk4_converges_at_order_four(h):
    """With the same piecewise-linear torques (samples every h), steps of h, h/2 and h/4:
    the error at t = 4 s falls by 2⁴ per halving."""
    n = int(round(4.0 / h))
    ref = _reference(h, n)
    errors = []
    for split in (1, 2, 4):
        coarse = _torques(n, h)[::2]
        t_in = np.arange(n + 1) * h
        t = np.arange(2 * n * split + 1) * (h / (2 * split))
        u = np.column_stack([np.interp(t, t_in, coarse[:, k]) for k in range(2)])
        state, _ = simulate(P, u, h / split, False)
        errors.append(np.abs(state[-1] - ref).max())
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(12 < r < 20 for r in ratios), (errors, ratios)


def test_values_at_samples_are_the_grids_interpolated():
    """Samples between grid points get the linear interpolation of the two around them,
    sensitivities included, as the grid's own output gives it."""
    h, n = 1e-3, 2000
    u = _torques(n, h)
    grid_states, grid_sens = simulate(P, u, h)
    t = np.sort(np.random.default_rng(2).uniform(0, n * h, 700))
    at = np.minimum((t / h).astype(np.int64), n - 1)
    frac = t / h - at
    states, sens = simulate(P, u, h, True, at, frac)
    w = frac[:, None]
    expected = grid_states[at] + w * (grid_states[at + 1] - grid_states[at])
    np.testing.assert_allclose(states, expected, rtol=0, atol=1e-15)
    w3 = frac[:, None, None]
    expected = grid_sens[at] + w3 * (grid_sens[at + 1] - grid_sens[at])
    np.testing.assert_allclose(sens, expected, rtol=0, atol=1e-14)
