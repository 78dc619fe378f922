"""The RK4 kernel against an independent solution (tests/reference.py: solve_ivp DOP853 at
rtol 1e-10, atol 1e-12, written from the paper's equations without reading core/)."""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.core import COL, load_spec, simulate_arrays
from reference import reference_solution

# Issue 2's bound for dt = 1e-4; the RK4 truncation error there is ~1e-9 (measured), the
# reference's own error ~1e-10, so 1e-7 leaves room without hiding a wrong equation.
BOUND = 1e-7
COMPARED = (
    "x", "y", "theta", "v", "omega", "v_bar", "omega_bar", "theta_bar", "r_v_bar",
    "v_hat", "omega_hat", "theta_hat", "r_v", "v_I", "omega_I", "z_v", "H_z",  # eqs. 6-12, 22, 25
    "u1", "u2", "tau1", "tau2",  # section IV-A, eqs. 29-30; eq. 2
)  # fmt: skip


def _compare(spec_path, overrides):
    spec = load_spec(spec_path, ["noise={kind: none}", "integrator.dt=1e-4", *overrides]).spec
    rows = simulate_arrays(spec)
    ref = reference_solution(spec.model_dump(mode="python"), rows[:, COL["t"]])
    return {name: float(np.max(np.abs(rows[:, COL[name]] - ref[name]))) for name in COMPARED}


@pytest.mark.parametrize("scenario", ["paper_open_loop.yaml", "paper_closed_loop.yaml"])
def test_noise_free_run_matches_reference(experiments, scenario):
    errors = _compare(experiments / scenario, [])
    assert max(errors.values()) <= BOUND, errors


@pytest.mark.parametrize(
    "overrides",
    [
        ["observer.coulomb=false"],
        ["observer.dynamic_scaling=false"],
        ["observer.friction={fv1: 0.3, fv2: 0.07, alpha1: 60, fw1: 0.2, fw2: 0.1, alpha2: 50}"],
        ["controller.kind=state-feedback"],
        ["controller.friction_compensation=false"],
    ],
    ids=["no-coulomb", "no-scaling", "own-friction", "state-feedback", "no-compensation"],
)
def test_switches_match_reference(experiments, overrides):
    """Each ablation switch means the same thing in the kernel as in the reference."""
    errors = _compare(experiments / "paper_closed_loop.yaml", ["duration=10", *overrides])
    assert max(errors.values()) <= BOUND, errors
