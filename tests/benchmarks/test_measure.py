"""The bench's measuring helpers (benchmarks/measure.py, benchmarks/kernel.py,
benchmarks/monte_carlo.py): sides taking turns, the median of the rounds; failed commands named;
peak memory of a child; the agreement of two runs' rows; the Monte Carlo's index check."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository's benchmarks/
from benchmarks.kernel import worst_difference
from benchmarks.measure import CommandFailed, peak_rss_mb, run, take_turns
from benchmarks.monte_carlo import check_index


def test_take_turns_alternates_within_rounds_and_keeps_the_median():
    calls = []
    times = {"a": iter([3.0, 1.0, 2.0]), "b": iter([5.0, 9.0, 4.0])}

    def timer(name):
        def measure():
            calls.append(name)
            return next(times[name])

        return measure

    median = take_turns({"a": timer("a"), "b": timer("b")}, 3)
    assert calls == ["a", "b", "a", "b", "a", "b"]
    assert median == {"a": 2.0, "b": 5.0}


def test_take_turns_runs_at_least_one_round():
    assert take_turns({"a": lambda: 2.0}, 0) == {"a": 2.0}


def test_a_failed_command_is_named_with_its_last_line():
    script = "import sys; print('first'); print('the reason', file=sys.stderr); sys.exit(3)"
    with pytest.raises(CommandFailed) as caught:
        run([sys.executable, "-c", script])
    message = str(caught.value)
    assert message.endswith("exited 3: the reason"), message
    assert message.startswith(f"`{Path(sys.executable).name} -c "), message


def test_peak_rss_grows_with_what_the_child_holds():
    small = peak_rss_mb([sys.executable, "-c", "pass"])
    big = peak_rss_mb([sys.executable, "-c", "b = bytearray(200 * 2**20)"])
    assert 150 < big - small < 250, (small, big)


def test_peak_rss_of_a_failing_child_raises():
    with pytest.raises(CommandFailed, match="exited 2"):
        peak_rss_mb([sys.executable, "-c", "raise SystemExit(2)"])


def test_worst_difference_is_relative_to_each_columns_size():
    reference = np.array([[0.5, 100.0], [0.25, -200.0]])
    rows = reference + np.array([[1e-6, 0.0], [0.0, 2e-3]])
    assert worst_difference(rows, reference) == pytest.approx(1e-5)  # 2e-3 / 200
    assert worst_difference(reference, reference) == 0.0
    assert worst_difference(rows[:1], reference) == float("inf")


def _planned(n):
    return [
        SimpleNamespace(variant=f"mc-{i:04d}", overrides={"seed": i, "a": 0.5 * i})
        for i in range(n)
    ]


def _index(folder, planned, status="ok"):
    rows = [{"variant": p.variant, "overrides": p.overrides, "status": status} for p in planned]
    (folder / "index.json").write_text(json.dumps({"runs": rows}))


def test_check_index_accepts_the_planned_runs(tmp_path):
    _index(tmp_path, _planned(3))
    check_index(tmp_path, _planned(3))


def test_check_index_refuses_other_runs_or_failed_ones(tmp_path):
    _index(tmp_path, _planned(2))
    with pytest.raises(RuntimeError, match="other runs than planned"):
        check_index(tmp_path, _planned(3))
    _index(tmp_path, _planned(2), status="diverged")
    with pytest.raises(RuntimeError, match="did not end ok"):
        check_index(tmp_path, _planned(2))
