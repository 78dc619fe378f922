"""The finite-difference baseline (``observer.kind: finite-difference``): v̂, ω̂ from the noisy
measurements through a first-order low-pass, q̇ = ω_c·(m − q), ṁ̂ = ω_c·(m − q),
v̂ = φ(θ_m)ᵀ(ẋ̂, ẏ̂), ω̂ = θ̇̂_m; what a practitioner does without the paper's observer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from diffobs.core import COL, load_spec, simulate_arrays
from reference import reference_solution

CUTOFF_HZ = 20.0
W_C = 2.0 * math.pi * CUTOFF_HZ  # ω_c [rad/s]
FD = ["observer.kind=finite-difference", f"observer.cutoff_hz={CUTOFF_HZ:g}"]
NOISE_FREE = ["noise={kind: none}"]


def _run(path, overrides):
    return simulate_arrays(load_spec(path, overrides).spec)


def _rms(rows, column, start, stop=math.inf):
    t = rows[:, COL["t"]]
    window = (t >= start) & (t <= stop)
    return float(np.sqrt(np.mean(rows[window, COL[column]] ** 2)))


@pytest.mark.parametrize("scenario", ["paper_open_loop.yaml", "paper_closed_loop.yaml"])
def test_noise_free_run_matches_reference(experiments, scenario):
    """Open loop (observer beside the position feedback) and closed loop (output feedback fed
    the finite-difference v̂, ω̂) against tests/reference.py. Measured worst: ~1e-8 (v_hat,
    closed loop; ω_c = 126 rad/s multiplies the filter's error); the bound is test_fidelity's."""
    spec = load_spec(experiments / scenario, [*NOISE_FREE, "integrator.dt=1e-4", *FD]).spec
    rows = simulate_arrays(spec)
    ref = reference_solution(spec.model_dump(mode="python"), rows[:, COL["t"]])
    compared = ("x", "y", "theta", "v", "omega", "v_hat", "omega_hat")
    errors = {name: float(np.max(np.abs(rows[:, COL[name]] - ref[name]))) for name in compared}
    assert max(errors.values()) <= 1e-7, errors


@pytest.mark.parametrize(
    "initial, column, rate",
    [("initial.v=0.3", "v_hat", 0.3), ("initial.omega=0.2", "omega_hat", 0.2)],
    ids=["straight-line", "turn-on-the-spot"],
)
def test_filter_of_a_ramp(paper_open_loop_path, initial, column, rate):
    """No friction and zero gains leave v, ω constant, so the measurement is a ramp
    m0 + c·t and the filtered derivative is exactly c·(1 − e^(−ω_c·t)) (q(0) = m0).
    Measured: 2.3e-11 (the RK4 error of the exponential at ω_c·dt = 0.013)."""
    free = "friction={fv1: 0, fv2: 0, alpha1: 120, fw1: 0, fw2: 0, alpha2: 110}"
    overrides = [*NOISE_FREE, free, "controller.kx=0", "controller.kc=0", "duration=0.5"]
    rows = _run(paper_open_loop_path, [*overrides, "initial.v=0", "initial.omega=0", initial, *FD])
    t = rows[:, COL["t"]]
    assert np.max(np.abs(rows[:, COL[column]] - rate * (1.0 - np.exp(-W_C * t)))) <= 1e-9


def test_lag_after_the_transient(paper_open_loop_path):
    """Noise-free, the low-pass leaves a lag the paper's observer does not have.

    Expanding the filter, ṁ̂ = ṁ − m̈/ω_c + O(ω_c⁻²), and φ(θ)ᵀ(ẍ, ÿ) = v̇, so v̄ ≈ −v̇/ω_c:
    small, not zero, and predicted to within 2.4 % RMS on [1, 3] s (measured). Measured RMS
    of v̄ on [1, 3] s: 4.26e-3 (finite-difference); once the paper's observer has converged,
    on [2, 4] s, 3.5e-3 against 3.1e-9 (immersion-invariance), a ratio of 1.1e6.
    """
    fd = _run(paper_open_loop_path, [*NOISE_FREE, *FD])
    ii = _run(paper_open_loop_path, NOISE_FREE)
    lag = _rms(fd, "v_bar", 1.0, 3.0)
    assert 1e-3 <= lag <= 1e-2
    f = load_spec(paper_open_loop_path, []).spec.friction
    v = fd[:, COL["v"]]
    v_dot = fd[:, COL["u1"]] - f.fv1 * v - f.fv2 * np.tanh(f.alpha1 * v)  # eq. (4)
    t = fd[:, COL["t"]]
    window = (t >= 1.0) & (t <= 3.0)
    residual = fd[window, COL["v_bar"]] + v_dot[window] / W_C
    assert np.sqrt(np.mean(residual**2)) <= 0.1 * lag
    assert _rms(fd, "v_bar", 2.0, 4.0) >= 1e4 * _rms(ii, "v_bar", 2.0, 4.0)


def test_noise_is_amplified(paper_open_loop_path):
    """With the shipped spec's noise (Gaussian, std 0.01, 1 kHz, shared), differentiating it
    costs far more than the paper's observer. Measured RMS of v̄ over [2, 20] s: 1.302 m/s
    (finite-difference, of the order of ω_c·std = 1.26 m/s: nearly all of the noise lies above
    the cut-off) against 0.0908 m/s (immersion-invariance), a ratio of 14.3."""
    fd = _run(paper_open_loop_path, FD)
    ii = _run(paper_open_loop_path, [])
    assert _rms(fd, "v_bar", 2.0) >= 3.0 * _rms(ii, "v_bar", 2.0)


def test_filter_starts_at_the_first_measurement(paper_open_loop_path):
    """q(0) = (z_m(0), θ_m(0)), noise included, so both estimates start at exactly 0."""
    rows = _run(paper_open_loop_path, ["duration=0.01", *FD])
    first = rows[0]
    assert first[COL["noise_x"]] != 0.0  # the paper's noise is really there
    assert first[COL["v_hat"]] == 0.0
    assert first[COL["omega_hat"]] == 0.0
    assert first[COL["theta_est"]] == first[COL["theta_m"]]  # the 3D view draws q_θ
    assert first[COL["r_v"]] == 0.0  # not the baseline's: the column keeps the buffer's zero
