"""``diffobs report``: one self-contained HTML page per run, or a comparison of several."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.argument(
    "runs", metavar="RUN.mcap...", nargs=-1, required=True, type=click.Path(path_type=Path)
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="The HTML file (default: the first run's name with .html, beside it).",
)
@click.option(
    "--figures-dir",
    type=click.Path(file_okay=False, path_type=Path),
    help="Also save every figure alone in this folder (for a LaTeX paper).",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["pdf", "svg", "png"]),
    help="Format of the figures in --figures-dir (default pdf); needs --figures-dir.",
)
def report(
    runs: tuple[Path, ...], output: Path | None, figures_dir: Path | None, fmt: str | None
) -> None:
    """Render RUN.mcap as an HTML page with the paper's figures, metrics and notes.

    Several runs give one comparison page: each figure overlays them, and the metrics table
    has a column per run. The page is self-contained (figures inline) and opens offline.

    \b
    Examples:
      diffobs report runs/paper-open-loop.mcap
      diffobs report runs/paper-open-loop.mcap clean.mcap -o compare.html --figures-dir figs
    """
    from diffobs.reports import default_report_path, open_run, render_report

    if fmt is not None and figures_dir is None:
        raise click.UsageError(
            "--format sets the format of the figures saved in --figures-dir; give "
            "--figures-dir DIR too (the page's own figures are inline SVG)"
        )
    fmt = fmt or "pdf"
    opened = [open_run(path) for path in runs]
    out = output or default_report_path(runs)
    render_report(opened, out, figures_dir, fmt)
    click.echo(f"report: {out}" + (f", figures in {figures_dir}/" if figures_dir else ""))
