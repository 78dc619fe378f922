"""Logs of the identified model made independently of diffobs's simulation: eqs. (3)-(4)
driven by a multisine of torques, integrated by scipy's DOP853 at rtol 1e-10, the pose
sampled and given independent Gaussian noise; packed as the estimate's ``Inputs``."""

from __future__ import annotations

import numpy as np
from diffobs.core.estimate.inputs import Inputs
from scipy.integrate import solve_ivp

PAPER = {
    "mass": 5.64, "inertia": 3.115, "wheel_radius": 0.09, "half_axle": 0.157,
    "fv1": 0.15, "fv2": 0.14, "alpha1": 120.0, "fw1": 0.13, "fw2": 0.15, "alpha2": 110.0,
}  # fmt: skip
START = (0.1, 0.3, 0.5, 0.0, 0.0)


def multisine(rms: float, lines: np.ndarray, f0: float, seed: int):
    """t ↦ Σ A·sin(2π·k·f0·t + φ_k) over harmonics ``lines``, rms ``rms``."""
    phases = np.random.default_rng(seed).uniform(0, 2 * np.pi, len(lines))
    a = rms * np.sqrt(2.0 / len(lines))
    w = 2 * np.pi * f0 * lines
    return lambda t: a * np.sin(np.multiply.outer(np.atleast_1d(t), w) + phases).sum(axis=-1)


def make_log(
    duration=60.0, rate=1000, sigma=0.01, rms=(0.3, 0.6), band=(0.05, 1.0), seed=3,
    offset=(0.0, 0.0), **changes,
):  # fmt: skip
    """(Inputs, truth dict): a log of ``duration`` at ``rate`` Hz; ``changes`` replace PAPER's."""
    p = {**PAPER, **changes}
    lo, hi = band
    n_lines = int(hi / lo + 1e-9)
    u1 = multisine(rms[0], np.arange(1, n_lines + 1, 2), lo, seed)
    u2 = multisine(rms[1], np.arange(2, n_lines + 1, 4), lo, seed + 1)

    def accel(t):
        return u1(t) + offset[0], u2(t) + offset[1]

    def f(t, s):
        a1, a2 = accel(t)
        v, w = s[3], s[4]
        return [
            np.cos(s[2]) * v, np.sin(s[2]) * v, w,
            a1[0] - p["fv1"] * v - p["fv2"] * np.tanh(p["alpha1"] * v),
            a2[0] - p["fw1"] * w - p["fw2"] * np.tanh(p["alpha2"] * w),
        ]  # fmt: skip

    n = int(round(duration * rate)) + 1
    t_ns = np.arange(n, dtype=np.int64) * (1_000_000_000 // rate)
    t = t_ns / 1e9
    sol = solve_ivp(f, (0, t[-1]), START, t_eval=t, rtol=1e-10, atol=1e-12, method="DOP853")
    s = sol.y.T
    a1, a2 = accel(t)
    m, inertia, r, big_r = p["mass"], p["inertia"], p["wheel_radius"], p["half_axle"]
    tau1 = r * (0.5 * m * a1 + inertia * a2 / (4 * big_r))
    tau2 = r * (0.5 * m * a1 - inertia * a2 / (4 * big_r))
    pose = s[:, :3] + sigma * np.random.default_rng(seed + 100).standard_normal((n, 3))
    inputs = Inputs(
        origin_ns=0, n_ticks=n, tick_ns=int(t_ns[1]), pose_t=t_ns, pose=pose, input_t=t_ns,
        inputs=np.column_stack([a1, a2, tau1, tau2]), truth=None, covered=None,
    )  # fmt: skip
    return inputs, p, s
