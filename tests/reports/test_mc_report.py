"""A Monte Carlo statistics file in the report: the paper's figures with bands drawn from the
file's own samples, the final-tick statistics table, and ``diffobs info``."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.core import load_experiment, run_monte_carlo
from diffobs.reports import open_run, render_report
from diffobs.reports.decimate import minmax_decimate
from diffobs.reports.monte_carlo import figures_mc
from diffobs.reports.monte_carlo.figures_mc import MC_ERR, band_decimate
from diffobs.reports.monte_carlo.figures_mc_runs import drawn_values, late_rms
from diffobs.reports.run_page.figure_set import figures_for
from diffobs.reports.run_page.figures import FIGURES
from diffobs.reports.run_page.metrics import run_metrics, velocity_error_fit
from figure_geometry import drawn, problems

SINGLE_CAPTIONS = {f.number: f.caption for f in FIGURES}
EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"


def _band(ax) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The (t, lower, upper) edges of the one fill_between band of ``ax``."""
    (band,) = ax.collections
    (path,) = band.get_paths()
    x, y = path.vertices[:, 0], path.vertices[:, 1]
    t = np.unique(x)
    return t, np.array([y[x == v].min() for v in t]), np.array([y[x == v].max() for v in t])


def _line(ax, label: str):
    (line,) = [line for line in ax.get_lines() if line.get_label() == label]
    return np.asarray(line.get_xdata()), np.asarray(line.get_ydata())


def _assert_inside(band, line) -> None:
    """The piecewise-linear ``line`` lies in the band at every time, not only at its points:
    both are linear between their points, so checking at the union of points is exact."""
    tb, lo, hi = band
    t, y = line
    grid = np.union1d(tb, t)
    grid = grid[(grid >= max(tb[0], t[0])) & (grid <= min(tb[-1], t[-1]))]
    inside = np.interp(grid, t, y)
    assert np.all(np.interp(grid, tb, lo) <= inside) and np.all(inside <= np.interp(grid, tb, hi))


def test_mc_files_get_the_papers_figures_with_the_run_count(open_mc, closed_mc):
    opened = figures_for([open_run(open_mc)])
    assert [f.number for f in opened] == ["2", "A5", "A6", "A7"]
    closed = figures_for([open_run(closed_mc)])
    assert [f.number for f in closed] == ["3", "4", "5", "6", "A5", "A6", "A7"]
    for figure, runs in [(f, 6) for f in opened] + [(f, 4) for f in closed]:
        assert figure.caption.endswith(f" — Monte Carlo over {runs} runs"), figure.caption
        if figure.paper:
            assert figure.caption.startswith(SINGLE_CAPTIONS[figure.number])


def test_band_median_and_envelope_are_the_files_samples(open_mc):
    run = open_run(open_mc)
    fig2, *_ = figures_for([run])
    fig = fig2.build([run], [run.name])
    data = run.signals(MC_ERR)
    assert len(data["t"]) == 2001  # short enough to be drawn undecimated
    for ax, signal in zip(fig.axes, ("v_bar", "omega_bar"), strict=True):
        t, lo, hi = _band(ax)
        np.testing.assert_array_equal(t, data["t"])
        np.testing.assert_array_equal(lo, data[f"{signal}_p05"])
        np.testing.assert_array_equal(hi, data[f"{signal}_p95"])
        median = _line(ax, "median")
        np.testing.assert_array_equal(median[1], data[f"{signal}_p50"])
        assert median[1].max() == data[f"{signal}_p50"].max()  # peaks kept
        _assert_inside((t, lo, hi), median)
        np.testing.assert_array_equal(_line(ax, "mean")[1], data[f"{signal}_mean"])
        np.testing.assert_array_equal(_line(ax, "max |·|")[1], data[f"{signal}_max_abs"])
        np.testing.assert_array_equal(_line(ax, "_−max |·|")[1], -data[f"{signal}_max_abs"])
    assert [text.get_text() for text in fig.legends[0].get_texts()] == [
        "5–95 %",
        "median",
        "mean",
        "max |·|",
    ]


