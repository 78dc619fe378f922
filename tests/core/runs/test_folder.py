"""An experiment owns its folder: a re-run replaces the earlier results as a whole, a reader
of the folder takes the files its index lists, and a user's own files are left alone."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner
from diffobs.cli.main import main

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"
CHECK = "checks=[{name: v̄ bounded, signal: observer_error.v_bar, bounded: 100}]"
SHORT = ["--set", "duration=0.5", "--set", CHECK]


def _run(*args) -> object:
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert result.exit_code == 0, result.output
    return result


def _names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_a_rerun_replaces_the_earlier_results(tmp_path):
    spec = EXPERIMENTS / "noise_sweep.yaml"
    _run("run", spec, *SHORT, "--out-dir", tmp_path, "-q")
    folder = tmp_path / "noise-sweep"
    first = json.loads((folder / "index.json").read_text())["runs"]
    assert len(first) == 6
    (folder / first[0]["file"]).with_suffix(".html").write_text("a report of the old run")
    (folder / "notes.txt").write_text("mine")
    _run("run", spec, *SHORT, "--set", "sweep={noise.std: [0.02]}", "--out-dir", tmp_path, "-q")
    rows = json.loads((folder / "index.json").read_text())["runs"]
    assert [r["file"] for r in rows] == [
        "base__noise.std=0.02.mcap", "finite-difference__noise.std=0.02.mcap",
    ]  # fmt: skip
    assert _names(folder) == sorted([*(r["file"] for r in rows), "index.csv", "index.json",
                                     "notes.txt"])  # fmt: skip
    assert (folder / "notes.txt").read_text() == "mine"
    checks = CliRunner().invoke(main, ["checks", str(folder)])
    assert checks.exit_code == 0 and checks.output.count("v̄ bounded") == 2, checks.output


def test_checks_of_a_folder_read_its_index_not_stray_files(tmp_path):
    spec = EXPERIMENTS / "noise_sweep.yaml"
    _run("run", spec, *SHORT, "--set", "sweep={noise.std: [0.0]}", "--out-dir", tmp_path, "-q")
    folder = tmp_path / "noise-sweep"
    stray = folder / "stray.mcap"
    stray.write_bytes((folder / "base__noise.std=0.0.mcap").read_bytes())
    checks = CliRunner().invoke(main, ["checks", str(folder)])
    assert "stray" not in checks.output and checks.output.count("v̄ bounded") == 2
    assert stray.exists()  # never listed by an index, so never removed


def test_a_monte_carlo_rerun_leaves_no_earlier_kept_run(tmp_path):
    mc = "monte_carlo={runs: 3, keep: 2, vary: {initial.theta: {uniform: [0.3, 0.7]}}}"
    base = ["run", EXPERIMENTS / "paper_open_loop.yaml", *SHORT, "--set", "name=mc",
            "--out-dir", tmp_path, "-q"]  # fmt: skip
    _run(*base, "--set", mc)
    folder = tmp_path / "mc"
    kept = sorted(p.name for p in folder.glob("mc-0*.mcap"))
    assert len(kept) == 2 and (folder / "mc-mc.mcap").exists()
    assert json.loads((folder / "index.json").read_text())["statistics"] == "mc-mc.mcap"
    _run(*base, "--set", mc.replace("keep: 2", "keep: 1"))
    assert sorted(p.name for p in folder.glob("mc-0*.mcap")) == kept[:1]
    assert (folder / "mc-mc.mcap").exists() and not (folder / ".diffobs.lock").exists()


def test_examples_copy_keeps_an_edited_spec(tmp_path):
    _run("examples", "--copy", tmp_path)
    edited = tmp_path / "paper_open_loop.yaml"
    edited.write_text(edited.read_text() + "# my edit\n")
    (tmp_path / "noise_sweep.yaml").unlink()
    result = CliRunner().invoke(main, ["examples", "--copy", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert edited.read_text().endswith("# my edit\n")
    assert (tmp_path / "noise_sweep.yaml").exists()
    assert "kept 1 file" in result.stderr and "paper_open_loop.yaml" in result.stderr
