"""``diffobs report``: one self-contained HTML page per run, a comparison of several, or
the index of a folder of runs (``diffobs report DIR``)."""

from __future__ import annotations

import sys
from pathlib import Path

import click


@click.command()
@click.argument(
    "runs", metavar="RUN.mcap...|DIR", nargs=-1, required=True, type=click.Path(path_type=Path)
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

    A folder, alone, gives its index, DIR/index.html. An experiment's folder (written by
    `diffobs run SPEC --out-dir D`: it has index.json) gets the experiment's name, spec, a
    sortable table of its runs (swept and drawn values, status, checks, metrics with units),
    each linked to its page, and its comparisons' figures. A folder of experiments (as
    runs/paper/) gets an index of their indexes, its studies, pages and single runs. Every
    run page (and study page) that is missing or older than its file is rendered first, one
    progress bar over them on a terminal; each page links back to its index.

    \b
    Examples:
      diffobs report runs/paper-open-loop.mcap
      diffobs report runs/paper-open-loop.mcap clean.mcap -o compare.html --figures-dir figs
      diffobs report runs/tradeoff/tradeoff.json
      diffobs report runs/noise-sweep
              its runs' pages and the experiment's index, runs/noise-sweep/index.html
    """
    from diffobs.reports import default_report_path, render_report

    if fmt is not None and figures_dir is None:
        raise click.UsageError(
            "--format sets the format of the figures saved in --figures-dir; give "
            "--figures-dir DIR too (the page's own figures are inline SVG)"
        )
    fmt = fmt or "pdf"
    from diffobs.reports.studies.tradeoff_page import is_tradeoff, open_study, render_tradeoff

    studies = [is_tradeoff(path) for path in runs]
    folders = [path.is_dir() and not study for path, study in zip(runs, studies, strict=True)]
    if any(folders) and not any(studies):  # a study among them: the studies' own message
        if len(runs) > 1:
            raise click.UsageError(
                "a folder's index is a page of its own: give the folder alone "
                "(diffobs report DIR), and runs in a report of their own"
            )
        if output is not None or figures_dir is not None:
            raise click.UsageError(
                "a folder's index is written as DIR/index.html, its figures inline: "
                "-o and --figures-dir name a page of runs"
            )
        _index(runs[0])
        return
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
    from diffobs.reports.compare.page_runs import open_for_page

    opened = open_for_page(runs)
    out = output or default_report_path(runs)
    render_report(opened, out, figures_dir, fmt)
    click.echo(f"report: {out}" + (f", figures in {figures_dir}/" if figures_dir else ""))


def _index(folder: Path) -> None:
    """``report DIR``: the stale pages, then the indexes; a bar on a terminal, otherwise a
    line each tenth of the way."""
    from diffobs.reports.index.folder_index import report_folder

    from ._progress import ProgressBar

    with ProgressBar(sys.stderr.isatty(), "report") as bar:

        def progress(done: int, total: int, what: str) -> None:
            if bar is not None:
                bar(done, total)
            elif done == total or done * 10 // total > (done - 1) * 10 // total:
                click.echo(f"report: {done}/{total} {what}", err=True)

        out, rendered, kept = report_folder(folder, progress)
    pages = "1 page" if rendered == 1 else f"{rendered} pages"
    click.echo(f"report: {out} ({pages} rendered, {kept} up to date)")
