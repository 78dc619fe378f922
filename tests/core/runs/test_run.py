"""The shipped paper scenarios do what the paper shows (the numbers of the paper's section IV)."""

from __future__ import annotations

import numpy as np
from diffobs.core import COL, load_spec, simulate_arrays


def test_closed_loop_regulates(paper_closed_loop_path):
    """Section IV-B: ‖z̃(T)‖ ≤ 0.05·‖z̃(0)‖ and |θ̃(T)| ≤ 0.15 rad with the observer in the loop."""
    spec = load_spec(paper_closed_loop_path).spec
    rows = simulate_arrays(spec)
    z_err = np.hypot(rows[:, COL["x_err"]], rows[:, COL["y_err"]])
    assert z_err[0] == np.hypot(0.1 - 4, 0.2 - 3)  # the paper's z(0) and z_d
    assert z_err[-1] <= 0.05 * z_err[0], (z_err[-1], z_err[0])
    assert abs(rows[-1, COL["theta_err"]]) <= 0.15, rows[-1, COL["theta_err"]]


def test_open_loop_observer_converges_without_noise(paper_open_loop_path):
    """Section IV-A with n = 0: v̄ and ω̄ go to zero (Proposition 1)."""
    rows = simulate_arrays(load_spec(paper_open_loop_path, ["noise.std=0"]).spec)
    late = rows[:, COL["t"]] >= 5.0
    assert np.abs(rows[late, COL["v_bar"]]).max() <= 1e-6
    assert np.abs(rows[late, COL["omega_bar"]]).max() <= 1e-6
