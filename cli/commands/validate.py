"""``diffobs validate``: check a spec without running it."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import override_option, resolve_spec_path


@click.command()
@click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
@override_option
def validate(spec: Path, overrides: tuple[str, ...]) -> None:
    """Check SPEC (and any --set patches) as `run` would, and say what it would simulate."""
    from diffobs.core import load_spec, timing, topics_of

    loaded = load_spec(resolve_spec_path(spec), overrides)
    s, g = loaded.spec, timing(loaded.spec)
    click.echo(
        f"ok: {s.name}: {s.duration:g} s, {g.n_steps} RK4 steps of {g.dt:g} s, "
        f"{g.n_ticks} log ticks on {len(topics_of(s))} channels, "
        f"controller {s.controller.kind}, noise {s.noise.kind}"
    )
