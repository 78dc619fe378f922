"""Comparison figures of 2, 7 and 20 runs, measured as matplotlib lays them out: every legend
outside every axes, every text inside the figure, no axes squashed, one colour per run in
every figure, no empty axes; a Monte Carlo file among runs drawn as its bands."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from diffobs.reports import open_run
from diffobs.reports.compare.comparison import OVERLAY_MAX
from diffobs.reports.read.runfile import run_label
from diffobs.reports.run_page.figure_set import figures_for
from diffobs.reports.run_page.figures import FIGURES
from diffobs.reports.style import PAPER_RC, readable
from figure_geometry import drawn, problems
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.colors import to_hex
from matplotlib.figure import Figure


def test_the_checks_find_a_bad_figure():
    """The checks fail where they should: a legend inside the data, a label cut by the
    edge, an axes squashed under a tall legend, an empty axes."""
    with matplotlib.rc_context(PAPER_RC):
        fig = Figure(figsize=(3.5, 1.5))
        top, bottom = fig.subplots(2, 1)
        top.plot(np.arange(10), np.arange(10), label="a run")
        top.legend(loc="center")
        top.set_ylabel("velocity error")
        top.yaxis.set_label_coords(-0.5, 0.5)  # past the left edge
        FigureCanvasAgg(fig).draw()
        found = problems(fig, fig.canvas.get_renderer())
    assert any(p.startswith("legend 'a run' over") for p in found), found
    assert any(p.startswith("text 'velocity error' clipped") for p in found), found
    assert any("in tall" in p for p in found), found
    assert any(p.endswith("is empty") for p in found), found


@pytest.mark.parametrize("n", [2, 7, 20])
def test_comparison_figures_are_legible(comparisons, n):
    runs = [open_run(path) for path in comparisons[n]]
    figures = drawn(runs)
    assert [key for key, *_ in figures] == [
        "fig1_noise",
        "fig2_velocity_errors",
        "figA1_path",
        "figA2_log_errors",
        "figA3_lyapunov",
    ]
    for key, fig, renderer in figures:
        assert problems(fig, renderer) == [], key
        assert all(ax.get_legend() is None for ax in fig.axes), key  # one legend a figure
        assert len(fig.legends) == 1, key


@pytest.mark.parametrize("n", [2, 7, 20])
def test_a_run_keeps_its_colour_in_every_figure(comparisons, n):
    runs = [open_run(path) for path in comparisons[n]]
    names = [run_label(run, runs) for run in runs]
    colours: dict[str, set[str]] = {name: set() for name in names}
    for _, fig, _ in drawn(runs):
        for ax in fig.axes:
            for line in ax.get_lines():
                if line.get_label() in colours:
                    # a title is in its line's colour, darkened where that is too pale
                    colours[line.get_label()].add(readable(to_hex(line.get_color())))
            if ax.get_title() in colours:  # a small multiple's name, in its colour
                colours[ax.get_title()].add(matplotlib.colors.to_hex(ax.title.get_color()))
    assert all(len(c) == 1 for c in colours.values()), colours
    assert len({c.pop() for c in colours.values()}) == n  # and no two runs share one


def test_overlaid_up_to_a_handful_then_small_multiples(comparisons):
    for n, width in [(2, 3.5), (7, 7.0), (20, 7.0)]:
        runs = [open_run(path) for path in comparisons[n]]
        ((_, fig, _),) = drawn(runs, "fig2_velocity_errors")
        assert fig.get_figwidth() == width, n
        assert len(fig.axes) == (2 if n <= OVERLAY_MAX else 2 * n), n
    # overlaid, the noisiest run is drawn first and thin, the observer over it
    runs = [open_run(path) for path in comparisons[2]]
    ((_, fig, _),) = drawn(runs, "fig2_velocity_errors")
    fd, ii = fig.axes[0].get_lines()
    assert fd.get_label() == "finite-difference__noise.std=0.01"
    assert fd.get_zorder() < ii.get_zorder() and fd.get_linewidth() < ii.get_linewidth()


def test_runs_that_draw_the_same_are_drawn_once(comparisons):
    """The four observers at one noise level share its n(t) and, the observer not being in
    the loop, its path: each drawn once, named for its runs; runs without noise are not in
    Fig. 1."""
    runs = [open_run(path) for path in comparisons[20]]
    for key, levels in [("fig1_noise", 4), ("figA1_path", 5)]:
        ((_, fig, _),) = drawn(runs, key)
        titles = [ax.get_title().replace("\n", " ") for ax in fig.axes]
        assert len(titles) == levels, (key, titles)  # the noise levels, less 0 for Fig. 1
        assert all(t.startswith("base__noise.std=") for t in titles), titles
        assert all(t.endswith(" and 3 more (the same)") for t in titles), titles


def test_figures_without_data_are_left_out(tmp_path, comparisons):
    quiet = [open_run(p) for p in comparisons[20] if p.stem.endswith("noise.std=0.0")]
    assert len(quiet) == 4
    keys = [key for key, *_ in drawn(quiet)]
    assert "fig1_noise" not in keys and "fig2_velocity_errors" in keys
    assert "fig1_noise" not in [f.key for f in figures_for(quiet[:1])]  # a single run too
    from diffobs.reports import render_report

    html = render_report(quiet, tmp_path / "quiet.html").read_text(encoding="utf-8")
    assert "Fig. 1." not in html and html.count("<svg") == len(keys)


def test_a_monte_carlo_file_among_runs_is_drawn_as_its_bands(tmp_path, open_mc, comparisons):
    mc = open_run(open_mc)
    runs = [mc] + [open_run(path) for path in comparisons[2]]
    figures = drawn(runs)
    by_key = {key: fig for key, fig, _ in figures}
    assert list(by_key) == [
        "fig1_noise",
        "fig2_velocity_errors",
        "figA1_path",
        "figA2_log_errors",
        "figA3_lyapunov",
    ]
    data = mc.signals("/mc/observer/error")
    for ax, signal in zip(by_key["fig2_velocity_errors"].axes, ("v_bar", "omega_bar"), strict=True):
        (band,) = [c for c in ax.collections if isinstance(c, PolyCollection)]
        y = band.get_paths()[0].vertices[:, 1]
        assert y.min() == data[f"{signal}_p05"].min() and y.max() == data[f"{signal}_p95"].max()
        (median,) = [line for line in ax.get_lines() if line.get_label() == run_label(mc, runs)]
        np.testing.assert_array_equal(median.get_ydata(), data[f"{signal}_p50"])
        assert band.get_zorder() > max(line.get_zorder() for line in ax.get_lines()[:2])
    # the noise and the path have no Monte Carlo: its single runs only
    assert all("mc-open" not in line.get_label() for line in by_key["figA1_path"].axes[0].lines)
    for key, fig, renderer in figures:
        assert problems(fig, renderer) == [], key


def test_every_figure_is_one_a_comparison_can_draw():
    """Every figure of a single run is drawn for several too (none is single-run only)."""
    for definition in FIGURES:
        assert definition.build.__qualname__.startswith("compared"), definition.key


def test_a_long_name_is_wrapped_between_its_parts():
    from diffobs.reports.compare.comparison import _wrapped

    assert (
        _wrapped("finite-difference__noise.std=0.01", 25) == "finite-difference__\nnoise.std=0.01"
    )
    assert _wrapped("kinematic-ekf-noise-free-large-initial", 25) == (
        "kinematic-ekf-noise-free-\nlarge-initial"
    )
    assert _wrapped("base", 25) == "base"
