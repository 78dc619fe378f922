"""An independent continuous-discrete EKF for the tests (tests/core/sim/observers/test_ekf.py),
written from docs/design.md §Kalman filters without reading core/: the plant of the paper's
open loop and the filter's mean and full 5×5 covariance integrated together by scipy's DOP853
between measurement instants, the noise held; at each instant t_k, k ≥ 1, after the draw, the
update with numpy (np.linalg.solve, Joseph form).

The noise rows are the run's own, as it logged them (one row per log tick at the noise's
rate), so the reference sees the measurements the run saw.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

KINDS = ("ekf", "kinematic-ekf")


def _belief(spec: dict) -> dict:
    o = spec["observer"]
    b = o.get("friction", "plant")
    return spec["friction"] if b == "plant" else b


def _r(spec: dict) -> np.ndarray:
    o, n = spec["observer"], spec["noise"]
    if o["measurement_noise"] == "auto":
        sigma = n["std"] if n["kind"] == "gaussian" else n["half_width"] / np.sqrt(3.0)
        s = np.array([sigma if t in n["targets"] else 0.0 for t in ("x", "y", "theta")])
        shared = n["shared"]
    else:
        m = o["measurement_noise"]
        s, shared = np.array([m["x"], m["y"], m["theta"]]), m["shared"]
    return np.outer(s, s) if shared else np.diag(s**2)


def _rhs(t, w, spec: dict, noise: np.ndarray, model: bool) -> np.ndarray:
    """Plant (eqs. 3-4, position feedback of section IV-A on the measured pose), then the
    filter's mean and its covariance (row-major)."""
    f, c = spec["friction"], spec["controller"]
    x, y, th, v, om = w[:5]
    xm, ym, thm = x + noise[0], y + noise[1], th + noise[2]
    u1 = -c["kx"] * (np.cos(thm) * xm + np.sin(thm) * ym)
    u2 = -c["kc"] * thm
    plant = [
        np.cos(th) * v, np.sin(th) * v, om,
        u1 - f["fv1"] * v - f["fv2"] * np.tanh(f["alpha1"] * v),
        u2 - f["fw1"] * om - f["fw2"] * np.tanh(f["alpha2"] * om),
    ]  # fmt: skip
    X, Y, TH, V, OM = w[5:10]
    P = w[10:].reshape(5, 5)
    F = np.zeros((5, 5))
    F[0, 2], F[0, 3] = -np.sin(TH) * V, np.cos(TH)
    F[1, 2], F[1, 3] = np.cos(TH) * V, np.sin(TH)
    F[2, 4] = 1.0
    mean = [np.cos(TH) * V, np.sin(TH) * V, OM, 0.0, 0.0]
    if model:
        b = _belief(spec)
        mean[3] = u1 - b["fv1"] * V - b["fv2"] * np.tanh(b["alpha1"] * V)
        mean[4] = u2 - b["fw1"] * OM - b["fw2"] * np.tanh(b["alpha2"] * OM)
        F[3, 3] = -b["fv1"] - b["fv2"] * b["alpha1"] / np.cosh(b["alpha1"] * V) ** 2
        F[4, 4] = -b["fw1"] - b["fw2"] * b["alpha2"] / np.cosh(b["alpha2"] * OM) ** 2
    q = spec["observer"]["process_noise"]
    Q = np.diag([0.0, 0.0, 0.0, q["v"], q["omega"]])
    dP = F @ P + P @ F.T + Q
    return np.concatenate([plant, mean, dP.ravel()])


def _update(w: np.ndarray, z: np.ndarray, R: np.ndarray) -> np.ndarray:
    x, P = w[5:10].copy(), w[10:].reshape(5, 5).copy()
    H = np.hstack([np.eye(3), np.zeros((3, 2))])
    innovation = z - x[:3]
    innovation[2] = (innovation[2] + np.pi) % (2 * np.pi) - np.pi  # small angles here
    S = H @ P @ H.T + R
    K = np.linalg.solve(S, H @ P).T  # P Hᵀ S⁻¹ (S, P symmetric)
    x = x + K @ innovation
    A = np.eye(5) - K @ H
    P = A @ P @ A.T + K @ R @ K.T
    P = 0.5 * (P + P.T)
    return np.concatenate([w[:5], x, P.ravel()])


def reference_filter(spec: dict, t: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """(v̂, ω̂) at the log ticks ``t`` (one per noise draw), from the spec's initial state;
    ``noise`` holds the row of each tick."""
    o, i = spec["observer"], spec["initial"]
    model = o["kind"] == "ekf"
    R = _r(spec)
    first = np.array([i["x"], i["y"], i["theta"]]) + noise[0]
    std = o["initial_std"]
    P0 = np.diag([std["x"], std["y"], std["theta"], std["v"], std["omega"]]) ** 2
    est = o["initial_estimate"]
    w = np.concatenate(
        [[i["x"], i["y"], i["theta"], i["v"], i["omega"]], first, [est["v"], est["omega"]],
         P0.ravel()]
    )  # fmt: skip
    out = [w[8:10].copy()]
    for k in range(len(t) - 1):
        sol = solve_ivp(
            _rhs, (t[k], t[k + 1]), w, method="DOP853", rtol=1e-12, atol=1e-14,
            args=(spec, noise[k], model),
        )  # fmt: skip
        w = sol.y[:, -1]
        z = w[:3] + noise[k + 1]
        w = _update(w, z, R)
        out.append(w[8:10].copy())
    return np.array(out)
