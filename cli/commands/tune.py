"""``diffobs tune``: an estimator's settings from a recording, without a truth."""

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


@click.command()
@click.argument("recording", type=click.Path(path_type=Path))
@click.option(
    "--spec",
    "spec_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="The robot, the observer to tune (its values are the first start), the RK4 step.",
)
@override_option
@recording_options
@measurement_options
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="TUNED.yaml to write (default: OUT_DIR/<recording>-tuned-<observer kind>.yaml).",
)
@click.option(
    "--from",
    "since",
    type=float,
    metavar="SECONDS",
    help="Score from this time of the log on (default: its second half, as late_rms; 0: "
    "the whole log).",
)
@click.option(
    "--by",
    type=click.Choice(["likelihood", "prediction"]),
    help="What to optimise: a filter's innovation likelihood (its default) or the pose "
    "prediction error at the ranking horizon (every other estimator's).",
)
@out_dir_option
@click.option("-q", "--quiet", is_flag=True, help="No table, no notes, no progress: only errors.")
def tune(
    recording: Path,
    spec_path: Path,
    overrides: tuple[str, ...],
    pose: str | None,
    effort: str | None,
    joints: tuple[str, str] | None,
    wheel_speeds: str | None,
    gyro: str | None,
    twist: str | None,
    time_source: str,
    output: Path | None,
    since: float | None,
    by: str | None,
    out_dir: Path,
    quiet: bool,
) -> None:
    """Tune the observer of --spec on RECORDING, with no truth, into TUNED.yaml.

    A Kalman filter (ekf, kinematic-ekf): its process noise q_v, q_ω, and its pose R
    (σ_x = σ_y, σ_θ) where the spec says 'auto' and the recording gives none, maximise the
    innovation log-likelihood of the filter over the log (the prediction-error method). The
    paper's observer (a1, a3) and finite differences (cutoff_hz): the lowest pose prediction
    error at the spec's ranking horizon (diagnostics.rank_by, default the longest of
    diagnostics.horizons). --by prediction tunes a filter by that error too, which judges
    v̂, ω̂ alone, where the likelihood judges the filter's whole prediction of the pose; a
    long horizon (--set 'diagnostics.horizons=[1, 100, 1000]') weighs the velocity most.
    Each value is searched in log space within its bounds, from the
    spec's value and three decades either side; every evaluation is one pass of the observer
    over the whole log, scored over its second half (past the transient of the initial
    estimate, which P(0) shapes, not q; as late_rms judges) unless --from says otherwise.

    The table gives each setting before and after, the objective, and the NIS, the
    innovations' whiteness and the pose prediction error of both passes. TUNED.yaml extends
    --spec with the --set given and the tuned values; run with it: `diffobs estimate LOG
    --spec TUNED.yaml`. RECORDING and the topic options are estimate's. Bad input (a log
    without what the observer needs, an observer with nothing to tune) is one line, exit 2.

    \b
    Examples:
      diffobs tune runs/paper-open-loop.mcap --spec paper_open_loop.yaml --set observer.kind=ekf
      diffobs estimate runs/paper-open-loop.mcap --spec runs/paper-open-loop-tuned-ekf.yaml --smooth
    """
    from diffobs.core import (
        InputFileError,
        Sources,
        load_spec,
        plan_estimate,
        run_tune,
        tune_table,
        write_tuned,
    )

    from ._compile import warm_up

    loaded = load_spec(resolve_spec_path(spec_path), overrides, recording=True)
    sources = Sources(
        pose=pose, effort=effort, joints=joints, time=time_source,
        wheel_speeds=wheel_speeds, gyro=gyro, twist=twist,
    )  # fmt: skip
    plan = plan_estimate(loaded, recording, sources, tune_r=True)
    kind = loaded.spec.observer.kind
    out = output or out_dir / f"{recording.stem}-tuned-{kind}.yaml"
    if out.resolve() == recording.resolve():
        raise InputFileError(str(out), "is the recording itself; give another -o")
    for warning in plan.warnings:
        click.echo(f"warning: {warning}", err=True)
    if not quiet:
        for note in [*loaded.notes, *plan.notes]:
            click.echo(f"note: {note}", err=True)
    warm_up(plan.loaded.spec, announce=not quiet, estimate=True)
    live = not quiet and sys.stderr.isatty()

    def progress(evaluations: int, best: float) -> None:
        if live:
            click.echo(f"\r  {evaluations} passes, best {best:.6g} ", err=True, nl=False)

    if not quiet:
        click.echo(f"tuning {kind} on {plan.inputs.n_ticks} log ticks …", err=True)
    result = run_tune(plan, since, progress, by)
    if live:
        click.echo("", err=True)
    write_tuned(result, plan, out)
    if not quiet:
        click.echo(tune_table(result, plan.estimate_entry["recording"]))
        click.echo(f"wrote {out}")
