"""Elementary functions of the kernel that are cheaper than libm's and as accurate.

:func:`tanh` (16 calls an RK4 step, one per Coulomb term and stage) and :func:`turned` (the
later RK4 stages' cos, sin of an angle from the first stage's) hold the kernel's speed
target; docs/performance.md gives the gain of each and the test that guards its accuracy.
"""

from __future__ import annotations

import math

from ._jit import jit

# tanh below TANH_RATIONAL_MAX: Cephes' rational form (S. L. Moshier, tanh.c), Q monic.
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

# Below this increment |d| [rad] :func:`turned` uses the angle sum, above it libm.
TURN_MAX = 0.0625


@jit
def tanh(x):
    """tanh x within 1.3 ulp of the correctly rounded value (tests/core/sim/test_fastmath.py).

    Below |x| = 0.625 Cephes' rational form x + x·z·P(z)/Q(z), z = x², P of degree 2 and Q
    of degree 3; from 0.625 glibc's own formula 1 − 2/(exp(2|x|) + 1) with x's sign; from 22
    on ±1 (1 − 2e⁻⁴⁴ rounds to 1, and exp would overflow in plain Python). NaN fails both
    tests and stays NaN.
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
def turned(c, s, angle, d):
    """cos, sin of ``angle`` = φ + d, given c, s = cos φ, sin φ.

    For |d| ≤ TURN_MAX by the angle sum, c + (c·(cos d − 1) − s·sin d) and
    s + (s·(cos d − 1) + c·sin d), with sin d and cos d − 1 from their Taylor series to d⁹
    and d⁸ (the first term left out is below 2⁻⁶⁴ of the last kept); else ``math.cos``,
    ``math.sin`` of ``angle`` itself. ``angle`` is the rounded sum fl(φ + d) and the angle
    sum gives the cos, sin of the exact one; they differ by less than ulp(φ), so either is
    the value to rounding. From c, s = 1, 0 it gives cos d, sin d (exactly 1, 0 at d = 0).
    """
    if abs(d) > TURN_MAX:
        return math.cos(angle), math.sin(angle)
    d2 = d * d
    sin_d = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 / 362880.0)))
    cos_m1 = d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 / 40320.0)))
    return c + (c * cos_m1 - s * sin_d), s + (s * cos_m1 + c * sin_d)
