"""Experiment files: variants × sweep grids, their files and index rows, Monte Carlo statistics."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.core import (
    COL,
    SpecError,
    load_experiment,
    load_spec,
    run_experiment,
    run_monte_carlo,
    run_spec,
    simulate_arrays,
)
from diffobs.reports import open_run
from reference import reference_solution

EXPERIMENTS = Path(__file__).resolve().parents[3] / "experiments"
OPEN_LOOP = EXPERIMENTS / "paper_open_loop.yaml"


def _write(tmp_path: Path, text: str, name: str = "exp.yaml") -> Path:
    path = tmp_path / name
    path.write_text(f"extends: {OPEN_LOOP}\n" + text, encoding="utf-8")
    return path


GRID = """\
name: grid
duration: 1
checks: []
variants:
  no-coulomb: {observer: {coulomb: false}}
  fast: {observer: {a1: 12}}
sweep:
  noise.std: [0.0, 0.02]
  observer.lambda5: [4, 8]
"""


def test_variant_and_sweep_grid_give_exactly_the_expected_files(tmp_path):
    experiment = load_experiment(_write(tmp_path, GRID))
    result = run_experiment(experiment, tmp_path / "out", workers=2)
    folder = tmp_path / "out" / "grid"
    stems = [
        f"{v}__noise.std={s}__observer.lambda5={lam}"
        for v in ("base", "no-coulomb", "fast")
        for s in ("0.0", "0.02")
        for lam in (4, 8)
    ]
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        [f"{s}.mcap" for s in stems] + ["index.json", "index.csv"]
    )
    index = json.loads((folder / "index.json").read_text())
    assert [r["file"] for r in index["runs"]] == [f"{s}.mcap" for s in stems]  # plan order
    assert index["runs"][3]["overrides"] == {"noise.std": 0.02, "observer.lambda5": 8}
    assert {r["status"] for r in index["runs"]} == {"ok"} and result.exit_code == 0
    with open(folder / "index.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["file"] for r in rows] == [f"{s}.mcap" for s in stems]
    assert rows[7]["variant"] == "no-coulomb" and rows[7]["observer.lambda5"] == "8"
    # each file is the run its name says
    run = open_run(folder / "fast__noise.std=0.02__observer.lambda5=8.mcap")
    assert run.spec["observer"]["a1"] == 12 and run.spec["observer"]["lambda5"] == 8
    assert run.spec["noise"]["std"] == 0.02 and run.summary["variant"] == "fast"


def test_variants_share_the_noise_realisation(tmp_path):
    experiment = load_experiment(_write(tmp_path, GRID))
    by_stem = {r.stem: r for r in experiment.runs}
    a = simulate_arrays(by_stem["base__noise.std=0.02__observer.lambda5=4"].loaded.spec)
    b = simulate_arrays(by_stem["no-coulomb__noise.std=0.02__observer.lambda5=4"].loaded.spec)
    np.testing.assert_array_equal(a[:, COL["noise_x"]], b[:, COL["noise_x"]])
    assert not np.array_equal(a[:, COL["v_bar"]], b[:, COL["v_bar"]])


CHECKED = """\
name: checked
duration: 0.2
checks:
  - {name: loose, signal: observer_error.v_bar, max_abs: 100}
  - {name: tight, signal: observer_error.v_bar, max_abs: 1.0e-9}
  - {name: fast only, signal: observer_error.v_bar, max_abs: 100, variants: [fast]}
variants:
  fast: {observer: {a1: 12}}
