"""``diffobs info``: a readable summary of a run's MCAP file."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.argument("run_file", metavar="RUN.mcap", type=click.Path(path_type=Path))
def info(run_file: Path) -> None:
    """Summarise RUN.mcap: spec, provenance, status, channels and the error metrics."""
    from diffobs.reports import describe_run, open_run

    click.echo(describe_run(open_run(run_file)))
