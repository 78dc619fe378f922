"""A rendered page in real headless Chromium (Debian's `chromium`, installed by .ci/run):
the full-page screenshot is not blank and the console stays silent (the page has no script,
so any console message at all is a fault)."""

from __future__ import annotations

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
