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
    help="The HTML file (default: RUN.html beside RUN.mcap; for several runs "
    "A_vs_B….html beside the first; for studies tradeoff.html beside the first).",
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

    A trade-off study's tradeoff.json (or its folder), one or several, gives the study's
    page instead: late RMS against settling time, each estimator's frontier
    (default: tradeoff.html beside the first).

    \b
    Examples:
      diffobs report runs/paper-open-loop.mcap
      diffobs report runs/paper-open-loop.mcap clean.mcap -o compare.html --figures-dir figs
      diffobs report runs/tradeoff/tradeoff.json
    """
    from diffobs.reports import default_report_path, open_run, render_report

    if fmt is not None and figures_dir is None:
        raise click.UsageError(
            "--format sets the format of the figures saved in --figures-dir; give "
            "--figures-dir DIR too (the page's own figures are inline SVG)"
        )
    fmt = fmt or "pdf"
    from diffobs.reports.tradeoff_page import is_tradeoff, open_study, render_tradeoff

    studies = [is_tradeoff(path) for path in runs]
    if any(studies):
        if not all(studies):
            raise click.UsageError(
                "a trade-off study's page draws studies only: give tradeoff.json files (or "
                "their folders) alone, and runs in a report of their own"
            )
        out = output or Path(runs[0] if runs[0].is_dir() else runs[0].parent) / "tradeoff.html"
        render_tradeoff([open_study(path) for path in runs], out, figures_dir, fmt)
        click.echo(f"report: {out}" + (f", figures in {figures_dir}/" if figures_dir else ""))
        return
    opened = [open_run(path) for path in runs]
    out = output or default_report_path(runs)
    render_report(opened, out, figures_dir, fmt)
    click.echo(f"report: {out}" + (f", figures in {figures_dir}/" if figures_dir else ""))
