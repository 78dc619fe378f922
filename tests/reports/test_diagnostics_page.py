"""The report's diagnostics without a truth (reports/run_page/diagnostics.py,
reports/compare/ranking.py): an estimate without a truth leads with what can be judged (its
traces, the NIS with its band, the whiteness figure, the prediction error by horizon) and says
what needs a truth; the smoothed estimate is drawn beside the filter's; a comparison of
estimates of one log ranks them by their pose prediction error."""

from __future__ import annotations

import math
import re
from pathlib import Path

import diffobs
import matplotlib
import pytest
from click.testing import CliRunner
from diffobs.cli.main import main
from diffobs.core import load_spec, run_spec
from diffobs.reports import open_run, render_report
from diffobs.reports.run_page.figures_diagnostics import whiteness
from diffobs.reports.style import FAIL_COLOUR, PAPER_RC, PASS_COLOUR

OPEN_LOOP = Path(__file__).resolve().parents[2] / "experiments" / "paper_open_loop.yaml"
# A short log whose pose noise is drawn on x, y and θ apart (R of full rank), estimated by
# the kinematic EKF and by finite differences, as a robot's log would be: without a truth.
SETS = ["--set", "duration=4", "--set", "noise.shared=false", "--set", "checks=[]"]
KEKF = ["--set", "observer={kind: kinematic-ekf}"]
FD = ["--set", "observer={kind: finite-difference, cutoff_hz: 20}"]
NO_TRUTH = "No truth in this recording: v̄, ω̄ and their RMS (late RMS, a filter"
JUDGED = "need one; what is judged here is the innovations and the pose prediction."


def _cli(*argv) -> None:
    result = CliRunner().invoke(main, [str(a) for a in argv])
    assert result.exit_code == 0, (result.output, result.exception)


@pytest.fixture(scope="module")
def estimates(tmp_path_factory) -> dict[str, Path]:
    """The log, and three estimates of it: ``kekf`` (no truth, smoothed), ``fd`` (no
    truth) and ``kekf-truth`` (with the log's truth, smoothed)."""
    folder = tmp_path_factory.mktemp("diagnostics")
    log = folder / "log.mcap"
    _cli("run", OPEN_LOOP, *SETS, *KEKF, "-q", "-o", log)
    out = {"log": log}
    for name, args in (
        ("kekf", [*KEKF, "--truth", "none", "--smooth"]),
        ("fd", [*FD, "--truth", "none"]),
        ("kekf-truth", [*KEKF, "--smooth"]),
    ):
        out[name] = folder / f"{name}.mcap"
        _cli("estimate", log, "--spec", OPEN_LOOP, *SETS, *args, "-q", "-o", out[name])
    return out


def _page(tmp_path: Path, *runs: Path) -> str:
    page = tmp_path / "page.html"
    _cli("report", *runs, "-o", page)
    return page.read_text(encoding="utf-8")


def _table(page: str, table_id: str) -> list[list[str]]:
    """The cells of the rows of table ``table_id`` (its header row left out)."""
    match = re.search(rf'<table id="{table_id}">(.*?)</table>', page, re.S)
    assert match, f"no table {table_id}"
    rows = re.findall(r"<tr[^>]*>(.*?)</tr>", match.group(1), re.S)
    return [re.findall(r"<td[^>]*>(.*?)</td>", row, re.S) for row in rows[1:]]


def _figure(page: str, key: str) -> str:
    match = re.search(rf'<figure id="{key}"[^>]*>(.*?)</figure>', page, re.S)
    assert match, f"no figure {key}"
    return match.group(1)


def _figure_keys(page: str) -> list[str]:
    return re.findall(r'<figure id="([^"]+)"', page)


