"""``diffobs tune`` (docs/design.md §Tuning), judged against the truth it never reads.

The paper's open loop with σ = 0.01 drawn on x, y and θ independently, the filters
believing in no friction (a model error, so the best q is not the smallest): the EKF tuned
by its innovation likelihood has a late RMS of v̄ within 1.25× of the best of a q sweep
judged by the truth (measured: 0.0028 against 0.0031). The kinematic EKF's tuned q is
measured in docs/design.md §Tuning: it improves on the shipped q but does not reach the
truth's best, which makes the filter's pose lag."""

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


def _late_rms(run: Path, folder: Path, sets: list[str]) -> float:
    loaded = load_spec(SPEC, sets, recording=True)
    out = folder / f"e{len(list(folder.iterdir()))}.mcap"
    result = run_estimate(plan_estimate(loaded, run, Sources()), out)
    return result.summary["metrics"]["v_bar"]["late_rms"]


@pytest.mark.slow
def test_the_tuned_ekf_is_near_the_truths_best_q(noisy_run, tmp_path):
    sweep = {
        q: _late_rms(noisy_run, tmp_path, [*EKF, f"observer.process_noise={{v: {q}, omega: {q}}}"])
        for q in SWEEP
    }
    best = min(sweep.values())
    out = tmp_path / "tuned.yaml"
    tuned = diffobs.tune(noisy_run, SPEC, *EKF, out=out)
    assert tuned.objective == "the innovation log-likelihood"
    assert tuned.score[1] < tuned.score[0]  # −ln L went down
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
    assert late <= 1.25 * best, (late, best, sweep)


@pytest.mark.slow
def test_the_tuned_kinematic_ekf_improves_on_its_shipped_q(noisy_run, tmp_path):
    sets = ["observer={kind: kinematic-ekf}", "noise.shared=false", "checks=[]"]
    shipped = _late_rms(noisy_run, tmp_path, sets)
    tuned = diffobs.tune(noisy_run, SPEC, *sets)
    values = [f"observer.process_noise.{k}={tuned.values[f'observer.process_noise.{k}']}"
              for k in ("v", "omega")]  # fmt: skip
    late = _late_rms(noisy_run, tmp_path, [*sets, *values])
    assert late < 0.25 * shipped, (late, shipped)  # measured: 0.0024 against 0.0149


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
