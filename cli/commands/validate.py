"""``diffobs validate``: check a spec without running it."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import override_option, resolve_spec_path


@click.command()
@click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
@override_option
def validate(spec: Path, overrides: tuple[str, ...]) -> None:
    """Check SPEC (and any --set patches) as `run` would, and say what it would simulate.

    Every run a spec describes (each variant, sweep point or Monte Carlo draw) is validated.
    """
    from diffobs.core import file_topics, load_experiment, timing, topics_of

    experiment = load_experiment(resolve_spec_path(spec), overrides)
    s, g = experiment.base.spec, timing(experiment.base.spec)
    click.echo(
        f"ok: {s.name}: {s.duration:g} s, {g.n_steps} RK4 steps of {g.dt:g} s, "
        f"{g.n_ticks} log ticks on {len(file_topics(s))} channels "
        f"({len(topics_of(s))} of signals), "
        f"observer {s.observer.kind}, controller {s.controller.kind}, noise {s.noise.kind}, "
        + (
            f"{len(s.checks)} checks"
            if experiment.tradeoff is None
            else "the base spec's checks dropped"
        )
    )
    if experiment.tradeoff is not None:
        plan = experiment.tradeoff
        counts = {}
        for setting in plan.settings:
            counts[setting.estimator] = counts.get(setting.estimator, 0) + 1
        click.echo(
            f"  trade-off: {len(plan.settings)} settings ("
            + ", ".join(f"{kind} {n}" for kind, n in counts.items())
            + f"), each a noise-free twin and {plan.study.seeds} noisy runs, "
            f"{len(plan.study.checks)} frontier checks"
        )
    elif experiment.monte_carlo is not None:
        mc = experiment.monte_carlo
        click.echo(
            f"  Monte Carlo: {mc.runs} runs varying {', '.join(mc.vary) or 'the noise seed'}"
            f", keeping {mc.keep}"
        )
    elif not experiment.is_single:
        click.echo(f"  {len(experiment.runs)} runs: " + ", ".join(r.stem for r in experiment.runs))
    notes = dict.fromkeys(note for run in experiment.runs for note in run.loaded.notes)
    for note in notes:
        click.echo(f"note: {note}", err=True)