def test_a_page_without_a_truth_leads_with_what_can_be_judged(tmp_path, estimates):
    page = _page(tmp_path, estimates["kekf"])
    diagnostics = diffobs.load(estimates["kekf"]).summary["diagnostics"]
    assert NO_TRUTH in page and JUDGED in page
    assert "<h1>log.mcap: kinematic-ekf estimate</h1>" in page  # titled after its recording
    note = page.index(NO_TRUTH)
    assert note < page.index("<figure") < page.index("Diagnostics without a truth")
    assert page.index("Diagnostics without a truth") < page.index("<h2>Runs</h2>")
    # the NIS of the pose with its band and verdict, as the summary has them
    nis = diagnostics["nis_mean"]["pose"]
    low, high = nis["band"]
    verdict = "✓ inside" if nis["within"] else "✗ outside"
    assert _table(page, "nis") == [
        ["pose", str(nis["corrections"]), "3", f"{nis['value']:.5g}",
         f"[{low:.4g}, {high:.4g}]", verdict],
    ]  # fmt: skip
    # the whiteness figure, its title the summary's verdict, and the line that explains it
    white = diagnostics["innovation_whiteness"]["pose"]
    figure = _figure(page, "figA9_whiteness")
    title = (
        f"pose: {100 * white['share_outside']:.0f} % of lags outside ±{white['bound']:.2g}, "
        + ("white" if white["white"] else "not white")
    )
    assert "<svg" in figure and title in figure
    explained = (
        "Innovations white: what the filter could not predict is noise"
        if white["white"]
        else "Innovations not white: the filter&#39;s model misses something it should track"
    )
    assert explained in page
    # the prediction error by horizon, the ranking one marked
    prediction = diagnostics["prediction_rms"]
    expected = [
        [str(h["k"]), f"{h['seconds']:.4g}", str(h["starts"]), f"{h['x']:.4g}", f"{h['y']:.4g}",
         f"{h['theta']:.4g}", f"{math.hypot(h['x'], h['y']):.4g}",
         "✓ ranks" if h["k"] == prediction["ranked_by"] else ""]
        for h in prediction["horizons"]
    ]  # fmt: skip
    assert _table(page, "prediction") == expected
    # the estimate and its smoothed estimate are drawn, the filter's ±2σ band and NIS (its
    # observer declares them); nothing that needs a truth is (no NEES, F3)
    assert _figure_keys(page) == [
        "figA4_estimates", "figF1_filter_sigma", "figF2_nis", "figA9_whiteness"
    ]  # fmt: skip
    assert r"$\hat v$, smoothed" in _figure(page, "figA4_estimates")
    assert "<h2>Metrics</h2>" not in page and 'id="estimators"' not in page
    assert 'id="ranking-table"' not in page  # one run: its diagnostics, no ranking


def test_a_finite_difference_estimate_without_a_truth_has_its_prediction_only(tmp_path, estimates):
    page = _page(tmp_path, estimates["fd"])
    assert "No truth in this recording" in page and "judged here is the pose prediction." in page
    assert "No innovations to test: finite-difference is no Kalman filter." in page
    assert _figure_keys(page) == ["figA4_estimates"]
    assert 'id="nis"' not in page and 'id="whiteness"' not in page
    prediction = diffobs.load(estimates["fd"]).summary["diagnostics"]["prediction_rms"]
    rows = _table(page, "prediction")
    assert [row[0] for row in rows] == [str(h["k"]) for h in prediction["horizons"]]


def test_the_smoothed_estimate_is_drawn_beside_the_filters(tmp_path, estimates):
    page = _page(tmp_path, estimates["kekf-truth"])
    summary = diffobs.load(estimates["kekf-truth"]).summary
    assert "No truth in" not in page
    assert r"$\hat v$, smoothed" in _figure(page, "figA4_estimates")
    errors = _figure(page, "figA8_smoothed_errors")
    assert r"$\bar v$, smoothed" in errors and r"$\bar\omega$, smoothed" in errors
    rows = {row[0]: row for row in _table(page, "metrics")}
    names = [row[0] for row in _table(page, "metrics")]
    assert names.index("v_bar, smoothed") == names.index("v_bar") + 1
    for signal in ("v_bar", "omega_bar"):
        late = summary["smoothed"]["metrics"][signal]["late_rms"]
        assert rows[f"{signal}, smoothed"][4] == f"{late:.3g}", rows[f"{signal}, smoothed"]
        assert rows[signal][4] == f"{summary['metrics'][signal]['late_rms']:.3g}"
    assert "Diagnostics without a truth" in page  # judged both ways


def _ranked(paths: list[Path]) -> list[tuple[str, float]]:
    """The runs' names in order of √(x² + y²) at their ranking horizon, from the summaries."""
    errors = []
    for path in paths:
        prediction = diffobs.load(path).summary["diagnostics"]["prediction_rms"]
        (h,) = [h for h in prediction["horizons"] if h["k"] == prediction["ranked_by"]]
        errors.append((path.stem, math.hypot(h["x"], h["y"])))
    return sorted(errors, key=lambda e: e[1])


