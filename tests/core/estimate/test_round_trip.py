"""``diffobs estimate`` over a diffobs run of the paper's open loop gives back the run's own
estimate, up to what holding the logged inputs between their samples allows.

In the run, the measurement z_m = z + n and the input u are continuous between log ticks
(the noise n is held between draws, which fall on ticks). The estimate sees only the ticks
and holds each input there, so over a tick of length h the held θ_m trails the true one by
θ(t) − θ(t_k) and the held u2 by u2(t) − u2(t_k). On the ω̂ channel (θ_m is the same at
the ticks) the difference e = ω_I,est − ω_I,run obeys, to first order in h,

    ė = −λ(t)·e + λ(t)·a1·(θ(t) − θ(t_k)) − (u2(t) − u2(t_k)),  λ = a1 + f̂ω′(ω̂) ≥ a1 + f̂ω1,

whose forcing averages (h/2)·(λ·a1·ω − u̇2) over a tick. By the comparison lemma

    |ω̂_est(t_k) − ω̂_run(t_k)| ≤ (h/2)·sup|λ·a1·ω − u̇2| / (a1 + f̂ω1)          (bound)

and both channels' differences are first order in h. ω, ω̂ and u̇2 come from the run
logged at every step; u̇2 from differences within a noise draw.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from diffobs.core import Sources, load_spec, plan_estimate, run_estimate, run_spec
from diffobs.reports.read.runfile import open_run

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
DURATION = 6.0
RATES = (1000, 10000)  # the paper's log rate, and the integration rate (dt = 1e-4)
TRANSIENT = 2.0  # s: the spec's own checks judge the errors after it


@pytest.fixture(scope="module")
def pairs(tmp_path_factory):
    """Per log rate: (the run, its estimate), both opened."""
    out = {}
    folder = tmp_path_factory.mktemp("round_trip")
    for rate in RATES:
        loaded = load_spec(SPEC, [f"duration={DURATION}", f"log.rate_hz={rate}"])
        run_spec(loaded, folder / f"run{rate}.mcap")
        plan = plan_estimate(loaded, folder / f"run{rate}.mcap", Sources())
        run_estimate(plan, folder / f"est{rate}.mcap")
        out[rate] = open_run(folder / f"run{rate}.mcap"), open_run(folder / f"est{rate}.mcap")
    return out


def _difference(pair, field: str) -> np.ndarray:
    run, est = pair
    a, b = run.signals("/observer/estimate"), est.signals("/observer/estimate")
    assert np.array_equal(a["t"], b["t"])
    return np.abs(a[field] - b[field])


def _omega_bound(dense, h: float) -> float:
    """The (bound) above, from the run logged at every step (dt = 1e-4, draws every 10)."""
    spec = dense.spec
    a1, belief = spec["observer"]["a1"], spec["friction"]  # observer.friction: plant
    omega_hat = dense.signals("/observer/estimate")["omega_hat"]
    omega = dense.signals("/robot/state")["omega"]
    u2 = dense.signals("/control")["u2"]
    dt = spec["integrator"]["dt"]
    lam = (
        a1
        + belief["fw1"]
        + belief["fw2"]
        * belief["alpha2"]
        / np.cosh(np.minimum(belief["alpha2"] * np.abs(omega_hat), 300.0)) ** 2
    )
    u2_dot = np.diff(u2) / dt
    per_draw = round(1.0 / (dt * spec["noise"]["rate_hz"]))
    within = (np.arange(len(u2_dot)) % per_draw) != per_draw - 1  # not across a new draw
    forcing = np.abs(lam[:-1] * a1 * omega[:-1] - u2_dot)[within]
    return 0.5 * h * forcing.max() / (a1 + belief["fw1"])


@pytest.mark.parametrize("rate", RATES)
def test_omega_hat_within_the_bound_of_holding(pairs, rate):
    bound = _omega_bound(pairs[10000][0], 1.0 / rate)
    measured = _difference(pairs[rate], "omega_hat").max()
    assert 0 < measured <= bound, (measured, bound)
    assert measured > bound / 3  # and the bound is not vacuous: measured 0.61 of it


@pytest.mark.parametrize("field", ["v_hat", "omega_hat", "theta_hat"])
def test_the_difference_is_first_order_in_the_sample_interval(pairs, field):
    """Ten times the interval, ten times the difference (the O(h²) rest is 0.3% here)."""
    ratio = _difference(pairs[1000], field).max() / _difference(pairs[10000], field).max()
    assert 9.5 < ratio < 10.5, ratio


@pytest.mark.parametrize("rate", RATES)
def test_after_the_transient_the_errors_stay_within_one_and_a_half_times(pairs, rate):
    run, est = pairs[rate]
    for field in ("v_bar", "omega_bar"):
        online, offline = run.signals("/observer/error"), est.signals("/observer/error")
        late = online["t"] >= TRANSIENT
        assert np.abs(offline[field][late]).max() <= 1.5 * np.abs(online[field][late]).max()


def test_the_first_tick_is_the_runs_own(pairs):
    """Same initial observer state, same first sample: the same v̂(0), ω̂(0), bit for bit."""
    for field in ("v_hat", "omega_hat", "theta_hat", "r_v"):
        assert _difference(pairs[1000], field)[0] == 0.0


def test_the_estimate_is_a_run_report_info_and_checks_read(pairs):
    _, est = pairs[1000]
    assert est.is_estimate and est.missing == []
    assert est.status == "ok" and est.spec["duration"] == DURATION
    record = est.estimate
    assert record["pose"] == {"topic": "/robot/measurement", "time": "log", "samples": 6001}
    assert record["truth"]["topic"] == "/robot/state"
    assert "zero-order hold" in record["hold"]
    assert est.spec["noise"] == {"kind": "none"}
    assert "noise_x" not in est.fields["/robot/measurement"]
    names = [c["name"] for c in est.summary["checks"]]
    assert "v̄ stays near zero under noise" in names
