"""core/sim/fastmath.py against exact values, ``decimal`` at 60 digits, in both builds: tanh
against (e^{2x} − 1)/(e^{2x} + 1) or its odd series where that would cancel; the turned
cos, sin of the RK4 stages against the Taylor series of cos and sin."""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np
import pytest

pytestmark = pytest.mark.usefixtures("decimal_60")


def true_tanh(x: float) -> Decimal:
    d = Decimal(x)
    if abs(x) < 1e-3:  # the series to x⁹: the next term is below 1e-30 of x
        d2 = d * d
        return d * (1 + d2 * (Decimal(-1) / 3 + d2 * (Decimal(2) / 15 + d2 * (
            Decimal(-17) / 315 + d2 * Decimal(62) / 2835))))  # fmt: skip
    e = (2 * d).exp()
    return (e - 1) / (e + 1)


def ulps(value: float, truth: Decimal) -> float:
    return float(abs(Decimal(value) - truth) / Decimal(math.ulp(float(truth))))


def sample() -> np.ndarray:
    rng = np.random.default_rng(7)
    a = np.concatenate(
        [
            rng.uniform(0, 0.625, 4000),  # the rational
            rng.uniform(0.62, 0.63, 500),  # both sides of its end
            rng.uniform(0.625, 3, 3000),  # 1 − 2/(e^{2|x|} + 1)
            rng.uniform(3, 22, 1000),
            10.0 ** rng.uniform(-300, -1, 500),  # tiny
            [5e-324, 1e-320, 0.625, 21.999999999999996],
        ]
    )
    return np.where(rng.random(len(a)) < 0.5, a, -a)


def test_tanh_within_three_ulps_as_libm(fastmath_build):
    """Within 3 ulp of the true value everywhere; glibc's tanh is within 2.1 on the same
    sample (measured; the check only asks that the sample is no easier for it)."""
    tanh = fastmath_build.tanh
    xs = [float(x) for x in sample()]
    errors = [ulps(tanh(x), true_tanh(x)) for x in xs]
    assert max(errors) <= 3.0, max(errors)
    assert np.mean(errors) <= 0.5  # mostly correctly rounded or one ulp off
    assert max(ulps(math.tanh(x), true_tanh(x)) for x in xs) <= 3.0


def test_tanh_special_values(fastmath_build):
    tanh = fastmath_build.tanh
    assert tanh(0.0) == 0.0
    assert tanh(22.0) == 1.0 and tanh(-22.0) == -1.0  # 1 − 2e⁻⁴⁴ rounds to 1
    assert tanh(math.inf) == 1.0 and tanh(-math.inf) == -1.0
    assert math.isnan(tanh(math.nan))
    for x in (0.1, 0.625, 2.5):  # odd, in every branch
        assert tanh(-x) == -tanh(x)


def true_cos_sin(angle: Decimal) -> tuple[Decimal, Decimal]:
    c, s, term = Decimal(0), Decimal(0), Decimal(1)
    for k in range(60):  # Σ (−1)^k x^(2k)/(2k)!, Σ (−1)^k x^(2k+1)/(2k+1)!
        c += term
        term *= angle / (2 * k + 1)
        s += term
        term *= -angle / (2 * k + 2)
    return c, s


def test_turned_cos_sin_within_rounding(fastmath_build):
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
        c, s = fastmath_build.turned(math.cos(phi), math.sin(phi), phi + d, d)
        true_c, true_s = true_cos_sin(Decimal(phi) + Decimal(d))
        worst = max(worst, float(abs(Decimal(c) - true_c)), float(abs(Decimal(s) - true_s)))
    assert worst <= 2 * math.ulp(1.0), worst
