"""The fitted rate ρ and constant m of eq. (13)."""

from __future__ import annotations

import numpy as np
from diffobs.core.runs.fit import fit_exponential
from diffobs.reports import open_run
from diffobs.reports.run_page.metrics import run_metrics


def test_fit_recovers_a_known_exponential():
    t = np.linspace(0, 5, 5001)
    fit = fit_exponential(t, 2.5 * np.exp(-3.0 * t))
    assert abs(fit.rho - 3.0) < 1e-9 and abs(fit.m - 1.0) < 1e-9


def test_fitted_rho_agrees_with_the_slope_of_log_omega_bar(clean_open_loop_mcap):
    """On a noise-free run the report's ρ for ω̄ equals an independent fit of log|ω̄|."""
    run = open_run(clean_open_loop_mcap)
    (omega,) = [m for m in run_metrics(run) if m.name == "omega_bar"]
    data = run.signals("/observer/error")
    t, w = data["t"], np.abs(data["omega_bar"])
    window = (t >= omega.fit.t0) & (t <= omega.fit.t1)
    # Independently: numpy's least squares with weights 1 on the same window ...
    (slope, _), *_ = np.linalg.lstsq(
        np.column_stack([t[window], np.ones(window.sum())]), np.log(w[window]), rcond=None
    )
    assert abs(omega.fit.rho + slope) <= 1e-9 * abs(slope)
    # ... and the secant of log|ω̄| across the window, which an exponential makes equal to it.
    secant = (np.log(w[window][0]) - np.log(w[window][-1])) / (t[window][-1] - t[window][0])
    assert abs(omega.fit.rho - secant) <= 0.05 * secant, (omega.fit.rho, secant)
    # The paper's claim: at least the globally guaranteed rate a1 + fω1 (docs/design.md §Slips).
    assert omega.fit.rho >= run.spec["observer"]["a1"] + run.spec["friction"]["fw1"]
    # m is the tightest constant: the bound touches the data somewhere in the window.
    bound = omega.fit.bound(t[window], w[window][0])
    assert np.all(w[window] <= bound * (1 + 1e-12)) and np.isclose((w[window] / bound).max(), 1)


def test_r_v_bar_decays_at_a3_over_4(clean_open_loop_mcap):
    """Once θ̄ ≈ 0, eq. (22) is ṙ_v = −(a3/4)·r̄_v: the fitted rate is a3/4 (2.25 for a3 = 9)."""
    run = open_run(clean_open_loop_mcap)
    (r_v,) = [m for m in run_metrics(run) if m.name == "r_v_bar"]
    assert abs(r_v.fit.rho - run.spec["observer"]["a3"] / 4) <= 0.01 * r_v.fit.rho, r_v.fit
