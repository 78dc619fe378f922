"""``diffobs report DIR``: an experiment's folder gets its run pages and its index, a folder
of experiments an index of their indexes; pages up to date are kept; every page links back
to its index; a folder with nothing to index, or a folder among other paths, is bad input."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from diffobs.cli.main import main

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
SPEC = """\
extends: {base}
name: pair
duration: 1
integrator: {{method: rk4, dt: 1.0e-3}}
variants:
  finite-difference: {{observer: {{kind: finite-difference, cutoff_hz: 20}}}}
"""


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def pair(tmp_path_factory) -> Path:
    """An experiment of two 1 s runs in ``OUT/pair/``, its index not yet drawn."""
    out = tmp_path_factory.mktemp("out")
    spec = out.parent / f"{out.name}-pair.yaml"
    spec.write_text(SPEC.format(base=EXPERIMENTS / "paper_open_loop.yaml"), encoding="utf-8")
    result = invoke("run", spec, "--out-dir", out, "-q")
    assert result.exit_code in (0, 1), result.output  # its checks need the whole 20 s
    return out / "pair"


def test_an_experiments_folder_gets_its_pages_and_its_index(pair, tmp_path):
    folder = tmp_path / "pair"
    shutil.copytree(pair, folder)
    result = invoke("report", folder)
    assert result.exit_code == 0, result.output
    assert result.stdout == f"report: {folder / 'index.html'} (2 pages rendered, 0 up to date)\n"
    # off a terminal: a line a step (2 pages, 1 comparison, the index), the last the index
    steps = result.stderr.splitlines()
    assert steps == [
        f"report: 1/4 {folder / 'base.html'}",
        f"report: 2/4 {folder / 'finite-difference.html'}",
        f"report: 3/4 {folder}: a comparison",
        f"report: 4/4 {folder / 'index.html'}",
    ]
    index = (folder / "index.html").read_text("utf-8")
    for name in ("base", "finite-difference"):
        assert f'<a href="{name}.html">{name}</a>' in index
        page = (folder / f"{name}.html").read_text("utf-8")
        assert '<nav id="back-link" style="font-size: .85rem"><a href="index.html">' in page
    again = invoke("report", folder)
    assert again.exit_code == 0, again.output
    assert again.stdout.endswith("(0 pages rendered, 2 up to date)\n")
    assert len(again.stderr.splitlines()) == 2  # the comparison and the index, drawn again


@pytest.mark.slow
def test_a_folder_of_experiments_gets_an_index_of_indexes(pair, tmp_path):
    shutil.copytree(pair, tmp_path / "pair")
    shutil.copy(pair / "base.mcap", tmp_path / "single.mcap")
    result = invoke("report", tmp_path)
    assert result.exit_code == 0, result.output
    assert result.stdout.endswith("(3 pages rendered, 0 up to date)\n")
    top = (tmp_path / "index.html").read_text("utf-8")
    assert '<a href="pair/index.html">pair</a>' in top
    assert '<a href="single.html">single.mcap</a>' in top
    sub = (tmp_path / "pair" / "index.html").read_text("utf-8")
    assert f'<a href="../index.html">↑ Index of {tmp_path.name}</a>' in sub
    single = (tmp_path / "single.html").read_text("utf-8")
    assert '<a href="index.html">' in single.split("<h1>")[0]
    # nothing changed: the experiment's index is kept, the folder's written again
    again = invoke("report", tmp_path)
    assert again.stderr.splitlines() == [f"report: 1/1 {tmp_path / 'index.html'}"]


def _refused(result, *fragments: str) -> None:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    errors = [line for line in result.stderr.splitlines() if line.startswith("Error: ")]
    assert len(errors) == 1, result.stderr
    for fragment in fragments:
        assert fragment in errors[0], errors[0]


def test_a_folder_with_nothing_to_index_is_one_line_exit_2(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    result = invoke("report", tmp_path)
    _refused(result, str(tmp_path), "nothing to index", "index.json")
    assert result.stderr.count("\n") == 1
    assert not (tmp_path / "index.html").exists()


def test_a_folder_takes_no_output_and_comes_alone(pair, tmp_path):
    _refused(invoke("report", pair, "-o", tmp_path / "x.html"), "DIR/index.html")
    _refused(invoke("report", pair, pair / "base.mcap"), "give the folder alone")
    assert not (pair / "index.html").exists()


def test_report_help_teaches_dir():
    text = invoke("report", "--help").output
    assert "RUN.mcap...|DIR" in text
    assert "diffobs report runs/noise-sweep" in text and "index.html" in text
    assert "older than its file is rendered first" in " ".join(text.split())
