"""Options and helpers shared by several commands."""

from __future__ import annotations

from pathlib import Path

import click

override_option = click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Patch a spec key, e.g. --set noise.std=0 --set observer.coulomb=false (repeatable).",
)


def resolve_spec_path(path: Path) -> Path:
    """``path`` itself, or a shipped example of that name when no such file exists."""
    if path.exists():
        return path
    from diffobs.core import example_path

    return example_path(path.name) or path
