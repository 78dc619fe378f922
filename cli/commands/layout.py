"""``diffobs layout``: the Foxglove layout for diffobs runs."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write the layout here (default: print it).",
)
def layout(output: Path | None) -> None:
    """The Foxglove layout: a 3D view of the robot and its estimate, the paper's plots, the log.

    In Foxglove (or Lichtblick): open RUN.mcap, then Layouts → Import from file… and pick
    the file this writes. Simulation time starts at 0, so set the time format to seconds
    (Settings → Time format → Seconds), or Foxglove shows dates in 1970.
    """
    from diffobs.reports.layout import layout_json

    text = layout_json()
    if output is None:
        click.echo(text, nl=False)
        return
    output.write_text(text, encoding="utf-8")
    click.echo(f"layout: {output}")
