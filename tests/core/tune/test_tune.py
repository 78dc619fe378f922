"""``diffobs tune`` (docs/design.md §Tuning), judged against the truth it never reads.

The paper's open loop with σ = 0.01 drawn on x, y and θ independently, the filters
believing in no friction (a model error, so the best q is not the smallest): the EKF tuned
by its innovation likelihood has a late RMS of v̄ within 1.25× of the best of a q sweep
judged by the truth (measured: 0.0028 against 0.0031); the kinematic EKF tuned by its pose
prediction at 1 s too (0.0011 against 0.0009), and by its likelihood it improves on its
shipped q (docs/design.md §Tuning says why it stops short of the best there)."""

from __future__ import annotations

from pathlib import Path

import diffobs
import pytest
import yaml
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.core import Sources, load_spec, plan_estimate, run_estimate

SPEC = Path(__file__).resolve().parents[3] / "experiments" / "paper_open_loop.yaml"
BELIEF = "{fv1: 0, fv2: 0, alpha1: 1, fw1: 0, fw2: 0, alpha2: 1}"
EKF = [f"observer={{kind: ekf, friction: {BELIEF}}}", "noise.shared=false", "checks=[]"]
SWEEP = [1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0]


@pytest.fixture(scope="module")
def noisy_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("tune") / "run.mcap"
    sets = [a for s in EKF for a in ("--set", s)]
    result = CliRunner().invoke(main, ["run", str(SPEC), *sets, "-o", str(out), "-q"])
    assert result.exit_code in (0, 1), result.output
    return out


def _sweep(run: Path, folder: Path, base: list[str]) -> float:
    """The best late RMS of v̄ over q_v = q_ω in :data:`SWEEP`, judged by the truth."""
    return min(
        _late_rms(run, folder, [*base, f"observer.process_noise={{v: {q}, omega: {q}}}"])
        for q in SWEEP
    )


def _late_rms(run: Path, folder: Path, sets: list[str]) -> float:
    loaded = load_spec(SPEC, sets, recording=True)
    out = folder / f"e{len(list(folder.iterdir()))}.mcap"
    result = run_estimate(plan_estimate(loaded, run, Sources()), out)
    return result.summary["metrics"]["v_bar"]["late_rms"]


@pytest.mark.slow
def test_the_tuned_ekf_is_near_the_truths_best_q(noisy_run, tmp_path):
    best = _sweep(noisy_run, tmp_path, EKF)
    out = tmp_path / "tuned.yaml"
    tuned = diffobs.tune(noisy_run, SPEC, *EKF, out=out)
    assert tuned.objective == "the innovation log-likelihood"
    assert tuned.score[1] > tuned.score[0]  # ln L went up
    text = out.read_text("utf-8")
    assert "# tuned; was 0.01" in text and "--set observer.process_noise.v=" in text
    # TUNED.yaml runs as a spec: the estimate with it is the tuned filter
    result = CliRunner().invoke(
        main, ["estimate", str(noisy_run), "--spec", str(out), "-o", str(tmp_path / "t.mcap"), "-q"]
    )
    assert result.exit_code in (0, 1), result.output
    late = diffobs.load(tmp_path / "t.mcap").summary["metrics"]["v_bar"]["late_rms"]
    assert yaml.safe_load(text)["observer"]["process_noise"]["v"] == pytest.approx(
        tuned.values["observer.process_noise.v"], rel=1e-7
    )
    assert late <= 1.25 * best, (late, best)


KINEMATIC = ["observer={kind: kinematic-ekf}", "noise.shared=false", "checks=[]"]


def _tuned_late_rms(run: Path, folder: Path, sets: list[str], **options) -> float:
    tuned = diffobs.tune(run, SPEC, *sets, **options)
    values = [f"observer.process_noise.{k}={tuned.values[f'observer.process_noise.{k}']}"
              for k in ("v", "omega")]  # fmt: skip
    return _late_rms(run, folder, [*sets, *values])


@pytest.mark.slow
def test_the_kinematic_ekf_tuned_by_its_likelihood_improves_on_its_shipped_q(noisy_run, tmp_path):
    shipped = _late_rms(noisy_run, tmp_path, KINEMATIC)
    late = _tuned_late_rms(noisy_run, tmp_path, KINEMATIC)
    assert late < 0.25 * shipped, (late, shipped)  # measured: 0.0024 against 0.0149


@pytest.mark.slow
def test_the_kinematic_ekf_tuned_by_its_long_prediction_is_near_the_truths_best(
    noisy_run, tmp_path
):
    sets = [*KINEMATIC, "diagnostics.horizons=[1, 100, 1000]"]
    late = _tuned_late_rms(noisy_run, tmp_path, sets, by="prediction")
    best = _sweep(noisy_run, tmp_path, KINEMATIC)
    assert late <= 1.25 * best, (late, best)  # measured: 0.0011 against 0.0009


def test_nothing_to_tune_and_nothing_to_read_are_one_line(noisy_run, tmp_path):
    wheel = ["--set", "observer={kind: wheel-odometry}"]
    result = CliRunner().invoke(main, ["tune", str(noisy_run), "--spec", str(SPEC), *wheel])
    assert result.exit_code == 2
    assert "nothing to tune" in result.output or "wheel speeds" in result.output
    assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1
    bad = CliRunner().invoke(
        main, ["tune", str(noisy_run), "--spec", str(SPEC), "--set", EKF[0], "--from", "99"]
    )
    assert bad.exit_code == 2 and "outside the log's span" in bad.output


@pytest.mark.slow
def test_an_r_the_log_does_not_give_is_tuned_too(tmp_path):
    """A pose without covariance (an Odometry whose covariance is 0) and R 'auto': the
    estimate refuses it, tune searches σ_x = σ_y and σ_θ with q and finds the noise drawn
    (σ = 0.01 on x and y; θ is exact, and its σ goes towards its lower bound)."""
    import numpy as np
    from ros_forms import write_rosbag2

    rng = np.random.default_rng(4)
    t = np.arange(600) * 0.01
    x = 0.4 * t + 0.3 * np.sin(2.0 * t) + 0.01 * rng.standard_normal(len(t))
    y = 0.01 * rng.standard_normal(len(t))
    epoch = 1_760_000_000_000_000_000
    entries = [("/odom", "nav_msgs/msg/Odometry", epoch + int(round(k * 1e7)),
                {"stamp_ns": epoch + int(round(k * 1e7)), "frame": "odom",
                 "pose": (float(x[k]), float(y[k]), 0.0), "v": 0.0, "omega": 0.0})
               for k in range(len(t))]  # fmt: skip
    bag = write_rosbag2(tmp_path / "straight", entries)
    sets = ["observer={kind: kinematic-ekf}", "log.rate_hz=100", "checks=[]"]
    refused = CliRunner().invoke(
        main, ["estimate", str(bag), "--spec", str(SPEC), "--pose", "/odom",
               *[a for s in sets for a in ("--set", s)], "-o", str(tmp_path / "e.mcap")],
    )  # fmt: skip
    assert refused.exit_code == 2 and "covariance" in refused.output
    tuned = diffobs.tune(bag, SPEC, *sets, pose="/odom", since=0.0)
    assert set(tuned.values) == {
        "observer.process_noise.v", "observer.process_noise.omega",
        "observer.measurement_noise.x", "observer.measurement_noise.y",
        "observer.measurement_noise.theta",
    }  # fmt: skip
    assert tuned.values["observer.measurement_noise.x"] == pytest.approx(0.01, rel=0.15)
    assert tuned.values["observer.measurement_noise.theta"] < 1e-3
