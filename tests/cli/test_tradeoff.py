"""``diffobs run`` of a trade-off study, its page and its claims, as a user runs them."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent
EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
SHORT = [
    "--set", "duration=2", "--set", "tradeoff.seeds=2", "--set", "tradeoff.late=[1, 2]",
    "--set", "tradeoff.only=[immersion-invariance, finite-difference]",
]  # fmt: skip


def diffobs(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(BIN / "diffobs"), *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    """The shipped study, short; its frontier checks judged on 2-s runs."""
    out = tmp_path_factory.mktemp("study")
    checks = (
        "tradeoff.checks=[{name: quiet enough, estimator: immersion-invariance, "
        "settles_within: 1.0, late_rms_below: 1.0}, {name: too strict, estimator: "
        "finite-difference, settles_within: 1.0, late_rms_below: 1.0e-9}]"
    )
    result = diffobs("run", str(EXPERIMENTS / "tradeoff.yaml"), *SHORT, "--set", checks,
                     "--out-dir", str(out), cwd=out)  # fmt: skip
    # one check fails: named with its value, exit 1, and the files are whole all the same
    assert result.returncode == 1, result.stderr
    assert "check failed: too strict in tradeoff: late RMS of v_bar at t_s ≤ 1 s" in result.stderr
    assert "17 settings, checks 1/2 passed" in result.stdout, result.stdout
    return out / "tradeoff"


def test_the_study_writes_its_csv_and_json(study):
    lines = (study / "tradeoff.csv").read_text().splitlines()
    assert lines[0] == (
        "estimator,setting,v_bar_0,omega_bar_0,t_s_v,t_s_omega,late_rms_v,late_rms_v_se,"
        "late_rms_omega,late_rms_omega_se,prediction_rms,prediction_rms_se"
    )
    assert len(lines) == 1 + 10 + 7
    data = json.loads((study / "tradeoff.json").read_text())
    assert [c["passed"] for c in data["checks"]] == [True, False]
    assert not list(study.glob("*.part"))


def test_its_page_draws_each_frontier(study, tmp_path):
    result = diffobs("report", str(study / "tradeoff.json"), "--figures-dir", str(tmp_path),
                     "--format", "png", cwd=tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr
    page = (study / "tradeoff.html").read_text()
    assert page.count("<svg") == 1 and "paper's gains" in page and "FAIL" in page
    assert (tmp_path / "tradeoff.png").stat().st_size > 10_000


def test_checks_lists_the_studys_claims(study):
    result = diffobs("checks", str(study.parent), cwd=study)
    assert result.returncode == 1
    rows = [line for line in result.stdout.splitlines() if line.startswith("tradeoff ")]
    assert len(rows) == 2 and rows[0].split()[-3:] == ["≤", "1", "pass"]
    assert rows[1].split()[-3:] == ["≤", "1e-09", "FAIL"]


def test_a_study_refuses_o_and_a_bad_page_is_one_line(experiments, tmp_path):
    result = diffobs("run", str(experiments / "tradeoff.yaml"), "-o", "x.mcap", cwd=tmp_path)
    assert result.returncode == 2 and "trade-off study" in result.stderr
    (tmp_path / "tradeoff.json").write_text('{"kind": "run"}')
    result = diffobs("report", str(tmp_path / "tradeoff.json"), cwd=tmp_path)
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1, result.stderr
    assert "not a trade-off study's JSON" in result.stderr
    result = diffobs("report", str(tmp_path / "tradeoff.json"), str(experiments), cwd=tmp_path)
    assert result.returncode == 2 and "studies only" in result.stderr
