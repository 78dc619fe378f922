"""The bench's targets and table (benchmarks/targets.py): a ratio against its limit, met or
not, and the table's rows and closing list of what was not met."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository's benchmarks/
from benchmarks.targets import Failure, Side, Target, status, table


def _target(measured: float, reference: float, limit: float = 1.5) -> Target:
    return Target("run / floor", limit, Side("run", measured, "s"), Side("floor", reference, "s"))


def test_ratio_is_measured_over_reference():
    assert _target(3.0, 2.0).ratio == pytest.approx(1.5)


@pytest.mark.parametrize(("measured", "met"), [(2.9, True), (3.0, True), (3.1, False)])
def test_a_target_is_met_up_to_its_limit_included(measured, met):
    target = _target(measured, 2.0)
    assert target.met is met
    assert status(target) == ("met" if met else "NOT MET")


def test_table_rows_show_ratio_limit_status_and_both_sides():
    text = table([_target(3.3, 2.0)], ["machine: test"])
    row = next(line for line in text.splitlines() if line.startswith("run / floor"))
    assert "1.65×" in row and "≤ 1.5×" in row and "NOT MET" in row, row
    assert "run 3.3 s / floor 2 s" in row, row
    assert "machine: test" in text


def test_table_lists_what_was_not_met_and_failed():
    targets = [
        _target(1.0, 2.0),
        Target("memory", 1.2, Side("200 s", 250.0, "MiB"), Side("20 s", 200.0, "MiB")),
        Failure("Monte Carlo", "CommandFailed: `diffobs run` exited 1", 2.0),
    ]
    text = table(targets, [])
    missed = text.split("NOT MET:\n", 1)[1].splitlines()
    assert missed == [
        "  - memory: 1.25× > 1.2×",
        "  - Monte Carlo: CommandFailed: `diffobs run` exited 1",
    ], text
    assert status(targets[2]) == "FAILED"


def test_table_says_so_when_every_target_is_met():
    text = table([_target(1.0, 2.0), _target(2.0, 2.0)], [])
    assert "NOT MET" not in text
    assert text.endswith("every target met (2 of 2)")


def test_as_dict_holds_the_ratio_and_verdict():
    d = _target(3.3, 2.0).as_dict()
    assert d["ratio"] == pytest.approx(1.65) and d["met"] is False
    assert d["measured"] == {"label": "run", "value": 3.3, "unit": "s"}


@pytest.mark.parametrize(
    ("value", "shown"), [(0.1673, "0.167"), (12.345, "12.3"), (220.8, "221"), (0.0, "0")]
)
def test_sides_show_three_significant_digits(value, shown):
    assert str(Side("kernel", value, "µs/step")) == f"kernel {shown} µs/step"
