"""The start: equation error, least squares on velocities and accelerations differentiated
from the pose.

The pose (on the grid) is differentiated by a Savitzky–Golay filter (cubic, ``WINDOW_S``
long): v = ẋ·cos θ + ẏ·sin θ, v̇ = ẍ·cos θ + ÿ·sin θ (the robot does not slip sideways, so
the ω·(ẏ·cos θ − ẋ·sin θ) term is zero), ω = θ̇, ω̇ = θ̈. The torques get the same filter, so
both sides of

    v̇ = k1·U1 − fv1·v − fv2·tanh(α1·v),   ω̇ = k2·U2 − fω1·ω − fω2·tanh(α2·ω)

see the same smoothing. For fixed α each channel is linear in (k, f₁, f₂); α is the best of a
log-spaced grid. The filter biases the gains by a few per cent and leaves α poorly
determined (the differentiated speed's noise exceeds 1/α): this is only a start for output
error (:mod:`.output_error`), which the result does not depend on.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls
from scipy.signal import savgol_filter

from .log import GridLog

WINDOW_S = 0.25
ALPHAS_PER_DECADE = 8


def velocities(log: GridLog) -> dict[str, np.ndarray]:
    """θ (smoothed), v, v̇, ω, ω̇ and U1, U2 on the grid, all through the same filter."""
    pose = log.on_grid(log.pose)
    n = len(pose)
    window = int(round(WINDOW_S / log.h)) | 1
    window = max(5, min(window, n - (1 - n % 2)))
    if n < 5:
        raise ValueError("fewer than 5 log ticks")

    def sg(values, deriv):
        return savgol_filter(values, window, 3, deriv=deriv, delta=log.h, axis=0, mode="interp")

    z, dz, ddz = sg(pose, 0), sg(pose, 1), sg(pose, 2)
    c, s = np.cos(z[:, 2]), np.sin(z[:, 2])
    u = sg(log.u[::2], 0)
    return {
        "x": z[:, 0], "y": z[:, 1], "theta": z[:, 2],
        "v": dz[:, 0] * c + dz[:, 1] * s, "dv": ddz[:, 0] * c + ddz[:, 1] * s,
        "omega": dz[:, 2], "domega": ddz[:, 2],
        "U1": u[:, 0], "U2": u[:, 1], "window": np.array([window]),
    }  # fmt: skip


def channel_fit(speed: np.ndarray, accel: np.ndarray, torque: np.ndarray) -> tuple[float, ...]:
    """(k, f₁, f₂, α) of accel = k·torque − f₁·speed − f₂·tanh(α·speed), α from a grid
    spanning 0.1 to 10⁴ over the speed's rms; k, f₁, f₂ ≥ 0 (non-negative least squares),
    so the start's friction dissipates and output error's first simulation stays bounded."""
    scale = float(np.sqrt(np.mean(speed**2))) or 1.0
    alphas = np.geomspace(0.1 / scale, 1e4 / scale, 5 * ALPHAS_PER_DECADE + 1)
    best: tuple[float, tuple[float, ...]] = (np.inf, (0.0, 0.0, 0.0, alphas[0]))
    scales = np.array([np.std(torque) or 1.0, scale, 1.0])
    for alpha in alphas:
        a = np.column_stack([torque, -speed, -np.tanh(alpha * speed)])
        coef, residual = nnls(a / scales, accel)
        coef = coef / scales
        ssr = residual**2
        if ssr < best[0]:
            best = (ssr, (*map(float, coef), float(alpha)))
    return best[1]


def equation_error_start(log: GridLog) -> np.ndarray:
    """The parameter vector (:data:`.trajectory.NAMES`) equation error gives."""
    d = velocities(log)
    edge = int(d["window"][0]) // 2
    inner = slice(edge, len(d["v"]) - edge) if len(d["v"]) > 2 * edge + 10 else slice(None)
    k1, fv1, fv2, a1 = channel_fit(d["v"][inner], d["dv"][inner], d["U1"][inner])
    k2, fw1, fw2, a2 = channel_fit(d["omega"][inner], d["domega"][inner], d["U2"][inner])
    s0 = [d["x"][0], d["y"][0], d["theta"][0], d["v"][0], d["omega"][0]]
    return np.array([k1, fv1, fv2, np.log(a1), k2, fw1, fw2, np.log(a2), *s0])
