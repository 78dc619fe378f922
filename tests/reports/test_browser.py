"""A rendered page in real headless Chromium (Debian's `chromium`, installed by .ci/run):
the full-page screenshot is not blank and the console stays silent (the page has no script,
so any console message at all is a fault); on comparison pages of 2, 7 and 20 runs every
figure is drawn and none of its text runs past its edge, as the browser sets it."""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from diffobs.reports import open_run, render_report
from PIL import Image

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
if CHROMIUM is None:
    if os.environ.get("CI"):
        raise RuntimeError("CI must have chromium (.ci/run installs it): cannot test the page")
    pytestmark = pytest.mark.skip(
        reason="!!! chromium NOT INSTALLED: the browser test did not run (apt-get install chromium)"
    )

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--enable-logging=stderr",
    "--v=0",
]


def _load(page: Path, tmp_path: Path, height: int = 3000) -> tuple[np.ndarray, list[str]]:
    shot = tmp_path / f"{page.stem}.png"
    result = subprocess.run(
        [
            CHROMIUM,
            *FLAGS,
            f"--user-data-dir={tmp_path / 'profile'}",
            f"--window-size=1100,{height}",
            f"--screenshot={shot}",
            page.resolve().as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert shot.exists(), result.stderr[-2000:]
    console = [line for line in result.stderr.splitlines() if re.search(r":CONSOLE[:(]", line)]
    return np.asarray(Image.open(shot).convert("L"), dtype=float), console


def test_the_console_check_can_fail(tmp_path):
    page = tmp_path / "broken.html"
    page.write_text(
        "<html><body><p>x</p><script>console.error('boom'); nope();</script></body></html>"
    )
    _, console = _load(page, tmp_path, height=300)
    assert any("boom" in line for line in console) and any("nope" in line for line in console)


def test_report_renders_and_the_console_is_silent(tmp_path, closed_loop_mcap):
    page = render_report([open_run(closed_loop_mcap)], tmp_path / "closed.html")
    pixels, console = _load(page, tmp_path)
    assert console == [], console
    assert pixels.std() > 20, pixels.std()  # white page with black text and plots
    dark = (pixels < 128).mean()
    assert 0.005 < dark < 0.5, dark  # ink, but not a black screen
    # The figures drew: some rows of the upper screen carry plot lines and ticks.
    assert (pixels[400:1600] < 200).any(axis=1).sum() > 300


# Injected into a copy of a page: after loading, every figure's SVG box and the texts of it
# whose box the browser draws outside it (cut off), written into the page for --dump-dom.
MEASURE = """<script>
addEventListener("load", () => {
  const out = [];
  document.querySelectorAll("figure").forEach((figure) => {
    const svg = figure.querySelector("svg");
    const box = svg.getBoundingClientRect();
    const cut = [];
    svg.querySelectorAll("text").forEach((text) => {
      // the glyphs' own boxes (a <text> element's box also holds an empty strut at the
      // page's font size, wider than the label it carries)
      const walker = document.createTreeWalker(text, NodeFilter.SHOW_TEXT);
      for (let node = walker.nextNode(); node; node = walker.nextNode()) {
        if (!node.textContent.trim()) continue;
        const range = document.createRange();
        range.selectNodeContents(node);
        for (const r of range.getClientRects()) {
          if (r.left < box.left - 1 || r.right > box.right + 1 ||
              r.top < box.top - 1 || r.bottom > box.bottom + 1) {
            cut.push(node.textContent.trim());
          }
        }
      }
    });
    out.push({id: figure.id, width: box.width, height: box.height,
              texts: svg.querySelectorAll("text").length, cut: cut});
  });
  const pre = document.createElement("pre");
  pre.id = "measured";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""


def _measure(page: Path, tmp_path: Path) -> list[dict]:
    """Each figure of ``page`` as Chromium lays it out: its SVG's size, its texts, and the
    texts drawn past the SVG's edge."""
    probe = tmp_path / f"{page.stem}-measured.html"
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", MEASURE + "</body>"))
    result = subprocess.run(
        [
            CHROMIUM,
            *FLAGS,
            f"--user-data-dir={tmp_path / 'profile'}",
            "--window-size=1100,3000",
            "--virtual-time-budget=10000",
            "--dump-dom",
            probe.resolve().as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=180,
    )
    found = re.search(r'<pre id="measured">(.*?)</pre>', result.stdout, re.S)
    assert found, result.stderr[-2000:]
    return json.loads(html.unescape(found.group(1)))


@pytest.mark.parametrize(
    "n", [2, pytest.param(7, marks=pytest.mark.slow), pytest.param(20, marks=pytest.mark.slow)]
)
def test_comparison_pages_render_every_figure_uncut(tmp_path, comparisons, n):
    runs = [open_run(path) for path in comparisons[n]]
    page = render_report(runs, tmp_path / f"compare-{n}.html")
    pixels, console = _load(page, tmp_path, height=6000 if n > 2 else 3000)
    assert console == [], console
    assert pixels.std() > 20 and 0.005 < (pixels < 128).mean() < 0.5
    figures = _measure(page, tmp_path)
    assert [f["id"] for f in figures] == [
        "fig1_noise",
        "fig2_velocity_errors",
        "figA1_path",
        "figA2_log_errors",
        "figA3_lyapunov",
    ]
    for figure in figures:
        assert figure["width"] > 300 and figure["height"] > 150, figure  # drawn, not a strip
        assert figure["texts"] > 10, figure  # ticks and labels are text the browser sets
        assert figure["cut"] == [], figure
    wide = {f["id"] for f in figures if f["width"] > 600}  # small multiples take the page
    multiples = {"fig1_noise", "fig2_velocity_errors", "figA2_log_errors", "figA3_lyapunov"}
    assert wide == (set() if n == 2 else multiples | {"figA1_path"}), wide


@pytest.mark.slow
def test_a_tradeoff_page_renders_every_study_uncut(tmp_path, experiments):
    """Two short studies (the friction known, and 50 % low) on one page: each figure drawn,
    its labels and legend inside it, the console silent."""
    from diffobs.core import load_experiment, run_tradeoff
    from diffobs.reports.studies.tradeoff_page import open_study, render_tradeoff

    short = ["duration=2", "tradeoff.seeds=2", "tradeoff.late=[1, 2]", "tradeoff.checks=[]"]
    for name in ("tradeoff", "tradeoff_friction_minus_50"):
        experiment = load_experiment(experiments / f"{name}.yaml", short)
        run_tradeoff(experiment, tmp_path, workers=2)
    studies = [open_study(tmp_path / n) for n in ("tradeoff", "tradeoff-friction-minus-50")]
    page = render_tradeoff(studies, tmp_path / "tradeoff.html")
    pixels, console = _load(page, tmp_path, height=6000)
    assert console == [], console
    assert pixels.std() > 20
    figures = _measure(page, tmp_path)
    assert [f["id"] for f in figures] == [
        "tradeoff-tradeoff",
        "tradeoff-tradeoff-friction-minus-50",
    ]
    for figure in figures:
        assert figure["width"] > 600 and figure["height"] > 200, figure
        assert figure["texts"] >= 15, figure  # tick labels, axis labels and the legend
        assert figure["cut"] == [], figure


def test_the_cut_text_check_can_fail(tmp_path):
    page = tmp_path / "cut.html"
    page.write_text(
        '<html><body><figure id="f"><svg width="100" height="50">'
        '<text x="60" y="20" style="font-size: 20px">velocity error</text></svg></figure>'
        "</body></html>"
    )
    (figure,) = _measure(page, tmp_path)
    assert figure["cut"] == ["velocity error"], figure