def test_a_decimated_band_never_shrinks_and_holds_the_median(open_mc, monkeypatch):
    monkeypatch.setattr(figures_mc, "COLUMNS_PX", 150)  # 2001 ticks → decimated
    run = open_run(open_mc)
    fig2, *_ = figures_for([run])
    fig = fig2.build([run], [run.name])
    data = run.signals(MC_ERR)
    for ax, signal in zip(fig.axes, ("v_bar", "omega_bar"), strict=True):
        p05, p50, p95 = (data[f"{signal}_{stat}"] for stat in ("p05", "p50", "p95"))
        t, lo, hi = _band(ax)
        assert len(t) <= 2 * 150 + 2 < len(data["t"])
        assert np.isin(t, data["t"]).all()  # every point at a logged tick
        assert np.isin(lo, p05).all() and np.isin(hi, p95).all()  # values of the file's own
        assert np.all(np.interp(data["t"], t, lo) <= p05)  # the full band is inside
        assert np.all(np.interp(data["t"], t, hi) >= p95)
        assert lo.min() == p05.min() and hi.max() == p95.max()
        tm, ym = _line(ax, "median")
        index = np.rint(tm * run.spec["log"]["rate_hz"]).astype(int)
        np.testing.assert_array_equal(ym, p50[index])
        assert ym.max() == p50.max() and ym.min() == p50.min()
        _assert_inside((t, lo, hi), (tm, ym))


@pytest.mark.parametrize("seed", range(5))
def test_band_decimate_holds_a_minmax_decimated_line(seed):
    rng = np.random.default_rng(seed)
    t = np.arange(50_000) * 1e-3
    mid = np.cumsum(rng.standard_normal(t.size)) + 20 * (t > 17.3)  # a walk with a step
    lo = mid - rng.exponential(0.5, t.size)
    hi = mid + rng.exponential(0.5, t.size)
    band = band_decimate(t, lo, hi, columns=100)
    assert len(band[0]) == 200 and np.all(np.diff(band[0]) > 0)
    assert np.all(np.interp(t, band[0], band[1]) <= lo)
    assert np.all(np.interp(t, band[0], band[2]) >= hi)
    _assert_inside(band, minmax_decimate(t, mid, columns=100))


def test_mc_page_has_the_bands_and_the_statistics_table(tmp_path, open_mc):
    run = open_run(open_mc)
    html = render_report([run], tmp_path / "mc.html").read_text(encoding="utf-8")
    assert "Fig. 2. Transient behavior of v̄ and ω̄ — Monte Carlo over 6 runs" in html
    assert html.count("<svg") == 4  # Fig. 2, the other signals, the late RMS twice
    assert "6 runs, 0 failed; varied observer.a1 ~ uniform [5, 9]" in html
    assert 'id="metrics"' not in html  # no single-run metrics for an MC file
    table = re.search(r'<table class="mc-stats" id="mc-stats-1">(.*?)</table>', html, re.S)
    rows = re.findall(r"<tr><td>(\w+)</td><td>[^<]*</td><td>([^<]*)</td>", table.group(1))
    names = [name for name, _ in rows]
    assert names[:4] == ["v_bar", "omega_bar", "theta_bar", "r_v_bar"]
    assert sorted(names[4:]) == ["H_z", "z_v"]
    p50 = run.signals(MC_ERR)["v_bar_p50"][-1]
    assert rows[0][1] == f"{p50:.3g}"  # the final tick's median
    assert "<script" not in html


def test_closed_loop_mc_page(tmp_path, closed_mc):
    html = render_report([open_run(closed_mc)], tmp_path / "mc.html").read_text(encoding="utf-8")
    for number in ("3", "4", "5", "6"):
        assert f"Fig. {number}. {SINGLE_CAPTIONS[number]} — Monte Carlo over 4 runs" in html
    assert "Fig. 2." not in html and "Fig. 7." not in html
    assert "<td>x_err</td>" in html and "4 runs, 0 failed" in html


