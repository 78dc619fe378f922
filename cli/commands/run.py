"""``diffobs run``: simulate a spec and write its MCAP."""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import click

from ._common import out_dir_option, override_option, resolve_spec_path
from ._compile import warm_up
from ._progress import ProgressBar

EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}  # 128 + signal number, as shells do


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
@click.option("-q", "--quiet", is_flag=True, help="No progress bar and no summary line.")
def run(
    spec: Path,
    overrides: tuple[str, ...],
    output: Path | None,
    out_dir: Path,
    scheduler: str | None,
    scheduler_file: str | None,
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
    terminal they show one progress bar; otherwise one line for each run that fails, as it
    fails. Either way a summary line ends the output.

    A spec with `tradeoff` is a trade-off study: each estimator over its own settings from
    one start, a noise-free twin (its settling time) and `seeds` noisy runs (their late RMS)
    a setting, held in memory; it writes OUT_DIR/<name>/tradeoff.csv and tradeoff.json, whole
    or not at all (docs/design.md §Trade-off study), and `diffobs report` draws it.

    With --scheduler or --scheduler-file (or DASK_SCHEDULER_ADDRESS set) such a spec runs on
    a Dask cluster instead, with the same files, index and statistics; OUT_DIR must be a
    folder every worker can write (docs/cluster.md).

    \b
    Examples:
      diffobs run experiments/paper_open_loop.yaml
      diffobs run experiments/paper_open_loop.yaml --set noise.std=0 -o clean.mcap
      diffobs run paper_closed_loop.yaml --set observer.coulomb=false -o no-coulomb.mcap
                exits 1: without the Coulomb term the paper's claims fail
      diffobs run experiments/noise_sweep.yaml --out-dir runs
      diffobs run experiments/noise_sweep.yaml --scheduler local:2
      diffobs run experiments/tradeoff.yaml --set tradeoff.seeds=4
                a trade-off study, 4 noisy runs a setting -> runs/tradeoff/
    """
    from diffobs.core import load_experiment, run_spec

    experiment = load_experiment(resolve_spec_path(spec), overrides)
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

        _run_many(experiment, out_dir, quiet, cluster_target(scheduler, scheduler_file))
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


def exit_as_result(result, stop: StopOnSignal, name: str, what: str) -> None:
    """Exit as a single run (or estimate) ended: 130 / 143 if stopped, else its exit code,
    having named ``what`` diverged and each failed check of ``name``."""
    if result.status == "interrupted":
        sys.exit(EXIT_SIGNAL.get(stop.signum, 130))
    if result.status == "diverged":
        click.echo(
            f"Error: {what} diverged at t = {result.t_reached:g} s "
            f"(state non-finite or beyond 1e9); file kept: {result.path}",
            err=True,
        )
    for check in result.failed_checks:
        _say_failed(check, name)
    sys.exit(result.exit_code)


def _run_many(experiment, out_dir: Path, quiet: bool, target=None) -> None:
    from diffobs.core import run_experiment, run_monte_carlo, run_on_cluster

    bar = ProgressBar(not quiet and sys.stderr.isatty(), experiment.name)
    monte_carlo = experiment.monte_carlo is not None

    live = not quiet and not bar.enabled  # not on a terminal: failures as they happen

    def report(done: int, total: int, row: dict) -> None:
        if bar.enabled and not monte_carlo:  # a Monte Carlo's bar counts slabs
            bar.update(done, total)
        elif live and _row_failed(row):
            click.echo(_failure_line(row), err=True)

    command = ["diffobs", *sys.argv[1:]]
    spec = experiment.runs[0].loaded.spec

    def start() -> None:
        warm_up(spec, monte_carlo, announce=not quiet)

    stop = StopOnSignal()
    with stop, bar:
        if target is not None:
            if not quiet:
                click.echo(f"on the Dask cluster {target.label}", err=True)
            result = run_on_cluster(
                experiment,
                out_dir,
                target,
                report=report,
                progress=bar.update if bar.enabled and monte_carlo else None,
                command=command,
                should_stop=stop.requested,
            )
        elif monte_carlo:
            result = run_monte_carlo(
                experiment,
                out_dir,
                report=report,
                progress=bar.update if bar.enabled else None,
                command=command,
                should_stop=stop.requested,
                on_start=start,
            )
        else:
            result = run_experiment(
                experiment,
                out_dir,
                report=report,
                command=command,
                should_stop=stop.requested,
                on_start=start,
            )
    if not live:  # on a terminal (after the bar) or quiet: the failures now
        for row in result.failed:
            if _row_failed(row):
                click.echo(_failure_line(row), err=True)
    if monte_carlo and result.statistics is None:
        total = experiment.monte_carlo.runs
        unfinished = total - sum(r["status"] == "ok" for r in result.rows)
        click.echo(
            f"Error: no Monte Carlo statistics written: {unfinished} of {total} runs did not "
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
    live = not quiet and not bar.enabled

    def progress(done: int, total: int) -> None:
        if bar.enabled:
            bar.update(done, total)
        elif live and (done == total or done % max(1, total // 10) == 0):
            click.echo(f"{experiment.name}: {done}/{total} settings", err=True)

    def start() -> None:  # every estimator's kernel, before the workers fork
        kinds = {s.estimator: s.twin.spec for s in plan.settings}
        for spec in kinds.values():
            warm_up(spec, announce=not quiet)

    stop = StopOnSignal()
    try:
        with stop, bar:
            result = run_tradeoff(
                experiment, out_dir, progress=progress, should_stop=stop.requested, on_start=start
            )
    except TradeoffStopped:
        click.echo(f"{experiment.name}: stopped; nothing written", err=True)
        sys.exit(EXIT_SIGNAL.get(stop.signum, 130))
    for check in result.failed:
        _say_failed(check, experiment.name)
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


def _row_failed(row: dict) -> bool:
    """Whether an index row is said as it ends: a run that failed or was interrupted (a run
    never started is only counted)."""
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


def _say_failed(check: dict, run: str) -> None:
    click.echo(f"check failed: {check['name']} in {run}: {check['detail']}", err=True)


def summary_line(result) -> str:
    """The run's last line, its first word agreeing with the exit code: ``ok`` only when
    the run completed and every check it judged passed."""
    metrics = result.summary["metrics"]
    status = result.status
    if status == "ok" and result.failed_checks:
        status = "checks failed"
    parts = [f"{status}: t = {result.t_reached:g} s"]
    if metrics:
        parts.append(f"final |v̄| = {abs(metrics['v_bar']['final']):.3g} m/s")
        parts.append(f"|ω̄| = {abs(metrics['omega_bar']['final']):.3g} rad/s")
    checks = result.summary.get("checks", [])
    if checks:
        parts.append(f"checks {len(checks) - len(result.failed_checks)}/{len(checks)} passed")
    not_judged = result.summary.get("not_judged", [])
    if not_judged:
        parts.append(f"{len(not_judged)} not judged")
    return ", ".join(parts) + f" -> {result.path}"


class StopOnSignal:
    """Turns SIGINT/SIGTERM into a stop request the simulation sees between blocks."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict = {}

    def requested(self) -> bool:
        return self.signum is not None

    def _handle(self, signum, frame) -> None:
        self.signum = signum

    def __enter__(self):
        for signum in EXIT_SIGNAL:
            self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
