"""``diffobs info``: a readable summary of a run's MCAP file."""

from __future__ import annotations

import sys
from pathlib import Path

import click


@click.command()
@click.argument("run_file", metavar="RUN.mcap", type=click.Path(path_type=Path))
def info(run_file: Path) -> None:
    """Summarise RUN.mcap: spec, provenance, status, channels and the error metrics.

    A valid MCAP that holds no diffobs run is summarised as `mcap info` would (channels,
    schemas, message counts, time range, metadata), then refused (exit 2).
    """
    from diffobs.reports import describe_run, open_run
    from diffobs.reports.describe import describe_mcap
    from diffobs.reports.runfile import NotADiffobsRun

    try:
        run = open_run(run_file)
    except NotADiffobsRun as exc:
        click.echo(describe_mcap(run_file))
        click.echo(f"Error: {exc}", err=True)
        sys.exit(exc.exit_code)
    click.echo(describe_run(run))
