"""The paper's error identities along a simulated trajectory, by numerical differentiation.

Eq. (14): ω̄̇ = −(a1 + fω1)·ω̄ − fω2·[tanh(α2·ω̂) − tanh(α2·ω)]
Eq. (19): v̄̇ = −a3·φ(θ̂)ᵀφ(θ)·v̄ − fv1·v̄ − fv2·[tanh(α1·v̂) − tanh(α1·v)]
(the line before eq. 14 drops the factor fω2; docs/design.md §Slips).
The logged errors are differentiated with a five-point stencil (error O(h⁴)); the identity
is an exact consequence of the observer equations, so the residual is only that of the
stencil and of RK4.
"""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.core import COL, load_spec, simulate_arrays


def _derivative(y: np.ndarray, h: float) -> np.ndarray:
    """Five-point central difference at the interior points 2 … n−3."""
    return (-y[4:] + 8 * y[3:-1] - 8 * y[1:-3] + y[:-4]) / (12 * h)


@pytest.fixture(scope="module")
def trajectory(request):
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
    # 10 kHz log, dt = 1e-5: the stencil's h is 1e-4 s, far below the fastest decay (~1/25 s).
    spec = load_spec(
        path, ["noise={kind: none}", "integrator.dt=1e-5", "log.rate_hz=10000", "duration=3"]
    ).spec
    return spec, simulate_arrays(spec), 1e-4


def test_eq14_omega_bar(trajectory):
    spec, rows, h = trajectory
    o, f = spec.observer, spec.friction
    w_bar = rows[:, COL["omega_bar"]]
    lhs = _derivative(w_bar, h)
    rhs = -(o.a1 + f.fw1) * w_bar - f.fw2 * (
        np.tanh(f.alpha2 * rows[:, COL["omega_hat"]]) - np.tanh(f.alpha2 * rows[:, COL["omega"]])
    )
    residual = np.abs(lhs - rhs[2:-2])
    scale = np.max(np.abs(lhs))
    assert residual.max() <= 1e-6 * scale, (residual.max(), scale)


def test_eq19_v_bar(trajectory):
    spec, rows, h = trajectory
    o, f = spec.observer, spec.friction
    v_bar = rows[:, COL["v_bar"]]
    lhs = _derivative(v_bar, h)
    phi_dot = np.cos(rows[:, COL["theta_hat"]] - rows[:, COL["theta"]])  # φ(θ̂)ᵀφ(θ)
    rhs = (
        -o.a3 * phi_dot * v_bar
        - f.fv1 * v_bar
        - f.fv2
        * (np.tanh(f.alpha1 * rows[:, COL["v_hat"]]) - np.tanh(f.alpha1 * rows[:, COL["v"]]))
    )
    residual = np.abs(lhs - rhs[2:-2])
    scale = np.max(np.abs(lhs))
    assert residual.max() <= 1e-6 * scale, (residual.max(), scale)


@pytest.mark.parametrize("noise", ["{kind: none}", None])
def test_r_v_stays_at_least_one(paper_open_loop_path, noise):
    """Eq. (22)'s invariant set is r_v ≥ 1 (the paper's "r_v ≥ 0" is a slip), noise or not."""
    overrides = [f"noise={noise}"] if noise else []
    rows = simulate_arrays(load_spec(paper_open_loop_path, overrides).spec)
    assert rows[:, COL["r_v"]].min() >= 1.0, rows[:, COL["r_v"]].min()
    assert rows[0, COL["r_v"]] == 3.0
