"""The metrics table (reports/run_page/metrics.py): the late RMS over the run's second half for
every run, never over one sample; settling times (core/runs/merit.py) for noise-free runs only."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from diffobs.core import load_spec, run_spec
from diffobs.reports import open_run, render_report
from diffobs.reports.run_page.metrics import noisy_reason, run_metrics, signal_metrics

H = 1e-3  # s, the synthetic signals' sample interval
OPEN_LOOP = Path(__file__).resolve().parents[2] / "experiments" / "paper_open_loop.yaml"


@pytest.fixture(scope="module")
def noise_free_mcap(tmp_path_factory):
    out = tmp_path_factory.mktemp("free") / "free.mcap"
    run_spec(load_spec(OPEN_LOOP, ["duration=4", "noise={kind: none}"]), out)
    return out


def test_a_noisy_signal_has_its_late_rms_over_the_second_half_and_no_settling_time():
    """Under noise |e| is above 2 % of |e(0)| at the last sample: a settling time there would
    leave one sample to take the RMS over. The late RMS is over [T/2, T] instead."""
    t = np.arange(0, 4001) * H
    y = np.exp(-3 * t) + 0.05 * np.cos(997 * t)  # never within 2 % of y(0) = 1.05 for long
    m = signal_metrics(t, y, "v_bar", "v", "m/s", noisy="noisy run")
    late = y[t >= 2.0]
    assert len(late) == 2001
    assert m.late_rms == pytest.approx(np.sqrt(np.mean(late**2)), rel=1e-12)
    assert m.late_rms != pytest.approx(abs(y[-1]), rel=1e-3)  # not the last sample's |y|
    assert m.t_2pct is None and m.t_1e6 is None
    assert m.t_2pct_text == m.t_1e6_text == "— (noisy run)"


def test_a_noise_free_signal_settles_where_merit_says():
    """e = e^(−t/τ): t_s = τ·ln 50 to 2 %, τ·ln 1e6 to 1e-6 (to O(h²) by merit's interpolation)."""
    tau = 0.5
    t = np.arange(0, 10001) * H
    m = signal_metrics(t, 2.0 * np.exp(-t / tau), "v_bar", "v", "m/s")
    assert m.t_2pct == pytest.approx(tau * math.log(50), abs=1e-6)
    assert m.t_1e6 == pytest.approx(tau * math.log(1e6), abs=1e-6)
    assert m.t_2pct_text == f"{tau * math.log(50):.3f} s" == "1.956 s"


def test_one_sample_gives_no_late_rms_and_no_settling_time():
    m = signal_metrics(np.array([0.0]), np.array([1.0]), "v_bar", "v", "m/s")
    assert m.late_rms is None and m.t_2pct is None and m.t_2pct_text == "—"


def test_a_shipped_noisy_run(open_loop_mcap):
    run = open_run(open_loop_mcap)
    assert noisy_reason(run) == "noisy run"
    err = run.signals("/observer/error")
    t, v = err["t"], err["v_bar"]
    (m, *_) = run_metrics(run)
    window = (t >= 3.0) & (t <= 6.0)  # the 6-s run's second half, both ends
    assert window.sum() == 3001
    assert m.name == "v_bar" and m.late_rms == pytest.approx(np.sqrt(np.mean(v[window] ** 2)))
    assert m.t_2pct is None and m.noisy == "noisy run"


def test_a_shipped_noise_free_run_settles(noise_free_mcap):
    run = open_run(noise_free_mcap)
    assert noisy_reason(run) is None
    err = run.signals("/observer/error")
    t, v = err["t"], err["v_bar"]
    (m, *_) = run_metrics(run)
    bound = 0.02 * abs(v[0])
    k = np.flatnonzero(np.abs(v) > bound)[-1]  # the last sample above 2 %
    assert t[k] <= m.t_2pct <= t[k + 1]
    assert np.all(np.abs(v[t > m.t_2pct]) <= bound)
    assert 0 < m.t_2pct < m.t_1e6 < t[-1]


def _table(html: str, table_id: str) -> list[list[str]]:
    body = re.search(rf'<table id="{table_id}">(.*?)</table>', html, re.S).group(1)
    rows = re.findall(r"<tr>(.*?)</tr>", body, re.S)
    return [
        [re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<t[hd][^>]*>(.*?)</t[hd]>", r)]
        for r in rows
    ]


def test_the_page_says_why_a_noisy_run_has_no_settling_time(tmp_path, open_loop_mcap):
    out = render_report([open_run(open_loop_mcap)], tmp_path / "page.html")
    html = out.read_text("utf-8")
    header, *rows = _table(html, "metrics")
    assert header[4:7] == [
        "late RMS (second half)",
        "settling time to 2 % (noise-free runs)",
        "settling time to 1e-6 (noise-free runs)",
    ]
    assert rows and all(r[5] == r[6] == "— (noisy run)" for r in rows)
    assert "RMS after transient" not in html
    assert "noise-free twin" in html


def test_the_comparison_shows_the_noise_free_runs_settling_time(
    tmp_path, open_loop_mcap, noise_free_mcap
):
    free = open_run(noise_free_mcap)
    out = render_report([open_run(open_loop_mcap), free], tmp_path / "page.html")
    rows = _table(out.read_text("utf-8"), "metrics")
    metric = "settling time to 2 % (noise-free runs) [s]"  # every metric names its unit
    settle = [r for r in rows if r[:2] == ["v_bar", metric]]
    expected = run_metrics(free)[0].t_2pct
    assert settle == [["v_bar", metric, "— (noisy run)", f"{expected:.3f} s"]]