def test_mc_beside_a_single_run_renders(tmp_path, open_mc, open_loop_mcap):
    mc, single = open_run(open_mc), open_run(open_loop_mcap)
    assert run_metrics(mc) == [] and velocity_error_fit(mc) is None
    html = render_report([single, mc], tmp_path / "mixed.html").read_text(encoding="utf-8")
    header = re.search(r"<tr><th>signal</th><th>metric</th>(.*?)</tr>", html).group(1)
    assert header == "<th>paper-open-loop</th>"  # the MC file has no single-run metrics
    assert 'id="mc-stats-1"' in html


def test_info_on_an_mc_file(open_mc):
    result = CliRunner().invoke(main, ["info", str(open_mc)])
    assert result.exit_code == 0, result.output
    assert "monte carlo 6 runs, 0 failed; varied observer.a1 ~ uniform [5, 9]" in result.output
    assert re.search(r"/mc/observer/error\s+2001 messages", result.output), result.output


def test_the_statistics_file_records_each_runs_late_rms_and_draws(open_mc):
    """``diffobs.mc`` holds, in run order, what index.json lists: each run's late RMS of
    each error signal and its drawn a1."""
    run = open_run(open_mc)
    index = json.loads((open_mc.parent / "index.json").read_text())["runs"]
    late = late_rms(run)
    assert list(late) == ["v_bar", "omega_bar", "theta_bar", "r_v_bar", "z_v", "H_z"]
    for name, values in late.items():
        np.testing.assert_array_equal(values, [r["metrics"][name]["late_rms"] for r in index])
    draws = drawn_values(run)
    np.testing.assert_array_equal(
        draws["observer.a1"], [r["overrides"]["observer.a1"] for r in index]
    )


def test_mc_page_shows_every_signal_its_spread_and_its_dependence(open_mc):
    run = open_run(open_mc)
    figures = {key: (fig, renderer) for key, fig, renderer in drawn([run])}
    assert list(figures) == [
        "fig2_velocity_errors_mc",
        "figA5_mc_other_errors",
        "figA6_mc_late_rms",
        "figA7_mc_late_rms_vs_draws",
    ]
    for key, (fig, renderer) in figures.items():
        assert problems(fig, renderer) == [], key
    # the bands of every error signal of the file: Fig. 2's two, A5's others
    shown = [ax.get_ylabel() for key in list(figures)[:2] for ax in figures[key][0].axes]
    assert len(shown) == len([f for f in run.fields[MC_ERR] if f.endswith("_p50")]) == 6
    assert figures["figA5_mc_other_errors"][0].axes[-1].get_yscale() == "log"  # H_z
    late, draws = late_rms(run), drawn_values(run)["observer.a1"]
    # A6: a histogram of each signal's late RMS over the 6 runs, a tick a run
    a6 = figures["figA6_mc_late_rms"][0].axes
    assert len(a6) == len(late)
    for ax, (name, values) in zip(a6, late.items(), strict=True):
        (filled,) = [p for p in ax.patches if p.get_fill()]
        tops = {  # the histogram's bins: the outline's horizontal steps, (left, right): count
            (a[0], b[0]): a[1]
            for a, b in zip(filled.get_xy()[:-1], filled.get_xy()[1:], strict=True)
            if a[1] == b[1] and b[0] > a[0]
        }
        assert sum(tops.values()) == 6, (name, tops)
        (ticks,) = ax.get_lines()
        np.testing.assert_array_equal(np.sort(ticks.get_xdata()), np.sort(values))
    # A7: each signal's late RMS against a1, a dot a run
    a7 = figures["figA7_mc_late_rms_vs_draws"][0].axes
    assert len(a7) == len(late)
    for ax, values in zip(a7, late.values(), strict=True):
        assert ax.get_xlabel() == "observer.a1"
        (dots,) = ax.get_lines()
        np.testing.assert_array_equal(dots.get_xdata(), draws)
        np.testing.assert_array_equal(dots.get_ydata(), values)


