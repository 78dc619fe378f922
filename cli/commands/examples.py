"""``diffobs examples``: the specs shipped with diffobs."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.option(
    "--copy",
    "copy_to",
    type=click.Path(file_okay=False, path_type=Path),
    help="Copy the shipped specs into this folder to edit them (a file there that differs "
    "from the shipped one is kept).",
)
def examples(copy_to: Path | None) -> None:
    """List the shipped experiment specs (run one by its file name).

    With --copy DIR, each shipped spec is copied into DIR unless DIR already has a file of
    that name that differs from it (an edited copy): that one is kept and named on stderr
    (remove it to get the shipped one again).
    """
    import shutil

    from diffobs.core import list_examples

    kept = []
    copied = 0
    for path, description in list_examples():
        click.echo(f"{path.name:32} {description}")
        if copy_to:
            target = copy_to / path.name
            if target.exists() and target.read_bytes() != path.read_bytes():
                kept.append(target.name)
                continue
            copy_to.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, target)
            copied += 1
    if copy_to:
        click.echo(f"copied {copied} to {copy_to}/")
        if kept:
            click.echo(
                f"note: kept {len(kept)} file{'s' * (len(kept) != 1)} of {copy_to}/ that differ "
                f"from the shipped ones: {', '.join(kept)} (remove one to copy it again)",
                err=True,
            )
