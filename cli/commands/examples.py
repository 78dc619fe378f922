"""``diffobs examples``: the specs shipped with diffobs."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.option(
    "--copy",
    "copy_to",
    type=click.Path(file_okay=False, path_type=Path),
    help="Copy the shipped specs into this folder to edit them.",
)
def examples(copy_to: Path | None) -> None:
    """List the shipped experiment specs (run one by its file name)."""
    import shutil

    from diffobs.core import list_examples

    for path, description in list_examples():
        click.echo(f"{path.name:32} {description}")
        if copy_to:
            copy_to.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, copy_to / path.name)
    if copy_to:
        click.echo(f"copied to {copy_to}/")
