"""``diffobs recover``: make a killed run's ``.part`` file whole again."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.argument("part", metavar="FILE.mcap.part", type=click.Path(path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="The indexed copy (default: FILE.mcap, beside it).",
)
def recover(part: Path, output: Path | None) -> None:
    """Write an indexed copy of a run that was killed (kill -9, power loss) while writing.

    Every message up to the file's last complete chunk is kept, with the spec, provenance
    and attachments; the copy's summary says `truncated` and where. `info` and `report`
    read a .part directly too, so recovering is only needed for other MCAP tools.
    """
    from diffobs.reports.read.recover import recover as recover_file

    out = output or (
        part.with_suffix("") if part.suffix == ".part" else part.with_suffix(".recovered.mcap")
    )
    count, note = recover_file(part, out)
    click.echo(
        f"recovered {count} messages -> {out}" + (f" ({note})" if note else " (the file was whole)")
    )
