"""``diffobs checks`` on a real run: every claim with its measured value and its bound with
the comparator, columns aligned by display width, exit 1 when one failed."""

from __future__ import annotations

from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.reports import open_run
from diffobs.reports.index.claims import display_width


def test_checks_prints_each_bound_with_its_comparator(open_loop_mcap):
    result = CliRunner().invoke(main, ["checks", str(open_loop_mcap)])
    lines = result.output.splitlines()
    checks = open_run(open_loop_mcap).summary["checks"]
    # the 6-s run cannot cover "r_v returns to 1" (after 10 s): it fails, and the command too
    assert result.exit_code == 1, result.output
    assert [c["passed"] for c in checks] == [True, True, True, False], result.output
    rows = lines[1 : 1 + len(checks)]
    for line, check in zip(rows, checks, strict=True):
        measured, sign, bound, verdict = line.split()[-4:]
        assert measured == ("—" if check["value"] is None else f"{check['value']:.4g}"), line
        assert (sign, bound) == ("≤", f"{check['threshold']:g}"), line  # max_abs, bounded
        assert verdict == ("pass" if check["passed"] else "FAIL"), line
    assert lines[1].split()[-3:] == ["≤", "0.5", "pass"] and "v̄ stays near zero" in lines[1]
    # v̄ and ω̄ pad as one column each: every row as wide, its bound ending under "bound"
    assert len({display_width(line) for line in rows}) == 1, result.output
    end = display_width(lines[0][: lines[0].rindex("  ")])
    assert {display_width(line[: line.rindex("  ")]) for line in rows} == {end}, result.output
