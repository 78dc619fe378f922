"""``diffobs.load_experiment`` (api/_index.py): an experiment folder's index as rows, a
DataFrame with index.csv's columns typed, each run's file; errors that name the file."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import diffobs
import numpy as np
import pytest
from click.testing import CliRunner
from diffobs.cli.main import main

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"

SWEEP = """\
name: sweep
duration: 0.2
checks:
  - {name: loose, signal: observer_error.v_bar, max_abs: 100}
  - {name: tight, signal: observer_error.v_bar, max_abs: 1.0e-9}
sweep:
  noise.std: [0.0, 0.01]
"""

MC = """\
name: mc
duration: 0.2
checks: []
monte_carlo: {runs: 3, keep: 1, vary: {observer.a1: {uniform: [5, 9]}}}
"""


def _experiment(tmp_path_factory, text: str) -> Path:
    """``diffobs run SPEC --out-dir DIR``, the real command, for a spec over the paper's."""
    folder = tmp_path_factory.mktemp("experiment")
    spec = folder / "spec.yaml"
    spec.write_text(f"extends: {EXPERIMENTS / 'paper_open_loop.yaml'}\n{text}")
    result = CliRunner().invoke(main, ["run", str(spec), "--out-dir", str(folder), "-q"])
    assert result.exit_code in (0, 1), result.output
    return folder


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    return _experiment(tmp_path_factory, SWEEP) / "sweep"


@pytest.fixture(scope="module")
def monte_carlo(tmp_path_factory) -> Path:
    return _experiment(tmp_path_factory, MC) / "mc"


def test_the_rows_are_index_json(sweep):
    index = diffobs.load_experiment(sweep)
    assert index.rows == json.loads((sweep / "index.json").read_text())["runs"]
    assert index.name == "sweep" and index.spec_file == "spec.yaml" and index.seed == 1
    assert len(index) == 2 and [row["overrides"] for row in index] == [
        {"noise.std": 0.0},
        {"noise.std": 0.01},
    ]
    assert [(r["checks_passed"], r["checks_total"]) for r in index] == [(1, 2), (1, 2)]
    assert diffobs.load_experiment(sweep / "index.json").rows == index.rows


def test_to_pandas_types_index_csvs_columns(sweep):
    frame = diffobs.load_experiment(sweep).to_pandas()
    assert list(frame["file"]) == ["base__noise.std=0.0.mcap", "base__noise.std=0.01.mcap"]
    assert list(frame["noise.std"]) == [0.0, 0.01]
    assert frame["checks_passed"].dtype.kind == "i" and list(frame["checks_total"]) == [2, 2]
    assert frame["t_end"].dtype.kind == "f" and frame["v_bar_rms"].dtype.kind == "f"
    assert list(frame["checks_failed"]) == ["tight", "tight"]
    first = diffobs.load_experiment(sweep).rows[0]
    assert frame["v_bar_final"][0] == first["metrics"]["v_bar"]["final"]


def test_a_row_loads_its_run(sweep):
    index = diffobs.load_experiment(sweep)
    by_position, by_file = index.load(1), index.load("base__noise.std=0.01.mcap")
    assert by_position.path == by_file.path == sweep / "base__noise.std=0.01.mcap"
    assert by_position.spec["noise"]["std"] == 0.01
    assert by_position.summary["metrics"] == index.rows[1]["metrics"]
    with pytest.raises(KeyError, match=r"did you mean 'base__noise.std=0.01.mcap'\?\."):
        index.load("base__noise.std=0.01.mcp")
    # subscripted, by the file without .mcap; a variant of several runs names them
    assert index["base__noise.std=0.01"].path == by_file.path
    with pytest.raises(KeyError, match=r"variant 'base' has 2 runs; name one by its file"):
        index["base"]


def test_the_frame_stacks_every_runs_channel_in_long_format(sweep):
    index = diffobs.load_experiment(sweep)
    long = index.frame("/observer/error")
    assert list(long.columns[:4]) == ["file", "variant", "noise.std", "t"]
    for row in index.rows:
        mine = long[long["file"] == row["file"]]
        channel = index[row["file"]].channel("/observer/error")
        assert np.array_equal(mine["v_bar"], channel["v_bar"])
        assert (mine["noise.std"] == row["overrides"]["noise.std"]).all()


def test_the_repr_lists_the_runs(sweep):
    text = repr(diffobs.load_experiment(sweep))
    assert text.splitlines() == [
        f"<diffobs.ExperimentIndex 'sweep' (spec.yaml, seed 1) in {sweep}>",
        "  2 runs: 2 ok",
        "  base__noise.std=0.0.mcap   ok  checks 1/2",
        "  base__noise.std=0.01.mcap  ok  checks 1/2",
    ], text


def test_a_monte_carlos_runs_not_kept_have_no_file(monte_carlo):
    index = diffobs.load_experiment(monte_carlo)
    assert len(index) == 3 and index.load(0).path == monte_carlo / "mc-0000.mcap"
    with pytest.raises(diffobs.InputFileError, match="run 1 .ok. has no file"):
        index.load(1)
    statistics = diffobs.load(monte_carlo / "mc-mc.mcap")
    assert statistics.topics == ["/mc/observer/error"]
    assert statistics.channel("/mc/observer/error")["v_bar_mean"].shape == (201,)
    assert list(index.to_pandas()["observer.a1"]) == [r["overrides"]["observer.a1"] for r in index]


def test_what_is_not_an_experiment_folder_is_refused_naming_it(tmp_path, experiments):
    with pytest.raises(diffobs.InputFileError, match=f"^{tmp_path / 'nope'}: no such folder"):
        diffobs.load_experiment(tmp_path / "nope")
    with pytest.raises(diffobs.InputFileError) as caught:
        diffobs.load_experiment(tmp_path)
    assert str(caught.value).startswith(f"{tmp_path / 'index.json'}: no such file: an experiment")
    assert "diffobs run SPEC --out-dir DIR" in str(caught.value)
    spec = experiments / "noise_sweep.yaml"
    with pytest.raises(diffobs.InputFileError, match="a file, not an experiment folder"):
        diffobs.load_experiment(spec)
    (tmp_path / "index.json").write_text("{not json")
    with pytest.raises(diffobs.InputFileError, match="index.json: not valid JSON"):
        diffobs.load_experiment(tmp_path)
    (tmp_path / "index.json").write_text('{"runs": 3}')
    with pytest.raises(diffobs.InputFileError, match="index.json: not a diffobs index"):
        diffobs.load_experiment(tmp_path)


def test_to_pandas_without_pandas_says_how_to_get_it(sweep, monkeypatch):
    index = diffobs.load_experiment(sweep)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"needs pandas.*pip install diffobs\[pandas\]"):
        index.to_pandas()
