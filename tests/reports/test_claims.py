"""The claims table of ``diffobs checks`` (reports/index/claims.py): each bound with the comparator
its check's kind means, columns aligned by display width, the measured value where
docs/readme_claims.py reads it (the token before the bound)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import pytest
from diffobs.reports.index.claims import claim_rows, claims_table, comparator, display_width

ROOT = Path(__file__).resolve().parents[2]
KINDS = {
    "max_abs": ("≤", 0.36, 0.5),
    "max_abs_at_least": ("≥", 0.2, 0.1),
    "rate_at_least": ("≥", 4.2, 2.9),
    "bounded": ("≤", 3.0, 3.0),
    "final_below": ("≤", 1e-9, 1e-7),
    "rms_below": ("≤", 4.6e-8, 1e-6),
    "rms_at_least": ("≥", 0.09, 0.05),
    "mean_below": ("≤", 0.14, 1.0),
    "mean_at_least": ("≥", 2.95, 2.9),
}


def _run(name: str, checks: list[dict], status: str = "ok") -> SimpleNamespace:
    return SimpleNamespace(
        name=name, path=Path(f"{name}.mcap"), summary={"status": status, "checks": checks}
    )


def _check(kind: str, name: str, value: float, threshold: float) -> dict:
    holds = value <= threshold if KINDS[kind][0] == "≤" else value >= threshold
    return {"name": name, "kind": kind, "value": value, "threshold": threshold,
            "passed": holds, "detail": f"{kind} = {value:.4g}"}  # fmt: skip


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_each_kind_prints_its_comparator_with_the_bound(kind):
    sign, value, threshold = KINDS[kind]
    (row,) = claim_rows([_run("r", [_check(kind, "a claim", value, threshold)])])
    line = claims_table([row]).splitlines()[1]
    assert line.split()[-3:-1] == [sign, f"{threshold:g}"]
    assert line.split()[-4] == f"{value:.4g}"


def test_the_bounds_read_as_written():
    rows = claim_rows([_run("r", [_check("final_below", "f", 1e-9, 1e-7),
                                  _check("rate_at_least", "g", 4.2, 2.9),
                                  _check("mean_below", "h", 2.95, 3.048)])])  # fmt: skip
    assert [r.bound for r in rows] == ["≤ 1e-07", "≥ 2.9", "≤ 3.048"]


@pytest.mark.parametrize(
    "detail, sign",
    [
        ("max |observer_error.v_bar| over [2, 6] s = 0.36 ≤ 0.5", "≤"),
        ("RMS of observer_error.v_bar over [10, 20] s = 0.2 > 0.1", "≤"),
        ("mean of observer_estimate.nis over [10, 20] s = 2.95 ≥ 2.9", "≥"),
        ("RMS of observer_error.v_bar over [10, 20] s = 0.01 < 0.05 (run incomplete)", "≥"),
        ("decay rate of |observer_error.v_bar| fitted over [0, 3] s = 4.2 1/s ≥ 2.9", "≥"),
    ],
)
def test_a_summary_without_the_kind_gives_the_comparator_from_its_detail(detail, sign):
    assert comparator({"detail": detail}) == sign


def test_columns_align_by_display_width_with_combining_marks():
    """v̄ is v and U+0304: one column, two code points. Every row's measured value ends in
    the same column as the header's "measured", and its bound too."""
    assert display_width("v̄") == 1 and len("v̄") == 2
    assert display_width("x̃ → 0") == 5
    checks = [
        _check("max_abs", "v̄ stays near zero under noise", 0.36, 0.5),
        _check("max_abs", "ω̄ and x̃ stay near zero", 0.29, 0.5),
        _check("bounded", "r_v stays bounded by r_v(0)", 3.0, 3.0),
    ]
    lines = claims_table(claim_rows([_run("paper-open-loop", checks)])).splitlines()
    header, rows = lines[0], lines[1:4]

    def end_of(line: str, token: str) -> int:  # the display column where `` token `` ends
        return display_width(line[: line.index(f" {token} ") + 1 + len(token)])

    measured, bound = end_of(header, "measured"), end_of(header, "bound")
    for line, check in zip(rows, checks, strict=True):
        assert end_of(line, f"{check['value']:.4g}") == measured, lines
        assert end_of(line, f"≤ {check['threshold']:g}") == bound, lines
        assert display_width(line) == display_width(rows[0]), lines


def test_a_run_that_did_not_complete_has_no_bound():
    summary = {"status": "diverged", "t_end": 1.5}
    (row,) = claim_rows([SimpleNamespace(name="r", path=Path("r.mcap"), summary=summary)])
    line = claims_table([row]).splitlines()[1]
    assert line.split()[-3:] == ["—", "—", "FAIL"]


def test_readme_claims_reads_every_measured_value():
    """docs/readme_claims.py reads each row's measured value, the token before its bound."""
    spec = importlib.util.spec_from_file_location("readme_claims", ROOT / "docs/readme_claims.py")
    readme_claims = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(readme_claims)
    checks = [_check(kind, f"claim {kind} ≤ 3 (0.1)", v, b) for kind, (_, v, b) in KINDS.items()]
    rows = claim_rows([_run("estimators/ekf", checks)])
    summary = {"status": "diverged", "t_end": 1.5}
    rows += claim_rows([SimpleNamespace(name="r", path=Path("r.mcap"), summary=summary)])
    out = claims_table(rows)
    assert readme_claims.measured_values(out) == {f"{c['value']:.4g}" for c in checks} | {"—"}
