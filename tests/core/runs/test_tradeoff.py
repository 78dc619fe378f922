"""The trade-off study (docs/design.md §Trade-off study): its start, its CSV, its frontier,
its checks and its refusals, against values computed here from the runs replayed alone."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from diffobs.core import SpecError, load_experiment, load_spec, run_in_memory
from diffobs.core.runs.tradeoff import (
    COLUMNS,
    frontier_value,
    pareto_front,
    run_tradeoff,
    window_prediction,
)

# A short study: 2 s runs, the late window [1, 2] s, two seeds, two settings an estimator.
SHORT = [
    "duration=2",
    "tradeoff.seeds=2",
    "tradeoff.late=[1, 2]",
    "tradeoff.checks=[]",
    "tradeoff.estimators={"
    "immersion-invariance: {settings: [{observer.a1: 2, observer.a3: 2}, "
    "{observer.a1: 7, observer.a3: 9}], marks: {paper: {observer.a1: 7, observer.a3: 9}}}, "
    "ekf: {settings: [{observer.process_noise: {v: 0.01, omega: 0.01}}]}, "
    "kinematic-ekf: {settings: [{observer.process_noise: {v: 1, omega: 1}}]}, "
    "finite-difference: {settings: [{observer.cutoff_hz: 5}]}}",
]


def test_every_estimator_of_the_shipped_study_starts_from_the_same_error(experiments):
    """v̄(0) and ω̄(0) equal the study's start to 1e-12 for every setting, in the twin and in
    a noisy run (whose first measurement carries noise)."""
    plan = load_experiment(
        experiments / "tradeoff.yaml", ["duration=0.01", "tradeoff.late=[0, 0.01]"]
    ).tradeoff
    kinds = {s.estimator for s in plan.settings}
    assert kinds == {"immersion-invariance", "ekf", "kinematic-ekf", "finite-difference"}
    assert min(sum(s.estimator == k for s in plan.settings) for k in kinds) >= 7
    for setting in plan.settings:
        for loaded in (setting.twin, setting.noisy[0]):
            err = run_in_memory(loaded).channel("/observer/error")
            assert abs(err["v_bar"][0] - 0.5) <= 1e-12, setting.setting
            assert abs(err["omega_bar"][0] - 0.5) <= 1e-12, setting.setting


def test_a_filters_prior_and_r_are_told_the_truth(experiments):
    plan = load_experiment(experiments / "tradeoff.yaml").tradeoff
    (ekf, *_) = [s for s in plan.settings if s.estimator == "ekf"]
    for loaded in (ekf.twin, ekf.noisy[0]):
        o = loaded.spec.observer
        assert (o.initial_std.v, o.initial_std.omega) == (0.5, 0.5)
        assert (o.initial_std.x, o.initial_std.y, o.initial_std.theta) == (0.01, 0.01, 0.01)
        assert (o.measurement_noise.x, o.measurement_noise.shared) == (0.01, False)
        assert o.update_hz == 1000.0
    assert ekf.twin.spec.noise.kind == "none" and ekf.noisy[0].spec.noise.std == 0.01
    # run i of every setting has the Monte Carlo's seed i
    seeds = [np.random.SeedSequence([1, 2, i]).generate_state(1)[0] for i in range(20)]
    for setting in plan.settings:
        assert [r.spec.seed for r in setting.noisy] == seeds


def test_the_csv_holds_each_settings_figures_as_its_runs_replayed_alone(experiments, tmp_path):
    experiment = load_experiment(experiments / "tradeoff.yaml", SHORT)
    result = run_tradeoff(experiment, tmp_path, workers=1)
    with open(tmp_path / "tradeoff" / "tradeoff.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == COLUMNS == (
        "estimator", "setting", "v_bar_0", "omega_bar_0", "t_s_v", "t_s_omega",
        "late_rms_v", "late_rms_v_se", "late_rms_omega", "late_rms_omega_se",
        "prediction_rms", "prediction_rms_se",
    )  # fmt: skip
    assert [r[0] for r in rows[1:]] == [
        "immersion-invariance", "immersion-invariance", "ekf", "kinematic-ekf",
        "finite-difference",
    ]  # fmt: skip
    assert rows[2][1] == "--set observer.a1=7 --set observer.a3=9"
    assert (
        rows[3][1] == "--set observer.process_noise.v=0.01 --set observer.process_noise.omega=0.01"
    )
    # the paper's observer at its gains, replayed from the base spec with --set
    base = [
        "duration=2", "observer.a1=7", "observer.a3=9", "noise.shared=false", "checks=[]",
        "observer.initial_estimate={v: 0.5, omega: 0.5}",
    ]  # fmt: skip
    twin = run_in_memory(
        load_spec(experiments / "paper_open_loop.yaml", [*base, "noise={kind: none}"])
    )
    err = twin.channel("/observer/error")
    t, v = err["t"], np.abs(err["v_bar"])
    k = np.flatnonzero(v > 0.02 * v[0])[-1]  # the last sample above 2 % of |v̄(0)|
    t_s = t[k] + (v[k] - 0.02 * v[0]) / (v[k] - v[k + 1]) * (t[k + 1] - t[k])
    row = [float(x) for x in rows[2][2:]]
    assert row[0] == float(err["v_bar"][0]) and row[1] == float(err["omega_bar"][0])
    assert row[2] == t_s
    late, prediction = [], []
    for i in range(2):
        seed = int(np.random.SeedSequence([1, 2, i]).generate_state(1)[0])
        loaded = load_spec(experiments / "paper_open_loop.yaml", [*base, f"seed={seed}"])
        run = run_in_memory(loaded)
        e = run.channel("/observer/error")
        window = (e["t"] >= 1.0) & (e["t"] <= 2.0)
        late.append([np.sqrt(np.mean(e[k][window] ** 2)) for k in ("v_bar", "omega_bar")])
        prediction.append(window_prediction(loaded.spec, run.columns.T, (1.0, 2.0)))
    late = np.array(late)
    assert row[8] == pytest.approx(np.mean(prediction), rel=1e-15)  # the runs replayed alone
    assert row[4] == pytest.approx(late[:, 0].mean(), rel=1e-15)
    assert row[5] == pytest.approx(late[:, 0].std(ddof=1) / math.sqrt(2), rel=1e-12)
    assert row[6] == pytest.approx(late[:, 1].mean(), rel=1e-15)
    study = json.loads((tmp_path / "tradeoff" / "tradeoff.json").read_text())
    assert study["rows"][1]["marks"] == ["paper"] and study["seeds"] == 2
    assert result.rows[1]["t_s_v"] == row[2]


def test_pareto_front_of_known_points():
    points = [(1.0, 5.0), (2.0, 3.0), (2.5, 4.0), (3.0, 1.0), (0.5, 9.0), (3.0, 0.5),
              (math.inf, 0.1), (4.0, 0.5), (1.0, 6.0)]  # fmt: skip
    # (2.5, 4) is beaten by (2, 3); (3, 1) by (3, 0.5); (4, 0.5) ties (3, 0.5) but is slower;
    # (1, 6) by (1, 5); ∞ never settles
    assert pareto_front(points) == [4, 0, 1, 5]


def test_frontier_value_is_the_quietest_setting_that_settles_in_time():
    rows = [
        {"estimator": "a", "t_s_v": 0.5, "late_rms_v": 0.3},
        {"estimator": "a", "t_s_v": 0.9, "late_rms_v": 0.1},
        {"estimator": "a", "t_s_v": 2.0, "late_rms_v": 0.01},
        {"estimator": "b", "t_s_v": math.inf, "late_rms_v": 1e-9},
    ]
    assert frontier_value(rows, "a", "v_bar", 1.0) == 0.1
    assert frontier_value(rows, "a", "v_bar", 0.4) == math.inf
    assert frontier_value(rows, "b", "v_bar", 100.0) == math.inf


@pytest.mark.parametrize(
    "override, key, words",
    [
        ("tradeoff.estimators.nope={settings: [{observer.a1: 1}]}", "tradeoff.estimators.nope",
         "no observer of that kind"),
        ("tradeoff.late=[10, 30]", "tradeoff.late", "within the run's duration"),
        ("tradeoff.start={v: 0, omega: 0.5}", "tradeoff.start", "nonzero"),
        ("tradeoff.seeds=1", "tradeoff.seeds", "greater than or equal to 2"),
        ("noise={kind: none}", "tradeoff", "noisy base spec"),
        ("tradeoff.estimators.ekf.marks={x: {observer.process_noise: {v: 3, omega: 3}}}",
         "tradeoff.estimators.ekf.marks.x", "one of the estimator's settings"),
        ("variants={a: {noise: {std: 0.02}}}", "tradeoff", "cannot be combined"),
        ("tradeoff.estimators.ekf={settings: [{noise.std: 0.001}]}",
         "tradeoff.estimators.ekf.settings", "noise.std: a setting tunes the estimator's own"),
        ("tradeoff.estimators.ekf={settings: [{observer.kind: kinematic-ekf}]}",
         "tradeoff.estimators.ekf.settings", "observer.kind: a setting tunes"),
        ("tradeoff.estimators.ekf={settings: [{observer.initial_estimate: {v: 0, omega: 0}}]}",
         "tradeoff.estimators.ekf.settings", "observer.initial_estimate: a setting tunes"),
        ("tradeoff.estimators.ekf={settings: [{observer.process_noise: {v: -1, omega: 1}}]}",
         "observer.process_noise.v", "in setting ekf"),
    ],
)  # fmt: skip
def test_a_bad_study_is_one_error_naming_its_key(experiments, override, key, words):
    with pytest.raises(SpecError) as caught:
        load_experiment(experiments / "tradeoff.yaml", [override])
    assert caught.value.key == key and words in caught.value.reason, (
        caught.value.key,
        caught.value.reason,
    )


def test_a_stopped_study_writes_nothing(experiments, tmp_path):
    from diffobs.core import TradeoffStopped

    experiment = load_experiment(experiments / "tradeoff.yaml", SHORT)
    calls = iter(range(100))
    with pytest.raises(TradeoffStopped):  # stopped after its first setting
        run_tradeoff(experiment, tmp_path, workers=1, should_stop=lambda: next(calls) >= 1)
    assert sorted(p.name for p in (tmp_path / "tradeoff").iterdir()) == []
