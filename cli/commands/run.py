"""``diffobs run``: simulate a spec and write its MCAP."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ._common import out_dir_option, override_option, resolve_spec_path
from ._compile import warm_up
from ._ending import EXIT_SIGNAL, StopOnSignal, exit_as_result, say_failed, summary_line
from ._progress import ProgressBar, SparseLines, say


@click.command()
@click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
@override_option
@click.option(
    "-o",
    "--output",
    "output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="The MCAP file to write (default: OUT_DIR/<spec name>.mcap).",
)
@out_dir_option
@click.option(
    "--scheduler",
    metavar="ADDRESS",
    help="Run the experiment's runs on a Dask cluster: tcp://HOST:PORT, or local[:N] for a "
    "local cluster of N processes (default: DASK_SCHEDULER_ADDRESS if set; else this "
    "machine's cores). Needs pip install 'diffobs[dask]'.",
)
@click.option(
    "--scheduler-file",
    type=click.Path(dir_okay=False),
    help="The Dask scheduler's file (dask scheduler --scheduler-file), instead of --scheduler.",
)
@click.option(
    "--resume",
    is_flag=True,
    help="Keep the runs of OUT_DIR/<name>/ that are planned again and whole; run the rest.",
)
@click.option("-q", "--quiet", is_flag=True, help="No progress bar and no summary line.")
def run(
    spec: Path,
    overrides: tuple[str, ...],
    output: Path | None,
    out_dir: Path,
    scheduler: str | None,
    scheduler_file: str | None,
    resume: bool,
    quiet: bool,
) -> None:
    """Simulate SPEC and stream every signal to an MCAP file.

    The file is written as OUT.mcap.part and renamed when whole. Ctrl-C or SIGTERM stops
    the run within a second and still finishes the file (its summary says `interrupted`;
    exit 130 / 143). A diverged run (a state non-finite or beyond 1e9) ends its file and
    exits 1, and so does a run whose checks fail (each failed check is named, with its
    measured value).

    A spec with `variants`, a `sweep` or a `monte_carlo` describes several runs: they go
    in parallel to OUT_DIR/<name>/<variant>[__key=value].mcap with an index.json and
    index.csv (and <name>-mc.mcap for a Monte Carlo); -o is refused for such a spec. On a
    terminal they show one progress bar; otherwise a line at each tenth of the runs, and one
    for each run that fails or is interrupted, as it ends. Either way a summary line counting
    the runs ok, failed, interrupted and not run ends the output.

    A spec with `tradeoff` is a trade-off study: each estimator over its own settings from
    one start, a noise-free twin (its settling time) and `seeds` noisy runs (their late RMS)
    a setting, held in memory; it writes OUT_DIR/<name>/tradeoff.csv and tradeoff.json, whole
    or not at all (docs/design.md §Trade-off study), and `diffobs report` draws it.

    With --scheduler or --scheduler-file (or DASK_SCHEDULER_ADDRESS set) such a spec runs on
    a Dask cluster instead, with the same files, index and statistics; OUT_DIR must be a
    folder every worker can write (docs/cluster.md).

    --resume continues an experiment that was stopped: the runs of OUT_DIR/<name>/index.json
    planned again (same spec file, seed, variant and drawn values), ended ok or diverged,
    and whose file is whole are kept as they are; the others run, and the folder then
    equals an uninterrupted run's. A Monte Carlo is kept whole or run again (its statistics
    need every run). A folder without an index runs everything; an index of another spec
    file or seed exits 2, and so does --resume with a Dask scheduler (it runs here). Without
    --resume a run replaces the folder's results.

    \b
    Examples:
      diffobs run experiments/paper_open_loop.yaml
      diffobs run experiments/paper_open_loop.yaml --set noise.std=0 -o clean.mcap
      diffobs run paper_closed_loop.yaml --set observer.coulomb=false -o no-coulomb.mcap
                exits 1: without the Coulomb term the paper's claims fail
      diffobs run experiments/noise_sweep.yaml --out-dir runs
      diffobs run experiments/noise_sweep.yaml --scheduler local:2
      diffobs run experiments/noise_sweep.yaml --out-dir runs --resume
      diffobs run experiments/tradeoff.yaml --set tradeoff.seeds=4
                a trade-off study, 4 noisy runs a setting -> runs/tradeoff/
    """
    from diffobs.core import load_experiment, run_spec

    experiment = load_experiment(resolve_spec_path(spec), overrides)
    if resume and (experiment.tradeoff is not None or experiment.is_single):
        what = "one run" if experiment.tradeoff is None else "a trade-off study, written whole"
        raise click.UsageError(
            f"{spec} is {what}: --resume continues an experiment's runs (variants, a sweep "
            "or a Monte Carlo)"
        )
    if experiment.tradeoff is not None:
        if output is not None or scheduler or scheduler_file:
            raise click.UsageError(
                f"{spec} is a trade-off study: it writes OUT_DIR/<name>/tradeoff.csv and "
                "runs here; use --out-dir DIR, without -o or --scheduler"
            )
        _run_tradeoff(experiment, out_dir, quiet)
        return
    if not experiment.is_single:
        if output is not None:
            raise click.UsageError(
                f"{spec} describes {len(experiment.runs)} runs (variants, sweep or Monte Carlo); "
                "-o names one file: use --out-dir DIR"
            )
        from diffobs.core import cluster_target

        target = cluster_target(scheduler, scheduler_file)
        if resume and target is not None:
            raise click.UsageError(
                f"--resume runs here only, not on the Dask cluster {target.label}: "
                "drop --scheduler/--scheduler-file (or unset DASK_SCHEDULER_ADDRESS)"
            )
        _run_many(experiment, out_dir, quiet, target, resume)
        return
    if scheduler or scheduler_file:
        raise click.UsageError(
            f"{spec} is one run, which runs here; --scheduler runs the runs of an experiment "
            "(variants, a sweep or a Monte Carlo)"
        )
    loaded = experiment.runs[0].loaded
    if not quiet:
        for note in loaded.notes:
            click.echo(f"note: {note}", err=True)
    out = output or out_dir / f"{loaded.spec.name}.mcap"
    stop = StopOnSignal()
    show_progress = not quiet and sys.stderr.isatty()
    with stop, ProgressBar(show_progress, loaded.spec.name) as progress:
        result = run_spec(
            loaded,
            out,
            on_start=lambda: warm_up(loaded.spec, announce=not quiet),
            progress=progress,
            should_stop=stop.requested,
            command=["diffobs", *sys.argv[1:]],
        )
    if not quiet:
        click.echo(summary_line(result))
    exit_as_result(result, stop, loaded.spec.name, loaded.spec.name)


def _run_many(experiment, out_dir: Path, quiet: bool, target=None, resume=False) -> None:
    from diffobs.core import run_experiment

    bar = ProgressBar(not quiet and sys.stderr.isatty(), experiment.name)
    monte_carlo = experiment.monte_carlo is not None
    live = not quiet and not bar.enabled  # not on a terminal: failures as they happen
    # one progress over the runs (a Monte Carlo's: over its slabs of ticks of all runs)
    lines = SparseLines(live, experiment.name, "slabs of ticks" if monte_carlo else "runs")
    progress = bar.update if bar.enabled else lines.update

    def report(done: int, total: int, row: dict) -> None:
        if live and _said_as_it_ends(row) and not (monte_carlo and _stopped_unkept(row)):
            click.echo(_failure_line(row), err=True)
        if not monte_carlo:
            progress(done, total)

    command = ["diffobs", *sys.argv[1:]]
    # a Monte Carlo's runs differ in their drawn numbers only: its first run's code is all's
    runs = experiment.runs[:1] if monte_carlo else experiment.runs
    specs = [run.loaded.spec for run in runs]

    def start() -> None:  # every observer's code, before the workers fork
        warm_up(specs, monte_carlo, announce=not quiet)

    def note(line: str) -> None:
        if not quiet:
            say(line)

    stop = StopOnSignal()
    if target is not None and not quiet:
        click.echo(f"on the Dask cluster {target.label}", err=True)
    with stop, bar:
        result = run_experiment(
            experiment,
            out_dir,
            target=target,
            report=report,
            progress=progress,  # a Monte Carlo's slabs; runs are told by report
            command=command,
            should_stop=stop.requested,
            on_start=start if target is None else None,  # a cluster's workers compile their own
            resume=resume,
            note=note,
        )
    if not live:  # on a terminal (after the bar) or quiet: the failures now
        for row in result.failed:
            if _said_as_it_ends(row) and not (monte_carlo and _stopped_unkept(row)):
                click.echo(_failure_line(row), err=True)
    if monte_carlo and result.statistics is None:
        total = experiment.monte_carlo.runs
        unfinished = total - sum(r["status"] == "ok" for r in result.rows)
        what = "interrupted" if stop.signum is not None else "Error"
        click.echo(
            f"{what}: no Monte Carlo statistics written: {unfinished} of {total} runs did not "
            "finish ok (see index.json)",
            err=True,
        )
    if not quiet:
        from diffobs.core import outcome_counts

        click.echo(
            f"{outcome_counts(result.rows)} -> {result.folder}/ (index.json, index.csv"
            + (f", {result.statistics.name}" if result.statistics else "")
            + ")"
        )
    if stop.signum is not None:
        sys.exit(EXIT_SIGNAL.get(stop.signum, 130))
    sys.exit(result.exit_code)


def _run_tradeoff(experiment, out_dir: Path, quiet: bool) -> None:
    from diffobs.core import TradeoffStopped, run_tradeoff

    plan = experiment.tradeoff
    runs = sum(1 + len(s.noisy) for s in plan.settings)
    if not quiet:
        click.echo(
            f"{experiment.name}: {len(plan.settings)} settings, {runs} runs "
            f"(a noise-free twin and {plan.study.seeds} noisy runs a setting)",
            err=True,
        )
    bar = ProgressBar(not quiet and sys.stderr.isatty(), experiment.name)
    lines = SparseLines(not quiet and not bar.enabled, experiment.name, "settings")
    progress = bar.update if bar.enabled else lines.update

    def start() -> None:  # every estimator's kernel, before the workers fork
        kinds = {s.estimator: s.twin.spec for s in plan.settings}
        warm_up(list(kinds.values()), announce=not quiet)

    stop = StopOnSignal()
    try:
        with stop, bar:
            result = run_tradeoff(
                experiment, out_dir, progress=progress, should_stop=stop.requested, on_start=start
            )
    except TradeoffStopped:
        click.echo(
            f"interrupted: {experiment.name}: nothing written (a trade-off study is written "
            "whole or not at all)",
            err=True,
        )
        sys.exit(EXIT_SIGNAL.get(stop.signum, 130))
    for check in result.failed:
        say_failed(check, experiment.name)
    if not quiet:
        click.echo(
            f"{len(result.rows)} settings, checks {len(result.checks) - len(result.failed)}/"
            f"{len(result.checks)} passed -> {result.folder}/ (tradeoff.csv, tradeoff.json)"
        )
    sys.exit(result.exit_code)


def _row_name(row: dict) -> str:
    """A run of an index: its file, or (a Monte Carlo run not kept) its drawn values."""
    if row["file"]:
        return row["file"]
    drawn = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                      for k, v in row["overrides"].items())  # fmt: skip
    return f"the run with {drawn}" if drawn else "a run not kept"


def _stopped_unkept(row: dict) -> bool:
    """A Monte Carlo's run without a file that was stopped: counted, not said one by one."""
    return not row["file"] and row["status"] in ("interrupted", "not-run")


def _said_as_it_ends(row: dict) -> bool:
    """Whether an index row gets a line as it ends: its outcome failed or interrupted (a run
    never started is only counted). Not ``row_failed``, the index's, for which every row
    that is not ``ok`` with all its checks passed counts against the exit code."""
    from diffobs.core import row_outcome

    return row_outcome(row) in ("failed", "interrupted")


def _failure_line(row: dict) -> str:
    """One line for a run that failed: how it ended, and each failed check with its value;
    an interrupted run's says only that (its checks judged a part of it)."""
    failed = [f"{c['name']}: {c['detail']}" for c in row["checks"] if not c["passed"]]
    if row.get("error"):  # the run could not write its file
        return f"Error: {row['error']}"
    if row["status"] == "interrupted":
        return f"interrupted: {_row_name(row)} at t = {row['t_end']:g} s"
    if row["status"] != "ok":
        ended = f"{row['status']} at t = {row['t_end']:g} s"
        return f"Error: {_row_name(row)} {ended}" + (
            f"; {len(failed)} checks failed" if failed else ""
        )
    return f"check failed in {_row_name(row)}: " + "; ".join(failed)
