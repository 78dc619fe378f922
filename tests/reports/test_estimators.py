"""The estimators table (reports/run_page/estimators.py): late RMS, the settling time of noise-free
runs only, and a filter's mean NIS and NEES each against the χ² band of its own degrees of
freedom, marked inside or outside."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from diffobs.core import load_spec, run_spec, settling_time
from diffobs.reports import open_run, render_report
from diffobs.reports.run_page.estimators import (
    Consistency,
    chi2_mean_band,
    consistency,
    estimator_row,
    nis_dof,
)
from scipy.stats import chi2

OPEN_LOOP = Path(__file__).resolve().parents[2] / "experiments" / "paper_open_loop.yaml"
EKF = ["duration=2", "observer.kind=ekf", "checks=[]"]
GIVEN_R = "observer={kind: ekf, measurement_noise: {x: 0.001, y: 0.001, theta: 0.001}}"
EKF_RUNS = {
    "shared": EKF,  # the paper's one n(t) on x, y and θ: R = σσᵀ, rank one
    "independent": [*EKF, "noise.shared=false"],
    "noise-free": ["duration=2", GIVEN_R, "noise={kind: none}", "initial.v=0.5", "checks=[]"],
}


@pytest.fixture(scope="module")
def ekf_runs(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("ekf")
    out = {}
    for name, overrides in EKF_RUNS.items():
        out[name] = folder / f"{name}.mcap"
        run_spec(load_spec(OPEN_LOOP, [*overrides, f"name={name}"]), out[name])
    return out


@pytest.mark.parametrize(
    "k, n, rtol",
    [(3, 10001, 1e-7), (1, 10001, 1e-6), (2, 1001, 1e-5), (3, 10, 1e-3), (2, 4, 1.3e-2)],
)
def test_the_band_is_wilson_hilferty_of_chi2_kn_over_n(k, n, rtol):
    """χ²_{kn}/n's 2.5 % and 97.5 % quantiles: to 1e-3 relative from kn = 30, 1.3 % at
    kn = 8 (the per-tick band of a Monte Carlo of 4 runs)."""
    expected = chi2.ppf([0.025, 0.975], k * n) / n
    np.testing.assert_allclose(chi2_mean_band(k, n), expected, rtol=rtol)


def test_the_design_text_band_of_the_ekf_nis():
    """docs/design.md: mean NIS 2.95 at the lower edge of its 95 % band [2.952, 3.048] over
    the 10 001 samples of [10, 20] s at 1 kHz."""
    band = chi2_mean_band(3, 10001)
    cell = Consistency(2.9499, 3, 10001, band)
    assert not cell.inside
    assert cell.text == "2.9499 ✗ outside [2.952, 3.048]"
    assert Consistency(3.01, 3, 10001, band).text == "3.01 ✓ inside [2.952, 3.048]"


def test_no_consistency_over_one_sample():
    assert consistency(np.array([3.0]), 3) is None
    c = consistency(np.array([1.0, 2.0, 4.0]), 2)
    assert (c.mean, c.samples, c.band) == (pytest.approx(7 / 3), 3, chi2_mean_band(2, 3))


SHARED = {"kind": "gaussian", "std": 0.01, "targets": ["x", "y", "theta"], "shared": True}
UNIFORM = {"kind": "uniform", "half_width": 0.02, "targets": ["x", "y", "theta"], "shared": True}


@pytest.mark.parametrize(
    "spec, dof",
    [
        ({"observer": {"kind": "ekf"}, "noise": SHARED}, 1),
        ({"observer": {"kind": "ekf", "measurement_noise": "auto"}, "noise": SHARED}, 1),
        ({"observer": {"kind": "ekf"}, "noise": {**SHARED, "shared": False}}, 3),
        ({"observer": {"kind": "ekf"}, "noise": {**SHARED, "shared": False, "targets": ["x"]}}, 1),
        (
            {
                "observer": {"kind": "ekf"},
                "noise": {**SHARED, "shared": False, "targets": ["x", "y"]},
            },
            2,
        ),  # fmt: skip  (θ exact: P_θθ collapses, two innovations remain)
        ({"observer": {"kind": "ekf"}, "noise": UNIFORM}, 1),
        (
            {
                "observer": {"kind": "ekf", "measurement_noise": {"x": 1, "y": 1, "theta": 1}},
                "noise": SHARED,
            },
            3,
        ),  # fmt: skip  (R given, not shared: diag)
        (
            {
                "observer": {
                    "kind": "ekf",
                    "measurement_noise": {"x": 1, "y": 1, "theta": 1, "shared": True},
                },
                "noise": {"kind": "none"},
            },
            1,
        ),  # fmt: skip
        (
            {
                "observer": {"kind": "ekf", "measurement_noise": {"x": 1, "y": 1, "theta": 1}},
                "noise": {"kind": "none"},
            },
            3,
        ),  # fmt: skip
    ],
)
def test_the_nis_dof_is_the_rank_of_r(spec, dof):
    assert nis_dof(spec) == dof


def test_each_filter_run_gets_its_own_bands(ekf_runs):
    for name, dof in (("shared", 1), ("independent", 3), ("noise-free", 3)):
        run = open_run(ekf_runs[name])
        row = estimator_row(run, name)
        err, est = run.signals("/observer/error"), run.signals("/observer/estimate")
        late = (err["t"] >= 1.0) & (err["t"] <= 2.0)  # the 2-s run's second half
        assert late.sum() == 1001
        assert row.nis.dof == dof and row.nees.dof == 2, name
        assert row.nis.samples == row.nees.samples == 1001
        assert row.nis.mean == pytest.approx(np.mean(est["nis"][late]), rel=1e-12)
        assert row.nees.mean == pytest.approx(np.mean(err["nees"][late]), rel=1e-12)
        assert row.nis.band == chi2_mean_band(dof, 1001)
        assert row.nees.band == chi2_mean_band(2, 1001)
        assert row.late_rms_v == pytest.approx(np.sqrt(np.mean(err["v_bar"][late] ** 2)))
    noisy = estimator_row(open_run(ekf_runs["independent"]), "independent")
    assert noisy.t_2pct_v is None and noisy.t_2pct_v_text == "— (noisy run)"
    free = open_run(ekf_runs["noise-free"])
    err = free.signals("/observer/error")
    row = estimator_row(free, "noise-free")
    assert row.t_2pct_v == settling_time(err["t"], err["v_bar"]) > 0
    assert row.t_2pct_v_text == f"{row.t_2pct_v:.3f} s"


def _cells(html: str) -> list[list[str]]:
    body = re.search(r'<table id="estimators">(.*?)</table>', html, re.S).group(1)
    return [
        re.findall(r"<t[hd]([^>]*)>(.*?)</t[hd]>", r)
        for r in re.findall(r"<tr>(.*?)</tr>", body, re.S)
    ]


def test_the_page_marks_each_band_inside_or_outside_in_words(tmp_path, ekf_runs):
    runs = [open_run(ekf_runs[name]) for name in EKF_RUNS]
    html = render_report(runs, tmp_path / "page.html").read_text("utf-8")
    header, *rows = _cells(html)
    assert [h for _, h in header][6:] == [
        "t<sub>s</sub> of v̄ (2 %, noise-free runs)",
        "mean NEES (2 dof), 95 % band",
        "mean NIS (dof), 95 % band",
    ]
    for (_, label), *_, (_, settle), (nees_class, nees), (nis_class, nis) in rows:
        row = estimator_row(runs[list(EKF_RUNS).index(label)], label)
        assert settle == row.t_2pct_v_text
        assert nees == row.nees.text and nis == f"{row.nis.text} ({row.nis.dof} dof)"
        for cell, c in ((nees_class, row.nees), (nis_class, row.nis)):
            word = "inside" if c.inside else "outside"
            assert word in (nees if c is row.nees else nis)
            assert ("pass" if c.inside else "fail") in cell
    assert "(1 dof)" in html and "(3 dof)" in html


def test_one_filter_run_has_its_table(tmp_path, ekf_runs):
    html = render_report([open_run(ekf_runs["shared"])], tmp_path / "one.html").read_text("utf-8")
    _, (_, *cells) = _cells(html)
    assert cells[-1][1].endswith("(1 dof)")
