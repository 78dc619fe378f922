"""A run's page and Foxglove layout follow its observer's declaration (``figures``, ``plots``,
``paper`` of core/sim/observers/base.py): a filter's page draws v̂, ω̂ with ±2σ over the
truth and its NIS and NEES over their χ² bands, and has nothing of the paper's observer
(eq. (13)'s fit, H_z, the paper's slips); the paper's observer's page is as it was; a
plug-in that declares a figure gets it; a filter's layout plots v̂ ± 2σ, NIS and NEES
from User Scripts over the run's own channels."""

from __future__ import annotations

import dataclasses
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import toy_observer
from diffobs.core import OBSERVERS, load_spec, run_spec
from diffobs.core.sim.observers import register, unregister
from diffobs.reports import open_run, render_report
from diffobs.reports.foxglove.layout import build_layout, message_paths
from diffobs.reports.run_page.estimators import nis_dof
from diffobs.reports.run_page.figure_set import figures_for, page_figures_for
from diffobs.reports.run_page.figures import FigureDef, new_figure, run_figures_for
from diffobs.reports.run_page.figures_filter import OBSERVER_FIGURES, add_figure, remove_figure
from scipy.stats import chi2

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"

EKF = [
    "duration=2",
    "observer={kind: ekf}",  # measurement_noise auto: the shared noise, R of rank one
    "checks=[]",
]
FILTER_KEYS = {"figF1_filter_sigma", "figF2_nis", "figF3_nees"}


@pytest.fixture(scope="module")
def ekf_mcap(tmp_path_factory):
    out = tmp_path_factory.mktemp("ekf") / "ekf.mcap"
    run_spec(load_spec(EXPERIMENTS / "paper_open_loop.yaml", EKF), out)
    return out


def _keys(runs) -> list[str]:
    return [f.key for f in page_figures_for(runs)]


def test_an_ekf_page_has_its_band_nis_and_nees_and_nothing_of_the_papers(tmp_path, ekf_mcap):
    run = open_run(ekf_mcap)
    keys = _keys([run])
    assert FILTER_KEYS <= set(keys) and "figA3_lyapunov" not in keys
    html = render_report([run], tmp_path / "ekf.html").read_text(encoding="utf-8")
    for key in FILTER_KEYS:
        assert f'<figure id="{key}"' in html, key
    assert "<h1>paper-open-loop — EKF on the model</h1>" in html
    assert "<title>diffobs report: paper-open-loop — EKF on the model</title>" in html
    assert "Known slips" not in html and "r_v ≥ 1, not r_v ≥ 0" not in html
    assert "eq. 13" not in html and "eq. (13)" not in html and "ρ [1/s]" not in html
    (a2,) = re.findall(
        r'<figure id="figA2_log_errors">.*?<figcaption>(.*?)</figcaption>', html, re.S
    )
    assert "bound" not in a2 and a2.startswith("Fig. A2. |v̄| and |ω̄| on a log axis")


def test_the_band_is_the_files_v_hat_plus_minus_two_sigma(ekf_mcap):
    run = open_run(ekf_mcap)
    est, state = run.signals("/observer/estimate"), run.signals("/robot/state")
    n = len(est["t"])
    assert n == 2001  # 2 s at 1000 Hz: drawn whole, not decimated
    fig = OBSERVER_FIGURES["filter_sigma"].build([run], ["ekf"])
    for ax, (field, sigma, truth) in zip(
        fig.axes, (("v_hat", "sigma_v", "v"), ("omega_hat", "sigma_omega", "omega")), strict=True
    ):
        (band,) = ax.collections
        edges = band.get_paths()[0].vertices[:, 1]
        lo, hi = est[field] - 2 * est[sigma], est[field] + 2 * est[sigma]
        assert np.array_equal(edges[1 : n + 1], lo)  # fill_between: the lower edge, then
        assert np.array_equal(edges[n + 2 : 2 * n + 2][::-1], hi)  # the upper one reversed
        estimate, true = ax.lines
        assert np.array_equal(estimate.get_ydata(), est[field])
        assert np.array_equal(true.get_ydata(), state[truth])
        inside = np.mean((lo <= state[truth]) & (state[truth] <= hi))
        assert inside > 0.5, inside  # the truth is mostly in its band