"""


def test_the_index_counts_checks_as_numbers(tmp_path):
    """index.json and index.csv give the checks passed and judged as two integers (a CSV
    reader gets numbers, not "1/2"), and index.csv names the failed ones."""
    result = run_experiment(load_experiment(_write(tmp_path, CHECKED)), tmp_path, workers=1)
    folder = tmp_path / "checked"
    runs = json.loads((folder / "index.json").read_text())["runs"]
    assert [(r["checks_passed"], r["checks_total"]) for r in runs] == [(1, 2), (2, 3)]
    with open(folder / "index.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["checks_passed"], r["checks_total"]) for r in rows] == [("1", "2"), ("2", "3")]
    assert [r["checks_failed"] for r in rows] == ["tight", "tight"]
    assert len(result.failed) == 2 and result.exit_code == 1


def test_results_do_not_depend_on_the_number_of_workers(tmp_path):
    experiment = load_experiment(_write(tmp_path, GRID))
    one = run_experiment(experiment, tmp_path / "one", workers=1)
    two = run_experiment(experiment, tmp_path / "two", workers=2)
    assert one.rows == two.rows


@pytest.mark.parametrize(
    "text, key, says",
    [
        ("name: g\nvariants: {base: {seed: 2}}\n", "variants.base", "not 'base'"),
        ("name: g\nvariants: {x: {observer: {a9: 1}}}\n", "observer.a9", "unknown key"),
        ("name: g\nsweep: {noise.std: []}\n", "sweep.noise.std", "non-empty list"),
        ("name: g\nsweep: {noise.std: [-1]}\n", "noise.std", "(in run base__noise.std=-1)"),
        ("name: g\nmonte_carlo: {runs: 2, keep: 3}\n", "monte_carlo", "at most runs"),
        (
            "name: g\nvariants: {x: {}}\nmonte_carlo: {runs: 2}\n",
            "monte_carlo",
            "cannot be combined",
        ),
    ],
)
def test_bad_experiments_name_the_key(tmp_path, text, key, says):
    with pytest.raises(SpecError) as caught:
        load_experiment(_write(tmp_path, text))
    assert caught.value.key == key and says in str(caught.value), str(caught.value)
    assert str(caught.value).startswith(str(tmp_path / "exp.yaml") + ":")


def test_no_coulomb_ablation_matches_an_independent_solution(tmp_path):
    """The shipped ablation's no-coulomb variant against solve_ivp (DOP853, rtol 1e-10) of the
    same equations written another way: the reference keeps its Coulomb terms but is told the
    observer believes fv2 = fω2 = 0 (the plant keeps its own friction)."""
    experiment = load_experiment(EXPERIMENTS / "ablations.yaml", ["noise={kind: none}"])
    (run,) = [r for r in experiment.runs if r.variant == "no-coulomb"]
    spec = run.loaded.spec
    rows = simulate_arrays(spec)
    belief = {**spec.friction.model_dump(), "fv2": 0.0, "fw2": 0.0}
    independent = spec.model_dump()
    independent["observer"] = {**independent["observer"], "coulomb": True, "friction": belief}
    ref = reference_solution(independent, rows[:, COL["t"]])
    for name in ("x", "y", "theta", "v", "omega", "v_bar", "omega_bar", "theta_bar", "r_v_bar"):
        error = np.max(np.abs(rows[:, COL[name]] - ref[name]))
        assert error <= 1e-7, (name, error)


MC = """\
name: mc
duration: 1
integrator: {method: rk4, dt: 1.0e-3}
checks: []
monte_carlo:
  runs: 5
  keep: 5
  vary:
    observer.a1: {uniform: [5, 9]}
    initial.theta_hat: {normal: [0.6, 0.1]}
