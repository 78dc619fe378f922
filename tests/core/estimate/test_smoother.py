"""``diffobs estimate --smooth``: the RTS smoother (docs/design.md §Smoother).

A robot driving straight along x (y_m = θ_m = 0) makes the kinematic EKF a linear Kalman
filter on (X, v): Ẋ = v, v̇ = w with E[w²] = q_v, x measured with variance σ². Its exact
discretisation between pose samples Δ apart is Φ = [[1, Δ], [0, 1]],
Q_d = q_v·[[Δ³/3, Δ²/2], [Δ²/2, Δ]] (the filter's RK4 of the Riccati equation and its
fourth-order exp(F·h) are exact here: the solutions are cubic polynomials and F is
nilpotent). For a linear Gaussian model the RTS smoother's mean is the batch posterior
mean, the minimiser of

    (s₀ − m₀)ᵀP₀⁻¹(s₀ − m₀) + Σₖ (sₖ₊₁ − Φ·sₖ)ᵀQ_d⁻¹(sₖ₊₁ − Φ·sₖ) + Σₖ₌₁ (zₖ − Xₖ)²/σ²,

which numpy solves here as one least-squares problem: the smoothed channel agrees with it to
1e-8. On the paper's open loop with no friction model in the EKF (a model error) the
smoothed v̄ is well below the filter's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from diffobs import load
from diffobs.cli.main import main
from ros_forms import write_rosbag2

EPOCH = 1_760_000_000_000_000_000
SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
SIGMA, Q, DT, N = 0.01, 0.5, 0.01, 300  # chosen: a 3 s log at 100 Hz
STD0 = (0.1, 1.0)  # the spec's initial_std of x and v


def _straight_log(path: Path) -> np.ndarray:
    rng = np.random.default_rng(11)
    t = np.arange(N) * DT
    x = 0.4 * t + 0.3 * np.sin(2.0 * t) + SIGMA * rng.standard_normal(N)
    entries = [
        ("/odom", "nav_msgs/msg/Odometry", EPOCH + int(round(k * DT * 1e9)),
         {"stamp_ns": EPOCH + int(round(k * DT * 1e9)), "frame": "odom",
          "pose": (float(x[k]), 0.0, 0.0), "v": 0.0, "omega": 0.0})
        for k in range(N)
    ]  # fmt: skip
    write_rosbag2(path, entries)
    return x


def _batch_mean(z: np.ndarray) -> np.ndarray:
    """The batch posterior mean of (X, v) at every sample (module docstring)."""
    phi = np.array([[1.0, DT], [0.0, 1.0]])
    qd = Q * np.array([[DT**3 / 3, DT**2 / 2], [DT**2 / 2, DT]])
    w_q = np.linalg.cholesky(np.linalg.inv(qd)).T  # wᵀw = Q_d⁻¹
    rows, rhs = [], []
    prior = np.zeros((2, 2 * N))
    prior[:, :2] = np.diag(1.0 / np.array(STD0))
    rows.append(prior)
    rhs.append(np.array([z[0], 0.0]) / np.array(STD0))
    for k in range(N - 1):
        block = np.zeros((2, 2 * N))
        block[:, 2 * k : 2 * k + 2] = -w_q @ phi
        block[:, 2 * k + 2 : 2 * k + 4] = w_q
        rows.append(block)
        rhs.append(np.zeros(2))
    for k in range(1, N):
        row = np.zeros((1, 2 * N))
        row[0, 2 * k] = 1.0 / SIGMA
        rows.append(row)
        rhs.append(np.array([z[k] / SIGMA]))
    a, b = np.vstack(rows), np.concatenate(rhs)
    return np.linalg.lstsq(a, b, rcond=None)[0].reshape(N, 2)


def test_the_smoothed_estimate_is_the_batch_posterior(tmp_path):
    z = _straight_log(tmp_path / "straight")
    out = tmp_path / "smoothed.mcap"
    observer = (
        f"observer={{kind: kinematic-ekf, process_noise: {{v: {Q}, omega: {Q}}}, "
        f"measurement_noise: {{x: {SIGMA}, y: {SIGMA}, theta: {SIGMA}}}, "
        f"initial_std: {{x: {STD0[0]}, y: 0.1, theta: 0.1, v: {STD0[1]}, omega: 1.0}}}}"
    )
    args = ["estimate", str(tmp_path / "straight"), "--spec", str(SPEC), "--set", observer,
            "--set", "log.rate_hz=100", "--set", "checks=[]", "--pose", "/odom", "--smooth",
            "-o", str(out), "-q"]  # fmt: skip
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    smoothed = load(out).channel("/observer/smoothed")
    batch = _batch_mean(z)
    assert len(smoothed["t"]) == N
    np.testing.assert_allclose(smoothed["x_hat"], batch[:, 0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(smoothed["v_hat"], batch[:, 1], rtol=0, atol=1e-8)
    np.testing.assert_allclose(smoothed["theta_hat"], 0.0, rtol=0, atol=1e-15)
    # the filter's last estimate is the smoother's (the recursion starts there), and the
    # smoothed σ_v is below the filter's everywhere before the end
    filtered = load(out).channel("/observer/estimate")
    assert smoothed["v_hat"][-1] == filtered["v_hat"][-1]
    assert (smoothed["sigma_v"][:-1] < filtered["sigma_v"][:-1]).all()


@pytest.mark.slow
def test_the_smoother_halves_the_late_error_of_an_ekf_without_friction(tmp_path):
    """The paper's open loop, σ = 0.01 drawn on x, y, θ independently, the EKF believing
    in no friction (a model error its q must absorb): the smoothed late RMS of v̄ and ω̄
    over [10, 20] s is below 0.6 of the filter's (measured: v̄ 0.0074 against 0.0147,
    ω̄ 0.0082 against 0.0153)."""
    belief = "{fv1: 0, fv2: 0, alpha1: 1, fw1: 0, fw2: 0, alpha2: 1}"
    sets = ["--set", f"observer={{kind: ekf, friction: {belief}}}", "--set", "noise.shared=false"]
    run = tmp_path / "run.mcap"
    result = CliRunner().invoke(main, ["run", str(SPEC), *sets, "-o", str(run), "-q"])
    assert result.exit_code == 0, result.output
    out = tmp_path / "smoothed.mcap"
    args = ["estimate", str(run), "--spec", str(SPEC), *sets, "--smooth", "-o", str(out), "-q"]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    summary = load(out).summary
    for signal in ("v_bar", "omega_bar"):
        filtered = summary["metrics"][signal]["late_rms"]
        smoothed = summary["smoothed"]["metrics"][signal]["late_rms"]
        assert smoothed < 0.6 * filtered, (signal, smoothed, filtered)
