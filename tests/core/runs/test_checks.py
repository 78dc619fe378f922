"""core/runs/checks.py: each check kind on an analytic signal, streaming, variants, a real run."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from diffobs.core import COL, load_spec
from diffobs.core.runs.checks import CheckEvaluator, CheckResult, column_of
from diffobs.core.signals import N_COLUMNS
from diffobs.core.sim.simulate import Simulation
from diffobs.core.spec.checks import Check

# The analytic signal of the synthetic tests: v̄(t) = A·exp(−ρ·t), logged at 1 kHz on [0, T].
A, RHO, T_END, RATE_HZ = 2.0, 3.0, 5.0, 1000
TIGHT = 1e-12  # relative margin around an exact max: far above rounding (~1e-16), far below 1


def decay_rows(t_end: float = T_END) -> np.ndarray:
    t = np.arange(round(t_end * RATE_HZ) + 1) / RATE_HZ  # i/1000 is exact at whole ms: t=2.0
    rows = np.zeros((len(t), N_COLUMNS))
    rows[:, COL["t"]] = t
    rows[:, COL["v_bar"]] = A * np.exp(-RHO * t)
    return rows


def v_bar(**kind: float | None) -> Check:
    return Check(signal="observer_error.v_bar", **kind)


def evaluate(checks: list[Check], rows: np.ndarray, complete: bool = True) -> list[CheckResult]:
    evaluator = CheckEvaluator(checks)
    evaluator.add(rows)
    return evaluator.results(complete=complete)


def judge(check: Check, rows: np.ndarray | None = None) -> CheckResult:
    (result,) = evaluate([check], decay_rows() if rows is None else rows)
    return result


def test_rate_of_an_exponential_is_its_exponent():
    """log|v̄| is exactly the line log A − ρ·t, so the fitted ρ is 3 up to rounding."""
    for before in (None, 4.0):
        passing = judge(v_bar(rate_at_least=2.9, before=before))
        assert passing.passed, passing.detail
        assert passing.value == pytest.approx(RHO, abs=1e-9)
        failing = judge(v_bar(rate_at_least=3.1, before=before))
        assert not failing.passed and failing.value == passing.value, failing.detail


def test_max_abs_after_a_time_is_the_value_then():
    """|v̄| decreases, so its max over [2, T] is A·exp(−2ρ) = 2e⁻⁶, at t = 2 exactly."""
    peak = A * math.exp(-2 * RHO)
    loose = judge(v_bar(after=2.0, max_abs=peak * (1 + TIGHT)))
    assert loose.passed and loose.value == pytest.approx(peak, rel=1e-15), loose.detail
    assert loose.detail == f"max |observer_error.v_bar| over [2, 5] s = {peak:.4g} ≤ {peak:g}"
    tight = judge(v_bar(after=2.0, max_abs=peak * (1 - TIGHT)))
    assert not tight.passed and ">" in tight.detail, tight.detail
    # An end to the window changes nothing for a decreasing signal.
    assert judge(v_bar(after=2.0, before=3.0, max_abs=peak * (1 + TIGHT))).passed


def test_max_abs_at_least_needs_the_effect_to_show():
    """Over [1, 3] s the max of |v̄| is A·exp(−ρ) = 2e⁻³, at t = 1."""
    peak = A * math.exp(-RHO)
    assert judge(v_bar(after=1.0, before=3.0, max_abs_at_least=peak * (1 - TIGHT))).passed
    short = judge(v_bar(after=1.0, before=3.0, max_abs_at_least=peak * (1 + TIGHT)))
    assert not short.passed and short.value == pytest.approx(peak, rel=1e-15), short.detail


def test_bounded_is_the_whole_run():
    """max |v̄| over the run is v̄(0) = A = 2; `after` does not narrow a bounded check."""
    assert judge(v_bar(bounded=2.0)).passed
    over = judge(v_bar(bounded=1.99, after=3.0))
    assert not over.passed and over.value == A, over.detail


def test_final_below_reads_the_last_row():
    final = A * math.exp(-RHO * T_END)  # 2e⁻¹⁵ ≈ 6.1e-7
    at = judge(v_bar(final_below=final * (1 + TIGHT)))
    assert at.passed and at.value == pytest.approx(final, rel=1e-15), at.detail
    assert not judge(v_bar(final_below=final * (1 - TIGHT))).passed


def all_kinds() -> list[Check]:
    return [
        v_bar(rate_at_least=2.9),
        v_bar(rate_at_least=2.9, after=0.5, before=4.0),
        v_bar(after=2.0, max_abs=5e-3),
        v_bar(after=1.0, before=3.0, max_abs_at_least=0.09),
        v_bar(bounded=2.0),
        v_bar(final_below=1e-6),
    ]


@pytest.mark.parametrize("block", [1, 7])
def test_blocks_give_the_same_results_as_one_array(block):
    rows = decay_rows()
    whole = evaluate(all_kinds(), rows)
    assert all(r.passed for r in whole), [r.detail for r in whole if not r.passed]
    evaluator = CheckEvaluator(all_kinds())
    buffer = np.empty((block, N_COLUMNS))  # reused, as Simulation reuses its block buffer
    for i in range(0, len(rows), block):
        n = len(rows[i : i + block])
        buffer[:n] = rows[i : i + block]
        evaluator.add(buffer[:n])
    assert evaluator.results() == whole


def test_variants_keep_only_their_checks():
    checks = [v_bar(bounded=2.0), v_bar(bounded=3.0, variants=["no-coulomb", "no-scaling"])]
    assert [c.threshold for c in CheckEvaluator(checks).checks] == [2.0]
    assert [c.threshold for c in CheckEvaluator(checks, "no-scaling").checks] == [2.0, 3.0]


def test_measurement_x_reads_column_x_m():
    """/robot/measurement publishes column x_m as its field x (core/signals.py)."""
    check = Check(signal="robot_measurement.x", bounded=1.0)
    assert column_of(check) == COL["x_m"]
    rows = decay_rows()
    rows[:, COL["x"]] = 5.0
    rows[:, COL["x_m"]] = -0.5
    result = judge(check, rows)
    assert result.passed and result.value == 0.5, result.detail


def test_window_after_the_run_is_not_measured():
    """A run that ended (say it diverged) at 3 s can say nothing about t ≥ 5 s."""
    (result,) = evaluate([v_bar(after=5.0, max_abs=1.0)], decay_rows(3.0))
    assert (result.value, result.passed) == (None, False)
    assert result.detail == "no samples after 5 s: the run ended at 3 s"
    (empty,) = CheckEvaluator([v_bar(bounded=1.0)]).results()
    assert (empty.value, empty.passed) == (None, False), empty.detail


def test_window_past_a_finished_run_fails():
    """A claim about [0, 10] s is not proven by a run that finished at 5 s."""
    result = judge(v_bar(before=10.0, max_abs=2.0))
    assert result.value == A and not result.passed, result.detail
    assert "before the window's end 10 s" in result.detail


def test_incomplete_run_proves_only_the_windows_it_passed():
    """Stopped at 3 s: windows that end by 3 s are covered; the rest cannot pass."""
    checks = all_kinds() + [v_bar(before=2.0, max_abs=2.0)]
    results = evaluate(checks, decay_rows(3.0), False)
    assert all(r.detail.endswith(" (run incomplete)") for r in results), results
    ends = [c.before is not None and c.before <= 3.0 for c in checks]
    covered = [r for r, end in zip(results, ends, strict=True) if end]
    uncovered = [r for r, end in zip(results, ends, strict=True) if not end]
    assert len(covered) == 2 and all(r.passed for r in covered), covered
    assert not any(r.passed for r in uncovered), [r.detail for r in uncovered if r.passed]
    # Each still reports what it measured, which the same rows pass as a finished run.
    assert all(r.value is not None for r in uncovered)
    finished = evaluate([v_bar(bounded=2.0), v_bar(final_below=1e-3)], decay_rows(3.0))
    assert all(r.passed for r in finished), [r.detail for r in finished]


def test_results_are_json_safe():
    rows = decay_rows()
    rows[4000:, COL["v_bar"]] = np.nan  # a non-finite sample is not measured
    results = evaluate(all_kinds(), rows)
    reach_4s = [r for r, c in zip(results, all_kinds(), strict=True) if c.before != 3.0]
    assert not any(r.passed for r in reach_4s), results
    assert results[2].detail == "observer_error.v_bar is not finite at t = 4 s"
    text = json.dumps([r.as_dict() for r in results], allow_nan=False)
    assert json.loads(text)[2]["value"] is None


def test_paper_open_loop_checks(paper_open_loop_path):
    """Section IV-A without noise: ω̄ decays at least at a1 + fω1 = 7.13 (docs/design.md §Slips, the
    globally guaranteed rate of the ω̄ equation) and is below 1e-6 after 5 s (test_scenarios)."""
    spec = load_spec(paper_open_loop_path, ["noise.std=0", "duration=6"]).spec
    guaranteed = spec.observer.a1 + spec.friction.fw1
    assert guaranteed == pytest.approx(7.13)
    checks = [
        Check(signal="observer_error.omega_bar", after=5.0, max_abs=1e-6),
        Check(signal="observer_error.omega_bar", after=0.0, before=2.0, rate_at_least=guaranteed),
    ]
    evaluator = CheckEvaluator(checks)
    sim = Simulation(spec)
    for _, rows in sim:  # rows is a reused buffer: the evaluator must not keep views of it
        evaluator.add(rows)
    assert sim.status == "ok"
    late, rate = evaluator.results()
    assert late.passed, late.detail
    assert rate.passed, rate.detail
    print(late.detail, rate.detail, sep="\n")


def test_a_bound_per_swept_value_scales_with_it(paper_open_loop_path):
    """``per: noise.std`` judges each run against b × its noise.std + plus: the analytic peak
    A·exp(−2ρ) = 4.96e-3 passes against 10 × 6e-4 and fails against 10 × 4e-4; with no noise
    the bound is ``plus`` alone."""
    peak = A * math.exp(-2 * RHO)
    check = v_bar(after=2.0, max_abs=10.0, per="noise.std")
    assert check.label == "observer_error.v_bar max_abs 10 × noise.std over [2, T] s"
    base = load_spec(paper_open_loop_path).spec
    for std, passes in ((6e-4, True), (4e-4, False)):
        spec = base.model_copy(update={"noise": base.noise.model_copy(update={"std": std})})
        judged = check.for_run(spec)
        (result,) = evaluate([judged], decay_rows())
        assert judged.threshold == 10.0 * std and result.threshold == 10.0 * std
        assert result.passed is passes and result.value == pytest.approx(peak, rel=1e-15)
        assert result.detail.endswith(f"(the bound 10 × noise.std ({std:g}))"), result.detail
        assert result.name == check.label
    floor = v_bar(after=2.0, max_abs=10.0, per="noise.std", plus=6e-3).for_run(
        base.model_copy(update={"noise": base.noise.model_copy(update={"std": 0.0})})
    )
    assert floor.threshold == 6e-3 and evaluate([floor], decay_rows())[0].passed
    assert v_bar(max_abs=1.0).for_run(base).bound_from is None
