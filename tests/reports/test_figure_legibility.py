"""Comparison figures that hide nothing, measured on the matplotlib artists: the noisiest
run underneath and thin, every legend entry drawn, a fitted bound over the lines, each
small multiple on its own run's scale, titles at WCAG AA contrast (from the WCAG formula),
log bins for late RMS values that span decades."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from diffobs.reports import open_run
from diffobs.reports.compare.run_styles import THIN
from diffobs.reports.compare.scales import DECADES
from diffobs.reports.monte_carlo.figures_mc_runs import _edges, _log_edges, spans_decades
from diffobs.reports.read.runfile import run_label
from diffobs.reports.run_page.figures import FIGURES
from diffobs.reports.style import AA_CONTRAST, MANY_COLOURS, PAPER_RC, contrast, readable
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_hex
from matplotlib.lines import Line2D

FOUR = ["base", "finite-difference", "ekf", "no-coulomb"]  # at noise.std = 0.01
BY_KEY = {f.key: f for f in FIGURES}


def _figure(runs, key):
    names = [run_label(run, runs) for run in runs]
    with matplotlib.rc_context(PAPER_RC):
        fig = BY_KEY[key].build(runs, names)
        FigureCanvasAgg(fig).draw()
    return fig, names


@pytest.fixture(scope="module")
def four(twenty_runs):
    by_stem = {p.stem: p for p in twenty_runs}
    return [open_run(by_stem[f"{v}__noise.std=0.01"]) for v in FOUR]


@pytest.fixture(scope="module")
def seven(comparisons):
    return [open_run(path) for path in comparisons[7]]


def test_the_wcag_formula_on_known_pairs():
    """Black on white is 21:1 and white on white 1:1 by the formula's definition; Okabe-Ito's
    orange #E69F00 is 2.25:1 (its luminance by hand: 0.2126·0.7913 + 0.7152·0.3467)."""
    assert contrast("#000000") == pytest.approx(21.0)
    assert contrast("#ffffff") == pytest.approx(1.0)
    assert contrast("#E69F00") == pytest.approx(
        1.05 / (0.2126 * 0.7913 + 0.7152 * 0.3467 + 0.05), abs=0.01
    )
    for colour in MANY_COLOURS:
        assert contrast(readable(colour)) >= AA_CONTRAST, colour
    assert readable("#0072B2") == "#0072b2"  # 5.2:1 already: kept


def test_small_multiples_titles_have_aa_contrast(seven):
    fig, _ = _figure(seven, "fig2_velocity_errors")
    titles = [ax.title for ax in fig.axes if ax.get_title()]
    assert len(titles) >= 7
    lines = {to_hex(line.get_color()) for ax in fig.axes for line in ax.lines}
    assert any(contrast(c) < AA_CONTRAST for c in lines)  # some line colours are pale
    for title in titles:
        assert contrast(to_hex(title.get_color())) >= AA_CONTRAST, title.get_text()


def _runs_lines(ax, names):
    return {line.get_label(): line for line in ax.lines if line.get_label() in names}


def test_the_noisiest_run_is_underneath_and_thin(four):
    fig, names = _figure(four, "fig2_velocity_errors")
    for ax in fig.axes:
        lines = _runs_lines(ax, names)
        noisy = lines[names[1]]  # finite differences
        assert noisy.get_linewidth() == pytest.approx(THIN)
        assert all(
            noisy.get_zorder() < other.get_zorder() for k, other in lines.items() if k != names[1]
        )


def test_a_panel_of_decades_is_drawn_as_magnitudes_on_a_log_axis(four):
    """The late RMS of v̄ of finite differences over the EKF's, from the files' summaries:
    more than DECADES, so the panel is |v̄| on a log axis (a linear one draws the EKF flat)."""
    late = [run.summary["metrics"]["v_bar"]["late_rms"] for run in four]
    assert max(late) / min(late) > DECADES
    fig, _ = _figure(four, "fig2_velocity_errors")
    top = fig.axes[0]
    assert top.get_yscale() == "log" and top.get_ylabel().startswith(r"$|\bar v|$")
    assert all((np.asarray(line.get_ydata()) > 0).all() for line in top.lines)


@pytest.mark.parametrize("key", ["fig2_velocity_errors", "figA2_log_errors", "figA1_path"])
def test_every_legend_entry_is_drawn(four, key):
    """Each line in the legend has a drawn line of its colour and style inside the axes'
    limits; a fitted bound is drawn over every run's line."""
    fig, _ = _figure(four, key)
    drawn = [line for ax in fig.axes for line in ax.lines]
    for legend in fig.legends:
        for handle, text in zip(legend.legend_handles, legend.get_texts(), strict=True):
            if not isinstance(handle, Line2D) or text.get_text().startswith("target"):
                continue
            style = handle.get_linestyle()
            colour = to_hex(handle.get_color())
            same = [
                line
                for line in drawn
                if line.get_linestyle() == style
                and (style != "-" or to_hex(line.get_color()) == colour)
            ]
            assert same, text.get_text()
    if key == "figA2_log_errors":
        for ax in fig.axes:
            bounds = [line for line in ax.lines if line.get_linestyle() == ":"]
            others = [line for line in ax.lines if line.get_linestyle() == "-"]
            assert bounds and min(b.get_zorder() for b in bounds) > max(
                o.get_zorder() for o in others
            )
            low, high = ax.get_ylim()
            assert all(low <= y <= high for b in bounds for y in b.get_ydata())


def test_small_multiples_are_scaled_per_cell(seven):
    """Each cell's y axis spans its own run's line (≤ 5 % more each side), not the widest
    run's: the cells' limits differ."""
    fig, _ = _figure(seven, "fig2_velocity_errors")
    limits = []
    for ax in fig.axes:
        if not ax.get_title():
            continue
        own = np.concatenate([line.get_ydata() for line in ax.lines if line.get_linestyle() == "-"])
        low, high = ax.get_ylim()
        if ax.get_yscale() == "log":
            own, low, high = np.log10(own[own > 0]), np.log10(low), np.log10(high)
        span = own.max() - own.min()
        assert low <= own.min() and own.max() <= high
        assert (high - low) <= 1.1 * span + 1e-9, ax.get_title()
        limits.append((round(low, 6), round(high, 6)))
    assert len(set(limits)) > 1


def test_late_rms_histograms_bin_decades_on_a_log_scale():
    """An EKF's 0.005 and a kinematic EKF's 0.015 (the issue's values) beside a baseline's
    0.3: linear bins put the first two in one bin, log bins apart."""
    values = np.array([0.005, 0.0052, 0.015, 0.016, 0.3, 0.31])
    assert spans_decades(values)
    assert not spans_decades(np.array([0.1, 0.5, 0.9]))
    assert not spans_decades(np.array([-0.1, 0.5]))
    linear, log = _edges(values), _log_edges(values)
    assert np.digitize(0.005, linear) == np.digitize(0.015, linear)
    assert np.digitize(0.005, log) != np.digitize(0.015, log)
    assert log[0] == pytest.approx(0.005) and log[-1] == pytest.approx(0.31)
