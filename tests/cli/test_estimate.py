"""``diffobs estimate`` as a user runs it: Ctrl-C finishes the file, the finite-difference
baseline on the same log compares with the observer in one report, and the estimate has a
Foxglove layout whose every message path it holds."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.reports.read.runfile import open_run

OPEN_LOOP = Path(__file__).resolve().parents[2] / "experiments" / "paper_open_loop.yaml"
DIFFOBS = Path(sys.executable).parent / "diffobs"
FD = ["--set", "observer.kind=finite-difference", "--set", "observer.cutoff_hz=20"]


def _invoke(*argv: str):
    result = CliRunner().invoke(main, list(argv))
    assert result.exit_code in (0, 1), (result.output, result.exception)
    return result


def test_ctrl_c_finishes_the_estimate_file(tmp_path):
    log = tmp_path / "log.mcap"
    slow = ["--set", "duration=300", "--set", "log.rate_hz=10", "--set", "checks=[]"]
    _invoke("run", str(OPEN_LOOP), *slow, "-q", "-o", str(log))
    out = tmp_path / "est.mcap"
    proc = subprocess.Popen(
        [str(DIFFOBS), "estimate", str(log), "--spec", str(OPEN_LOOP), *slow, "-o", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    part = out.with_name("est.mcap.part")
    deadline = time.monotonic() + 60
    while not part.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    run = open_run(out)
    assert run.summary["status"] == "interrupted" and not part.exists()
    assert 0 < run.summary["t_end"] < 300


def test_the_baseline_on_the_same_log_compares_in_one_report(tmp_path, open_loop_mcap):
    ii, fd = tmp_path / "ii.mcap", tmp_path / "fd.mcap"
    spec = [str(open_loop_mcap), "--spec", str(OPEN_LOOP), "--set", "duration=6"]
    _invoke("estimate", *spec, "-o", str(ii), "-q")
    _invoke("estimate", *spec, *FD, "-o", str(fd), "-q")
    assert open_run(fd).spec["observer"]["kind"] == "finite-difference"
    assert "theta_hat" not in open_run(fd).fields["/observer/estimate"]
    page = tmp_path / "cmp.html"
    result = _invoke("report", str(ii), str(fd), "-o", str(page))
    assert result.exit_code == 0, result.output
    html = page.read_text("utf-8")
    assert "ii" in html and "fd" in html and "Transient behavior of v̄ and ω̄" in html


def test_an_estimates_layout_names_only_what_it_holds(tmp_path, open_loop_mcap):
    est, layout = tmp_path / "est.mcap", tmp_path / "layout.json"
    _invoke("estimate", str(open_loop_mcap), "--spec", str(OPEN_LOOP), "--truth", "none",
            "--set", "duration=6", "--set", "checks=[]", "-o", str(est), "-q")  # fmt: skip
    assert _invoke("layout", str(est), "-o", str(layout)).exit_code == 0
    text = layout.read_text("utf-8")
    json.loads(text)
    topics = set(re.findall(r'"(/[a-z_/]+)\.[a-z_A-Z]+', text))
    run = open_run(est)
    assert topics and all(run.counts.get(t) for t in topics), (topics, run.counts)
    assert "/observer/error" not in run.counts  # no truth: no errors