@pytest.mark.parametrize(("key", "topic", "field", "dof"), [
    ("nis", "/observer/estimate", "nis", 1),  # one shared noise: R of rank one
    ("nees", "/observer/error", "nees", 2),
])  # fmt: skip
def test_nis_and_nees_are_drawn_over_their_chi2_band(ekf_mcap, key, topic, field, dof):
    run = open_run(ekf_mcap)
    if key == "nis":
        assert nis_dof(run.spec) == dof
    fig = OBSERVER_FIGURES[key].build([run], ["ekf"])
    (ax,) = fig.axes
    assert ax.get_yscale() == "log"
    (span,) = ax.patches  # axhspan: x in axes units, y in data units
    low, high = chi2.ppf([0.025, 0.975], dof)  # scipy.stats, not the page's scipy.special
    assert np.isclose(span.get_y(), low, rtol=1e-9)
    assert np.isclose(span.get_y() + span.get_height(), high, rtol=1e-9)
    data = run.signals(topic)[field]
    seen = data[data > 0]
    assert np.array_equal(ax.lines[-1].get_ydata(), seen)
    share = np.mean((seen < low) | (seen > high))
    assert ax.get_title().startswith(f"{100 * share:.1f} % of ticks outside")


def test_the_papers_observer_page_is_as_it_was(tmp_path, open_loop_mcap):
    run = open_run(open_loop_mcap)
    assert figures_for([run]) == run_figures_for([run])  # the same definitions, in order
    assert not FILTER_KEYS & set(_keys([run]))
    html = render_report([run], tmp_path / "paper.html").read_text(encoding="utf-8")
    assert "<h1>paper-open-loop — the paper&#39;s I&amp;I observer</h1>" in html
    assert "Known slips" in html and "r_v ≥ 1, not r_v ≥ 0" in html
    assert "ρ [1/s]" in html and "(eq. 13)." in html
    assert "with the bound m·e^(−ρt)·‖ē(0)‖ of eq. (13)" in html


def test_a_comparison_fits_eq_13_to_the_papers_runs_only(tmp_path, open_loop_mcap, ekf_mcap):
    runs = [open_run(open_loop_mcap), open_run(ekf_mcap)]
    keys = _keys(runs)
    assert not FILTER_KEYS & set(keys) and "figA3_lyapunov" in keys  # H_z of the I&I run
    fig = next(f for f in figures_for(runs) if f.key == "figA2_log_errors")
    assert "for the paper's observer's runs" in fig.caption
    html = render_report(runs, tmp_path / "both.html").read_text(encoding="utf-8")
    assert html.count("(eq. 13).") == 1 and "Known slips" in html  # the I&I run's fit


def _theta_figure(runs, names):
    (run,) = runs
    fig, (ax,) = new_figure(1)
    data = run.signals("/observer/estimate")
    ax.plot(data["t"], data["theta_hat"])
    return fig


THETA = FigureDef("figT1_toy_theta", "T1", "ξ_θ of the toy", ("/observer/estimate",),
                  _theta_figure, paper=False)  # fmt: skip


@pytest.fixture
def toy_with_a_figure():
    """The tests' toy observer declaring a figure of its own, registered for one test."""
    add_figure("toy_theta", THETA)
    register(dataclasses.replace(toy_observer.OBSERVER, figures=("toy_theta",)))
    yield toy_observer.KIND
    unregister(toy_observer.KIND)
    remove_figure("toy_theta")
    assert toy_observer.KIND not in OBSERVERS and "toy_theta" not in OBSERVER_FIGURES


