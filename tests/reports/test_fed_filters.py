"""A filter fed more than the pose is named with what it corrects with, and one that does
not correct with the pose has no NIS to judge (its held NIS is the pose's: 0)."""

from __future__ import annotations

from diffobs.core import load_spec, run_spec
from diffobs.reports import open_run, render_report
from diffobs.reports.run_page.estimators import estimator_row

SENSORS = (
    "sensors={wheel_encoders: {counts_per_rev: 4096, rate_hz: 100}, "
    "gyro: {std: 0.005, bias: 0.0, rate_hz: 200}}"
)


def test_the_report_names_a_filters_measurements(tmp_path, paper_open_loop_path):
    sets = ["duration=2", "checks=[]", "noise.shared=false", SENSORS]
    fused = (
        "observer={kind: kinematic-ekf, measurements: {wheel_speeds: {std: 0.063}, "
        "gyro: {std: auto}}}"
    )
    blind = (
        "observer={kind: kinematic-ekf, measurements: {pose: false, wheel_speeds: {std: 0.063}}}"
    )
    runs = {}
    for name, observer in (("fused", fused), ("blind", blind), ("plain", "observer.kind=ekf")):
        loaded = load_spec(paper_open_loop_path, [*sets, observer])
        runs[name] = open_run(run_spec(loaded, tmp_path / f"{name}.mcap").path)
    rows = {name: estimator_row(run, name) for name, run in runs.items()}
    assert rows["fused"].observer == "kinematic-ekf (pose, wheel speeds, gyro)"
    assert rows["blind"].observer == "kinematic-ekf (wheel speeds)"
    assert rows["plain"].observer == "ekf"
    assert rows["blind"].nis is None and rows["fused"].nis is not None
    page = render_report(list(runs.values()), tmp_path / "page.html").read_text(encoding="utf-8")
    assert "kinematic-ekf (pose, wheel speeds, gyro)" in page
