"""``diffobs schema``: the JSON Schema of the experiment spec."""

from __future__ import annotations

import click


@click.command()
def schema() -> None:
    """Print the JSON Schema of a spec: every key, its type, range and unit."""
    import json

    from diffobs.core import spec_json_schema

    click.echo(json.dumps(spec_json_schema(), indent=2, ensure_ascii=False))
