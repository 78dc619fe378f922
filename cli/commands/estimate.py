"""``diffobs estimate``: run a spec's observer over a recorded log and write it as a run."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ._common import (
    measurement_options,
    out_dir_option,
    override_option,
    recording_options,
    resolve_spec_path,
)
from ._compile import warm_up
from ._ending import StopOnSignal, exit_as_result, summary_line
from ._progress import ProgressBar


@click.command()
@click.argument("recording", type=click.Path(path_type=Path))
@click.option(
    "--spec",
    "spec_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="The robot, observer, its initial values, the RK4 step and the log rate.",
)
@override_option
@recording_options
@measurement_options
@click.option(
    "--truth", metavar="TOPIC", help="Odometry or /robot/state to compare; none: no truth."
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="The MCAP to write (default: OUT_DIR/<recording>-estimate-<observer kind>.mcap).",
)
@click.option(
    "--smooth",
    is_flag=True,
    help="A Kalman filter's smoothed estimate too (RTS, over the whole log): /observer/smoothed.",
)
@out_dir_option
@click.option("-q", "--quiet", is_flag=True, help="No progress bar, no notes, no summary line.")
def estimate(
    recording: Path,
    spec_path: Path,
    overrides: tuple[str, ...],
    pose: str | None,
    effort: str | None,
    joints: tuple[str, str] | None,
    wheel_speeds: str | None,
    gyro: str | None,
    twist: str | None,
    truth: str | None,
    time_source: str,
    output: Path | None,
    smooth: bool,
    out_dir: Path,
    quiet: bool,
) -> None:
    """Run the observer of --spec over RECORDING (a log) and write the estimate as a run.

    RECORDING is a log as it was recorded: an MCAP file (a diffobs run, or any tool's), a
    rosbag2 directory (storage mcap or sqlite3, split into several files, compressed per
    file or per message), a sqlite3 .db3 file or a ROS 1 .bag. A split bag is one recording.

    RECORDING gives what the spec's observer uses, each at its own, possibly irregular,
    rate, and a truth if there is one: the paper's observer the pose and the wheel torques
    τ1 (right), τ2 (left); the EKF on the model the torques and its measurements; the
    kinematic EKF its measurements (pose; wheel speeds, gyro, twist with
    observer.measurements); finite differences the pose; wheel odometry the wheel speeds.
    A robot without torque sensing runs the last three. A diffobs run needs no topic flags.
    A ROS recording gives the pose as PoseStamped, PoseWithCovarianceStamped, Odometry or tf
    (--pose /tf:world:base_link), the torques as a JointState's effort, the wheel speeds as
    its velocity (or positions, differenced), the gyro as an Imu, the twist as Odometry or
    TwistStamped; wheels by --joints or by the names holding right and left; each kind's
    one topic is taken where no flag names it. What is missing is refused in one line that
    says what the recording can feed (diffobs info BAG lists it too).

    The pose and the torques are held at their latest sample between samples (zero-order
    hold, as an observer on the robot sees them), the other measurements correct a filter
    at their own instants, and the observer integrates with the spec's RK4 step from the
    time every signal has begun. A filter's 'auto' R is the recording's own noise (a
    diffobs run's, a message's covariance), refused where it has none. The spec's
    controller, noise, duration, seed and the plant's initial state are not used.

    The output is a run (report, info, checks and Foxglove read it): the estimate, the
    measurements and inputs as used and, with a truth, the errors; its summary's
    diagnostics judge the estimate without a truth (a filter's NIS and innovation
    whiteness, every estimator's pose prediction error). --smooth adds a Kalman filter's
    Rauch-Tung-Striebel smoothed estimate, the best a whole log gives. Bad input is refused in
    one line (exit 2); a gap in an input longer than ten of its sample intervals is a
    warning. Ctrl-C or SIGTERM finishes the file (exit 130 / 143).

    A ROS bag names its topics, e.g. `diffobs estimate bags/day1 --spec robot.yaml --pose
    /mocap/pose --effort /joint_states --joints right_wheel,left_wheel --truth /odom`;
    `diffobs info BAG` lists them and says which ones the estimate would take.

    \b
    Examples:
      diffobs estimate runs/paper-open-loop.mcap --spec paper_open_loop.yaml
      diffobs estimate runs/paper-open-loop.mcap --spec paper_open_loop.yaml --truth none
    """
    from diffobs.core import (
        InputFileError,
        Sources,
        load_spec,
        observer_of,
        plan_estimate,
        run_estimate,
    )

    loaded = load_spec(resolve_spec_path(spec_path), overrides, recording=True)
    if smooth and not observer_of(loaded.spec).is_filter:
        raise click.UsageError(
            f"--smooth smooths a Kalman filter (ekf, kinematic-ekf); the spec's observer is "
            f"{loaded.spec.observer.kind}"
        )
    sources = Sources(
        pose=pose, effort=effort, truth=truth, joints=joints, time=time_source,
        wheel_speeds=wheel_speeds, gyro=gyro, twist=twist,
    )  # fmt: skip
    plan = plan_estimate(loaded, recording, sources)
    kind = loaded.spec.observer.kind
    out = output or out_dir / f"{recording.stem}-estimate-{kind}.mcap"
    if out.resolve() == recording.resolve():
        raise InputFileError(str(out), "is the recording itself; give another -o")
    for warning in plan.warnings:
        click.echo(f"warning: {warning}", err=True)
    if not quiet:
        unused = ", ".join(u.split(" (")[0] for u in plan.estimate_entry["unused"])
        click.echo(f"note: not used from {loaded.path.name}: {unused}", err=True)
        for note in [*loaded.notes, *plan.notes]:
            click.echo(f"note: {note}", err=True)
    stop = StopOnSignal()
    with stop, ProgressBar(not quiet and sys.stderr.isatty(), loaded.spec.name) as progress:
        warm_up(plan.loaded.spec, announce=not quiet, estimate=True, smooth=smooth)
        result = run_estimate(
            plan,
            out,
            progress=progress,
            should_stop=stop.requested,
            command=["diffobs", *sys.argv[1:]],
            smooth=smooth,
        )
    if not quiet:
        not_judged = result.summary.get("not_judged", [])
        for check in not_judged:
            click.echo(f"note: not judged: {check['name']}: {check['reason']}", err=True)
        click.echo(summary_line(result))
    exit_as_result(result, stop, loaded.spec.name, "the observer")
