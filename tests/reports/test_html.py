"""The HTML page: the expected figures and captions, the header, escaping, self-containment."""

from __future__ import annotations

import re

import pytest
from diffobs.core import load_spec, run_spec
from diffobs.reports import open_run, render_report

OPEN_CAPTIONS = ["Fig. 1. Noise signal added to θ and z", "Fig. 2. Transient behavior of v̄ and ω̄"]
CLOSED_CAPTIONS = [
    "Fig. 3. Transient behavior of the position errors z̃",
    "Fig. 4. Transient behavior of the angular error θ̃",
    "Fig. 5. Transient behavior of v̄ and ω̄",
    "Fig. 6. Transient behavior of θ̄ and r̄_v",
    "Fig. 7. Transient behavior of the input controller τ",
]
EXTRA_CAPTIONS = [
    "Fig. A1. Path in the plane",
    "Fig. A2. |v̄| and |ω̄| on a log axis",
    "Fig. A3. Lyapunov function H_z",
]


def _page(tmp_path, *mcaps, **kwargs) -> str:
    out = render_report([open_run(p) for p in mcaps], tmp_path / "report.html", **kwargs)
    return out.read_text(encoding="utf-8")


def _assert_self_contained(html: str) -> None:
    assert not re.search(r"""(?:src|href)\s*=\s*["']?(?:https?:)?//""", html)
    assert "<script" not in html and "<link" not in html and "@import" not in html


def test_open_loop_page(tmp_path, open_loop_mcap):
    run = open_run(open_loop_mcap)
    html = _page(tmp_path, open_loop_mcap)
    for caption in OPEN_CAPTIONS + EXTRA_CAPTIONS:
        assert caption in html, caption
    assert "Fig. 3." not in html
    assert html.count("<svg") == len(OPEN_CAPTIONS + EXTRA_CAPTIONS)
    for text in (
        "paper-open-loop",
        run.provenance["git_commit"],
        run.provenance["created"],
        "Resolved spec",
        "noise: {kind: gaussian",
    ):
        assert text in html, text
    assert "Known slips" in html and "r_v ≥ 1, not r_v ≥ 0" in html
    assert "std: 0.01, rate_hz: 1000" in html  # the chosen noise, from the spec's comments
    _assert_self_contained(html)


def test_closed_loop_page(tmp_path, closed_loop_mcap):
    html = _page(tmp_path, closed_loop_mcap)
    for caption in CLOSED_CAPTIONS + EXTRA_CAPTIONS:
        assert caption in html, caption
    assert "Fig. 1." not in html
    metrics = html.split('<table id="metrics">', 1)[1].split("</table>", 1)[0]
    rows = re.findall(r"<tr><td>(\w+)</td><td>", metrics)
    assert rows == ["v_bar", "omega_bar", "theta_bar", "r_v_bar", "x_err", "y_err", "theta_err"]


def test_comparison_names_both_runs(tmp_path, open_loop_mcap, clean_open_loop_mcap):
    html = _page(tmp_path, open_loop_mcap, clean_open_loop_mcap)
    assert "Comparison of 2 runs" in html
    assert "open.mcap" in html and "clean.mcap" in html
    header = re.search(r"<tr><th>signal</th><th>metric</th>(.*?)</tr>", html).group(1)
    assert header == "<th>open</th><th>clean</th>"  # same spec name: labelled by file


def test_figures_dir_saves_each_figure_alone(tmp_path, closed_loop_mcap):
    _page(tmp_path, closed_loop_mcap, figures_dir=tmp_path / "figs", fmt="svg")
    saved = sorted(p.name for p in (tmp_path / "figs").iterdir())
    assert saved == sorted(
        f"{k}.svg"
        for k in (
            "fig3_position_errors",
            "fig4_angular_error",
            "fig5_velocity_errors",
            "fig6_theta_r_v",
            "fig7_torques",
            "figA1_path",
            "figA2_log_errors",
            "figA3_lyapunov",
        )
    )


def test_text_from_the_spec_is_escaped(tmp_path, paper_open_loop_path):
    hostile = "<script>alert('x')</script> & <b>bold</b>"
    loaded = load_spec(paper_open_loop_path, ["duration=1", f"description={hostile}"])
    mcap = run_spec(loaded, tmp_path / "hostile.mcap").path
    html = _page(tmp_path, mcap)
    assert hostile not in html and "<script>" not in html
    assert "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &lt;b&gt;bold&lt;/b&gt;" in html


@pytest.mark.slow
def test_a_60_s_run_at_1_khz_stays_under_5_mb(tmp_path, paper_closed_loop_path):
    loaded = load_spec(
        paper_closed_loop_path, ["duration=60", "noise={kind: gaussian, std: 0.01, rate_hz: 1000}"]
    )
    mcap = run_spec(loaded, tmp_path / "long.mcap").path
    size = len(_page(tmp_path, mcap).encode())
    assert size < 5 * 2**20, size


def test_figures_drawn_in_parallel_equal_those_drawn_in_one_process(monkeypatch, closed_loop_mcap):
    """The pool draws each figure in a forked process; the page must not depend on that
    (and, with SVG dates left out, two renderings are byte for byte the same)."""
    from diffobs.reports.run_page import html

    run = open_run(closed_loop_mcap)
    parallel = html.render_figures([run])
    monkeypatch.setattr(html.os, "cpu_count", lambda: 1)
    serial = html.render_figures([open_run(closed_loop_mcap)])
    assert [f.key for f in parallel] == [f.key for f in serial]
    assert len(parallel) >= 5
    for a, b in zip(parallel, serial, strict=True):
        assert a.svg == b.svg, a.key
