"""A comparison page of many runs holds each run's figures' points, not its channels
(:mod:`diffobs.reports.compare.page_runs`): the figures draw the same points, the tables the same
numbers, and the runs are one table."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from diffobs.reports import open_run
from diffobs.reports.compare.page_runs import TABLE_CHANNELS, open_for_page
from diffobs.reports.compare.traces import TAKEN
from diffobs.reports.read.runfile import run_label
from diffobs.reports.run_page.estimators import estimator_rows
from diffobs.reports.run_page.figures import FIGURES
from diffobs.reports.run_page.html import render_report
from diffobs.reports.run_page.metrics import run_metrics, velocity_error_fit
from diffobs.reports.style import PAPER_RC


@pytest.fixture(scope="module")
def pair(open_loop_mcap, fd_open_loop_mcap):
    """The same two runs (6 s and 4 s logged at 1 kHz: past the 2002 points a line is
    thinned to), whole and taken."""
    paths = [open_loop_mcap, fd_open_loop_mcap]
    return [open_run(p) for p in paths], open_for_page(paths)


def _points(runs, key):
    names = [run_label(run, runs) for run in runs]
    definition = next(f for f in FIGURES if f.key == key)
    with matplotlib.rc_context(PAPER_RC):
        fig = definition.build(runs, names)
    return [
        (line.get_label(), np.asarray(line.get_xdata()), np.asarray(line.get_ydata()))
        for ax in fig.axes
        for line in ax.lines
    ]


OVERLAID = ["fig2_velocity_errors", "figA2_log_errors", "figA3_lyapunov"]
MULTIPLES = ["fig1_noise", "figA1_path"]  # a cell a run: re-thinned to the cell's width


@pytest.mark.parametrize("key", OVERLAID + MULTIPLES)
def test_a_taken_run_draws_the_points_of_the_whole_one(pair, key):
    """Every line of an overlaid comparison, point for point, from the whole runs and from
    the taken ones (thinning is the drawing's own min/max decimation, done earlier); in
    small multiples, every point of a run's path is one of its samples."""
    whole, taken = pair
    a, b = _points(whole, key), _points(taken, key)
    assert len(a) == len(b) > 0
    assert 1000 < max(len(x) for _, x, _ in a) <= 2002  # thinned, of 4001 and 6001 ticks
    for (label, x, y), (label_b, xb, yb) in zip(a, b, strict=True):
        assert label == label_b
        if key in OVERLAID:
            np.testing.assert_array_equal(x, xb)
            np.testing.assert_array_equal(y, yb)
        elif key == "figA1_path" and not label.startswith("_") and len(xb) > 1:
            run = whole[[run_label(r, whole) for r in whole].index(label)]
            state = run.signals("/robot/state")
            samples = set(zip(state["x"].tolist(), state["y"].tolist(), strict=True))
            assert set(zip(xb.tolist(), yb.tolist(), strict=True)) <= samples, label


def test_a_taken_run_keeps_its_tables_exact(pair):
    whole, taken = pair
    labels = [run_label(run, whole) for run in whole]
    assert estimator_rows(whole, labels) == estimator_rows(taken, labels)
    for a, b in zip(whole, taken, strict=True):
        assert run_metrics(a) == run_metrics(b)
        assert velocity_error_fit(a) == velocity_error_fit(b)


def test_a_taken_run_holds_no_channels(pair):
    """No message kept, of its channels only the table fields at full rate; each figure's
    line at most 2·1000 + 2 points, of the runs' 4001 and 6001 ticks."""
    whole, taken = pair
    assert [len(run.signals("/observer/error")["t"]) for run in whole] == [6001, 4001]
    for run in taken:
        assert not vars(run).get("_raw")
        for topic, data in run._cache.items():
            assert set(data) <= set(TABLE_CHANNELS[topic]), topic
        held = getattr(run, TAKEN)
        assert held and all(len(t.x) <= 2002 for traces in held.values() for t in traces)


def test_the_runs_of_a_comparison_are_one_table(comparisons, tmp_path):
    paths = comparisons[7]
    html = render_report(open_for_page(paths), tmp_path / "seven.html").read_text("utf-8")
    runs = html[html.index("<h2>Runs</h2>") : html.index("<h2>Figures</h2>")]
    assert runs.count('<table class="runs"') == 1 and '<dl class="meta"' not in runs
    assert runs.count('<tr id="run-') == 7
    assert all(p.name in runs for p in paths)
    assert runs.count("<pre>") == 7  # each resolved spec, in one folded block