"""


def _numpys_statistics(runs: np.ndarray) -> dict[str, np.ndarray]:
    """Over the runs (axis 0), as numpy computes them with each tick's values contiguous
    (its pairwise sum; over a strided axis 0 it would add them one by one): the reference."""
    values = np.ascontiguousarray(runs.T)
    p05, p50, p95 = np.percentile(values, [5, 50, 95], axis=-1)
    return {
        "mean": values.mean(axis=-1),
        "std": values.std(axis=-1),
        "p05": p05,
        "p50": p50,
        "p95": p95,
        "max_abs": np.abs(values).max(axis=-1),
    }


ERRORS = ("v_bar", "omega_bar", "theta_bar", "r_v_bar", "z_v", "H_z")


def test_monte_carlo_statistics_equal_numpys_over_the_kept_runs(tmp_path):
    """Slabs of 300 ticks (not a multiple of 8: the slab layout's blocks end part-way) over
    1001 ticks, the last slab short; 5 runs, fewer than a group of 8."""
    experiment = load_experiment(_write(tmp_path, MC))
    result = run_monte_carlo(experiment, tmp_path / "out", workers=2, slab_ticks=300)
    folder = tmp_path / "out" / "mc"
    kept = [open_run(folder / f"mc-{i:04d}.mcap").signals("/observer/error") for i in range(5)]
    stats = open_run(folder / "mc-mc.mcap").signals("/mc/observer/error")
    assert len(stats["t"]) == 1001
    for signal in ERRORS:
        expected = _numpys_statistics(np.stack([k[signal] for k in kept]))
        for stat, array in expected.items():
            np.testing.assert_array_equal(
                stats[f"{signal}_{stat}"], array, err_msg=f"{signal}_{stat}"
            )
    index = json.loads((folder / "index.json").read_text())
    draws = [r["overrides"] for r in index["runs"]]
    assert len({d["seed"] for d in draws}) == 5  # each run its own noise
    assert all(5 <= d["observer.a1"] <= 9 for d in draws)
    for i, d in enumerate(draws):  # the index's draws are the runs' specs
        spec = open_run(folder / f"mc-{i:04d}.mcap").spec
        assert spec["observer"]["a1"] == d["observer.a1"] and spec["seed"] == d["seed"]
    assert result.exit_code == 0


def test_a_filters_monte_carlo_reduces_its_nis_as_numpy_does(tmp_path):
    """An EKF's Monte Carlo: /mc/observer/estimate holds the NIS's statistics, numpy's over
    the kept runs bit for bit, beside the NEES's on /mc/observer/error."""
    spec = (
        MC.replace("    observer.a1: {uniform: [5, 9]}\n", "")
        .replace("runs: 5", "runs: 4")
        .replace("keep: 5", "keep: 4")
        + "observer: {kind: ekf}\nnoise: {shared: false}\n"
    )
    result = run_monte_carlo(
        load_experiment(_write(tmp_path, spec)), tmp_path / "out", slab_ticks=300
    )
    assert result.exit_code == 0
    folder = tmp_path / "out" / "mc"
    kept = [open_run(folder / f"mc-{i:04d}.mcap") for i in range(4)]
    mc = open_run(folder / "mc-mc.mcap")
    for topic, signal in (("/observer/estimate", "nis"), ("/observer/error", "nees")):
        stats = mc.signals(f"/mc{topic}")
        expected = _numpys_statistics(np.stack([k.signals(topic)[signal] for k in kept]))
        for stat, array in expected.items():
            np.testing.assert_array_equal(stats[f"{signal}_{stat}"], array, err_msg=stat)
    assert list(mc.signals("/mc/observer/estimate")) == ["t"] + [
        f"nis_{stat}" for stat in ("mean", "std", "p05", "p50", "p95", "max_abs")
    ]


def test_monte_carlo_statistics_do_not_depend_on_slabs_threads_or_keep(tmp_path):
    """19 runs (two groups of 8 and a short one): the statistics with 3 kept, 2 threads and
    slabs of 700 ticks are numpy's over the 19 runs kept whole, bit for bit, and so are
    those of 1 thread and one slab; the unkept runs' index rows are the kept runs'."""
    spec = MC.replace("runs: 5", "runs: 19").replace("duration: 1", "duration: 2")
    whole = run_monte_carlo(
        load_experiment(_write(tmp_path, spec.replace("keep: 5", "keep: 19"))), tmp_path / "all"
    )
    kept = [open_run(path).signals("/observer/error") for path in sorted(
        (tmp_path / "all" / "mc").glob("mc-0*.mcap"))]  # fmt: skip
    assert len(kept) == 19
    few = spec.replace("keep: 5", "keep: 3")
    for out, workers, slab in (("a", 2, 700), ("b", 1, None)):
        result = run_monte_carlo(
            load_experiment(_write(tmp_path, few)), tmp_path / out, workers=workers, slab_ticks=slab
        )
        assert result.exit_code == 0 and result.statistics is not None
        stats = open_run(result.statistics).signals("/mc/observer/error")
        for signal in ERRORS:
            expected = _numpys_statistics(np.stack([k[signal] for k in kept]))
            for stat, array in expected.items():
                np.testing.assert_array_equal(stats[f"{signal}_{stat}"], array, err_msg=out)
        for row, reference in zip(result.rows, whole.rows, strict=True):
            assert row["status"] == reference["status"] == "ok"
            assert row["t_end"] == reference["t_end"] == 2.0
            for name, metrics in reference["metrics"].items():  # in other blocks, bit for bit
                assert row["metrics"][name] == metrics, name


def test_a_monte_carlo_run_replays_alone_to_its_index_row(tmp_path):
    """Runs advanced in slabs of 300 ticks on 2 threads, none kept: each replayed alone from
    the base spec with its overrides (``--set``, blocks of 1000 ticks) has its index row's
    status, end and metrics, bit for bit."""
    spec = MC.replace("keep: 5", "keep: 0").replace("runs: 5", "runs: 3")
    result = run_monte_carlo(
        load_experiment(_write(tmp_path, spec)), tmp_path / "out", workers=2, slab_ticks=300
    )
    base = _write(tmp_path, spec.split("monte_carlo:")[0], "base.yaml")
    for i, row in enumerate(result.rows):
        sets = [f"{key}={value!r}" for key, value in row["overrides"].items()]
        alone = run_spec(load_spec(base, sets), tmp_path / f"alone-{i}.mcap").summary
        assert row["status"] == alone["status"] == "ok"
        assert row["t_end"] == alone["t_end"] and row["metrics"] == alone["metrics"], i


def test_monte_carlo_draws_are_reproducible(tmp_path):
    first = load_experiment(_write(tmp_path, MC))
    second = load_experiment(_write(tmp_path, MC))
    assert [r.draws for r in first.runs] == [r.draws for r in second.runs]


def _cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_a_sabotaged_gain_fails_its_check_and_exits_1(tmp_path):
    """a1 = 0.5 instead of 7: ω̄ decays at a1 + fω1 ≈ 0.63 1/s, far from the claimed 7.13."""
    spec = EXPERIMENTS / "paper_noise_free.yaml"
    result = _cli("run", spec, "--set", "observer.a1=0.5", "--out-dir", tmp_path)
    assert result.exit_code == 1, result.output
    (line,) = [line for line in result.stderr.splitlines() if "base.mcap" in line]  # one a run
    assert line.startswith("check failed in base.mcap: "), result.stderr
    assert "ω̄ decays at ≥ a1 + fω1: decay rate" in line and "< 7.13" in line, line


def test_the_claims_hold_with_the_papers_values(tmp_path):
    result = _cli("run", EXPERIMENTS / "paper_noise_free.yaml", "--out-dir", tmp_path)
    assert result.exit_code == 0, result.output
    checks = _cli("checks", tmp_path)
    # 6 checks of the base run, 2 of the no-coulomb variant (a check's variants filter)
    assert checks.exit_code == 0, checks.stdout
    assert "8 claims: 8 passed, 0 failed" in checks.stdout, checks.stdout


def test_o_is_refused_for_a_spec_of_several_runs(tmp_path):
    result = _cli("run", _write(tmp_path, GRID), "-o", tmp_path / "x.mcap")
    assert result.exit_code == 2 and "describes 12 runs" in result.output
    assert not (tmp_path / "x.mcap").exists()


def test_a_monte_carlo_with_a_diverged_run_writes_no_statistics(tmp_path):
    """kx < 0 is positive position feedback (x grows like e^(7t), past 1e9 in ~3 s): the
    statistics would not be over every run, so there are none; the index says why."""
    spec = MC.replace("duration: 1", "duration: 5").replace("keep: 5", "keep: 0")
    spec = spec.replace("observer.a1: {uniform: [5, 9]}", "controller.kx: {uniform: [-60, -50]}")
    folder = tmp_path / "out" / "mc"
    done = _cli("run", _write(tmp_path, spec), "--out-dir", tmp_path / "out")
    assert done.exit_code == 1, done.output
    assert "no Monte Carlo statistics written: 5 of 5 runs did not finish ok" in done.output
    assert not (folder / "mc-mc.mcap").exists()
    assert not list(folder.glob("*.part"))
    runs = json.loads((folder / "index.json").read_text())["runs"]
    assert [r["status"] for r in runs] == ["diverged"] * 5
    assert all(2.0 < r["t_end"] < 5.0 for r in runs)
