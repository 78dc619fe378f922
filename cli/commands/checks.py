"""``diffobs checks``: the table of every checked claim in some runs."""

from __future__ import annotations

import sys
from pathlib import Path

import click


@click.command()
@click.argument(
    "paths", metavar="RUN.mcap|DIR...", nargs=-1, required=True, type=click.Path(path_type=Path)
)
def checks(paths: tuple[Path, ...]) -> None:
    """Print every check of the runs (MCAP files, or folders searched for them) with its
    measured value and pass/fail; exit 1 if one failed or a run did not complete.

    `make reproduce-paper` ends with `diffobs checks runs/paper`: the paper's claims.
    """
    from diffobs.reports.index.claims import claims_table, load_claims

    rows = load_claims(paths)
    if not rows:
        raise click.UsageError("no checks found in these runs")
    click.echo(claims_table(rows))
    sys.exit(0 if all(r.passed for r in rows) else 1)
