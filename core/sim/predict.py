"""The pose predicted from an estimate (docs/design.md §Pose prediction): from the pose
X, Y, θ and the velocities v, ω at a start, eqs. (3)-(4) are integrated ahead with the
logged inputs u held over each log tick (RK4, one step a tick),

    Ẋ = cos θ·v,  Ẏ = sin θ·v,  θ̇ = ω,  v̇ = u1 − f̂v1·v − f̂v2·tanh(α̂1·v),
    ω̇ = u2 − f̂ω1·ω − f̂ω2·tanh(α̂2·ω),

or, for an estimator without a model, the kinematic model v̇ = ω̇ = 0. The squared errors
of the measured pose against the prediction, at each horizon, are summed.
"""

from __future__ import annotations

import math

from .numba_jit import jit


@jit
def _rates(th, v, w, u1, u2, f, model):
    dv, dw = 0.0, 0.0
    if model:
        dv = u1 - f[0] * v - f[1] * math.tanh(f[2] * v)
        dw = u2 - f[3] * w - f[4] * math.tanh(f[5] * w)
    return math.cos(th) * v, math.sin(th) * v, w, dv, dw


@jit
def prediction_sums(starts, rows, h, steps, friction, model, sums, counts):
    """Add to ``sums[k]`` the squared errors (x, y, θ wrapped) of the pose measured
    ``steps[k]`` ticks after each start against its prediction, and to ``counts[k]`` one.

    ``rows`` holds per tick (x_m, y_m, θ_m, v̂, ω̂, u1, u2): the measured pose (a start's and
    a target's), the velocities, the inputs held over the tick; ``steps`` increase and
    every start has ``steps[-1]`` ticks after it; ``h`` is the tick [s]."""
    last = steps[len(steps) - 1]
    for i in starts:
        x, y, th, v, w = rows[i, 0], rows[i, 1], rows[i, 2], rows[i, 3], rows[i, 4]
        k = 0
        for j in range(last):
            u1, u2 = rows[i + j, 5], rows[i + j, 6]
            a = _rates(th, v, w, u1, u2, friction, model)
            b = _rates(th + 0.5 * h * a[2], v + 0.5 * h * a[3], w + 0.5 * h * a[4], u1, u2,
                       friction, model)  # fmt: skip
            c = _rates(th + 0.5 * h * b[2], v + 0.5 * h * b[3], w + 0.5 * h * b[4], u1, u2,
                       friction, model)  # fmt: skip
            d = _rates(th + h * c[2], v + h * c[3], w + h * c[4], u1, u2, friction, model)
            x += h / 6.0 * (a[0] + 2.0 * b[0] + 2.0 * c[0] + d[0])
            y += h / 6.0 * (a[1] + 2.0 * b[1] + 2.0 * c[1] + d[1])
            th += h / 6.0 * (a[2] + 2.0 * b[2] + 2.0 * c[2] + d[2])
            v += h / 6.0 * (a[3] + 2.0 * b[3] + 2.0 * c[3] + d[3])
            w += h / 6.0 * (a[4] + 2.0 * b[4] + 2.0 * c[4] + d[4])
            while k < len(steps) and steps[k] == j + 1:
                m = rows[i + j + 1]
                dth = m[2] - th
                dth -= 2.0 * math.pi * math.ceil((dth - math.pi) / (2.0 * math.pi))
                sums[k, 0] += (m[0] - x) ** 2
                sums[k, 1] += (m[1] - y) ** 2
                sums[k, 2] += dth * dth
                counts[k] += 1
                k += 1