def test_a_comparison_of_estimates_of_one_log_ranks_them(tmp_path, estimates):
    paths = [estimates["fd"], estimates["kekf"]]
    page = _page(tmp_path, *paths)
    rows = _table(page, "ranking-table")
    expected = _ranked(paths)
    assert [(row[0], row[1]) for row in rows] == [
        (str(i), name) for i, (name, _) in enumerate(expected, start=1)
    ]
    assert [row[3] for row in rows] == [f"{error:.4g}" for _, error in expected]
    prediction = diffobs.load(estimates["kekf"]).summary["diagnostics"]["prediction_rms"]
    (h,) = [h for h in prediction["horizons"] if h["k"] == prediction["ranked_by"]]
    assert f"prediction error at {h['k']}·Δ = {h['seconds']:.4g} s [m]" in page
    by_name = {row[1]: row for row in rows}
    nis = diffobs.load(estimates["kekf"]).summary["diagnostics"]["nis_mean"]["pose"]
    assert by_name["kekf"][4].startswith(f"{nis['value']:.5g} ")
    assert by_name["fd"][4:6] == ["—", "—"]  # no innovations
    horizons = [h["k"] for h in prediction["horizons"]]
    table = []
    for name, _ in expected:
        found = diffobs.load(estimates[name]).summary["diagnostics"]["prediction_rms"]
        at = {h["k"]: f"{math.hypot(h['x'], h['y']):.4g}" for h in found["horizons"]}
        table.append([name, *(at[k] for k in horizons)])
    assert _table(page, "ranking-horizons") == table
    assert "late RMS v̄" not in page  # no truth, no errors
    assert "No truth in these recordings" in page
    assert "not estimates over one recording" not in page


def test_the_late_rms_is_ranked_beside_only_where_there_is_a_truth(tmp_path, estimates):
    paths = [estimates["fd"], estimates["kekf-truth"]]
    page = _page(tmp_path, *paths)
    rows = {row[1]: row for row in _table(page, "ranking-table")}
    late = diffobs.load(estimates["kekf-truth"]).summary["metrics"]["v_bar"]["late_rms"]
    assert rows["kekf-truth"][-1] == f"{late:.4g}" and rows["fd"][-1] == "— (no truth)"
    assert [row[1] for row in _table(page, "ranking-table")] == [n for n, _ in _ranked(paths)]
    assert "No truth in the recording of fd" in page


def test_a_run_without_diagnostics_has_no_section(tmp_path, estimates):
    """A file written before diffobs judged without a truth: no section, no ranking."""
    runs = [open_run(estimates["kekf-truth"]), open_run(estimates["fd"])]
    for run in runs:
        run.summary.pop("diagnostics")
    one = render_report(runs[:1], tmp_path / "one.html").read_text(encoding="utf-8")
    assert "Diagnostics without a truth" not in one and "figA9_whiteness" not in one
    both = render_report(runs, tmp_path / "both.html").read_text(encoding="utf-8")
    assert 'id="ranking-table"' not in both


def test_a_rank_one_r_gives_the_nis_one_degree_of_freedom(tmp_path, paper_open_loop_path):
    """The paper's one n(t) on x, y and θ: the EKF's R is of rank one, so its NIS has one
    degree of freedom (docs/design.md §Innovation tests), and the page judges it so."""
    loaded = load_spec(paper_open_loop_path, ["duration=2", "observer.kind=ekf", "checks=[]"])
    run = open_run(run_spec(loaded, tmp_path / "shared.mcap").path)
    pose = run.summary["diagnostics"]["nis_mean"]["pose"]
    assert pose["dof"] == 1 and pose["within"]
    assert len(run.summary["diagnostics"]["innovation_whiteness"]["pose"]["autocorrelation"]) == 1
    page = render_report([run], tmp_path / "shared.html").read_text(encoding="utf-8")
    assert "is of rank 1" not in page  # the band is already the rank's
    assert "NIS mean below its band" not in page and "NIS mean above its band" not in page


def _contrast(colour: str) -> float:
    """WCAG 2.1's contrast ratio of ``colour`` on white."""

    def channel(c: float) -> float:
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4

    r, g, b = (channel(c) for c in matplotlib.colors.to_rgb(colour))
    return 1.05 / (0.2126 * r + 0.7152 * g + 0.0722 * b + 0.05)


def test_the_whiteness_titles_meet_wcag_aa(estimates):
    assert _contrast(PASS_COLOUR) >= 4.5 and _contrast(FAIL_COLOUR) >= 4.5
    run = open_run(estimates["kekf"])
    white = run.summary["diagnostics"]["innovation_whiteness"]["pose"]["white"]
    with matplotlib.rc_context(PAPER_RC):
        fig = whiteness([run], ["kekf"])
    (ax,) = fig.axes
    colour = matplotlib.colors.to_hex(ax.title.get_color())
    assert colour == (PASS_COLOUR if white else FAIL_COLOUR)
    assert len(ax.get_lines()) == 3 + 1  # x, y, θ and the zero line
    assert len(fig.legends) == 1  # below the axes, outside them