def test_nothing_varied_leaves_out_the_dependence(tmp_path_factory):
    """A Monte Carlo over noise seeds alone has no drawn values to plot against."""
    folder = tmp_path_factory.mktemp("seeds")
    spec = folder / "seeds.yaml"
    spec.write_text(
        f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n"
        "name: seeds\nduration: 1\nintegrator: {method: rk4, dt: 1.0e-3}\nchecks: []\n"
        "monte_carlo: {runs: 3, keep: 0}\n",
        encoding="utf-8",
    )
    run_monte_carlo(load_experiment(spec), folder, workers=1)
    run = open_run(folder / "seeds" / "seeds-mc.mcap")
    numbers = [f.number for f in figures_for([run])]
    assert numbers == ["2", "A5", "A6"]


def test_a_filters_mc_page_shows_its_mean_nees_and_nis_against_their_bands(tmp_path_factory):
    """The NEES and the NIS are judged by their means: Fig. A5 draws the band of the per-tick
    mean over the runs (χ²_{kN}/N) and gives the mean over runs × late ticks against its
    band; the page's table says inside or outside; the late RMS figures leave the NEES out."""
    from diffobs.reports.run_page.estimators import chi2_mean_band, mc_mean, mc_nees

    folder = tmp_path_factory.mktemp("ekf-mc")
    spec = folder / "ekf-mc.yaml"
    spec.write_text(
        f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n"
        "name: ekf-mc\nduration: 1\nintegrator: {method: rk4, dt: 1.0e-3}\nchecks: []\n"
        "observer: {kind: ekf, process_noise: {v: 0.01, omega: 0.01}}\n"
        "noise: {shared: false}\n"
        "monte_carlo: {runs: 4, keep: 0, "
        "vary: {observer.process_noise.v: {uniform: [0.005, 0.02]}}}\n",
        encoding="utf-8",
    )
    run_monte_carlo(load_experiment(spec), folder, workers=1)
    path = folder / "ekf-mc" / "ekf-mc-mc.mcap"
    run = open_run(path)
    data = run.signals(MC_ERR)
    late = data["t"] >= 0.5
    assert late.sum() == 501
    nees = mc_nees(run)
    assert nees.mean == pytest.approx(np.mean(data["nees_mean"][late]), rel=1e-12)
    assert (nees.dof, nees.samples, nees.band) == (2, 4 * 501, chi2_mean_band(2, 4 * 501))
    figures = {key: fig for key, fig, _ in drawn([run])}
    (panel,) = [ax for ax in figures["figA5_mc_other_errors"].axes if ax.get_ylabel() == "NEES"]
    levels = sorted(
        line.get_ydata()[0] for line in panel.get_lines() if line.get_linestyle() == "-."
    )
    assert levels == pytest.approx(chi2_mean_band(2, 4))
    verdict = "inside" if nees.inside else "outside"
    assert panel.get_title() == (
        f"mean NEES (2 dof), second half: {nees.mean:.4g}, {verdict} "
        f"[{nees.band[0]:.4g}, {nees.band[1]:.4g}]"
    )
    # the NIS likewise, on /mc/observer/estimate, with three degrees of freedom (R diagonal)
    nis = mc_mean(run, "nis")
    est = run.signals("/mc/observer/estimate")
    assert nis.mean == pytest.approx(np.mean(est["nis_mean"][est["t"] >= 0.5]), rel=1e-12)
    assert (nis.dof, nis.samples, nis.band) == (3, 4 * 501, chi2_mean_band(3, 4 * 501))
    (nis_panel,) = [ax for ax in figures["figA5_mc_other_errors"].axes if ax.get_ylabel() == "NIS"]
    levels = sorted(
        line.get_ydata()[0] for line in nis_panel.get_lines() if line.get_linestyle() == "-."
    )
    assert levels == pytest.approx(chi2_mean_band(3, 4))
    assert nis_panel.get_title().startswith(f"mean NIS (3 dof), second half: {nis.mean:.4g}, ")
    assert "nees" not in late_rms(run)
    a6 = figures["figA6_mc_late_rms"].axes
    assert not any("NEES" in ax.get_xlabel() for ax in a6)
    html = render_report([run], folder / "page.html").read_text("utf-8")
    table = re.search(r'<table id="mc-consistency">(.*?)</table>', html, re.S).group(1)
    assert f">{nees.text}</td>" in table and ("fail" if not nees.inside else "pass") in table
    assert f">{nis.text} (3 dof)</td>" in table
