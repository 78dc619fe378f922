"""Convergence order of the fixed-step RK4: fit log(error) against log(dt) (as diffrax's
test_ode_order does)."""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.core import COL, load_spec, simulate_arrays
from reference import reference_solution

STATES = ("x", "y", "theta", "v", "omega", "v_I", "omega_I", "theta_hat", "r_v")
DTS = (4e-3, 2e-3, 1e-3, 5e-4)  # all land on a 250 Hz log grid


def _max_error(spec_path, dt, extra):
    overrides = ["noise={kind: none}", f"integrator.dt={dt}", "log.rate_hz=250", "duration=2"]
    spec = load_spec(spec_path, [*overrides, *extra]).spec
    rows = simulate_arrays(spec)
    # The reference at far tighter tolerance than the smallest RK4 error (4e-9).
    ref = reference_solution(
        spec.model_dump(), rows[:, COL["t"]], rtol=1e-13, atol=1e-15, max_step=1e-3
    )
    return max(float(np.max(np.abs(rows[:, COL[k]] - ref[k]))) for k in STATES)


@pytest.mark.parametrize(
    "scenario, extra",
    [
        ("paper_open_loop.yaml", []),
        # The closed loop crosses the Coulomb terms' steep zone (α = 110-120) so fast that
        # these dt are pre-asymptotic there (measured slope 3.0); with α = 5 the same code
        # path is smooth and shows its order.
        ("paper_closed_loop.yaml", ["friction.alpha1=5", "friction.alpha2=5"]),
    ],
)
def test_rk4_is_fourth_order(experiments, scenario, extra):
    errors = [_max_error(experiments / scenario, dt, extra) for dt in DTS]
    slope = np.polyfit(np.log(DTS), np.log(errors), 1)[0]
    assert abs(slope - 4.0) <= 0.2, (slope, errors)
