"""The RK4 stages' cos, sin of θ and θ̂ turned by the angle sum (core/kernel.py: turned)
against exact values: ``decimal`` at 60 digits, from the Taylor series of cos and sin."""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np
import pytest

pytestmark = pytest.mark.usefixtures("decimal_60")


def true_cos_sin(angle: Decimal) -> tuple[Decimal, Decimal]:
    c, s, term = Decimal(0), Decimal(0), Decimal(1)
    for k in range(60):  # Σ (−1)^k x^(2k)/(2k)!, Σ (−1)^k x^(2k+1)/(2k+1)!
        c += term
        term *= angle / (2 * k + 1)
        s += term
        term *= -angle / (2 * k + 2)
    return c, s


def test_turned_cos_sin_within_rounding(kernel_build):
    """cos, sin of φ + d by the angle sum from cos φ, sin φ (RK4 stages) are within 2 ulp
    of 1 (4.4e-16) of the exact values, for increments on both sides of TURN_MAX (where sin,
    cos take over): the inputs' rounding by libm (≤ 1/2 ulp each), the sum's own (≤ 1 ulp)."""
    rng = np.random.default_rng(3)
    worst = 0.0
    for phi, d in zip(
        rng.uniform(-7, 7, 400),
        np.concatenate([rng.uniform(-0.07, 0.07, 300), 10.0 ** rng.uniform(-12, -2, 100)]),
        strict=True,
    ):
        phi, d = float(phi), float(d)
        c, s = kernel_build.turned(math.cos(phi), math.sin(phi), phi + d, d)
        true_c, true_s = true_cos_sin(Decimal(phi) + Decimal(d))
        worst = max(worst, float(abs(Decimal(c) - true_c)), float(abs(Decimal(s) - true_s)))
    assert worst <= 2 * math.ulp(1.0), worst
