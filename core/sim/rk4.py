"""The classic fourth-order Runge–Kutta method: its tableau's two operations on state tuples.

    k1 = f(t, s),  k2 = f(t + h/2, s + h/2·k1),  k3 = f(t + h/2, s + h/2·k2),
    k4 = f(t + h, s + h·k3),  s(t + h) = s + h/6·(k1 + 2·k2 + 2·k3 + k4).

A state is a tuple of floats whose length depends on the observer (the plant's five and the
observer's own); compiled code gets each operation written out for that length
(:func:`~.numba_jit.unrolled`). The stages themselves are evaluated by
:func:`diffobs.core.sim.kernel.rk4_from`, which shares work between them;
tests/core/sim/test_rk4.py checks the order on known solutions.
"""

from __future__ import annotations

from .numba_jit import unrolled


def _axpy_source(n: int) -> str:
    terms = ", ".join(f"s[{i}] + h * k[{i}]" for i in range(n))
    return f"def axpy(s, h, k):\n    return ({terms},)\n"


def _combine_source(n: int) -> str:
    terms = ", ".join(
        f"s[{i}] + sixth * (k1[{i}] + 2.0 * k2[{i}] + 2.0 * k3[{i}] + k4[{i}])" for i in range(n)
    )
    return f"def combine(s, h, k1, k2, k3, k4):\n    sixth = h / 6.0\n    return ({terms},)\n"


@unrolled(_axpy_source)
def axpy(s, h, k):
    """s + h·k: a stage's state."""
    return tuple(a + h * b for a, b in zip(s, k, strict=True))


@unrolled(_combine_source)
def combine(s, h, k1, k2, k3, k4):
    """s + h/6·(k1 + 2·k2 + 2·k3 + k4): the step's result."""
    sixth = h / 6.0
    return tuple(
        a + sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
        for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4, strict=True)
    )
