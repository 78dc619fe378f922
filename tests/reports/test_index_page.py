"""An experiment's index page (reports/index/index_page.py), the folder of experiments' index
(reports/index/folder_index.py) and the rule of the links back (reports/index/index_links.py): the
table against the rows of index.json, the comparisons an experiment is grouped into, which
pages are stale, and each index's figures drawn from a real experiment."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest
from diffobs.core import InputFileError, load_experiment, run_experiment
from diffobs.reports.index.folder_index import plan, render_folder_index, stale
from diffobs.reports.index.index_links import back_link
from diffobs.reports.index.index_page import groups, render_experiment_index, table

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
SPEC = """\
extends: {base}
name: small
description: Two estimators at two noise levels.
duration: 1
integrator: {{method: rk4, dt: 1.0e-3}}
variants:
  finite-difference: {{observer: {{kind: finite-difference, cutoff_hz: 20}}}}
sweep:
  noise.std: [0.0, 0.01]
checks:
  - {{name: "v̄ small", signal: observer_error.v_bar, after: 0.5, max_abs: 0.5, variants: [base]}}
"""


def _row(file: str, variant: str, overrides: dict, **extra) -> dict:
    return {
        "file": file,
        "variant": variant,
        "overrides": overrides,
        "status": "ok",
        "t_end": 1.0,
        "checks_passed": 0,
        "checks_total": 0,
        "checks": [],
        "metrics": {},
        **extra,
    }


def _folder(tmp_path: Path, rows: list[dict], **document) -> Path:
    for r in rows:
        if r["file"]:
            (tmp_path / r["file"]).write_bytes(b"")
    text = json.dumps({"spec": "x", "file": "x.yaml", "seed": 1, "runs": rows, **document})
    (tmp_path / "index.json").write_text(text)
    return tmp_path


def test_a_sweep_of_variants_is_compared_at_each_point_then_along_it(tmp_path):
    rows = [
        _row(f"{v}__noise.std={n}.mcap", v, {"noise.std": n})
        for v in ("base", "fd")
        for n in (0.0, 0.01, 0.05)
    ]
    found = groups(_folder(tmp_path, rows), json.loads((tmp_path / "index.json").read_text()))
    assert [g.title for g in found] == [
        "The variants at noise.std = 0",
        "The variants at noise.std = 0.01",
        "The variants at noise.std = 0.05",
        "base over noise.std",
        "fd over noise.std",
    ]
    assert [p.name for p in found[1].paths] == [
        "base__noise.std=0.01.mcap",
        "fd__noise.std=0.01.mcap",
    ]
    assert len(found[3].paths) == 3


def test_variants_without_a_sweep_are_one_comparison_and_a_monte_carlo_its_bands(tmp_path):
    rows = [_row("base.mcap", "base", {}), _row("a.mcap", "a", {}), _row("", "b", {})]
    found = groups(_folder(tmp_path, rows), json.loads((tmp_path / "index.json").read_text()))
    assert [(g.title, [p.name for p in g.paths]) for g in found] == [
        ("The variants", ["base.mcap", "a.mcap"])  # b wrote no file
    ]
    mc = tmp_path / "mc"
    mc.mkdir()
    draws = [_row("", f"mc-{i:04d}", {"seed": 7 + i}) for i in range(3)]
    (mc / "x-mc.mcap").write_bytes(b"")
    folder = _folder(mc, draws, statistics="x-mc.mcap")
    (only,) = groups(folder, json.loads((folder / "index.json").read_text()))
    assert [p.name for p in only.paths] == ["x-mc.mcap"] and only.note == "over its 3 runs"


def test_the_table_holds_each_rows_values_with_units(tmp_path):
    check = {"name": "v̄ small", "kind": "max_abs", "threshold": 0.5, "value": 0.0123456,
             "passed": True, "detail": "max |v̄| = 0.01235 ≤ 0.5"}  # fmt: skip
    metrics = {"v_bar": {"late_rms": 0.0421, "final": 0.1}, "omega_bar": {"late_rms": 1.5e-7}}
    rows = [
        _row(
            "base.mcap",
            "base",
            {"noise.std": 0.01},
            checks=[check],
            metrics=metrics,
            checks_passed=1,
            checks_total=1,
        ),  # fmt: skip
        _row("", "a", {"noise.std": 0.05}, status="not-run"),
    ]
    (tmp_path / "base.html").write_text("")
    columns, out = table(_folder(tmp_path, rows), rows)
    labels = [(c["label"], c.get("unit")) for c in columns]
    assert labels == [
        ("#", None), ("run", None), ("noise.std", None), ("status", None),
        ("checks (value, bound)", None), ("v̄ late RMS", "m/s"), ("ω̄ late RMS", "rad/s"),
    ]  # fmt: skip
    first, second = out
    assert first["href"] == "base.html" and second["href"] == ""
    assert first["keys"] == [("0.01", 0.01)]
    assert first["checks"][0]["value"] == "0.01235" and first["checks"][0]["bound"] == "≤ 0.5"
    assert first["metrics"] == [("0.0421", 0.0421), ("1.5e-07", 1.5e-7)]
    assert second["metrics"] == [("—", ""), ("—", "")] and second["outcome"] == "not-run"


def test_a_page_links_the_index_of_its_folder_else_of_the_folder_above(tmp_path):
    experiment = tmp_path / "exp"
    experiment.mkdir()
    page = experiment / "base.html"
    assert back_link(page) is None
    coming = [experiment / "index.html"]
    assert back_link(page, coming) == {"href": "index.html", "label": "exp"}
    (tmp_path / "index.html").write_text("")
    assert back_link(page) == {"href": "../index.html", "label": tmp_path.name}
    # an index links the one above it, never itself
    (experiment / "index.html").write_text("")
    assert back_link(experiment / "index.html")["href"] == "../index.html"
    assert back_link(tmp_path / "index.html") is None


def test_a_page_is_stale_when_missing_older_than_its_run_or_without_its_link(tmp_path):
    run, page = tmp_path / "a.mcap", tmp_path / "a.html"
    run.write_bytes(b"")
    assert stale(page, run)
    page.write_text('<body>\n<nav id="back-link"></nav>')
    os.utime(run, ns=(1_000_000_000, 1_000_000_000))
    assert not stale(page, run)
    os.utime(run, ns=(page.stat().st_mtime_ns + 10**9,) * 2)
    assert stale(page, run)
    page.write_text("<body>\n")  # written before there was an index
    os.utime(run, ns=(1_000_000_000, 1_000_000_000))
    assert stale(page, run)


def test_a_folder_with_nothing_to_index_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputFileError, match="nothing to index"):
        plan(tmp_path)
    with pytest.raises(InputFileError, match="no such folder"):
        plan(tmp_path / "missing")


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> Path:
    """A real experiment: base and finite differences at two noise levels, 1 s each."""
    folder = tmp_path_factory.mktemp("small")
    spec = folder / "small.yaml"
    spec.write_text(SPEC.format(base=EXPERIMENTS / "paper_open_loop.yaml"), encoding="utf-8")
    return run_experiment(load_experiment(spec), folder, workers=1).folder


def test_the_experiments_index_draws_its_comparisons(small):
    out = render_experiment_index(small)
    text = out.read_text("utf-8")
    document = json.loads((small / "index.json").read_text())
    assert "<h1>Experiment: small</h1>" in text
    assert "Two estimators at two noise levels." in text
    assert "extends: " in text and "name: small" in text  # the spec as written
    headings = re.findall(r'<h3 id="group-\d+">(.*?) <span', text)
    assert headings == [
        "The variants at noise.std = 0",
        "The variants at noise.std = 0.01",
        "base over noise.std",
        "finite-difference over noise.std",
    ]
    # each comparison draws Fig. 2 and Fig. A2 of its runs
    assert text.count('<figure id="fig2_velocity_errors"') == 4
    assert text.count('<figure id="figA2_log_errors"') == 4
    assert text.count("<svg") == 8
    base = document["runs"][1]  # base at noise.std = 0.01
    check = base["checks"][0]
    assert f"{check['value']:.4g}" in text and base["status"] == "ok"
    assert f"{base['metrics']['v_bar']['late_rms']:.3g}</td>" in text
    assert "v̄ late RMS [m/s]" in text and "ω̄ late RMS [rad/s]" in text
    assert 'id="back-link"' not in text  # no index above it


def test_the_folder_index_lists_experiments_pages_and_runs(small):
    top = small.parent
    (top / "compare.html").write_text("<html><head><title>diffobs comparison: a, b</title>")
    found = plan(top)
    assert found.experiments == [small] and not found.own
    text = render_folder_index(found).read_text("utf-8")
    assert '<a href="small/index.html">small</a>' in text
    assert "4 runs: 4 ok, 0 failed" in text
    assert '<a href="compare.html">comparison: a, b</a>' in text
    assert "Two estimators at two noise levels." in text


def test_a_folder_of_folders_indexes_each_sub_folder_that_holds_something(tmp_path):
    runs = tmp_path / "runs"
    for sub in ("paper", "empty", ".hidden"):
        (runs / sub).mkdir(parents=True)
    (runs / "paper" / "a.html").write_text("<title>diffobs comparison: a, b</title>")
    (runs / ".hidden" / "b.html").write_text("")
    found = plan(runs)
    assert [f.folder for f in found.folders] == [runs / "paper"]
    assert found.indexes == [runs / "paper" / "index.html", runs / "index.html"]
    sub = render_folder_index(found.folders[0], found.indexes).read_text("utf-8")
    assert '<a href="../index.html">↑ Index of runs</a>' in sub
    top = render_folder_index(found, found.indexes).read_text("utf-8")
    assert '<a href="paper/index.html">paper</a> <span class="note">(1 page)</span>' in top
