"""The open-loop excitation controller (docs/design.md §Controllers): its lines, its rms and
symmetries on the log, the plant under it against DOP853 (tests/reference.py), the closed
path of the steady state, and its seeds."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from diffobs.core import COL, load_spec, simulate_arrays
from diffobs.core.sim.params import model_of
from reference import excitation_lines, reference_solution

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"
SPEC = "identify_excitation.yaml"
EPS = np.finfo(float).eps


def _spec(experiments, *overrides):
    return load_spec(experiments / SPEC, ["checks=[]", *overrides]).spec


def _period_ticks(spec) -> int:
    """Log ticks per period T = 1/lo (a whole number for the shipped spec: 20 s at 1 kHz)."""
    ticks = spec.log.rate_hz / spec.controller.band_hz[0]
    assert ticks == round(ticks)
    return round(ticks)


@pytest.fixture(scope="module")
def shipped() -> tuple:
    """The shipped 60 s run (three periods), with its noise: the plant is open loop, so the
    noise reaches only the measurements and the observer."""
    spec = _spec(EXPERIMENTS)
    return spec, simulate_arrays(spec)


def test_lines_lie_in_the_band_with_the_designed_counts(experiments):
    """[0.05, 1.0] Hz: u1 on k = 1, 3, …, 19 (10 lines), u2 on k = 2, 6, 10, 14, 18 (5);
    [0.1, 0.35]: hi/lo = 3.5, so u1 on k = 1, 3 and u2 on k = 2 alone. Amplitudes
    rms·√(2/n)."""
    for band, k1, k2 in [
        ((0.05, 1.0), range(1, 20, 2), range(2, 19, 4)),
        ((0.1, 0.35), (1, 3), (2,)),
    ]:
        spec = _spec(experiments, f"controller.band_hz=[{band[0]}, {band[1]}]")
        q = model_of(spec)
        lines, n1 = q.lines, q.n_u1
        assert lines.shape == (len(k1) + len(k2), 3) and n1 == len(k1)
        f = lines[:, 0] / (2 * math.pi)
        np.testing.assert_allclose(f, band[0] * np.array([*k1, *k2]), rtol=1e-15)
        assert f.min() >= band[0] and f.max() <= band[1] * (1 + 1e-9)
        rms = spec.controller.rms
        np.testing.assert_allclose(lines[:n1, 1], rms.u1 * math.sqrt(2 / len(k1)), rtol=1e-15)
        np.testing.assert_allclose(lines[n1:, 1], rms.u2 * math.sqrt(2 / len(k2)), rtol=1e-15)
        assert ((lines[:, 2] >= 0) & (lines[:, 2] < 2 * math.pi)).all()
    # the other controllers carry no lines
    other = model_of(_spec(experiments, "controller={kind: position-feedback, kx: 4, kc: 3.75}"))
    assert other.lines.shape == (0, 3) and other.n_u1 == 0


def test_rms_over_a_period_is_the_specs(shipped):
    """Equally spaced samples integrate a trigonometric polynomial of degree < N exactly over
    its period (the rectangle rule); u² has degree 2·19 = 38 harmonics of f0, far below the
    N = 20 000 samples of a period, so the sampled rms equals the rms up to rounding:
    N additions of terms ≤ max u², a relative error ≤ N·ε ≈ 4e-12."""
    spec, rows = shipped
    n = _period_ticks(spec)
    for channel, rms in (("u1", spec.controller.rms.u1), ("u2", spec.controller.rms.u2)):
        for p in range(len(rows) // n):
            u = rows[p * n : (p + 1) * n, COL[channel]]
            assert math.isclose(math.sqrt(np.mean(u**2)), rms, rel_tol=n * EPS), (channel, p)


def test_half_wave_symmetries_on_the_log(shipped):
    """u1(t + T/2) = −u1(t) and u2(t + T/4) = −u2(t). Each term's argument w·t + φ is rounded
    to ≤ ε·(w·t_max + 2π) in the kernel, so the sums differ by ≤ Σ A·ε·(w·t_max + 2π),
    doubled for the two times compared and for sin's own rounding."""
    spec, rows = shipped
    q = model_of(spec)
    n, t_max = _period_ticks(spec), rows[-1, COL["t"]]
    for channel, shift, lines in (
        ("u1", n // 2, q.lines[: q.n_u1]),
        ("u2", n // 4, q.lines[q.n_u1 :]),
    ):
        u = rows[:, COL[channel]]
        bound = 4 * EPS * np.sum(lines[:, 1] * (lines[:, 0] * t_max + 2 * math.pi + 1))
        assert np.abs(u[shift:] + u[:-shift]).max() <= bound, channel
        assert np.abs(u).max() > 1e6 * bound  # not trivially zero


def _plant_errors(spec) -> dict[str, float]:
    rows = simulate_arrays(spec)
    ref = reference_solution(spec.model_dump(mode="python"), rows[:, COL["t"]])
    names = ("x", "y", "theta", "v", "omega", "u1", "u2", "tau1", "tau2")
    return {name: float(np.max(np.abs(rows[:, COL[name]] - ref[name]))) for name in names}


@pytest.mark.slow
def test_plant_under_excitation_matches_dop853_at_order_four(experiments):
    """The plant (eqs. 3–4) under the multisine against solve_ivp DOP853 (rtol 1e-10, atol
    1e-12) of the same input, written independently from docs/design.md: halving dt from
    1e-3 s divides RK4's error on x, y, θ, ω by 2⁴ = 16 (order 4: within [11, 23], where
    order 3 gives 8 and order 5, 32); at the shipped dt = 1e-4 s, the error is below the
    error at 1e-3 s (which order 4 puts 10⁴ higher, the rest being the reference's own) and
    u, τ agree to rounding. v is left out of the order: at dt/2 its error (~1.5e-11) is
    already the reference's own. u2's rms is 0.6 rad/s² here (the shipped spec's is 0.3),
    so that ω's error at dt/2 stands above the reference's too."""
    base = ["noise={kind: none}", "duration=20", "controller.rms.u2=0.6"]
    coarse = _plant_errors(_spec(experiments, *base, "integrator.dt=1e-3"))
    half = _plant_errors(_spec(experiments, *base, "integrator.dt=5e-4"))
    shipped = _plant_errors(_spec(experiments, *base))
    for name in ("x", "y", "theta", "omega"):
        assert 11 <= coarse[name] / half[name] <= 23, (name, coarse[name], half[name])
    for name in ("x", "y", "theta", "v", "omega"):
        assert shipped[name] <= max(coarse[name], 1e-10), (name, shipped, coarse)
    for name in ("u1", "u2", "tau1", "tau2"):
        assert shipped[name] <= 1e-13, (name, shipped[name])


def test_steady_state_is_periodic_and_the_path_closed(experiments):
    """Two solutions under one input contract at least as e^{−f1·t} (friction odd and
    increasing with slope ≥ fv1, fω1), and z(t) and z(t + T) are two such solutions: over
    each period, max |v(t + T) − v(t)| shrinks by at least e^{−fv1·T} and |ω(t + T) − ω(t)|
    by e^{−fω1·T} (0.05 and 0.074 for T = 20 s). With v, ω periodic, θ and then x, y become
    T-periodic: their period-to-period drift vanishes too, and the excursion stays bounded
    (docs/design.md §Controllers)."""
    spec = _spec(experiments, "duration=100", "noise={kind: none}")
    rows = simulate_arrays(spec)
    n, f = _period_ticks(spec), spec.friction
    T = 1 / spec.controller.band_hz[0]
    periods = len(rows) // n
    drift = {}
    for name in ("x", "y", "theta", "v", "omega"):
        s = rows[: periods * n, COL[name]].reshape(periods, n)
        drift[name] = list(np.abs(s[1:] - s[:-1]).max(axis=1))
    floor = 1e-12  # rounding and RK4's error, where the contraction has reached them
    for name, rate in (("v", f.fv1), ("omega", f.fw1)):
        for early, late in zip(drift[name], drift[name][1:], strict=False):
            assert late <= math.exp(-rate * T) * early + floor, (name, drift[name])
    for name in ("x", "y", "theta"):
        assert drift[name][-1] <= 1e-4 * drift[name][0], (name, drift[name])
    assert np.hypot(rows[:, COL["x"]], rows[:, COL["y"]]).max() < 1.0  # measured 0.73 m


def test_speeds_spread_both_ways_beyond_the_coulomb_knee(shipped):
    """The shipped excitation drives v and ω well past 3/α (where tanh(α·v) reaches 0.995)
    in both directions, for a good share of the samples."""
    spec, rows = shipped
    f = spec.friction
    for name, knee in (("v", 3 / f.alpha1), ("omega", 3 / f.alpha2)):
        s = rows[:, COL[name]]
        assert (s > knee).mean() > 0.3 and (s < -knee).mean() > 0.3, name
        assert s.max() > 10 * knee and s.min() < -10 * knee, name


def test_phases_follow_the_seed_and_leave_the_noise_as_it_was(experiments):
    """Same seed, same phases; another seed, other phases (the frequencies and amplitudes
    stay); the noise is the first child stream's as before: its first draws for seed 1 are
    those the project drew before the excitation controller existed (recorded then), and
    the phases are the second child's uniform draws on [0, 2π)."""
    a, b = model_of(_spec(experiments)), model_of(_spec(experiments))
    c = model_of(_spec(experiments, "seed=2"))
    np.testing.assert_array_equal(a.lines, b.lines)
    np.testing.assert_array_equal(a.lines[:, :2], c.lines[:, :2])
    assert not np.any(a.lines[:, 2] == c.lines[:, 2])
    second = np.random.Generator(np.random.PCG64(np.random.SeedSequence(1).spawn(2)[1]))
    np.testing.assert_array_equal(a.lines[:, 2], second.uniform(0, 2 * math.pi, len(a.lines)))
    rows = simulate_arrays(_spec(experiments, "duration=0.001"))
    noise = rows[:, [COL["noise_x"], COL["noise_y"], COL["noise_theta"]]]
    before = 0.01 * np.array(
        [
            [-0.6403185283986665, 0.39277271540066333, -0.3931523837068824],
            [1.0972743902540472, -2.6728077553160707, -1.1072635659337238],
        ]
    )
    np.testing.assert_array_equal(noise, before)
    # and the independent reference draws the kernel's lines from the documented recipe
    u1, u2 = excitation_lines(_spec(experiments).model_dump(mode="python"))
    np.testing.assert_allclose([p for _, _, p in u1 + u2], a.lines[:, 2], rtol=0, atol=0)


def test_a_run_writes_no_target_channel_and_reports(experiments, tmp_path):
    """End to end: `diffobs run` then `diffobs report` of a short excitation run; it has no
    target, so no /regulation/error."""
    from click.testing import CliRunner
    from diffobs.cli.main import main

    out = tmp_path / "exc.mcap"
    runner = CliRunner()
    result = runner.invoke(
        main, ["run", str(experiments / SPEC), "--set", "duration=2", "-o", str(out), "-q"]
    )
    assert result.exit_code == 0, result.output
    result = runner.invoke(main, ["report", str(out), "-o", str(tmp_path / "exc.html")])
    assert result.exit_code == 0, result.output
    info = runner.invoke(main, ["info", str(out)])
    assert "/control" in info.output and "/regulation/error" not in info.output
