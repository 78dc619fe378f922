"""The pose prediction error (docs/design.md §Pose prediction) against what it must be: a
velocity error δ on a straight line gives an error δ·k·Δ exactly, and the prediction with
the model and a held input is the model's solution by scipy's DOP853 at rtol 1e-12."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from diffobs.core import load_spec
from diffobs.core.runs.prediction import MAX_STARTS, PosePrediction, position_rms
from diffobs.core.signals import COL, N_COLUMNS
from scipy.integrate import solve_ivp

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"


def _rows(t, x, y, th, v_hat, w_hat, u=(0.0, 0.0)):
    rows = np.zeros((len(t), N_COLUMNS))
    rows[:, COL["t"]] = t
    for name, value in (("x_m", x), ("y_m", y), ("theta_m", th), ("x_est", x), ("y_est", y),
                        ("theta_est", th), ("v_hat", v_hat), ("omega_hat", w_hat),
                        ("u1", u[0]), ("u2", u[1])):  # fmt: skip
        rows[:, COL[name]] = value
    return rows


def test_a_velocity_error_grows_the_error_by_the_horizon():
    spec = load_spec(SPEC, ["observer={kind: finite-difference, cutoff_hz: 5}"]).spec
    tick, n, v, delta = 1e-3, 5000, 0.4, 0.01
    t = np.arange(n) * tick
    rows = _rows(t, v * t, 0.0 * t, 0.0 * t, v + delta, 0.0)
    prediction = PosePrediction(spec, tick, tick, n)
    for block in np.array_split(rows, 9):
        prediction.add(block)
    got = prediction.result()
    assert got["model"] == "kinematic" and got["interval"] == tick
    for h in got["horizons"]:
        assert h["x"] == pytest.approx(delta * h["k"] * tick, rel=1e-9)
        assert h["y"] == h["theta"] == 0.0
        assert 0.9 * MAX_STARTS <= h["starts"] <= MAX_STARTS  # spread over the run
    assert position_rms(got) == pytest.approx(delta * 100 * tick, rel=1e-9)


def test_with_a_model_the_prediction_is_the_models_solution():
    spec = load_spec(SPEC, ["observer={kind: ekf}"]).spec
    f = spec.observer_friction
    u1, u2 = 0.8, -0.5

    def model(_, s):
        x, y, th, v, w = s
        return [np.cos(th) * v, np.sin(th) * v, w,
                u1 - f.fv1 * v - f.fv2 * np.tanh(f.alpha1 * v),
                u2 - f.fw1 * w - f.fw2 * np.tanh(f.alpha2 * w)]  # fmt: skip

    tick, n = 1e-3, 400
    t = np.arange(n) * tick
    exact = solve_ivp(model, (0, t[-1]), [0.1, 0.2, 0.3, 0.05, -0.1], method="DOP853",
                      t_eval=t, rtol=1e-12, atol=1e-14).y  # fmt: skip
    rows = _rows(t, exact[0], exact[1], exact[2], exact[3], exact[4], (u1, u2))
    prediction = PosePrediction(spec, tick, tick, n)
    prediction.add(rows)
    got = prediction.result()
    assert got["model"] == "the spec's model"
    for h in got["horizons"]:  # RK4 with a 1 ms step, against DOP853
        assert h["starts"] == n - 100
        assert max(h["x"], h["y"], h["theta"]) < 1e-10
