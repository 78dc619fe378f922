"""``diffobs identify``: the robot's input gains and friction from its own log, as FIT.yaml."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import out_dir_option, override_option, recording_options, resolve_spec_path
from ._compile import warm_up_identify


@click.command()
@click.argument("recording", type=click.Path(path_type=Path))
@click.option(
    "--spec",
    "spec_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="The robot's wheel radius and half axle, and the log rate (the grid).",
)
@override_option
@recording_options
@click.option(
    "--fix",
    "fixes",
    multiple=True,
    metavar="KEY=VALUE",
    help="Hold a parameter at a value, e.g. --fix friction.alpha1=120 (repeatable): "
    "robot.mass, robot.inertia, friction.*, initial.*.",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="FIT.yaml to write (default: OUT_DIR/<recording>-fit.yaml).",
)
@out_dir_option
@click.option(
    "--report",
    "report_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Also write an HTML page: measured against predicted pose, residuals, the table.",
)
@click.option("-q", "--quiet", is_flag=True, help="No table, no notes: only errors.")
def identify(
    recording: Path,
    spec_path: Path,
    overrides: tuple[str, ...],
    pose: str | None,
    effort: str | None,
    joints: tuple[str, str] | None,
    time_source: str,
    fixes: tuple[str, ...],
    output: Path | None,
    out_dir: Path,
    report_path: Path | None,
    quiet: bool,
) -> None:
    """Identify the robot's model from RECORDING, its pose and wheel torques, into FIT.yaml.

    The model is eqs. (3)-(4) with u = M⁻¹·B·τ: the input gains k1 = 1/(m·r), k2 = 2R/(I·r)
    and the six friction coefficients fv1, fv2, α1, fω1, fω2, α2. Equation error on
    filtered velocities gives a start; output error (the pose simulated from the torques,
    the initial state estimated too) refines it. RECORDING is any log `estimate` reads,
    with the same --pose, --effort, --joints and --time.

    Only the spec's wheel radius and half axle (to turn k1, k2 into robot.mass and
    robot.inertia) and its log rate (the grid) are used; its mass, inertia and friction are
    not read, and a diffobs run's recorded spec is not either.

    The table gives each value with its standard error (the output-error Jacobian's,
    scaled by χ²ᵣ) and α with its 95 % profile interval; a parameter the log cannot
    determine (no reversals, speeds inside the tanh's zone, a flat profile, a rank-deficient
    Jacobian, |corr| near 1) is listed with the reason and left out of FIT.yaml. FIT.yaml
    extends --spec; run the observer with it: `diffobs estimate LOG --spec FIT.yaml`.
    See docs/identify.md for the experiment to record.

    \b
    Examples:
      diffobs run identify_excitation.yaml
      diffobs identify runs/identify-excitation.mcap --spec identify_excitation.yaml -o runs/fit.yml
      diffobs estimate runs/identify-excitation.mcap --spec runs/fit.yml
    """
    from diffobs.core import InputFileError, Sources, load_spec, plan_identify, run_identify

    loaded = load_spec(resolve_spec_path(spec_path), overrides, recording=True)
    sources = Sources(pose=pose, effort=effort, joints=joints, time=time_source)
    plan = plan_identify(loaded, recording, sources, fixes)
    out = output or out_dir / f"{recording.stem}-fit.yaml"
    for path in (out, report_path):
        if path is not None and path.resolve() == recording.resolve():
            raise InputFileError(str(path), "is the recording itself; give another path")
    if report_path is not None and report_path.resolve() == out.resolve():
        raise InputFileError(str(report_path), "is FIT.yaml's path too; give --report another")
    for warning in plan.warnings:
        click.echo(f"warning: {warning}", err=True)
    if not quiet:
        for note in plan.notes:
            click.echo(f"note: {note}", err=True)
        samples = f"{len(plan.log.pose)} pose samples ({plan.log.duration:g} s)"
        click.echo(f"identifying from {samples}", err=True)

    warm_up_identify(announce=not quiet)

    def progress(stage: str) -> None:
        if not quiet:
            click.echo(f"  {stage} …", err=True)

    result = run_identify(plan, out, progress)
    if report_path is not None:
        from diffobs.reports import render_identify

        render_identify(result, report_path, title=f"{recording.name}: identified model")
    if not quiet:
        from diffobs.core import identify_table

        click.echo(identify_table(result))
        click.echo(f"wrote {out}" + (f" and {report_path}" if report_path else ""))
