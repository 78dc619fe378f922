"""The classic fourth-order Runge–Kutta method: its tableau's two operations on 9-tuples.

    k1 = f(t, s),  k2 = f(t + h/2, s + h/2·k1),  k3 = f(t + h/2, s + h/2·k2),
    k4 = f(t + h, s + h·k3),  s(t + h) = s + h/6·(k1 + 2·k2 + 2·k3 + k4).

The stages themselves are evaluated by :func:`diffobs.core.sim.kernel.rk4_from`, which
shares work between them; tests/core/sim/test_rk4.py checks the order on known solutions.
"""

from __future__ import annotations

from ._jit import jit


@jit
def axpy(s, h, k):
    """s + h·k for 9-tuples: a stage's state."""
    return (
        s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2],
        s[3] + h * k[3], s[4] + h * k[4], s[5] + h * k[5],
        s[6] + h * k[6], s[7] + h * k[7], s[8] + h * k[8],
    )  # fmt: skip


@jit
def combine(s, h, k1, k2, k3, k4):
    """s + h/6·(k1 + 2·k2 + 2·k3 + k4) for 9-tuples: the step's result."""
    sixth = h / 6.0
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
