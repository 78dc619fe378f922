"""``diffobs layout``: a Foxglove layout, generic or for some runs."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.argument("runs", nargs=-1, type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write the layout to FILE (default: print it; a comparison needs it).",
)
def layout(runs: tuple[Path, ...], output: Path | None) -> None:
    """A Foxglove layout: a 3D view of the robot and its estimate from above, the paper's
    plots (Figs. 1–7, titled), the plots the run's observer declares (a Kalman filter's
    v̂ and ω̂ with ±2σ over the truth, its NIS and NEES over their 95 % χ² bands), the log.

    Without RUN: the generic layout, every figure and every observer's plots. With one
    RUN: only the plots whose signals it has, the view framed on its path. With several:
    each signal of every run in one panel, labelled by run; Foxglove merges the topics of
    files opened together, so this also writes FILE's .mcap, the runs side by side under
    /<run>/..., to open with it. v̂ ± 2σ and the χ² bands are not in the run's file: the
    layout's User Scripts compute them from it (under /studio_script/diffobs/).

    In Foxglove: open the run (Open local file), then import the layout from the Layouts
    sidebar (Import layout). In Lichtblick use that same Layouts sidebar button: the app
    menu's "Import layout from file…" does nothing there. Simulation time starts at 0: set
    the time format to seconds in the app's settings, or the times show as dates in 1970.

    \b
    Examples:
      diffobs layout -o runs/diffobs-layout.json
      diffobs layout runs/paper-open-loop.mcap -o runs/open-loop-layout.json
    """
    from diffobs.reports import open_run
    from diffobs.reports.foxglove.layout import layout_json
    from diffobs.reports.read.runfile import run_label

    opened = [open_run(path) for path in runs]
    labels = [run_label(run, opened) for run in opened] if len(opened) > 1 else []
    if len(opened) > 1:
        if output is None:
            raise click.UsageError(
                "a comparison of several runs writes a layout and the runs side by side: "
                "give -o FILE.json (the runs go to FILE.mcap)"
            )
        from diffobs.reports.foxglove.side_by_side import write_side_by_side

        if len(set(labels)) != len(labels):
            raise click.UsageError(f"the runs' names clash ({', '.join(labels)}): rename a file")
        data = output.with_suffix(".mcap")
        write_side_by_side(opened, labels, data)
        click.echo(f"runs side by side: {data}")
    text = layout_json(opened, labels)
    if output is None:
        click.echo(text, nl=False)
        return
    output.write_text(text, encoding="utf-8")
    click.echo(f"layout: {output}")