@pytest.mark.slow
def test_a_plug_in_that_declares_a_figure_gets_it(
    tmp_path, toy_with_a_figure, paper_open_loop_path
):
    overrides = ["duration=0.5", "observer={kind: toy-tracker, bandwidth_hz: 5}", "checks=[]"]
    out = tmp_path / "toy.mcap"
    run_spec(load_spec(paper_open_loop_path, overrides), out)
    run = open_run(out)
    assert "figT1_toy_theta" in _keys([run])
    html = render_report([run], tmp_path / "toy.html").read_text(encoding="utf-8")
    assert '<figure id="figT1_toy_theta"' in html and "Fig. T1. ξ_θ of the toy" in html
    assert "<h1>paper-open-loop — toy-tracker</h1>" in html and "Known slips" not in html


def test_an_undrawn_figure_key_is_named(tmp_path, open_loop_mcap):
    broken = dataclasses.replace(OBSERVERS["immersion-invariance"], figures=("no-such",))
    OBSERVERS["immersion-invariance"], shipped = broken, OBSERVERS["immersion-invariance"]
    try:
        with pytest.raises(ValueError, match="declares the figure 'no-such', which no report"):
            figures_for([open_run(open_loop_mcap)])
    finally:
        OBSERVERS["immersion-invariance"] = shipped


def _javascript(source: str) -> str:
    """A layout's TypeScript User Script as JavaScript: its type lines and annotations out."""
    lines = [line for line in source.splitlines() if not line.startswith("type ")]
    text = "\n".join(lines).replace("(event: Input): Output", "(event)")
    return text.replace("export default function", "function").replace("export const", "const")


def test_an_ekf_layout_plots_its_band_nis_and_nees(ekf_mcap, open_loop_mcap):
    run = open_run(ekf_mcap)
    layout = build_layout([run])
    panels = layout["configById"]
    assert {"Plot!filter_v", "Plot!filter_omega", "Plot!nis", "Plot!nees"} <= set(panels)
    values = [p["value"] for p in panels["Plot!filter_v"]["paths"]]
    assert values == [
        "/observer/estimate.v_hat",
        "/studio_script/diffobs/observer/estimate.v_lo",
        "/studio_script/diffobs/observer/estimate.v_hi",
        "/robot/state.v",
    ]
    for value in message_paths(layout):  # what is not a script's is the file's
        topic, field = value.split(".", 1)
        assert run.has(topic, field), value
    scripts = layout["userNodes"]
    assert set(scripts) == {"diffobs/observer/estimate", "diffobs/observer/error"}
    for script in scripts.values():
        (output,) = re.findall(r'export const output = "([^"]+)"', script["sourceCode"])
        assert output.startswith("/studio_script/")
    paper = build_layout([open_run(open_loop_mcap)])
    assert paper["userNodes"] == {} and "Plot!nis" not in paper["configById"]


@pytest.mark.skipif(shutil.which("node") is None, reason="needs node to run the User Script")
def test_the_layouts_script_gives_the_files_v_hat_plus_minus_two_sigma(ekf_mcap):
    """The User Script run by node over the file's own messages: v̂ ± 2σ exactly as numpy
    computes it, and the NIS band of one χ²_1 sample (scipy.stats, to the 6 digits written)."""
    run = open_run(ekf_mcap)
    source = build_layout([run])["userNodes"]["diffobs/observer/estimate"]["sourceCode"]
    est = run.signals("/observer/estimate")
    messages = [dict(zip(est, row, strict=True)) for row in zip(*est.values(), strict=True)]
    program = _javascript(source) + (
        "\nconst out = JSON.parse(require('fs').readFileSync(0, 'utf8'))"
        ".map((message) => script({ message }));\nconsole.log(JSON.stringify(out));\n"
    )
    done = subprocess.run(["node", "-e", program], input=json.dumps(messages), text=True,
                          capture_output=True, check=True)  # fmt: skip
    out = json.loads(done.stdout)
    assert len(out) == len(est["t"]) == 2001
    assert np.array_equal([o["v_lo"] for o in out], est["v_hat"] - 2 * est["sigma_v"])
    assert np.array_equal([o["omega_hi"] for o in out], est["omega_hat"] + 2 * est["sigma_omega"])
    low, high = chi2.ppf([0.025, 0.975], 1)
    assert np.isclose(out[0]["nis_lo"], low, rtol=1e-5) and np.isclose(
        out[0]["nis_hi"], high, rtol=1e-5
    )
