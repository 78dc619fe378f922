"""The figures plot the file's own samples, keep its peaks, and follow the paper's numbering."""

from __future__ import annotations

import numpy as np
import pytest
from diffobs.reports import open_run
from diffobs.reports.decimate import minmax_decimate
from diffobs.reports.run_page.figure_set import figures_for
from diffobs.reports.run_page.figures import FIGURES

BY_KEY = {f.key: f for f in FIGURES}


def _lines(fig):
    return [(ax, line) for ax in fig.axes for line in ax.get_lines()]


def test_open_and_closed_loop_get_the_papers_figures(open_loop_mcap, closed_loop_mcap):
    assert [f.number for f in figures_for([open_run(open_loop_mcap)])] == [
        "1",
        "2",
        "A1",
        "A2",
        "A3",
    ]
    closed = [f.number for f in figures_for([open_run(closed_loop_mcap)])]
    assert closed == ["3", "4", "5", "6", "7", "A1", "A2", "A3"]


@pytest.mark.parametrize(
    "key, signals",
    [
        ("fig2_velocity_errors", [("/observer/error", "v_bar"), ("/observer/error", "omega_bar")]),
        ("fig3_position_errors", [("/regulation/error", "x_err"), ("/regulation/error", "y_err")]),
        ("fig4_angular_error", [("/regulation/error", "theta_err")]),
        ("fig6_theta_r_v", [("/observer/error", "theta_bar"), ("/observer/error", "r_v_bar")]),
        ("fig7_torques", [("/control", "tau1"), ("/control", "tau2")]),
    ],
)
def test_plotted_points_are_the_files_samples(open_loop_mcap, closed_loop_mcap, key, signals):
    path = open_loop_mcap if key.startswith("fig2") else closed_loop_mcap
    run = open_run(path)
    fig = BY_KEY[key].build([run], [run.name])
    lines = [line for _, line in _lines(fig)]
    assert len(lines) == len(signals)
    rate = run.spec["log"]["rate_hz"]
    for line, (topic, field) in zip(lines, signals, strict=True):
        t, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        data = run.signals(topic)
        index = np.rint(t * rate).astype(int)
        np.testing.assert_array_equal(data["t"][index], t)
        np.testing.assert_array_equal(data[field][index], y, err_msg=f"{topic}.{field}")
        assert y.max() == data[field].max() and y.min() == data[field].min()  # peaks kept
        assert len(t) <= 2 * 1000 + 2 < len(data["t"])  # decimated (the 8 s run has 8001)


def test_noise_figure_plots_the_shared_noise_once(open_loop_mcap):
    run = open_run(open_loop_mcap)
    (line,) = [line for _, line in _lines(BY_KEY["fig1_noise"].build([run], [run.name]))]
    noise = run.signals("/robot/measurement")["noise_theta"]
    assert line.get_ydata().max() == noise.max() and line.get_ydata().min() == noise.min()
    assert line.get_label() == "$n(t)$"


def test_minmax_decimation_keeps_every_bins_extremes():
    rng = np.random.default_rng(0)
    t = np.arange(100_000) * 1e-3
    y = rng.standard_normal(t.size)
    td, yd = minmax_decimate(t, y, columns=100)
    assert len(td) <= 202 and np.all(np.diff(td) > 0)
    for b in np.array_split(np.arange(t.size), 100):
        inside = (td >= t[b[0]]) & (td <= t[b[-1]])
        assert yd[inside].max() == y[b].max() and yd[inside].min() == y[b].min()


def test_comparison_overlays_both_runs(open_loop_mcap, clean_open_loop_mcap):
    runs = [open_run(open_loop_mcap), open_run(clean_open_loop_mcap)]
    fig = BY_KEY["fig2_velocity_errors"].build(runs, ["noisy", "clean"])
    for ax in fig.axes:
        labels = [line.get_label() for line in ax.get_lines()]
        assert len(labels) == 2 and labels[0].endswith("noisy") and labels[1].endswith("clean")
    noisy, clean = fig.axes[0].get_lines()
    assert not np.array_equal(noisy.get_ydata(), clean.get_ydata())
