"""The Notes list the chosen values as the run used them: a ``--set`` run its own value, a
variant only its own lines, an estimate none of what the recording replaced."""

from __future__ import annotations

import re

from diffobs.core import Sources, load_spec, plan_estimate, run_estimate, run_spec
from diffobs.reports import open_run, render_report
from diffobs.reports.run_page.chosen import chosen_values, unused_keys


def _notes(html: str) -> str:
    return html[html.index("<h2>Notes</h2>") : html.index("Known slips")]


def test_a_set_value_is_the_runs_not_the_files(tmp_path, paper_open_loop_path):
    loaded = load_spec(paper_open_loop_path, ["duration=1", "noise.std=0"])
    run = open_run(run_spec(loaded, tmp_path / "quiet.mcap").path)
    by_key = {c.text.split(":")[0]: c for c in chosen_values(run)}
    noise = by_key["noise"]
    assert "std: 0.0," in noise.text and "std: 0.01" not in noise.text, noise
    assert "std: 0.01" in noise.written and noise.file == "paper_open_loop.yaml"
    assert by_key["duration"].text == "duration: 1.0"
    assert by_key["seed"].written is None  # as the file writes it
    notes = _notes(render_report([run], tmp_path / "quiet.html").read_text(encoding="utf-8"))
    (line,) = [line for line in notes.splitlines() if line.startswith("noise:")]
    used, written = line.split("    # ")
    assert "std: 0.0," in used and "writes noise: {kind: gaussian, std: 0.01" in written


def test_the_noise_sweep_runs_show_their_own_noise(tmp_path, experiments):
    from diffobs.core import load_experiment, run_experiment

    experiment = load_experiment(experiments / "noise_sweep.yaml", ["duration=0.5"])
    result = run_experiment(experiment, tmp_path, workers=1)
    runs = {row["file"]: open_run(result.folder / row["file"]) for row in result.rows}
    texts = {f: [c.text for c in chosen_values(r)] for f, r in runs.items()}
    assert any("std: 0.05," in t for t in texts["base__noise.std=0.05.mcap"])
    assert not any("cutoff_hz" in t for t in texts["base__noise.std=0.05.mcap"])
    fd = texts["finite-difference__noise.std=0.0.mcap"]
    assert any("cutoff_hz: 20" in t for t in fd) and any("std: 0.0," in t for t in fd)


def test_an_estimate_lists_only_what_it_used(tmp_path, open_loop_mcap, paper_open_loop_path):
    loaded = load_spec(paper_open_loop_path, ["checks=[]"])
    out = tmp_path / "estimate.mcap"
    run_estimate(plan_estimate(loaded, open_loop_mcap, Sources()), out)
    run = open_run(out)
    assert {"duration", "seed", "noise", "controller"} <= set(unused_keys(run))
    texts = [c.text for c in chosen_values(run)]
    assert texts and not any(t.startswith(("noise", "duration", "seed")) for t in texts), texts
    html = render_report([run], tmp_path / "estimate.html").read_text(encoding="utf-8")
    runs = html[html.index("<h2>Runs</h2>") : html.index("<h2>Figures</h2>")]
    assert "noise none" not in runs and "<dt>controller</dt>" not in runs
    assert re.search(r"<dt>estimate</dt><dd>over open\.mcap: pose /robot/measurement", runs)
    notes = _notes(html)
    assert "gaussian" not in notes and "std: 0.01" not in notes
    assert "Not used by the estimate" in notes and "noise" in notes
